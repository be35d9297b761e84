//! The Newton iteration matrix S = a M + b C + c K of a string in a curved
//! hole: one dense 6x6 block per body and per hinge, in inertial
//! components, factorized by block elimination down the chain (O(N)).
//!
//! In a curved hole the bodies' axes differ from body to body, so the
//! straight string's split into four decoupled systems (see
//! `iteration_matrix`) does not exist: axial, lateral and tilt motions
//! couple through every hinge. Each hinge's blocks are the exact ones of
//! its spring-damper pair for the current axes and arms; each body's are
//! its mass, world inertia and drag, and each engaged support adds its
//! lateral stiffness across the body's axis. S depends on the
//! configuration only through the axes (a string spinning in the hole
//! leaves it unchanged), so it is rebuilt only when an axis has turned
//! since by its body's limit (a tenth of its polar over its transverse
//! inertia, at most a hundredth of a radian: `turn_limit`), a support
//! makes or breaks contact, or the bit's contact or torque slope changes
//! by 5 %; and then only from the first body whose blocks change down
//! (the elimination runs down the chain, so the pivots above it stand): a
//! stick-slipping bit's new torque slope refactors one pivot, not 330.
//! Left out, for Newton to correct: gyroscopic terms, friction slopes (at
//! long steps the step's linear solve carries them and the contacts'
//! direction, see `contact_slopes` and `krylov`) and, in dynamics, the
//! geometric stiffness of the axial forces (a static solve passes it in).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::iteration_matrix::{
    axis_split, point_map, rock_coupling, BitState, Preload, Scales, Singular,
};
use crate::model::{Chain, Joint};

fn add_rot(m: &mut Matrix6<f64>, k: &Matrix3<f64>) {
    let mut r = m.fixed_view_mut::<3, 3>(3, 3);
    r += k;
}

/// A joint's translational and rotational blocks in S about mean axis n.
fn joint_blocks(j: &Joint, s: &Scales, n: &Vector3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let (b, c) = (s.damping, s.stiffness);
    (
        axis_split(
            c * j.k_transverse + b * j.c_transverse,
            c * j.k_axial + b * j.c_axial,
            n,
        ),
        axis_split(
            c * j.k_bending + b * j.c_bending,
            c * j.k_torsional + b * j.c_torsional,
            n,
        ),
    )
}

/// Geometric stiffness of a force `f` applied at arm `a` of a body (the
/// torque a x f turns with the body): -[f]x [a]x on its rotation.
fn arm_stiffness(f: &Vector3<f64>, a: &Vector3<f64>) -> Matrix3<f64> {
    -(f.cross_matrix() * a.cross_matrix())
}

/// What S was built for: per body the rotation its blocks were built
/// with (bodies above a partial rebuild keep older ones), the supports'
/// contact states and the bit's terms.
#[derive(Debug, Clone, PartialEq)]
struct Built {
    rotation: Vec<Matrix3<f64>>,
    contacts: Vec<bool>,
    bit: BitState,
}

impl Built {
    /// The first body whose blocks must be rebuilt for `rotation`,
    /// `contacts` and `bit` (None: S serves as it is), taking the new
    /// rotations where they are needed. An axis turned by its body's limit
    /// (`limits`, see [`turn_limit`]) at body t: hinge t - 1's blocks reach
    /// body t - 1. A support making or breaking contact: its body. The
    /// bit's terms changed by 5 %: the last body. The bodies below the
    /// first one take the new rotations (so do the first one when it
    /// turned itself, the top body only); the bodies above keep theirs, and
    /// so their blocks and pivots.
    fn first_change(
        &mut self,
        chain: &Chain,
        rotation: &[Matrix3<f64>],
        contacts: &[bool],
        bit: &BitState,
        limits: &[f64],
    ) -> Option<usize> {
        let turned = |((b, r), limit): ((&Matrix3<f64>, &Matrix3<f64>), &f64)| {
            (b.column(2) - r.column(2)).amax() >= *limit
        };
        let t = self
            .rotation
            .iter()
            .zip(rotation)
            .zip(limits)
            .position(turned);
        let mut from = t.map(|t| t.saturating_sub(1));
        let mut at = |i: usize| from = Some(from.map_or(i, |f| f.min(i)));
        let supports = chain.stabilizers.iter().chain(&chain.wall_contacts);
        for ((sup, was), is) in supports.zip(&self.contacts).zip(contacts) {
            if was != is {
                at(sup.body);
            }
        }
        if !self.bit.is_near_terms(bit) {
            at(rotation.len() - 1);
        }
        if let Some(f) = from {
            let fresh = t.map_or(f + 1, |t| t.min(f + 1));
            self.rotation[fresh..].copy_from_slice(&rotation[fresh..]);
        }
        from
    }
}

