//! The Newton iteration matrix S = a M + b C + c K of the chain, linearised
//! about the straight vertical string, and its O(N) solve.
//!
//! About a vertical string the hinge stiffness is isotropic about the axis,
//! so S does not change as the string spins, and it splits exactly into four
//! independent systems: axial (tridiagonal), torsional (tridiagonal), and two
//! identical lateral planes (x, tilt about y) and (y, -tilt about x), each a
//! 2x2-block tridiagonal. It is refactored only when a stabilizer with
//! clearance makes or breaks contact; the bit's contact stiffness and torque
//! slope sit on the last diagonal entries and change only the last pivot.
//!
//! The bit's centre-of-gravity offset e couples its torsion to lateral
//! motion: turning the bit about its CG moves its hinge points sideways by
//! |e| dtheta. That coupling is rank one in the bit's torsional unknown, so
//! it is included exactly by a Schur complement on that unknown (one extra
//! plane solve per factorization, O(N) per solve).
//! What S still leaves out (gyroscopic coupling, geometric stiffness of the
//! axial load, tilt) the Newton iteration corrects.

use nalgebra::{Vector2, Vector3};

use super::banded::{BlockTridiagonal, BlockTridiagonalLu, Tridiagonal, TridiagonalLu};
use crate::model::Chain;

/// Scales of mass, damping and stiffness in S.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    pub mass: f64,
    pub damping: f64,
    pub stiffness: f64,
}

impl Scales {
    /// Implicit midpoint rule with step h: S = M + h/2 C + h^2/4 K.
    pub fn midpoint(h: f64) -> Scales {
        Scales {
            mass: 1.0,
            damping: h / 2.0,
            stiffness: h * h / 4.0,
        }
    }
}

/// Axial preload of the joints and dead vertical end forces, for the
/// geometric stiffness of a static solve (N; compression positive for
/// joints, upward positive for forces).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Preload {
    pub hinge: Vec<f64>,
    pub top_anchor: f64,
    pub bottom_anchor: f64,
    /// Dead upward force at the top hinge point (hook load).
    pub top_force: f64,
    /// Dead upward force at the bit (bit load, weight on bit).
    pub bottom_force: f64,
}

/// Error: the iteration matrix is singular (a free direction with no mass).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the chain's iteration matrix is singular")]
pub struct Singular;

/// S, factorized.
#[derive(Debug, Clone)]
pub struct IterationMatrix {
    scales: Scales,
    lateral_base: BlockTridiagonal,
    /// Stabilizer couplings (body, coupling vector) and their scaled stiffness.
    stabilizer_links: Vec<(usize, Vector2<f64>)>,
    stabilizer_scale: f64,
    engaged: Vec<bool>,
    lateral: BlockTridiagonalLu,
    axial: TridiagonalLu,
    torsion: TridiagonalLu,
    /// The bit's CG-offset coupling, when the bit has an offset.
    bit: Option<BitCoupling>,
    /// Unit lateral direction along which turning the bit moves its hinge
    /// points (e_z x the offset direction), set per iteration.
    bit_tangent: Vector2<f64>,
    /// Bit torque-slope term on the last torsional entry.
    bit_torsion_term: f64,
    plane_x: Vec<Vector2<f64>>,
    plane_y: Vec<Vector2<f64>>,
    line_z: Vec<f64>,
    line_t: Vec<f64>,
    /// Number of lateral refactorizations so far (for diagnostics).
    pub refactorizations: u64,
}

impl IterationMatrix {
    /// Builds and factorizes S with all stabilizers engaged.
    pub fn new(
        chain: &Chain,
        scales: Scales,
        stabilizer_stiffness: f64,
        stabilizer_damping: f64,
    ) -> Result<IterationMatrix, Singular> {
        Self::with_preload(
            chain,
            scales,
            stabilizer_stiffness,
            stabilizer_damping,
            None,
        )
    }

