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
//! leaves it unchanged), so it is rebuilt only when an axis has turned by
//! a hundredth of a radian since, a support makes or breaks contact, or the
//! bit's contact or torque slope changes by 5 %. Left out, for Newton to
//! correct: gyroscopic terms, friction slopes (at long steps the step's
//! linear solve carries them and the contacts' direction, see
//! `contact_slopes`) and, in dynamics, the geometric stiffness of the
//! axial forces (a static solve passes it in).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::iteration_matrix::{axis_split, point_map, BitState, Preload, Scales, Singular};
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

/// What S was built for.
#[derive(Debug, Clone, PartialEq)]
struct Built {
    axes: Vec<Vector3<f64>>,
    contacts: Vec<bool>,
    bit: BitState,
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
    z: Vec<Vector6<f64>>,
    built: Option<Built>,
}

impl CurvedMatrix {
    pub fn new(chain: &Chain, scales: Scales) -> CurvedMatrix {
        let n = chain.body_count();
        CurvedMatrix {
            scales,
            inverse: vec![Matrix6::zeros(); n],
            upper: vec![Matrix6::zeros(); n.saturating_sub(1)],
            inv_upper: vec![Matrix6::zeros(); n.saturating_sub(1)],
            z: vec![Vector6::zeros(); n],
            built: None,
        }
    }

    /// Rebuilds and refactorizes S for the configuration's `rotation`s
    /// (body to inertial), the supports' contact states and the bit's
    /// terms, unless the S in hand was built for nearly the same (see the
    /// module's note); always with a `preload`.
    pub fn update(
        &mut self,
        chain: &Chain,
        rotation: &[Matrix3<f64>],
        contacts: impl Iterator<Item = bool>,
        bit: BitState,
        preload: Option<&Preload>,
    ) -> Result<(), Singular> {
        let contacts: Vec<bool> = contacts.collect();
        if preload.is_none() {
            if let Some(b) = &self.built {
                let near = b.contacts == contacts
                    && b.bit.is_near_terms(&bit)
                    && b.axes
                        .iter()
                        .zip(rotation)
                        .all(|(a, r)| (a - r.column(2)).amax() < 1e-2);
                if near {
                    return Ok(());
                }
            }
        }
        self.build(chain, rotation, &contacts, &bit, preload)?;
        self.built = Some(Built {
            axes: rotation.iter().map(|r| r.column(2).into_owned()).collect(),
            contacts,
            bit,
        });
        Ok(())
    }

    fn build(
        &mut self,
        chain: &Chain,
        rotation: &[Matrix3<f64>],
        contacts: &[bool],
        bit: &BitState,
        preload: Option<&Preload>,
    ) -> Result<(), Singular> {
        let s = self.scales;
        let (a, b, c) = (s.mass, s.damping, s.stiffness);
        let n = chain.body_count();
        let axis = |i: usize| rotation[i].column(2).into_owned();
        let arms = |i: usize| {
            let (t, bo) = chain.bodies[i].hinge_arms();
            (rotation[i] * t, rotation[i] * bo)
        };
        let mut diag = vec![Matrix6::zeros(); n];
        for (i, body) in chain.bodies.iter().enumerate() {
            let seg = &body.segment;
            let ax = axis(i);
            let d = &mut diag[i];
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
        for (j, hinge) in chain.hinges.iter().enumerate() {
            let na = axis(j);
            let nb = axis(j + 1);
            let mean = (na + nb) * 0.5;
            let (k3, kr) = joint_blocks(hinge, &s, &mean);
            let ta = point_map(&arms(j).1);
            let tb = point_map(&arms(j + 1).0);
            diag[j] += ta.transpose() * k3 * ta;
            diag[j + 1] += tb.transpose() * k3 * tb;
            let mut u = -(ta.transpose() * k3 * tb);
            let mut ur = u.fixed_view_mut::<3, 3>(3, 3);
            ur -= kr;
            self.upper[j] = u;
            add_rot(&mut diag[j], &kr);
            add_rot(&mut diag[j + 1], &kr);
            if let Some(p) = preload {
                // The hinge force along the mean axis at each side's arm.
                let f_b = -mean * (c * p.hinge[j]);
                add_rot(&mut diag[j], &arm_stiffness(&-f_b, &arms(j).1));
                add_rot(&mut diag[j + 1], &arm_stiffness(&f_b, &arms(j + 1).0));
            }
        }
        // The anchors hold the ends to their reference orientations.
        if !chain.top_anchor.is_empty() {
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
        add_rot(
            &mut diag[last],
            &(bit_axis * bit_axis.transpose() * (b * bit.torque_slope)),
        );
        if let Some(p) = preload {
            let (top_arm, _) = arms(0);
            let f_top = Vector3::z() * (c * p.top_force) - axis(0) * (c * p.top_anchor);
            add_rot(&mut diag[0], &arm_stiffness(&f_top, &top_arm));
            let f_bottom = up * (c * p.bottom_force) + bit_axis * (c * p.bottom_anchor);
            add_rot(&mut diag[last], &arm_stiffness(&f_bottom, &bottom_arm));
        }
        let supports = chain.stabilizers.iter().chain(&chain.wall_contacts);
        for (sup, on) in supports.zip(contacts) {
            if *on {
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
        for (i, d) in diag.iter().enumerate() {
            let mut p = *d;
            if i > 0 {
                p -= self.upper[i - 1].transpose() * self.inv_upper[i - 1];
            }
            self.inverse[i] = p.try_inverse().ok_or(Singular)?;
            if i < last {
                self.inv_upper[i] = self.inverse[i] * self.upper[i];
            }
        }
        Ok(())
    }

    /// Solves S [dv; dw] = -[rv; rw] in place (inertial components).
    pub fn solve(&mut self, rv: &mut [Vector3<f64>], rw: &mut [Vector3<f64>]) {
        let n = rv.len();
        for i in 0..n {
            let mut y = -Vector6::new(rv[i].x, rv[i].y, rv[i].z, rw[i].x, rw[i].y, rw[i].z);
            if i > 0 {
                y -= self.upper[i - 1].transpose() * self.z[i - 1];
            }
            self.z[i] = self.inverse[i] * y;
        }
        for i in (0..n).rev() {
            let mut x = self.z[i];
            if i + 1 < n {
                x -= self.inv_upper[i] * self.z[i + 1];
            }
            self.z[i] = x;
            rv[i] = Vector3::new(x[0], x[1], x[2]);
            rw[i] = Vector3::new(x[3], x[4], x[5]);
        }
    }
}
