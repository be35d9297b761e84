//! The simulator: parameters in, state out, `step()`. Integrates the chain
//! with the implicit midpoint rule on the rotation group, solved by a
//! modified Newton iteration with the constant O(N) iteration matrix.
//!
//! One step from t to t + h, with unknown end velocities v1 (inertial) and
//! w1 (body frame):
//!
//! vm = (v + v1)/2,  wm = (w + w1)/2,
//! xm = x + h/2 vm,  qm = q exp(h wm / 2)                 (midpoint configuration)
//! m (v1 - v) = h F(xm, qm, vm, wm)
//! J (w1 - w) + h wm x J wm = h Rm^T T(xm, qm, vm, wm)    (Euler's equations)
//! x1 = x + h vm,    q1 = qm exp(h wm / 2)
//!
//! with exp the exponential map (see [`expmap`]). The scheme
//! is second order, symmetric (time-reversible), unconditionally stable for
//! the stiff linear part and has no numerical damping, so energy oscillates
//! without drift when the dampers are off.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use thiserror::Error;

use super::anderson::Anderson;
use super::forces::{Config, ForceEval, Forces, LoadSetup, StepContext};
use super::iteration_matrix::{BitState, IterationMatrix, Scales, Singular};
use super::state::{count_wraps, State};

/// Deepest halving of a step that does not converge (1/8 of the step).
const MAX_SUBSTEP_DEPTH: usize = 3;
use crate::inputs::Inputs;
use crate::loads::scripted::vard_phase;
use crate::model::Chain;
use crate::params::Params;

/// Why a step failed. The state is left as it was before the step.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum StepError {
    #[error("the state became non-finite at t = {time} s (step {step})")]
    NonFinite { time: f64, step: u64 },
    #[error(transparent)]
    Singular(#[from] Singular),
    #[error("no static equilibrium: {0}")]
    NoEquilibrium(String),
}

/// Counters of the Newton solver.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolverStats {
    pub steps: u64,
    pub iterations: u64,
    /// Steps that used all iterations without meeting the tolerance.
    pub unconverged_steps: u64,
    /// Largest final correction seen in an unconverged step.
    pub worst_correction: f64,
    /// Steps that were redone in sub-steps.
    pub substepped_steps: u64,
}

/// Cayley map: the unit quaternion (1, th/2) normalised, a rotation by
/// 2 atan(|th|/2) about th (second-order accurate, no trigonometry).
#[inline]
pub fn cayley(th: Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(1.0, 0.5 * th.x, 0.5 * th.y, 0.5 * th.z))
}

/// Exponential map: the unit quaternion (cos x, sin x th/|th|), x = |th|/2,
/// of rotation vector `th` (a rotation by exactly |th|). While x is small
/// (x^2 < 1e-3, i.e. up to 60 rad/s at a 1 ms step) cos x and sin(x)/x come
/// from their Taylor series in x^2: the first omitted terms, x^10/10! and
/// x^10/11!, are below 3e-22, far under an ulp, and the quaternion is then
/// unit to rounding with no square root or division (this map runs for
/// every body at every Newton iteration); beyond, `sin_cos` itself. A free
/// spin advances by exactly omega * h per step.
#[inline]
pub fn expmap(th: Vector3<f64>) -> UnitQuaternion<f64> {
    let x2 = 0.25 * th.norm_squared();
    let (c, sinc) = if x2 < 1e-3 {
        (
            1.0 - x2 * (1.0 / 2.0 - x2 * (1.0 / 24.0 - x2 * (1.0 / 720.0 - x2 * (1.0 / 40320.0)))),
            1.0 - x2
                * (1.0 / 6.0 - x2 * (1.0 / 120.0 - x2 * (1.0 / 5040.0 - x2 * (1.0 / 362880.0)))),
        )
    } else {
        cos_sinc(x2)
    };
    let v = th * (0.5 * sinc);
    UnitQuaternion::new_unchecked(Quaternion::new(c, v.x, v.y, v.z))
}

