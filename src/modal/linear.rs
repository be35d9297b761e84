//! Linearisation of the simulated model about its static equilibrium,
//! optionally spinning at a rotary speed: the same force evaluation the
//! integrator uses, differentiated numerically (central differences), so the
//! geometric stiffness of the axial load, mud pressure, stabilizers, anchors,
//! dampers and gyroscopic terms are all those of the simulator.
//!
//! Perturbation state per body: position dx, rotation dth (inertial frame,
//! R = exp(dth) R_ref), velocity dv, angular velocity dw (inertial), about a
//! reference spinning at Omega about the vertical: w = Omega e_z + dw, whose
//! kinematics are dth' = dw - dth x (Omega e_z). The string is taken
//! axisymmetric (the bit's CG offset is an excitation, not a stiffness, and
//! is dropped), so the linear system is time-invariant and splits exactly
//! into axial, torsional and lateral parts.

use nalgebra::{DMatrix, Matrix3, UnitQuaternion, Vector3};

use crate::dynamics::forces::{Configuration, Forces, StepContext};
use crate::dynamics::rotation::cayley;
use crate::dynamics::{State, StepError};
use crate::inputs::Inputs;
use crate::model::{Chain, LoadSetup, Model};
use crate::params::Params;

/// Which unknowns a subsystem holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// z translation of every body.
    Axial,
    /// Rotation about z of every body.
    Torsional,
    /// x, y translation and rotation about x, y of every body.
    Lateral,
    /// One lateral plane: x translation and rotation about y (without spin
    /// the two planes are identical and independent).
    LateralPlane,
}

impl Group {
    /// Local indices (0..6: x, y, z, th_x, th_y, th_z) of the group.
    pub fn components(self) -> &'static [usize] {
        match self {
            Group::Axial => &[2],
            Group::Torsional => &[5],
            Group::Lateral => &[0, 1, 3, 4],
            Group::LateralPlane => &[0, 4],
        }
    }
}

/// Linear second-order model of one group: M q'' + C q' + K q = 0 with q the
/// group's coordinates (body-major: body 0's components, then body 1's...).
#[derive(Debug, Clone)]
pub struct LinearModel {
    pub group: Group,
    pub bodies: usize,
    pub mass: DMatrix<f64>,
    /// Damping including the gyroscopic (skew) part.
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
}

/// The operating point: the equilibrium state and everything needed to
/// evaluate forces about it.
pub struct OperatingPoint {
    pub chain: Chain,
    setup: LoadSetup,
    inputs: Inputs,
    reference: State,
    spin: f64,
    h: f64,
}

impl OperatingPoint {
    /// The static equilibrium of `params` (gravity, mud, end loads; the
    /// bit's CG offset removed), spinning at `spin` rad/s.
    pub fn new(params: &Params, spin: f64) -> Result<OperatingPoint, StepError> {
        if !params.well.survey.is_vertical() {
            // The split into axial, torsional and lateral parts is that of
            // a string about the vertical: in a curved hole they couple.
            return Err(StepError::Unsupported(
                "well.survey: modes and campbell linearise about a string in a vertical hole; in a curved hole (an inclined survey) the axial, torsional and lateral motions couple and the split they rely on does not exist".into(),
            ));
        }
        let mut p = params.clone();
        p.bit.cg_offset = 0.0;
        let full = Model::new(&p)?;
        // Friction-type bit torques are regularised about zero speed; the
        // linearisation is about a steady state, so they only add damping.
        // A top drive's inertia stays on the top body; its speed loop is
        // left open (the modes of the string on a free drive).
        let model = Model {
            setup: full.setup.quiet(),
            chain: full.chain,
            top_drive: None,
            drawworks: None,
        };
        let start = State::initial(&model.chain, 0.0);
        let h = p.simulation.time_step;
        let reference = crate::dynamics::statics::equilibrium(&model, p.top.hook_load, h, &start)?;
        let inputs = Inputs::quiet(p.top.hook_load);
        Ok(OperatingPoint {
            chain: model.chain,
            setup: model.setup,
            inputs,
            reference,
            spin,
            h: p.simulation.time_step,
        })
    }

    pub fn reference(&self) -> &State {
        &self.reference
    }