/// S of a string in a curved hole, factorized.
#[derive(Debug, Clone)]
pub struct CurvedMatrix {
    scales: Scales,
    /// Per body the inverse of its pivot block, and inv * U (U the block
    /// coupling it to the body below).
    inverse: Vec<Matrix6<f64>>,
    upper: Vec<Matrix6<f64>>,
    inv_upper: Vec<Matrix6<f64>>,
    /// Per body below the top, inv * U^T of the block above: the forward
    /// sweep's one product on the chain's critical path (see `solve`).
    inv_lower: Vec<Matrix6<f64>>,
    z: Vec<Vector6<f64>>,
    /// The assembled blocks on the diagonal (before elimination).
    diag: Vec<Matrix6<f64>>,
    built: Option<Built>,
    /// Per body the turn of its axis that rebuilds S (see [`turn_limit`]).
    turn_limits: Vec<f64>,
}

/// The share of a body's polar over its transverse inertia that its axis
/// may turn by (rad) before S is rebuilt for it (see [`turn_limit`]).
const TURN_SHARE: f64 = 0.1;

/// The turn of a body's axis (rad) that S is rebuilt for: a hundredth of a
/// radian, or a tenth of the body's polar over its transverse inertia
/// where that is less. S holds each body's world inertia
/// Jt I + (Jp - Jt) n n^T for the axis n it was built with; an axis off by
/// d couples the spin to the tilt by (Jt - Jp) d, which beside the spin's
/// own Jp is d Jt / Jp. A 10 m pipe body has Jt / Jp = 2600, so at a
/// hundredth of a radian S missed its spin by more than the spin itself:
/// on the drilling well at 6 ms the first correction's contraction rate
/// rose past 1 (bodies at the top of the build leading), 2.43 iterations
/// per step. Limits of 1e-3, 3e-4, 1e-4 and 3e-5 rad for every body gave
/// 2.34, 1.97, 1.79 and 1.73 there and left the other wells' iterations
/// as they were; a tenth of Jp / Jt is 3.8e-5 rad for the pipe and
/// 4e-4 for the 8 in collars.
fn turn_limit(polar: f64, transverse: f64) -> f64 {
    (TURN_SHARE * polar / transverse).min(1e-2)
}

impl CurvedMatrix {
    pub fn new(chain: &Chain, scales: Scales) -> CurvedMatrix {
        let n = chain.body_count();
        CurvedMatrix {
            scales,
            inverse: vec![Matrix6::zeros(); n],
            upper: vec![Matrix6::zeros(); n.saturating_sub(1)],
            inv_upper: vec![Matrix6::zeros(); n.saturating_sub(1)],
            inv_lower: vec![Matrix6::zeros(); n],
            z: vec![Vector6::zeros(); n],
            diag: vec![Matrix6::zeros(); n],
            built: None,
            turn_limits: chain
                .bodies
                .iter()
                .map(|b| turn_limit(b.segment.polar_inertia, b.segment.transverse_inertia))
                .collect(),
        }
    }