/// cos x and sin(x)/x from x^2, out of line: inlined, LLVM treats the
/// `sin_cos` intrinsic as free of side effects and hoists it above the
/// branch of [`expmap`], so every call paid for it (seen: 6 % of a step).
#[cold]
#[inline(never)]
fn cos_sinc(x2: f64) -> (f64, f64) {
    let x = x2.sqrt();
    let (s, c) = x.sin_cos();
    (c, s / x)
}

/// The drillstring simulator.
#[derive(Debug, Clone)]
pub struct Simulator {
    params: Params,
    chain: Chain,
    setup: LoadSetup,
    state: State,
    initial_state: State,
    inputs: Inputs,
    forces: Forces,
    /// Iteration matrices for the step and its halvings (built on demand).
    matrices: Vec<IterationMatrix>,
    /// Which of them the current (sub)step uses.
    level: usize,
    substeps_taken: u64,
    stats: SolverStats,
    // Scratch space of the step.
    v1: Vec<Vector3<f64>>,
    w1: Vec<Vector3<f64>>,
    xm: Vec<Vector3<f64>>,
    vm: Vec<Vector3<f64>>,
    qm: Vec<UnitQuaternion<f64>>,
    wm: Vec<Vector3<f64>>,
    rv: Vec<Vector3<f64>>,
    rw: Vec<Vector3<f64>>,
    anderson: Anderson,
    x_flat: Vec<f64>,
    f_flat: Vec<f64>,
}

