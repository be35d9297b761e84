//! The Newton iteration matrix S = a M + b C + c K of the chain and its
//! O(N) solve.
//!
//! About a vertical string the hinge stiffness is isotropic about the axis,
//! so for every body but the bit S does not change as the string spins, and
//! it splits exactly into four independent systems: axial (tridiagonal),
//! torsional (tridiagonal), and two identical lateral planes (x, tilt about
//! y) and (y, -tilt about x), each a 2x2-block tridiagonal. These are
//! factorized once, and again only when a stabilizer with clearance makes or
//! breaks contact.
//!
//! The bit body carries what breaks that symmetry: its centre-of-gravity
//! offset (which couples its torsion to lateral motion and its axial motion
//! to tilt), the bit-rock contact and torque, a near-bit stabilizer. Its six
//! unknowns get an exact dense 6x6 block, rebuilt from the bit's current
//! orientation, and are eliminated against the rest of the chain by a Schur
//! complement (six extra solves per factorization, O(N) per solve).
//! What S still leaves out elsewhere (gyroscopic coupling, geometric
//! stiffness of the axial load, tilt) the Newton iteration corrects.

use nalgebra::{Matrix3, Matrix6, Vector2, Vector3, Vector6};

use super::banded::{
    BlockTridiagonal, BlockTridiagonalLu, ChainFactors, ChainRhs, ChainRow, Tridiagonal,
    TridiagonalLu,
};
use super::lu6::Lu6;
use crate::model::{Chain, Joint};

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

/// The bit's state that its block depends on, set before each solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BitState {
    /// Rotations of the bit body and of the body above it.
    pub rotation: Matrix3<f64>,
    pub rotation_above: Matrix3<f64>,
    /// Angular velocity of the bit (inertial), for its gyroscopic terms.
    pub omega: Vector3<f64>,
    /// Bit-rock contact stiffness and damping (0 off contact).
    pub contact_stiffness: f64,
    pub contact_damping: f64,
    /// d(torque on bit)/d(omega), N m s/rad.
    pub torque_slope: f64,
    /// d(torque on bit)/d(weight on bit) (m) and d(weight on bit)/d(omega)
    /// (N s/rad): the rock law's coupling of the bit's axial motion and
    /// its spin (0 without one).
    pub torque_per_weight: f64,
    pub weight_slope: f64,
}

impl BitState {
    /// True when the bit's contact and torque terms of `s` are within 5 %
    /// of these.
    pub fn is_near_terms(&self, s: &BitState) -> bool {
        let near = |a: f64, b: f64| (a - b).abs() <= 0.05 * a.abs().max(b.abs());
        near(s.contact_stiffness, self.contact_stiffness)
            && near(s.contact_damping, self.contact_damping)
            && near(s.torque_slope, self.torque_slope)
            && near(s.torque_per_weight, self.torque_per_weight)
            && near(s.weight_slope, self.weight_slope)
    }

    /// True when S built for `self` still serves `s`: the rotations and
    /// the angular velocity near, and the terms (`is_near_terms`).
    fn is_near(&self, s: &BitState) -> bool {
        (s.rotation - self.rotation).amax() < BIT_TURN
            && (s.rotation_above - self.rotation_above).amax() < BIT_TURN
            && (s.omega - self.omega).amax() < 0.05 * (1.0 + self.omega.amax())
            && self.is_near_terms(s)
    }
}

/// How far the bit's and its neighbour's rotation matrices may move (any
/// entry) before the bit's block is rebuilt. The spin turns the block's
/// centre-of-gravity terms with it; a block kept over a turn of 0.1 rad
/// misses S^-1 J e_k at the bit by up to 0.04 (0.001 for a block built at
/// the bit's own state; `solver`'s test of it), so each Newton iteration
/// still gains more than 20x, and the iterations per step stay 1.04. At
/// 12 rad/s it rebuilds every eighth step instead of at every evaluation
/// (`docs/performance.md`, 2026-12-24, second part).
pub(super) const BIT_TURN: f64 = 0.1;

/// The decoupled systems of bodies 0..N-2.
#[derive(Debug, Clone)]
struct Rest {
    lateral_base: BlockTridiagonal,
    lateral: BlockTridiagonalLu,
    axial: TridiagonalLu,
    torsion: TridiagonalLu,
    plane_x: Vec<Vector2<f64>>,
    plane_y: Vec<Vector2<f64>>,
    line_z: Vec<f64>,
    line_t: Vec<f64>,
}