    /// Rebuilds and refactorizes S for the configuration's `rotation`s
    /// (body to inertial), the supports' contact states and the bit's
    /// terms, unless the S in hand was built for nearly the same, and then
    /// from the first body whose blocks change (see the module's note);
    /// with a `preload` always, and whole.
    pub fn update(
        &mut self,
        chain: &Chain,
        rotation: &[Matrix3<f64>],
        contacts: impl Iterator<Item = bool>,
        bit: BitState,
        preload: Option<&Preload>,
    ) -> Result<(), Singular> {
        let contacts: Vec<bool> = contacts.collect();
        let (built, from) = match self.built.take() {
            Some(mut b) if preload.is_none() => {
                // What S was built for changes only with S: terms that
                // creep by under 5 % a step still rebuild once they add up.
                let from = b.first_change(chain, rotation, &contacts, &bit, &self.turn_limits);
                if from.is_some() {
                    b.contacts = contacts;
                    b.bit = bit;
                }
                (b, from)
            }
            _ => (
                Built {
                    rotation: rotation.to_vec(),
                    contacts,
                    bit,
                },
                Some(0),
            ),
        };
        if let Some(from) = from {
            // Left unbuilt on failure, so that the next update starts over.
            self.build(chain, &built, preload, from)?;
        }
        self.built = Some(built);
        Ok(())
    }