    /// Axial force in each hinge at the operating point (N, compression +).
    pub fn hinge_compression(&self) -> Vec<f64> {
        let mut f = Forces::new(&self.chain);
        let n = self.chain.body_count();
        let pos: Vec<_> = self.reference.bodies.iter().map(|b| b.position).collect();
        let ori: Vec<_> = self
            .reference
            .bodies
            .iter()
            .map(|b| b.orientation)
            .collect();
        let zeros = vec![Vector3::zeros(); n];
        self.evaluate(&mut f, &pos, &zeros, &ori, &zeros);
        f.eval.hinge_compression.clone()
    }

    fn evaluate(
        &self,
        f: &mut Forces,
        pos: &[Vector3<f64>],
        vel: &[Vector3<f64>],
        ori: &[UnitQuaternion<f64>],
        omega_body: &[Vector3<f64>],
    ) {
        let ctx = StepContext::quiet(self.h, self.reference.hole_bottom);
        let owned = Configuration::from_slices(pos, vel, ori, omega_body);
        let cfg = owned.view();
        f.evaluate(&self.chain, &self.setup, &self.inputs, &ctx, &cfg);
    }

    /// Accelerations (translational, angular, inertial) for a perturbation.
    /// `dq` and `dqd` hold 6 numbers per body: dx, dth and dv, dw.
    fn accelerations(&self, f: &mut Forces, dq: &[f64], dqd: &[f64]) -> Vec<f64> {
        let n = self.chain.body_count();
        let spin = Vector3::new(0.0, 0.0, self.spin);
        let mut pos = Vec::with_capacity(n);
        let mut vel = Vec::with_capacity(n);
        let mut ori = Vec::with_capacity(n);
        let mut omb = Vec::with_capacity(n);
        for (i, b) in self.reference.bodies.iter().enumerate() {
            let dx = Vector3::new(dq[6 * i], dq[6 * i + 1], dq[6 * i + 2]);
            let dth = Vector3::new(dq[6 * i + 3], dq[6 * i + 4], dq[6 * i + 5]);
            let dv = Vector3::new(dqd[6 * i], dqd[6 * i + 1], dqd[6 * i + 2]);
            let dw = Vector3::new(dqd[6 * i + 3], dqd[6 * i + 4], dqd[6 * i + 5]);
            let q = exp_quat(dth) * b.orientation;
            // Inertial angular velocity w = Omega e_z + dth' + dth x Omega e_z
            // with dth' = dw - dth x Omega e_z, i.e. w = Omega e_z + dw.
            let w = spin + dw;
            pos.push(b.position + dx);
            vel.push(dv);
            omb.push(q.inverse() * w);
            ori.push(q);
        }
        self.evaluate(f, &pos, &vel, &ori, &omb);
        let mut out = vec![0.0; 6 * n];
        for (i, body) in self.chain.bodies.iter().enumerate() {
            let seg = &body.segment;
            let j = Matrix3::from_diagonal(&Vector3::new(
                seg.transverse_inertia,
                seg.transverse_inertia,
                seg.polar_inertia,
            ));
            let a = f.eval.force.get(i) / seg.mass;
            let r = f.eval.rotation[i];
            let iw = r * j * r.transpose();
            let w = r * omb[i];
            let rhs = f.eval.torque.get(i) - w.cross(&(iw * w));
            let alpha = iw.try_inverse().unwrap_or_else(Matrix3::identity) * rhs;
            out[6 * i..6 * i + 3].copy_from_slice(a.as_slice());
            out[6 * i + 3..6 * i + 6].copy_from_slice(alpha.as_slice());
        }
        out
    }