    /// As [`new`](Self::new), with the geometric stiffness of an axial
    /// preload in the lateral systems. Second-order expansion of a joint's
    /// energy about a vertical string carrying compression P:
    /// -P h/2 (psi_a^2 + psi_b^2) + P (1 - k_t/k_a) d_x (psi_a + psi_b)/2,
    /// with h = l/2 the arm and d_x the lateral gap; a dead vertical force
    /// F at axial arm a adds F a to its body's tilt stiffness.
    pub fn with_preload(
        chain: &Chain,
        scales: Scales,
        stabilizer_stiffness: f64,
        stabilizer_damping: f64,
        preload: Option<&Preload>,
    ) -> Result<IterationMatrix, Singular> {
        let n = chain.bodies;
        let seg = &chain.segment;
        let h2 = seg.length / 2.0;
        let (a, b, c) = (scales.mass, scales.damping, scales.stiffness);
        let hinge = &chain.hinge;

        let mut lat = BlockTridiagonal::zeros(n);
        let mut ax = Tridiagonal::zeros(n);
        let mut tor = Tridiagonal::zeros(n);
        for i in 0..n {
            lat.diag[i][(0, 0)] += a * seg.mass + b * chain.drag_lateral;
            lat.diag[i][(1, 1)] += a * seg.transverse_inertia;
            ax.diag[i] += a * seg.mass + b * chain.drag_axial;
            tor.diag[i] += a * seg.polar_inertia + b * chain.drag_torsional;
        }
        let s_t = c * hinge.k_transverse + b * hinge.c_transverse;
        let s_b = c * hinge.k_bending + b * hinge.c_bending;
        for j in 0..n - 1 {
            // Gap of the hinge between j and j+1 in one plane:
            // (u_{j+1} + h2 psi_{j+1}) - (u_j - h2 psi_j).
            lat.add_link(j, Vector2::new(-1.0, h2), Vector2::new(1.0, h2), s_t);
            lat.add_link(j, Vector2::new(0.0, -1.0), Vector2::new(0.0, 1.0), s_b);
            ax.add_link(j, c * hinge.k_axial + b * hinge.c_axial);
            tor.add_link(j, c * hinge.k_torsional + b * hinge.c_torsional);
        }
        if let Some(pre) = preload {
            let geo = |p: f64, k_t: f64, k_a: f64| {
                let ratio = if k_a > 0.0 { 1.0 - k_t / k_a } else { 0.0 };
                (c * p, c * p * ratio)
            };
            for j in 0..n - 1 {
                let (p, pc) = geo(pre.hinge[j], hinge.k_transverse, hinge.k_axial);
                // -P h/2 psi^2 on each side.
                lat.diag[j][(1, 1)] -= p * h2;
                lat.diag[j + 1][(1, 1)] -= p * h2;
                // P' d_x psi_mean, symmetric: P' (g_d g_m^T + g_m g_d^T).
                let gd = [Vector2::new(-1.0, h2), Vector2::new(1.0, h2)];
                let gm = [Vector2::new(0.0, 0.5), Vector2::new(0.0, 0.5)];
                lat.diag[j] += (gd[0] * gm[0].transpose() + gm[0] * gd[0].transpose()) * pc;
                lat.diag[j + 1] += (gd[1] * gm[1].transpose() + gm[1] * gd[1].transpose()) * pc;
                lat.off[j] += (gd[0] * gm[1].transpose() + gm[0] * gd[1].transpose()) * pc;
            }
            let (pt, ptc) = geo(
                pre.top_anchor,
                chain.top_anchor.k_transverse,
                chain.top_anchor.k_axial,
            );
            let (gd, gm) = (Vector2::new(1.0, h2), Vector2::new(0.0, 0.5));
            lat.diag[0][(1, 1)] -= pt * h2;
            lat.diag[0] += (gd * gm.transpose() + gm * gd.transpose()) * ptc;
            let (pb, pbc) = geo(
                pre.bottom_anchor,
                chain.bottom_anchor.k_transverse,
                chain.bottom_anchor.k_axial,
            );
            let gd = Vector2::new(-1.0, h2);
            lat.diag[n - 1][(1, 1)] -= pb * h2;
            lat.diag[n - 1] += (gd * gm.transpose() + gm * gd.transpose()) * pbc;
            lat.diag[0][(1, 1)] += c * pre.top_force * h2;
            lat.diag[n - 1][(1, 1)] -= c * pre.bottom_force * h2;
        }
        let top = &chain.top_anchor;
        lat.add_local(
            0,
            Vector2::new(1.0, h2),
            c * top.k_transverse + b * top.c_transverse,
        );
        lat.add_local(
            0,
            Vector2::new(0.0, 1.0),
            c * top.k_bending + b * top.c_bending,
        );
        ax.diag[0] += c * top.k_axial + b * top.c_axial;
        tor.diag[0] += c * top.k_torsional + b * top.c_torsional;
        let bot = &chain.bottom_anchor;
        lat.add_local(
            n - 1,
            Vector2::new(1.0, -h2),
            c * bot.k_transverse + b * bot.c_transverse,
        );
        lat.add_local(
            n - 1,
            Vector2::new(0.0, 1.0),
            c * bot.k_bending + b * bot.c_bending,
        );
        ax.diag[n - 1] += c * bot.k_axial + b * bot.c_axial;
        tor.diag[n - 1] += c * bot.k_torsional + b * bot.c_torsional;

        let stabilizer_links: Vec<(usize, Vector2<f64>)> = chain
            .stabilizers
            .iter()
            .map(|s| (s.body, Vector2::new(1.0, s.axial_offset)))
            .collect();
        let stabilizer_scale = c * stabilizer_stiffness + b * stabilizer_damping;
        let engaged = vec![true; stabilizer_links.len()];
        let lateral = Self::factor_lateral(&lat, &stabilizer_links, stabilizer_scale, &engaged)?;
        let offset = chain.cg_offset[n - 1].norm();
        let mut bit_springs = Vec::new();
        if offset > 0.0 && n >= 2 {
            // Springs on the bit body with their coupling vectors: the hinge
            // to body n-2, the bottom anchor, and stabilizers (by index).
            let mut g = vec![Vector2::zeros(); n];
            g[n - 2] = Vector2::new(-1.0, h2);
            g[n - 1] = Vector2::new(1.0, h2);
            bit_springs.push(BitSpring {
                g,
                scale: s_t,
                stabilizer: None,
            });
            let anchor = c * bot.k_transverse + b * bot.c_transverse;
            if anchor != 0.0 {
                let mut g = vec![Vector2::zeros(); n];
                g[n - 1] = Vector2::new(1.0, -h2);
                bit_springs.push(BitSpring {
                    g,
                    scale: anchor,
                    stabilizer: None,
                });
            }
            for (k, (body, gv)) in stabilizer_links.iter().enumerate() {
                if *body == n - 1 {
                    let mut g = vec![Vector2::zeros(); n];
                    g[n - 1] = *gv;
                    bit_springs.push(BitSpring {
                        g,
                        scale: stabilizer_scale,
                        stabilizer: Some(k),
                    });
                }
            }
        }
        let bit = if offset > 0.0 {
            Some(BitCoupling::new(offset, bit_springs, &lateral, &engaged))
        } else {
            None
        };
        let mut torsion = tor.factor().ok_or(Singular)?;
        if let Some(bc) = &bit {
            torsion.set_last_extra(bc.torsion_term);
        }
        Ok(IterationMatrix {
            scales,
            lateral_base: lat,
            stabilizer_links,
            stabilizer_scale,
            engaged,
            lateral,
            axial: ax.factor().ok_or(Singular)?,
            torsion,
            bit,
            bit_tangent: Vector2::new(0.0, 1.0),
            bit_torsion_term: 0.0,
            plane_x: vec![Vector2::zeros(); n],
            plane_y: vec![Vector2::zeros(); n],
            line_z: vec![0.0; n],
            line_t: vec![0.0; n],
            refactorizations: 0,
        })
    }