    /// Assembles the blocks of bodies `from` and below (and the hinges
    /// that reach them) for `built`, and eliminates from `from` down; the
    /// pivots above stand as they were.
    fn build(
        &mut self,
        chain: &Chain,
        built: &Built,
        preload: Option<&Preload>,
        from: usize,
    ) -> Result<(), Singular> {
        let (rotation, contacts, bit) = (&built.rotation, &built.contacts, &built.bit);
        let s = self.scales;
        let (a, b, c) = (s.mass, s.damping, s.stiffness);
        let n = chain.body_count();
        let axis = |i: usize| rotation[i].column(2).into_owned();
        let arms = |i: usize| {
            let (t, bo) = chain.bodies[i].hinge_arms();
            (rotation[i] * t, rotation[i] * bo)
        };
        let diag = &mut self.diag;
        for (i, body) in chain.bodies.iter().enumerate().skip(from) {
            let seg = &body.segment;
            let ax = axis(i);
            let d = &mut diag[i];
            *d = Matrix6::zeros();
            let lin = axis_split(
                a * seg.mass + b * body.drag_lateral,
                a * seg.mass + b * body.drag_axial,
                &ax,
            );
            d.fixed_view_mut::<3, 3>(0, 0).copy_from(&lin);
            let r = rotation[i];
            let inertia = Matrix3::from_diagonal(&Vector3::new(
                seg.transverse_inertia,
                seg.transverse_inertia,
                seg.polar_inertia,
            ));
            add_rot(d, &(r * inertia * r.transpose() * a));
            add_rot(d, &(ax * ax.transpose() * (b * body.drag_torsional)));
        }
        // Hinge from - 1 reaches body from (its own blocks are as before:
        // bodies from - 1 and above keep their rotations).
        for (j, hinge) in chain.hinges.iter().enumerate().skip(from.saturating_sub(1)) {
            let na = axis(j);
            let nb = axis(j + 1);
            let mean = (na + nb) * 0.5;
            let (k3, kr) = joint_blocks(hinge, &s, &mean);
            let ta = point_map(&arms(j).1);
            let tb = point_map(&arms(j + 1).0);
            let above = j >= from;
            if above {
                diag[j] += ta.transpose() * k3 * ta;
            }
            diag[j + 1] += tb.transpose() * k3 * tb;
            let mut u = -(ta.transpose() * k3 * tb);
            let mut ur = u.fixed_view_mut::<3, 3>(3, 3);
            ur -= kr;
            self.upper[j] = u;
            if above {
                add_rot(&mut diag[j], &kr);
            }
            add_rot(&mut diag[j + 1], &kr);
            if let Some(p) = preload {
                // The hinge force along the mean axis at each side's arm.
                let f_b = -mean * (c * p.hinge[j]);
                if above {
                    add_rot(&mut diag[j], &arm_stiffness(&-f_b, &arms(j).1));
                }
                add_rot(&mut diag[j + 1], &arm_stiffness(&f_b, &arms(j + 1).0));
            }
        }
        // The anchors hold the ends to their reference orientations.
        if !chain.top_anchor.is_empty() && from == 0 {
            // Split along the hole's axis at the anchor (see forces).
            let ground = chain.reference_orientation(0) * Vector3::z();
            let (k3, kr) = joint_blocks(&chain.top_anchor, &s, &ground);
            let t = point_map(&arms(0).0);
            diag[0] += t.transpose() * k3 * t;
            add_rot(&mut diag[0], &kr);
        }
        let last = n - 1;
        let (_, bottom_arm) = arms(last);
        let tbot = point_map(&bottom_arm);
        let bit_axis = axis(last);
        let up = chain
            .hole
            .as_ref()
            .map_or(Vector3::z(), |h| -h.tangent(chain.length()));
        let mut k_bottom =
            up * up.transpose() * (c * bit.contact_stiffness + b * bit.contact_damping);
        if !chain.bottom_anchor.is_empty() {
            let ground = chain.reference_orientation(last) * Vector3::z();
            let (k3, kr) = joint_blocks(&chain.bottom_anchor, &s, &ground);
            k_bottom += k3;
            add_rot(&mut diag[last], &kr);
        }
        diag[last] += tbot.transpose() * k_bottom * tbot;
        diag[last] += rock_coupling(&s, bit, &tbot, &up, &bit_axis);
        add_rot(
            &mut diag[last],
            &(bit_axis * bit_axis.transpose() * (b * bit.torque_slope)),
        );
        if let Some(p) = preload {
            if from == 0 {
                let (top_arm, _) = arms(0);
                let f_top = Vector3::z() * (c * p.top_force) - axis(0) * (c * p.top_anchor);
                add_rot(&mut diag[0], &arm_stiffness(&f_top, &top_arm));
            }
            let f_bottom = up * (c * p.bottom_force) + bit_axis * (c * p.bottom_anchor);
            add_rot(&mut diag[last], &arm_stiffness(&f_bottom, &bottom_arm));
        }
        let supports = chain.stabilizers.iter().chain(&chain.wall_contacts);
        for (sup, on) in supports.zip(contacts) {
            if *on && sup.body >= from {
                let i = sup.body;
                let ax = axis(i);
                let local = Vector3::new(0.0, 0.0, sup.axial_offset) - chain.bodies[i].cg_offset;
                let t = point_map(&(rotation[i] * local));
                let across = (Matrix3::identity() - ax * ax.transpose())
                    * (c * sup.stiffness + b * sup.damping);
                diag[i] += t.transpose() * across * t;
            }
        }
        // Block elimination: P_0 = D_0, P_i = D_i - U_{i-1}^T P_{i-1}^-1 U_{i-1}.
        for (i, d) in diag.iter().enumerate().skip(from) {
            let mut p = *d;
            if i > 0 {
                p -= self.upper[i - 1].transpose() * self.inv_upper[i - 1];
            }
            self.inverse[i] = p.try_inverse().ok_or(Singular)?;
            if i > 0 {
                self.inv_lower[i] = self.inverse[i] * self.upper[i - 1].transpose();
            }
            if i < last {
                self.inv_upper[i] = self.inverse[i] * self.upper[i];
            }
        }
        Ok(())
    }