impl Simulator {
    /// Builds the simulator in its initial state (static equilibrium first
    /// if the parameters ask for it).
    pub fn new(params: &Params) -> Result<Simulator, StepError> {
        let chain = Chain::new(params);
        let setup = LoadSetup::new(params, &chain);
        let h = params.simulation.time_step;
        let matrix = iteration_matrix(&chain, params, h)?;
        let n = chain.bodies;
        let mut state = State::initial(&chain, 0.0);
        if params.initial.static_equilibrium {
            state = super::statics::equilibrium(params, &chain, &setup, &state)?;
        }
        set_spin(&chain, &mut state, params.initial.angular_velocity);
        let forces = Forces::new(&chain);
        let mut sim = Simulator {
            params: params.clone(),
            setup,
            inputs: Inputs::initial(params),
            initial_state: state.clone(),
            state,
            forces,
            matrices: vec![matrix],
            level: 0,
            substeps_taken: 0,
            stats: SolverStats::default(),
            v1: vec![Vector3::zeros(); n],
            w1: vec![Vector3::zeros(); n],
            xm: vec![Vector3::zeros(); n],
            vm: vec![Vector3::zeros(); n],
            qm: vec![UnitQuaternion::identity(); n],
            wm: vec![Vector3::zeros(); n],
            rv: vec![Vector3::zeros(); n],
            rw: vec![Vector3::zeros(); n],
            anderson: Anderson::new(anderson_weights(&chain), 3),
            x_flat: vec![0.0; 6 * n],
            f_flat: vec![0.0; 6 * n],
            chain,
        };
        sim.refresh_outputs();
        Ok(sim)
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    pub fn setup(&self) -> &LoadSetup {
        &self.setup
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// The state the simulator started from (and resets to).
    pub fn initial_state(&self) -> &State {
        &self.initial_state
    }

    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }

    /// The forces of the last step (evaluated at its midpoint).
    pub fn last_forces(&self) -> &ForceEval {
        &self.forces.eval
    }

    pub fn stats(&self) -> SolverStats {
        self.stats
    }

    pub fn time_step(&self) -> f64 {
        self.params.simulation.time_step
    }

    /// Latches inputs: they apply from the next step on.
    pub fn set_inputs(&mut self, inputs: Inputs) {
        self.inputs = inputs;
    }

    /// Back to the initial state (inputs back to the parameters' values).
    /// The solver's caches are rebuilt too, so that a reset run replays the
    /// first run bit for bit.
    pub fn reset(&mut self) -> Result<(), StepError> {
        self.state = self.initial_state.clone();
        self.inputs = Inputs::initial(&self.params);
        self.stats = SolverStats::default();
        self.rebuild_matrices()?;
        self.refresh_outputs();
        Ok(())
    }

    /// Replaces the state (e.g. a snapshot); the solver's caches start anew.
    pub fn set_state(&mut self, state: State) -> Result<(), StepError> {
        self.state = state;
        self.rebuild_matrices()?;
        self.refresh_outputs();
        Ok(())
    }

    fn rebuild_matrices(&mut self) -> Result<(), StepError> {
        self.matrices = vec![iteration_matrix(
            &self.chain,
            &self.params,
            self.params.simulation.time_step,
        )?];
        self.anderson.reset();
        Ok(())
    }

    /// Energy of the current state (J): kinetic, elastic, gravitational and
    /// the potential of constant end forces.
    pub fn energy(&self) -> f64 {
        let b = &self.state.bodies;
        let pos: Vec<_> = b.iter().map(|x| x.position).collect();
        let vel: Vec<_> = b.iter().map(|x| x.velocity).collect();
        let ori: Vec<_> = b.iter().map(|x| x.orientation).collect();
        let om: Vec<_> = b.iter().map(|x| x.omega).collect();
        let cfg = Config {
            position: &pos,
            velocity: &vel,
            orientation: &ori,
            omega: &om,
        };
        super::forces::energy(&self.chain, &self.setup, &cfg, self.state.hole_bottom)
    }

    /// Evaluates the forces at the current state without stepping, so that
    /// the outputs describe the initial state too.
    fn refresh_outputs(&mut self) {
        let n = self.chain.bodies;
        for i in 0..n {
            let b = &self.state.bodies[i];
            self.xm[i] = b.position;
            self.vm[i] = b.velocity;
            self.qm[i] = b.orientation;
            self.wm[i] = b.omega;
        }
        let ctx = StepContext {
            t0: self.state.time,
            h: self.params.simulation.time_step,
            vard_phase: self.state.vard_phase,
            hole_bottom: self.state.hole_bottom,
            bit_angle: self.state.spin_angle(n - 1),
        };
        let cfg = Config {
            position: &self.xm,
            velocity: &self.vm,
            orientation: &self.qm,
            omega: &self.wm,
        };
        self.forces
            .evaluate(&self.chain, &self.setup, &self.inputs, &ctx, &cfg);
    }

    /// Midpoint configuration for the current end-velocity guesses.
    fn midpoint(&mut self, h: f64) {
        let it = self
            .state
            .bodies
            .iter()
            .zip(self.v1.iter().zip(&self.w1))
            .zip(self.vm.iter_mut().zip(self.wm.iter_mut()))
            .zip(self.xm.iter_mut().zip(self.qm.iter_mut()));
        for (((b, (v1, w1)), (vm, wm)), (xm, qm)) in it {
            *vm = (b.velocity + v1) * 0.5;
            *wm = (b.omega + w1) * 0.5;
            *xm = b.position + *vm * (0.5 * h);
            *qm = b.orientation * expmap(*wm * (0.5 * h));
        }
    }

    /// Evaluates the forces at the midpoint of the current end-velocity
    /// guesses, updates the matrix's contact terms, and fills `rv`, `rw`
    /// with the step residual (inertial components).
    fn residual(&mut self, ctx: &StepContext) -> Result<(), StepError> {
        let h = ctx.h;
        let n = self.chain.bodies;
        let seg = self.chain.segment;
        let (jt, jp) = (seg.transverse_inertia, seg.polar_inertia);
        self.midpoint(h);
        let cfg = Config {
            position: &self.xm,
            velocity: &self.vm,
            orientation: &self.qm,
            omega: &self.wm,
        };
        self.forces
            .evaluate(&self.chain, &self.setup, &self.inputs, ctx, &cfg);
        let eval = &self.forces.eval;
        let matrix = &mut self.matrices[self.level];
        matrix.set_stabilizer_contacts(eval.stabilizers.iter().map(|s| s.in_contact))?;
        matrix.set_bit_state(BitState {
            rotation: eval.rotation[n - 1],
            rotation_above: eval.rotation[n - 2],
            omega: eval.rotation[n - 1] * self.wm[n - 1],
            contact_stiffness: eval.bit.contact_stiffness,
            contact_damping: eval.bit.contact_damping,
            torque_slope: eval.bit.tob_slope + eval.thesis_tob_slope,
        })?;
        // Residuals in inertial components: R (J dw + h wm x J wm) - h T.
        let m = seg.mass;
        let it = self
            .state
            .bodies
            .iter()
            .zip(self.v1.iter().zip(&self.w1))
            .zip(self.wm.iter().zip(eval.rotation.iter()))
            .zip(eval.force.iter().zip(&eval.torque))
            .zip(self.rv.iter_mut().zip(self.rw.iter_mut()));
        for ((((b, (v1, w1)), (wm, r)), (f, t)), (rv, rw)) in it {
            *rv = (v1 - b.velocity) * m - f * h;
            let jwm = Vector3::new(jt * wm.x, jt * wm.y, jp * wm.z);
            let dw = w1 - b.omega;
            let body = Vector3::new(jt * dw.x, jt * dw.y, jp * dw.z) + wm.cross(&jwm) * h;
            *rw = r * body - t * h;
        }
        Ok(())
    }

    /// Advances one fixed step. A step whose Newton iteration does not meet
    /// the tolerance is redone as two half steps (recursively, down to
    /// 1/8 of the step), so hard moments (contact onsets, strongly coupled
    /// whirl) are resolved instead of accepted unconverged.
    pub fn step(&mut self) -> Result<(), StepError> {
        let h = self.params.simulation.time_step;
        let t0 = self.state.time;
        let before = self.stats.unconverged_steps;
        let substeps_before = self.substeps_taken;
        self.advance(t0, h, 0)?;
        if self.substeps_taken > substeps_before {
            self.stats.substepped_steps += 1;
        }
        // Count a step unconverged once, however many of its sub-steps were.
        self.stats.unconverged_steps = before + u64::from(self.stats.unconverged_steps > before);
        self.state.steps += 1;
        self.state.time = self.state.steps as f64 * h;
        self.stats.steps += 1;
        Ok(())
    }

    fn advance(&mut self, t0: f64, h: f64, depth: usize) -> Result<(), StepError> {
        let last = depth == MAX_SUBSTEP_DEPTH;
        if self.attempt(t0, h, depth, last)? {
            return Ok(());
        }
        self.substeps_taken += 1;
        self.advance(t0, h / 2.0, depth + 1)?;
        self.advance(t0 + h / 2.0, h / 2.0, depth + 1)
    }

    /// One (sub)step of length `h` from `t0`. Commits and returns true if
    /// the iteration converged (or `commit_anyway`); otherwise leaves the
    /// state untouched and returns false.
    fn attempt(
        &mut self,
        t0: f64,
        h: f64,
        depth: usize,
        commit_anyway: bool,
    ) -> Result<bool, StepError> {
        let n = self.chain.bodies;
        let tol = self.params.simulation.tolerance;
        let max_iter = self.params.simulation.max_iterations;
        while self.matrices.len() <= depth {
            let hk = self.params.simulation.time_step / (1u64 << self.matrices.len()) as f64;
            self.matrices
                .push(iteration_matrix(&self.chain, &self.params, hk)?);
        }
        self.level = depth;
        let vard_f = if self.inputs.vard.enabled {
            self.inputs.vard.frequency
        } else {
            0.0
        };
        let (phase_mid, phase_end) = vard_phase(self.state.vard_phase, vard_f, h);
        let bit = &self.state.bodies[n - 1];
        let ctx = StepContext {
            t0,
            h,
            vard_phase: phase_mid,
            hole_bottom: self.state.hole_bottom,
            bit_angle: self.state.spin_angle(n - 1) + 0.5 * h * bit.omega.z,
        };
        // Predictor (see `predictor`), scaled to this step's length.
        let scale = h / self.state.last_step;
        let st = &self.state;
        let it = st
            .bodies
            .iter()
            .zip(st.history_v.iter().zip(&st.history_w))
            .zip(self.v1.iter_mut().zip(self.w1.iter_mut()));
        for ((b, (hv, hw)), (v1, w1)) in it {
            *v1 = b.velocity + hv.predict() * scale;
            *w1 = b.omega + hw.predict() * scale;
        }
        let mut converged = false;
        let mut correction = 0.0;
        let mut previous = f64::INFINITY;
        let mut rate = 0.0_f64;
        // Plain modified Newton while it contracts fast (the usual case);
        // Anderson mixing from the first iteration that gains less than 5x.
        let mut mixing = false;
        self.anderson.reset();
        for k in 0..max_iter {
            self.residual(&ctx)?;
            self.stats.iterations += 1;
            self.matrices[depth].solve(&mut self.rv, &mut self.rw);
            correction = self
                .rv
                .iter()
                .chain(&self.rw)
                .fold(0.0_f64, |m, v| m.max(v.amax()));
            if !correction.is_finite() {
                break;
            }
            // Remaining error after this correction, estimated from the
            // contraction rate theta (Hairer & Wanner, Solving ODEs II,
            // IV.8): theta / (1 - theta) * |correction|.
            let theta = if k == 0 {
                self.state.newton_rate
            } else {
                let t = correction / previous;
                rate = rate.max(t);
                t
            };
            if k >= 1 && theta > 0.2 {
                mixing = true;
            }
            previous = correction;
            let remaining = if theta < 0.5 {
                theta / (1.0 - theta) * correction
            } else {
                f64::INFINITY
            };
            if mixing {
                for i in 0..n {
                    let r = &self.forces.eval.rotation[i];
                    let dw = r.transpose() * self.rw[i];
                    self.x_flat[6 * i..6 * i + 3].copy_from_slice(self.v1[i].as_slice());
                    self.x_flat[6 * i + 3..6 * i + 6].copy_from_slice(self.w1[i].as_slice());
                    self.f_flat[6 * i..6 * i + 3].copy_from_slice(self.rv[i].as_slice());
                    self.f_flat[6 * i + 3..6 * i + 6].copy_from_slice(dw.as_slice());
                }
                self.anderson.update(&mut self.x_flat, &self.f_flat);
                for i in 0..n {
                    let x = &self.x_flat[6 * i..6 * i + 6];
                    self.v1[i] = Vector3::new(x[0], x[1], x[2]);
                    self.w1[i] = Vector3::new(x[3], x[4], x[5]);
                }
            } else {
                let it = self
                    .v1
                    .iter_mut()
                    .zip(self.w1.iter_mut())
                    .zip(self.rv.iter().zip(&self.rw))
                    .zip(&self.forces.eval.rotation);
                for (((v1, w1), (dv, dw)), r) in it {
                    *v1 += dv;
                    *w1 += r.tr_mul(dw);
                }
            }
            if correction < tol || remaining < tol {
                converged = true;
                break;
            }
        }
        if rate > 0.0 {
            self.state.newton_rate = rate.min(1.0);
        } else {
            // Only one correction was needed: the rate was not measured.
            // Let the estimate relax towards 1 so that a second correction
            // re-measures it every 20 steps or so.
            self.state.newton_rate = (self.state.newton_rate * 1.2).min(1.0);
        }
        let finite = correction.is_finite()
            && self
                .v1
                .iter()
                .chain(&self.w1)
                .all(|v| v.iter().all(|x| x.is_finite()));
        if !converged && !commit_anyway {
            return Ok(false);
        }
        if !finite {
            return Err(StepError::NonFinite {
                time: self.state.time,
                step: self.state.steps,
            });
        }
        let st = &mut self.state;
        let it = st
            .bodies
            .iter_mut()
            .zip(self.v1.iter().zip(&self.w1))
            .zip(st.half_turn_wraps.iter_mut())
            .zip(st.history_v.iter_mut().zip(st.history_w.iter_mut()));
        for (((b, (v1, w1)), wraps), (hv, hw)) in it {
            // x1 = x + h vm, q1 = q exp(h wm) (= qm exp(h wm / 2)).
            let vm = (b.velocity + v1) * 0.5;
            let wm = (b.omega + w1) * 0.5;
            let q1 = (b.orientation * expmap(wm * h)).into_inner();
            // Back to unit length: the product of two unit quaternions is
            // off by e ~ 1e-16, and q (3 - |q|^2) / 2 has norm 1 - O(e^2),
            // without the square root and division of a full normalisation.
            let q1 = UnitQuaternion::new_unchecked(q1 * (0.5 * (3.0 - q1.norm_squared())));
            count_wraps(b.orientation.quaternion(), q1.quaternion(), wraps);
            hv.push(v1 - b.velocity);
            hw.push(w1 - b.omega);
            b.position += vm * h;
            b.velocity = *v1;
            b.orientation = q1;
            b.omega = *w1;
        }
        self.state.last_step = h;
        self.state.hole_bottom -= h * self.forces.eval.bit.rop;
        self.state.vard_phase = phase_end;
        if !converged {
            self.stats.unconverged_steps += 1;
            self.stats.worst_correction = self.stats.worst_correction.max(correction);
        }
        Ok(true)
    }

    /// Steps until sim time reaches `t` (to the nearest step).
    pub fn run_until(&mut self, t: f64) -> Result<(), StepError> {
        let h = self.time_step();
        let target = (t / h).round() as u64;
        while self.state.steps < target {
            self.step()?;
        }
        Ok(())
    }
}

/// Mass weights of the Newton unknowns (m for velocities, the principal
/// inertias for body-frame angular velocities).
fn anderson_weights(chain: &Chain) -> Vec<f64> {
    let s = chain.segment;
    (0..chain.bodies)
        .flat_map(|_| {
            [
                s.mass,
                s.mass,
                s.mass,
                s.transverse_inertia,
                s.transverse_inertia,
                s.polar_inertia,
            ]
        })
        .collect()
}

/// Sets every body spinning about the string axis at `spin` rad/s.
/// The iteration matrix of a midpoint step of length `h`.
fn iteration_matrix(chain: &Chain, params: &Params, h: f64) -> Result<IterationMatrix, Singular> {
    IterationMatrix::new(
        chain,
        Scales::midpoint(h),
        params.stabilizers.stiffness,
        params.stabilizers.damping,
    )
}

pub fn set_spin(chain: &Chain, state: &mut State, spin: f64) {
    if spin == 0.0 {
        return;
    }
    for (i, b) in state.bodies.iter_mut().enumerate() {
        b.omega = Vector3::new(0.0, 0.0, spin);
        let e = b.orientation * chain.cg_offset[i];
        b.velocity = (b.orientation * b.omega).cross(&e);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series branch of `expmap` and its `sin_cos` branch agree with
    /// nalgebra's axis-angle quaternion to a few ulps on both sides of the
    /// switch (|th| = 0.063) and far beyond it, and are unit to rounding.
    /// 4e-16 is two ulps of 1: each component is a few rounded operations.
    #[test]
    fn expmap_is_the_exact_rotation_on_both_sides_of_the_series_switch() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        for mag in [0.0, 1e-9, 1e-4, 0.01, 0.0632, 0.0633, 0.064, 0.5, 3.0] {
            let th = axis * mag;
            let q = expmap(th);
            let exact = UnitQuaternion::from_scaled_axis(th);
            let diff = (q.into_inner() - exact.into_inner()).coords.amax();
            assert!(diff < 4e-16, "|th| = {mag}: differs by {diff:e}");
            let unit = (q.into_inner().norm() - 1.0).abs();
            assert!(unit < 4e-16, "|th| = {mag}: norm off by {unit:e}");
        }
    }

    /// The modified Newton iteration converges as fast as the iteration
    /// matrix S approximates the true Jacobian J of the step residual. For
    /// each unknown of the bit body (the body with the most couplings: CG
    /// offset, stabilizer, follower mud force), S^-1 J e_k must be close to
    /// e_k: within 0.05 at 30 bodies (each iteration gains at least 20x) and
    /// 0.1 at 300 (at least 10x; seen 0.055, from the tilt coupling of the
    /// short bit body's neighbour, which S treats in its reference form).
    #[test]
    fn iteration_matrix_inverts_the_step_jacobian_at_the_bit() {
        // 30 bodies, and 300, where the bit body is short (0.2 m) and its
        // CG-offset couplings are strongest relative to its inertia.
        for (segments, bound) in [(30usize, 0.05), (300, 0.1)] {
            jacobian_check(segments, bound);
        }
    }

    fn jacobian_check(segments: usize, bound: f64) {
        let set = [format!("string.segments={segments}")];
        let (p, _) = Params::load("params/default.yaml", &set).unwrap();
        let mut sim = Simulator::new(&p).unwrap();
        sim.run_until(2.0).unwrap();
        let n = sim.chain.bodies;
        let h = p.simulation.time_step;
        let ctx = StepContext {
            t0: sim.state.time,
            h,
            vard_phase: 0.0,
            hole_bottom: sim.state.hole_bottom,
            bit_angle: sim.state.spin_angle(n - 1),
        };
        for i in 0..n {
            sim.v1[i] = sim.state.bodies[i].velocity + sim.state.history_v[i].last();
            sim.w1[i] = sim.state.bodies[i].omega + sim.state.history_w[i].last();
        }
        sim.residual(&ctx).unwrap();
        let (r0v, r0w) = (sim.rv.clone(), sim.rw.clone());
        let r = sim.forces.eval.rotation[n - 1];
        for dof in 0..6 {
            // Perturb one unknown by eps (rotations in the inertial frame).
            let eps = 1e-6;
            let mut unit = [Vector3::zeros(), Vector3::zeros()];
            unit[dof / 3][dof % 3] = 1.0;
            sim.v1[n - 1] += unit[0] * eps;
            sim.w1[n - 1] += r.transpose() * unit[1] * eps;
            sim.residual(&ctx).unwrap();
            let mut dv: Vec<_> = (0..n).map(|i| (sim.rv[i] - r0v[i]) / eps).collect();
            let mut dw: Vec<_> = (0..n).map(|i| (sim.rw[i] - r0w[i]) / eps).collect();
            sim.matrices[0].solve(&mut dv, &mut dw);
            // solve() returns -S^-1 J e_k.
            for i in 0..n {
                for (got, want) in [(dv[i], unit[0]), (dw[i], unit[1])] {
                    let want = if i == n - 1 { -want } else { Vector3::zeros() };
                    assert!(
                        (got - want).amax() < bound,
                        "N = {segments}, unknown {dof}, body {i}: {got:?} vs {want:?}"
                    );
                }
            }
            sim.v1[n - 1] -= unit[0] * eps;
            sim.w1[n - 1] -= r.transpose() * unit[1] * eps;
        }
    }
}