    pub fn scales(&self) -> Scales {
        self.scales
    }

    fn factor_lateral(
        base: &BlockTridiagonal,
        links: &[(usize, Vector2<f64>)],
        scale: f64,
        engaged: &[bool],
    ) -> Result<BlockTridiagonalLu, Singular> {
        let mut m = base.clone();
        for ((body, g), on) in links.iter().zip(engaged) {
            if *on {
                m.add_local(*body, *g, scale);
            }
        }
        m.factor().ok_or(Singular)
    }

    /// Makes the stabilizer terms match the contact states; refactorizes the
    /// lateral systems only if one changed.
    pub fn set_stabilizer_contacts(
        &mut self,
        contacts: impl Iterator<Item = bool>,
    ) -> Result<bool, Singular> {
        let mut changed = false;
        for (e, c) in self.engaged.iter_mut().zip(contacts) {
            if *e != c {
                *e = c;
                changed = true;
            }
        }
        if changed {
            self.lateral = Self::factor_lateral(
                &self.lateral_base,
                &self.stabilizer_links,
                self.stabilizer_scale,
                &self.engaged,
            )?;
            if let Some(bc) = &mut self.bit {
                bc.refresh(&self.lateral, &self.engaged);
            }
            self.apply_torsion_terms();
            self.refactorizations += 1;
        }
        Ok(changed)
    }

    fn apply_torsion_terms(&mut self) {
        let coupling = self.bit.as_ref().map_or(0.0, |b| b.torsion_term);
        let extra = self.bit_torsion_term + coupling;
        if extra != self.torsion.last_extra() {
            self.torsion.set_last_extra(extra);
        }
    }

    /// Sets the inertial direction of the bit's CG offset (x, y components
    /// of R e); only its direction is used.
    pub fn set_bit_offset_direction(&mut self, ex: f64, ey: f64) {
        let r = ex.hypot(ey);
        if r > 0.0 {
            self.bit_tangent = Vector2::new(-ey / r, ex / r);
        }
    }