    /// Solves S [dv; dw] = -[rv; rw] in place (inertial components).
    ///
    /// Each sweep waits on the body before: z_i needs z_{i-1}, x_i needs
    /// x_{i+1}, so the solve's time is the chain's latency, not its
    /// arithmetic. The forward sweep therefore takes z_i = inv_i (-r_i) -
    /// (inv_i U_{i-1}^T) z_{i-1} (the first product off the chain, one on
    /// it, instead of two on it), and each product on the chain sums its
    /// six columns pairwise (`mul6`).
    pub fn solve(&mut self, rv: &mut [Vector3<f64>], rw: &mut [Vector3<f64>]) {
        let n = rv.len();
        let mut previous = Vector6::zeros();
        for i in 0..n {
            let r = Vector6::new(rv[i].x, rv[i].y, rv[i].z, rw[i].x, rw[i].y, rw[i].z);
            let mut z = -mul6(&self.inverse[i], &r);
            if i > 0 {
                z -= mul6(&self.inv_lower[i], &previous);
            }
            self.z[i] = z;
            previous = z;
        }
        for i in (0..n).rev() {
            let mut x = self.z[i];
            if i + 1 < n {
                x -= mul6(&self.inv_upper[i], &previous);
            }
            previous = x;
            rv[i] = Vector3::new(x[0], x[1], x[2]);
            rw[i] = Vector3::new(x[3], x[4], x[5]);
        }
    }
}