    /// The linear model of one group. Rotational coordinates are dth; the
    /// velocity coordinates are dth' (so that M q'' + C q' + K q = 0 holds
    /// with q' the time derivative of q).
    pub fn linearize(&self, group: Group) -> LinearModel {
        let n = self.chain.body_count();
        let comps = group.components();
        let dim = comps.len() * n;
        let index = |k: usize| 6 * (k / comps.len()) + comps[k % comps.len()];
        let mut f = Forces::new(&self.chain);
        let zero = vec![0.0; 6 * n];
        let accel = |f: &mut Forces, dq: &[f64], dqd: &[f64]| self.accelerations(f, dq, dqd);
        let spin = Vector3::new(0.0, 0.0, self.spin);
        // q'' = -(Minv K) q - (Minv C) q'; in terms of dth' the angular
        // velocity perturbation is dw = dth' + dth x Omega e_z, and the
        // acceleration of dth is dw' - dth' x Omega e_z.
        let mut a_pos = DMatrix::zeros(dim, dim);
        let mut a_vel = DMatrix::zeros(dim, dim);
        for col in 0..dim {
            let g = index(col);
            let rotational = g % 6 >= 3;
            // Step sizes: displacements 1e-7 m / rad, rates 1e-6.
            let (ep, ev) = (1e-7, 1e-6);
            // Position column: perturb dq, with dth' = 0 -> dw = dth x Omega.
            let mut colp = vec![0.0; 6 * n];
            for sgn in [1.0, -1.0] {
                let mut dq = zero.clone();
                dq[g] = sgn * ep;
                let mut dqd = zero.clone();
                if rotational {
                    let b = g / 6;
                    let dth = Vector3::new(dq[6 * b + 3], dq[6 * b + 4], dq[6 * b + 5]);
                    let dw = dth.cross(&spin);
                    dqd[6 * b + 3..6 * b + 6].copy_from_slice(dw.as_slice());
                }
                let acc = accel(&mut f, &dq, &dqd);
                for k in 0..6 * n {
                    colp[k] += sgn * acc[k] / (2.0 * ep);
                }
            }
            let mut colv = vec![0.0; 6 * n];
            for sgn in [1.0, -1.0] {
                let dq = zero.clone();
                let mut dqd = zero.clone();
                dqd[g] = sgn * ev;
                let acc = accel(&mut f, &dq, &dqd);
                for k in 0..6 * n {
                    colv[k] += sgn * acc[k] / (2.0 * ev);
                }
            }
            // Convert dw' to dth'' = dw' - dth' x Omega e_z: the velocity
            // column of a rotational unknown gains -e_g x Omega e_z.
            if rotational {
                let b = g / 6;
                let mut e = Vector3::zeros();
                e[g % 6 - 3] = 1.0;
                let extra = -e.cross(&spin);
                for c in 0..3 {
                    colv[6 * b + 3 + c] += extra[c];
                }
            }
            for row in 0..dim {
                a_pos[(row, col)] = colp[index(row)];
                a_vel[(row, col)] = colv[index(row)];
            }
        }
        let mut mass = DMatrix::zeros(dim, dim);
        for k in 0..dim {
            let seg = &self.chain.bodies[k / comps.len()].segment;
            mass[(k, k)] = match comps[k % comps.len()] {
                0..=2 => seg.mass,
                5 => seg.polar_inertia,
                _ => seg.transverse_inertia,
            };
        }
        let stiffness = -(&mass * a_pos);
        let damping = -(&mass * a_vel);
        LinearModel {
            group,
            bodies: n,
            mass,
            damping,
            stiffness,
        }
    }

    /// Largest coupling (relative) between `group` and the other unknowns,
    /// as a check that the split is exact.
    pub fn coupling_out_of(&self, group: Group) -> f64 {
        let n = self.chain.body_count();
        let comps = group.components();
        let mut f = Forces::new(&self.chain);
        let zero = vec![0.0; 6 * n];
        let base = self.accelerations(&mut f, &zero, &zero);
        let mut inside = 0.0_f64;
        let mut outside = 0.0_f64;
        for b in 0..n {
            for &c in comps {
                let mut dq = zero.clone();
                dq[6 * b + c] = 1e-7;
                let acc = self.accelerations(&mut f, &dq, &zero);
                for k in 0..6 * n {
                    let d = (acc[k] - base[k]).abs();
                    if comps.contains(&(k % 6)) {
                        inside = inside.max(d);
                    } else {
                        outside = outside.max(d);
                    }
                }
            }
        }
        outside / inside.max(f64::MIN_POSITIVE)
    }
}

/// Exact exponential map of a rotation vector, as a unit quaternion.
fn exp_quat(th: Vector3<f64>) -> UnitQuaternion<f64> {
    let angle = th.norm();
    if angle < 1e-12 {
        cayley(th)
    } else {
        UnitQuaternion::from_scaled_axis(th)
    }
}