    /// Sets the bit's contact stiffness/damping (axial) and torque slope
    /// (torsional) terms, already scaled.
    pub fn set_bit_terms(&mut self, axial: f64, torsional: f64) {
        if axial != self.axial.last_extra() {
            self.axial.set_last_extra(axial);
        }
        if torsional != self.bit_torsion_term {
            self.bit_torsion_term = torsional;
            self.apply_torsion_terms();
        }
    }

    /// Solves S [dv; dw] = -[rv; rw] in place (inertial components: rv the
    /// translational, rw the rotational residual of each body).
    pub fn solve(&mut self, rv: &mut [Vector3<f64>], rw: &mut [Vector3<f64>]) {
        let n = rv.len();
        for i in 0..n {
            self.plane_x[i] = Vector2::new(-rv[i].x, -rw[i].y);
            self.plane_y[i] = Vector2::new(-rv[i].y, rw[i].x);
            self.line_z[i] = -rv[i].z;
            self.line_t[i] = -rw[i].z;
        }
        self.lateral.solve(&mut self.plane_x);
        self.lateral.solve(&mut self.plane_y);
        self.axial.solve(&mut self.line_z);
        match &self.bit {
            None => self.torsion.solve(&mut self.line_t),
            Some(bc) => {
                // S = [P 0 bx; 0 P by; bx' by' T] with bx = -|e| t_x G.
                let (tx, ty) = (self.bit_tangent[0], self.bit_tangent[1]);
                let e = bc.offset;
                let gx = bc.dot_g(&self.plane_x);
                let gy = bc.dot_g(&self.plane_y);
                self.line_t[n - 1] += e * (tx * gx + ty * gy);
                self.torsion.solve(&mut self.line_t);
                let t = self.line_t[n - 1];
                for i in 0..n {
                    let z = bc.z[i];
                    self.plane_x[i] += z * (e * tx * t);
                    self.plane_y[i] += z * (e * ty * t);
                }
            }
        }
        for i in 0..n {
            rv[i] = Vector3::new(self.plane_x[i][0], self.plane_y[i][0], self.line_z[i]);
            rw[i] = Vector3::new(-self.plane_y[i][1], self.plane_x[i][1], self.line_t[i]);
        }
    }
}

/// A lateral spring-damper acting on the bit body: its plane coupling
/// vector and scaled coefficient.
#[derive(Debug, Clone)]
struct BitSpring {
    g: Vec<Vector2<f64>>,
    scale: f64,
    /// Index of the stabilizer it belongs to (engaged or not).
    stabilizer: Option<usize>,
}

/// Exact treatment of the bit's CG-offset coupling (see the module doc).
#[derive(Debug, Clone)]
struct BitCoupling {
    offset: f64,
    springs: Vec<BitSpring>,
    /// Bodies where G is nonzero.
    support: Vec<usize>,
    /// G = sum of scale * g over the engaged springs; z = P^-1 G.
    g: Vec<Vector2<f64>>,
    z: Vec<Vector2<f64>>,
    /// e^2 (sum of scales - G . P^-1 G), the Schur complement's change to
    /// the bit's torsional diagonal.
    torsion_term: f64,
}

impl BitCoupling {
    fn new(
        offset: f64,
        springs: Vec<BitSpring>,
        lateral: &BlockTridiagonalLu,
        engaged: &[bool],
    ) -> BitCoupling {
        let n = springs.first().map_or(0, |s| s.g.len());
        let mut support: Vec<usize> = springs
            .iter()
            .flat_map(|s| {
                s.g.iter()
                    .enumerate()
                    .filter(|(_, v)| **v != Vector2::zeros())
                    .map(|(i, _)| i)
            })
            .collect();
        support.sort_unstable();
        support.dedup();
        let mut bc = BitCoupling {
            offset,
            springs,
            support,
            g: vec![Vector2::zeros(); n],
            z: vec![Vector2::zeros(); n],
            torsion_term: 0.0,
        };
        bc.refresh(lateral, engaged);
        bc
    }

    fn refresh(&mut self, lateral: &BlockTridiagonalLu, engaged: &[bool]) {
        let n = self.g.len();
        self.g = vec![Vector2::zeros(); n];
        let mut total = 0.0;
        for s in &self.springs {
            if s.stabilizer.is_some_and(|k| !engaged[k]) {
                continue;
            }
            total += s.scale;
            for i in 0..n {
                self.g[i] += s.g[i] * s.scale;
            }
        }
        self.z = self.g.clone();
        lateral.solve(&mut self.z);
        let gz: f64 = self.g.iter().zip(&self.z).map(|(a, b)| a.dot(b)).sum();
        self.torsion_term = self.offset * self.offset * (total - gz);
    }

    /// G . v
    fn dot_g(&self, v: &[Vector2<f64>]) -> f64 {
        self.support.iter().map(|&i| self.g[i].dot(&v[i])).sum()
    }
}