impl Rest {
    /// The four systems' factors and right-hand sides.
    fn systems(&mut self) -> (ChainFactors<'_>, ChainRhs<'_>) {
        (
            ChainFactors {
                lateral: &self.lateral,
                axial: &self.axial,
                torsion: &self.torsion,
            },
            ChainRhs {
                plane_x: &mut self.plane_x,
                plane_y: &mut self.plane_y,
                axial: &mut self.line_z,
                torsion: &mut self.line_t,
            },
        )
    }

    /// Loads -[rv; rw] into the four systems and eliminates forward (the
    /// loading inside the sweep: see [`ChainFactors`]).
    fn forward(&mut self, rv: &[Vector3<f64>], rw: &[Vector3<f64>]) {
        let n = self.line_z.len();
        let (rv, rw) = (&rv[..n], &rw[..n]);
        let (factors, rhs) = self.systems();
        factors.forward(rhs, |i| {
            let (v, w) = (rv[i], rw[i]);
            ChainRow::new(
                Vector2::new(-v.x, -w.y),
                Vector2::new(-v.y, w.x),
                -v.z,
                -w.z,
            )
        });
    }

    /// The forward-eliminated right-hand side at the last body, as an
    /// inertial 6-vector (dv; dw).
    fn last_rhs(&self) -> Vector6<f64> {
        let k = self.line_z.len() - 1;
        let (px, py) = (self.plane_x[k], self.plane_y[k]);
        Vector6::new(px[0], py[0], self.line_z[k], -py[1], px[1], self.line_t[k])
    }

    /// Subtracts an inertial 6-vector from the last body's right-hand side.
    fn sub_last_rhs(&mut self, f: &Vector6<f64>) {
        let k = self.line_z.len() - 1;
        self.plane_x[k] -= Vector2::new(f[0], f[4]);
        self.plane_y[k] -= Vector2::new(f[1], -f[3]);
        self.line_z[k] -= f[2];
        self.line_t[k] -= f[5];
    }

    /// Back substitution, and the result into rv, rw (inside the sweep).
    fn backward(&mut self, rv: &mut [Vector3<f64>], rw: &mut [Vector3<f64>]) {
        let n = self.line_z.len();
        let (rv, rw) = (&mut rv[..n], &mut rw[..n]);
        let (factors, rhs) = self.systems();
        factors.backward(rhs, |i, r| {
            let (px, py) = (r.plane_x, r.plane_y);
            rv[i] = Vector3::new(px[0], py[0], r.axial);
            rw[i] = Vector3::new(-py[1], px[1], r.torsion);
        });
    }

    /// The last body's diagonal block of S_rr^-1 (the inverse of its last
    /// pivots), in inertial components (dv; dw).
    fn last_inverse_block(&self) -> Matrix6<f64> {
        let p = self.lateral.last_inverse_pivot();
        let mut g = Matrix6::zeros();
        // Plane x: (v_x, w_y); plane y: (v_y, -w_x).
        g[(0, 0)] = p[(0, 0)];
        g[(0, 4)] = p[(0, 1)];
        g[(4, 0)] = p[(1, 0)];
        g[(4, 4)] = p[(1, 1)];
        g[(1, 1)] = p[(0, 0)];
        g[(1, 3)] = -p[(0, 1)];
        g[(3, 1)] = -p[(1, 0)];
        g[(3, 3)] = p[(1, 1)];
        g[(2, 2)] = self.axial.last_inverse_pivot();
        g[(5, 5)] = self.torsion.last_inverse_pivot();
        g
    }
}

/// A stabilizer as the matrix sees it: its body, its contact point's axial
/// offset, and its stiffness and damping in S (c k + b c_s).
#[derive(Debug, Clone, Copy)]
struct StabilizerLink {
    body: usize,
    axial_offset: f64,
    scale: f64,
}

/// What the bit's block is built from: the bit body, the hinge above it and
/// the anchor below.
#[derive(Debug, Clone, Copy)]
struct BitBody {
    hinge: Joint,
    bottom_anchor: Joint,
    half_length: f64,
    half_length_above: f64,
    cg_offset: Vector3<f64>,
    mass: f64,
    inertia: Matrix3<f64>,
    drag: (f64, f64, f64),
}