/// m x with the six column products summed pairwise, ((c0 x0 + c1 x1) +
/// (c2 x2 + c3 x3)) + (c4 x4 + c5 x5): three additions deep where
/// nalgebra's product (a column at a time into one accumulator) is six,
/// which is what the solve's sweeps wait on.
#[inline(always)]
fn mul6(m: &Matrix6<f64>, x: &Vector6<f64>) -> Vector6<f64> {
    let c = |j: usize| m.column(j) * x[j];
    (c(0) + c(1)) + (c(2) + c(3)) + (c(4) + c(5))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Simulator;
    use crate::params::Params;
    use nalgebra::Rotation3;

    /// The build-and-hold well's string 0.05 s in, its bodies' rotations,
    /// and a bit on the rock (contact terms and a torque slope).
    fn curved_string() -> (Simulator, Vec<Matrix3<f64>>, BitState) {
        let (p, _) = Params::load("params/wells/build_and_hold.yaml", &[]).unwrap();
        let mut sim = Simulator::new(&p).unwrap();
        sim.run_until(0.05).unwrap();
        let rotation: Vec<Matrix3<f64>> = sim
            .state()
            .bodies
            .iter()
            .map(|b| b.orientation.to_rotation_matrix().into_inner())
            .collect();
        let n = rotation.len();
        let bit = BitState {
            rotation: rotation[n - 1],
            rotation_above: rotation[n - 2],
            omega: Vector3::zeros(),
            contact_stiffness: 1e8,
            contact_damping: 1e4,
            torque_slope: 100.0,
            torque_per_weight: 0.0,
            weight_slope: 0.0,
        };
        (sim, rotation, bit)
    }

    /// A solve of S: the correction for one fixed right-hand side.
    fn solution(m: &mut CurvedMatrix, n: usize) -> Vec<Vector3<f64>> {
        let mut rv: Vec<_> = (0..n)
            .map(|i| Vector3::new(1.0, -0.5, 0.25 * i as f64))
            .collect();
        let mut rw: Vec<_> = (0..n)
            .map(|i| Vector3::new(0.1 * i as f64, 2.0, -1.0))
            .collect();
        m.solve(&mut rv, &mut rw);
        rv.into_iter().chain(rw).collect()
    }

    /// S's solve is `want` and differs from the one `before` (so that the
    /// comparison can fail), which it then becomes.
    fn check(
        m: &mut CurvedMatrix,
        n: usize,
        before: &mut Vec<Vector3<f64>>,
        want: Vec<Vector3<f64>>,
        what: &str,
    ) {
        let got = solution(m, n);
        assert_eq!(got, want, "{what}");
        assert_ne!(&got, before, "{what} changes nothing");
        *before = got;
    }

    /// An S refactorized only from the first body whose blocks changed is
    /// the S built whole for the same blocks, bit for bit: after a support
    /// makes contact, after the bit's torque slope changes, and after an
    /// axis turns (the bodies above it keeping the rotations they were
    /// built with, the bodies from it down taking the new ones). And each
    /// change changes the solve, so the comparison can fail.
    #[test]
    fn a_partial_refactorization_is_the_whole_one() {
        let (sim, rotation, bit) = curved_string();
        let chain = &sim.model().chain;
        let n = chain.body_count();
        let supports = chain.stabilizers.len() + chain.wall_contacts.len();
        assert!(supports > 10, "{supports} supports");
        let mut contacts = vec![false; supports];
        let scales = Scales::midpoint(0.003);
        let update = |m: &mut CurvedMatrix, r: &[Matrix3<f64>], c: &[bool], b: BitState| {
            m.update(chain, r, c.iter().copied(), b, None).unwrap();
        };
        let whole = |r: &[Matrix3<f64>], c: &[bool], b: BitState| {
            let mut m = CurvedMatrix::new(chain, scales);
            update(&mut m, r, c, b);
            solution(&mut m, n)
        };
        let mut m = CurvedMatrix::new(chain, scales);
        update(&mut m, &rotation, &contacts, bit);
        let mut before = solution(&mut m, n);
        // A support halfway down makes contact.
        let k = supports / 2;
        contacts[k] = true;
        update(&mut m, &rotation, &contacts, bit);
        check(
            &mut m,
            n,
            &mut before,
            whole(&rotation, &contacts, bit),
            "a contact",
        );
        // The bit's torque slope doubles.
        let bit2 = BitState {
            torque_slope: 200.0,
            ..bit
        };
        update(&mut m, &rotation, &contacts, bit2);
        check(
            &mut m,
            n,
            &mut before,
            whole(&rotation, &contacts, bit2),
            "the bit's slope",
        );
        // A slope that creeps by 3 % an update: S stands for the first (it
        // is within 5 % of what S was built for) and is rebuilt at the
        // second (6.1 % from it), not left behind by a step-to-step test.
        let creep = |k: i32| BitState {
            torque_slope: 200.0 * 1.03_f64.powi(k),
            ..bit
        };
        update(&mut m, &rotation, &contacts, creep(1));
        assert_eq!(solution(&mut m, n), before, "a 3 % creep rebuilds");
        update(&mut m, &rotation, &contacts, creep(2));
        check(
            &mut m,
            n,
            &mut before,
            whole(&rotation, &contacts, creep(2)),
            "a creeping slope",
        );
        let bit2 = creep(2);
        // Every axis turns a little (below every body's limit), and body
        // t's by 0.02 rad: S takes the new rotations from t down only.
        let t = n / 3;
        let tilt = |r: &Matrix3<f64>, a: f64| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), a).into_inner() * r
        };
        let least = m.turn_limits.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        assert!(least > 0.0 && least < 1e-3, "least limit {least}");
        let mut turned: Vec<Matrix3<f64>> = rotation.iter().map(|r| tilt(r, 0.5 * least)).collect();
        turned[t] = tilt(&rotation[t], 0.02);
        update(&mut m, &turned, &contacts, bit2);
        let mixed: Vec<Matrix3<f64>> = (0..n)
            .map(|i| if i < t { rotation[i] } else { turned[i] })
            .collect();
        check(
            &mut m,
            n,
            &mut before,
            whole(&mixed, &contacts, bit2),
            "a turned axis",
        );
    }

    /// The pairwise product is nalgebra's to rounding: the two sum the same
    /// six products in other orders, so they differ by at most a few
    /// roundings of the sum of the products' sizes (6 eps bounds either
    /// sum's error).
    #[test]
    fn the_pairwise_product_is_the_product() {
        let m = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 11) as f64 - 5.3 + 0.1 * (r as f64));
        let x = Vector6::from_fn(|r, _| 1.0 / (r as f64 + 0.7) - 0.4);
        let got = mul6(&m, &x);
        let want = m * x;
        let size = m.abs() * x.abs();
        for r in 0..6 {
            let bound = 12.0 * f64::EPSILON * size[r];
            assert!(
                (got[r] - want[r]).abs() <= bound,
                "row {r}: {} {}",
                got[r],
                want[r]
            );
        }
    }

    /// The solve solves S: S times the solution is minus the right-hand
    /// side, with S multiplied out from its assembled blocks (D_i on the
    /// diagonal, U_i beside it), on a curved string with every other
    /// support in contact. The elimination is backward stable for this
    /// positive definite S, so the residual is rounding times S's size
    /// times the solution's: 1e-9 of the right-hand side's largest entry
    /// leaves room for S's spread of scales (mass to stiffness, 1e6).
    #[test]
    fn the_solve_solves_s() {
        let (sim, rotation, bit) = curved_string();
        let chain = &sim.model().chain;
        let n = chain.body_count();
        let supports = chain.stabilizers.len() + chain.wall_contacts.len();
        let mut m = CurvedMatrix::new(chain, Scales::midpoint(0.004));
        let contacts = (0..supports).map(|k| k % 2 == 0);
        m.update(chain, &rotation, contacts, bit, None).unwrap();
        let rhs: Vec<Vector6<f64>> = (0..n)
            .map(|i| Vector6::from_fn(|r, _| ((i * 5 + r * 3) % 7) as f64 - 3.0))
            .collect();
        let mut rv: Vec<Vector3<f64>> = rhs.iter().map(|r| r.fixed_rows::<3>(0).into()).collect();
        let mut rw: Vec<Vector3<f64>> = rhs.iter().map(|r| r.fixed_rows::<3>(3).into()).collect();
        m.solve(&mut rv, &mut rw);
        let x: Vec<Vector6<f64>> = (0..n)
            .map(|i| Vector6::new(rv[i].x, rv[i].y, rv[i].z, rw[i].x, rw[i].y, rw[i].z))
            .collect();
        let worst = (0..n)
            .map(|i| {
                let mut sx = m.diag[i] * x[i];
                if i + 1 < n {
                    sx += m.upper[i] * x[i + 1];
                }
                if i > 0 {
                    sx += m.upper[i - 1].transpose() * x[i - 1];
                }
                (sx + rhs[i]).amax()
            })
            .fold(0.0_f64, f64::max);
        let scale = rhs.iter().map(|r| r.amax()).fold(0.0_f64, f64::max);
        assert!(worst <= 1e-9 * scale, "residual {worst} against {scale}");
    }

    /// The turn that rebuilds S is a tenth of the body's polar over its
    /// transverse inertia, at most a hundredth of a radian: a 10 m pipe
    /// body's is below 1e-4 rad (its Jt / Jp is in the thousands), a short
    /// stubby body's is the hundredth.
    #[test]
    fn the_turn_limit_follows_the_bodys_inertias() {
        assert_eq!(turn_limit(1.0, 2600.0), 0.1 / 2600.0);
        assert_eq!(turn_limit(1.0, 2.0), 1e-2);
        let (p, _) = Params::load("params/wells/reference_drilling.yaml", &[]).unwrap();
        let sim = Simulator::new(&p).unwrap();
        let chain = &sim.model().chain;
        let m = CurvedMatrix::new(chain, Scales::midpoint(0.006));
        assert_eq!(
            chain.bodies[100].segment.length, 10.0,
            "body 100 a pipe body"
        );
        let pipe = m.turn_limits[100];
        assert!(pipe > 1e-5 && pipe < 1e-4, "pipe body's limit {pipe}");
    }
}