/// S, factorized.
#[derive(Debug, Clone)]
pub struct IterationMatrix {
    scales: Scales,
    rest: Rest,
    stabilizers: Vec<StabilizerLink>,
    engaged: Vec<bool>,
    /// The last rest body's diagonal block of S_rr^-1.
    g: Matrix6<f64>,
    body: BitBody,
    bit: Option<BitState>,
    /// The coupling block (rows: body N-2, columns: bit) and the factors of
    /// the bit's Schur complement.
    coupling: Matrix6<f64>,
    schur: Option<Lu6>,
    bit_preload: (f64, f64),
}

/// T = [I, -[a]x]: the displacement of a point at arm `a` for (dc, dth).
/// (Negations here and in the bit's block by `map`: nalgebra's `Neg` of a
/// matrix walks its element iterator, which does not unroll, about 450
/// instructions a block rebuild; `map` is indexed loops, the same bits.)
pub(super) fn point_map(a: &Vector3<f64>) -> nalgebra::Matrix3x6<f64> {
    let mut t = nalgebra::Matrix3x6::zeros();
    t.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    t.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&a.cross_matrix().map(|e| -e));
    t
}

/// The rock law's coupling of the bit's axial motion and its spin in S
/// (scales `s`): the weight W acts up at the bit's face (point map
/// `face_map`, `up` the hole's axis there) and falls with the spin
/// (d W / d Omega); the torque T acts about `axis`, against the spin
/// (Omega the angular velocity along `axis`), and follows the weight
/// (d T / d W, with -d W / d(face height and velocity) the contact's
/// slopes).
pub(super) fn rock_coupling(
    s: &Scales,
    bit: &BitState,
    face_map: &nalgebra::Matrix3x6<f64>,
    up: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> Matrix6<f64> {
    let face = face_map.transpose() * up;
    let spin = Vector6::new(0.0, 0.0, 0.0, axis.x, axis.y, axis.z);
    let weight = s.stiffness * bit.contact_stiffness + s.damping * bit.contact_damping;
    face * spin.transpose() * (-s.damping * bit.weight_slope)
        - spin * face.transpose() * (bit.torque_per_weight * weight)
}

/// k_t I + (k_a - k_t) n n^T.
pub(super) fn axis_split(transverse: f64, axial: f64, n: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * transverse + n * n.transpose() * (axial - transverse)
}

/// The four decoupled systems of bodies 0..N-2 about the straight string:
/// mass, drag, hinges and the top anchor (stabilizers are added at each
/// factorization, the bit's hinge side here).
fn rest_systems(chain: &Chain, scales: Scales) -> (BlockTridiagonal, Tridiagonal, Tridiagonal) {
    let n = chain.body_count();
    let nr = n - 1;
    let (a, b, c) = (scales.mass, scales.damping, scales.stiffness);
    let mut lat = BlockTridiagonal::zeros(nr);
    let mut ax = Tridiagonal::zeros(nr);
    let mut tor = Tridiagonal::zeros(nr);
    for (i, body) in chain.bodies[..nr].iter().enumerate() {
        let seg = &body.segment;
        lat.diag[i][(0, 0)] += a * seg.mass + b * body.drag_lateral;
        lat.diag[i][(1, 1)] += a * seg.transverse_inertia;
        ax.diag[i] += a * seg.mass + b * body.drag_axial;
        tor.diag[i] += a * seg.polar_inertia + b * body.drag_torsional;
    }
    for (j, hinge) in chain.hinges.iter().enumerate() {
        let s_t = c * hinge.k_transverse + b * hinge.c_transverse;
        let s_b = c * hinge.k_bending + b * hinge.c_bending;
        let s_a = c * hinge.k_axial + b * hinge.c_axial;
        let s_tor = c * hinge.k_torsional + b * hinge.c_torsional;
        // Gap of the hinge between j and j+1 in one plane:
        // (u_{j+1} + h_{j+1} psi_{j+1}) - (u_j - h_j psi_j).
        let h_above = chain.bodies[j].half_length();
        if j + 1 < nr {
            let h_below = chain.bodies[j + 1].half_length();
            lat.add_link(
                j,
                Vector2::new(-1.0, h_above),
                Vector2::new(1.0, h_below),
                s_t,
            );
            lat.add_link(j, Vector2::new(0.0, -1.0), Vector2::new(0.0, 1.0), s_b);
            ax.add_link(j, s_a);
            tor.add_link(j, s_tor);
        } else {
            // Body N-2's side of the hinge to the bit.
            lat.add_local(j, Vector2::new(-1.0, h_above), s_t);
            lat.add_local(j, Vector2::new(0.0, 1.0), s_b);
            ax.diag[j] += s_a;
            tor.diag[j] += s_tor;
        }
    }
    let top = &chain.top_anchor;
    let h0 = chain.bodies[0].half_length();
    lat.add_local(
        0,
        Vector2::new(1.0, h0),
        c * top.k_transverse + b * top.c_transverse,
    );
    lat.add_local(
        0,
        Vector2::new(0.0, 1.0),
        c * top.k_bending + b * top.c_bending,
    );
    ax.diag[0] += c * top.k_axial + b * top.c_axial;
    tor.diag[0] += c * top.k_torsional + b * top.c_torsional;
    (lat, ax, tor)
}

/// Adds the geometric stiffness of an axial preload to the lateral
/// systems; returns the bit's share (its hinge and anchor, and the dead
/// force at the bit) as the tilt stiffness of the bit block.
fn add_preload(chain: &Chain, c: f64, pre: &Preload, lat: &mut BlockTridiagonal) -> (f64, f64) {
    let n = chain.body_count();
    let nr = n - 1;
    let mut bit_preload = (0.0, 0.0);
    let geo = |p: f64, k_t: f64, k_a: f64| {
        let ratio = if k_a > 0.0 { 1.0 - k_t / k_a } else { 0.0 };
        (c * p, c * p * ratio)
    };
    let gm = [Vector2::new(0.0, 0.5), Vector2::new(0.0, 0.5)];
    for (j, hinge) in chain.hinges.iter().enumerate() {
        let (p, pc) = geo(pre.hinge[j], hinge.k_transverse, hinge.k_axial);
        let (h_above, h_below) = (
            chain.bodies[j].half_length(),
            chain.bodies[j + 1].half_length(),
        );
        let gd = [Vector2::new(-1.0, h_above), Vector2::new(1.0, h_below)];
        // -P h/2 psi^2 on each side; P' d_x psi_mean, symmetric.
        lat.diag[j][(1, 1)] -= p * h_above;
        lat.diag[j] += (gd[0] * gm[0].transpose() + gm[0] * gd[0].transpose()) * pc;
        if j + 1 < nr {
            lat.diag[j + 1][(1, 1)] -= p * h_below;
            lat.diag[j + 1] += (gd[1] * gm[1].transpose() + gm[1] * gd[1].transpose()) * pc;
            lat.off[j] += (gd[0] * gm[1].transpose() + gm[0] * gd[1].transpose()) * pc;
        } else {
            bit_preload.0 -= p * h_below;
        }
    }
    let top = &chain.top_anchor;
    let (pt, ptc) = geo(pre.top_anchor, top.k_transverse, top.k_axial);
    let h0 = chain.bodies[0].half_length();
    let (gd, gmv) = (Vector2::new(1.0, h0), Vector2::new(0.0, 0.5));
    lat.diag[0][(1, 1)] -= pt * h0;
    lat.diag[0] += (gd * gmv.transpose() + gmv * gd.transpose()) * ptc;
    lat.diag[0][(1, 1)] += c * pre.top_force * h0;
    let bottom = &chain.bottom_anchor;
    let (pb, _) = geo(pre.bottom_anchor, bottom.k_transverse, bottom.k_axial);
    let h_bit = chain.bodies[nr].half_length();
    bit_preload.0 -= pb * h_bit;
    bit_preload.1 = -c * pre.bottom_force * h_bit;
    bit_preload
}

impl IterationMatrix {
    /// Builds and factorizes S with all stabilizers engaged.
    pub fn new(chain: &Chain, scales: Scales) -> Result<IterationMatrix, Singular> {
        Self::with_preload(chain, scales, None)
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
        preload: Option<&Preload>,
    ) -> Result<IterationMatrix, Singular> {
        let n = chain.body_count();
        let nr = n - 1;
        let (b, c) = (scales.damping, scales.stiffness);
        let (mut lat, ax, tor) = rest_systems(chain, scales);
        let bit_preload = match preload {
            Some(pre) => add_preload(chain, c, pre, &mut lat),
            None => (0.0, 0.0),
        };
        // The stabilizers, then every body's wall contact: the same radial
        // spring-damper as the matrix sees it.
        let stabilizers: Vec<StabilizerLink> = chain
            .stabilizers
            .iter()
            .chain(&chain.wall_contacts)
            .map(|s| StabilizerLink {
                body: s.body,
                axial_offset: s.axial_offset,
                scale: c * s.stiffness + b * s.damping,
            })
            .collect();
        let engaged = vec![true; stabilizers.len()];
        let lateral = Self::factor_lateral(&lat, &stabilizers, &engaged)?;
        let rest = Rest {
            lateral_base: lat,
            lateral,
            axial: ax.factor().ok_or(Singular)?,
            torsion: tor.factor().ok_or(Singular)?,
            plane_x: vec![Vector2::zeros(); nr],
            plane_y: vec![Vector2::zeros(); nr],
            line_z: vec![0.0; nr],
            line_t: vec![0.0; nr],
        };
        let bit = &chain.bodies[nr];
        let seg = &bit.segment;
        let mut m = IterationMatrix {
            scales,
            rest,
            stabilizers,
            engaged,
            g: Matrix6::zeros(),
            body: BitBody {
                hinge: chain.hinges[nr - 1],
                bottom_anchor: chain.bottom_anchor,
                half_length: bit.half_length(),
                half_length_above: chain.bodies[nr - 1].half_length(),
                cg_offset: bit.cg_offset,
                mass: seg.mass,
                inertia: Matrix3::from_diagonal(&Vector3::new(
                    seg.transverse_inertia,
                    seg.transverse_inertia,
                    seg.polar_inertia,
                )),
                drag: (bit.drag_lateral, bit.drag_axial, bit.drag_torsional),
            },
            bit: None,
            coupling: Matrix6::zeros(),
            schur: None,
            bit_preload,
        };
        m.refresh_interface();
        m.set_bit_state(BitState {
            rotation: Matrix3::identity(),
            rotation_above: Matrix3::identity(),
            omega: Vector3::zeros(),
            contact_stiffness: 0.0,
            contact_damping: 0.0,
            torque_slope: 0.0,
            torque_per_weight: 0.0,
            weight_slope: 0.0,
        })?;
        Ok(m)
    }

    fn factor_lateral(
        base: &BlockTridiagonal,
        links: &[StabilizerLink],
        engaged: &[bool],
    ) -> Result<BlockTridiagonalLu, Singular> {
        let mut m = base.clone();
        let nr = m.diag.len();
        for (s, on) in links.iter().zip(engaged) {
            if *on && s.body < nr {
                m.add_local(s.body, Vector2::new(1.0, s.axial_offset), s.scale);
            }
        }
        m.factor().ok_or(Singular)
    }

    fn refresh_interface(&mut self) {
        self.g = self.rest.last_inverse_block();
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
            self.rest.lateral =
                Self::factor_lateral(&self.rest.lateral_base, &self.stabilizers, &self.engaged)?;
            self.refresh_interface();
            if let Some(state) = self.bit {
                self.bit = None;
                self.set_bit_state(state)?;
            }
        }
        Ok(changed)
    }

    /// Rebuilds the bit block for the bit's current state, unless it is
    /// close to the one it was built for (S is an approximation of the
    /// Jacobian: a rotation of up to `BIT_TURN` (a tenth of a radian), or
    /// a 5 % change of a slope or contact term, does not need a new block).
    pub fn set_bit_state(&mut self, s: BitState) -> Result<(), Singular> {
        if self.bit.is_some_and(|old| old.is_near(&s)) {
            return Ok(());
        }
        let (sbb, coupling) = self.bit_blocks(&s);
        let schur = sbb - coupling.transpose() * self.g * coupling;
        let lu = Lu6::new(&schur).ok_or(Singular)?;
        self.coupling = coupling;
        self.schur = Some(lu);
        self.bit = Some(s);
        Ok(())
    }

    /// The bit's diagonal block of S and its coupling block to body N-2.
    fn bit_blocks(&self, s: &BitState) -> (Matrix6<f64>, Matrix6<f64>) {
        let (b, c) = (self.scales.damping, self.scales.stiffness);
        let a_mass = self.scales.mass;
        let r = s.rotation;
        let body = self.body;
        let h2 = body.half_length;
        let e = body.cg_offset;
        let nb = r.column(2).into_owned();
        let na = s.rotation_above.column(2).into_owned();
        let mut sbb = Matrix6::zeros();
        // Mass, world inertia, drag, gyroscopic terms of the residual.
        let iw = r * body.inertia * r.transpose();
        sbb.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::from_diagonal(&Vector3::new(
                a_mass * body.mass + b * body.drag.0,
                a_mass * body.mass + b * body.drag.0,
                a_mass * body.mass + b * body.drag.1,
            )));
        let w = s.omega;
        let gyro = (w.cross_matrix() * iw - (iw * w).cross_matrix()) * b;
        let mut rot = iw * a_mass + gyro;
        rot[(2, 2)] += b * body.drag.2 + b * s.torque_slope;
        // Hinge to the body above: gap d = T_b dq_b - T_a dq_a.
        let j = &body.hinge;
        let n = (na + nb) * 0.5;
        let k3 = axis_split(
            c * j.k_transverse + b * j.c_transverse,
            c * j.k_axial + b * j.c_axial,
            &n,
        );
        let kr = axis_split(
            c * j.k_bending + b * j.c_bending,
            c * j.k_torsional + b * j.c_torsional,
            &n,
        );
        let tb = point_map(&(r * (Vector3::new(0.0, 0.0, h2) - e)));
        let ta = point_map(&(s.rotation_above * Vector3::new(0.0, 0.0, -body.half_length_above)));
        sbb += tb.transpose() * k3 * tb;
        let mut coupling = (ta.transpose() * k3 * tb).map(|e| -e);
        rot += kr;
        let mut cr = coupling.fixed_view::<3, 3>(3, 3).into_owned();
        cr -= kr;
        coupling.fixed_view_mut::<3, 3>(3, 3).copy_from(&cr);
        // Bottom anchor, bit-rock contact, stabilizers on the bit body.
        let bottom = r * (Vector3::new(0.0, 0.0, -h2) - e);
        let tbot = point_map(&bottom);
        let an = &body.bottom_anchor;
        let n_an = (nb + Vector3::z()) * 0.5;
        let k_an = axis_split(
            c * an.k_transverse + b * an.c_transverse,
            c * an.k_axial + b * an.c_axial,
            &n_an,
        ) + Vector3::z()
            * Vector3::z().transpose()
            * (c * s.contact_stiffness + b * s.contact_damping);
        sbb += tbot.transpose() * k_an * tbot;
        sbb += rock_coupling(&self.scales, s, &tbot, &Vector3::z(), &Vector3::z());
        rot += axis_split(
            c * an.k_bending + b * an.c_bending,
            c * an.k_torsional + b * an.c_torsional,
            &n_an,
        );
        let nbody = self.rest.line_z.len();
        let lateral_only = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0));
        for (st, on) in self.stabilizers.iter().zip(&self.engaged) {
            if *on && st.body == nbody {
                let t = point_map(&(r * (Vector3::new(0.0, 0.0, st.axial_offset) - e)));
                sbb += t.transpose() * (lateral_only * st.scale) * t;
            }
        }
        // Geometric stiffness of a static solve's preload on the bit's tilt.
        rot[(0, 0)] += self.bit_preload.0 + self.bit_preload.1;
        rot[(1, 1)] += self.bit_preload.0 + self.bit_preload.1;
        let mut srot = sbb.fixed_view::<3, 3>(3, 3).into_owned();
        srot += rot;
        sbb.fixed_view_mut::<3, 3>(3, 3).copy_from(&srot);
        (sbb, coupling)
    }

    /// Solves S [dv; dw] = -[rv; rw] in place (inertial components: rv the
    /// translational, rw the rotational residual of each body). One pass of
    /// block elimination with the bit as the last unknown: forward through
    /// the rest, the bit's Schur complement, back substitution.
    pub fn solve(&mut self, rv: &mut [Vector3<f64>], rw: &mut [Vector3<f64>]) {
        let nr = rv.len() - 1;
        let rb = Vector6::new(rv[nr].x, rv[nr].y, rv[nr].z, rw[nr].x, rw[nr].y, rw[nr].z);
        self.rest.forward(&rv[..nr], &rw[..nr]);
        let f = self.rest.last_rhs();
        let rhs = -rb - self.coupling.transpose() * (self.g * f);
        let xb = match &self.schur {
            Some(lu) => lu.solve(&rhs),
            None => Vector6::zeros(),
        };
        self.rest.sub_last_rhs(&(self.coupling * xb));
        self.rest.backward(&mut rv[..nr], &mut rw[..nr]);
        rv[nr] = Vector3::new(xb[0], xb[1], xb[2]);
        rw[nr] = Vector3::new(xb[3], xb[4], xb[5]);
    }
}
