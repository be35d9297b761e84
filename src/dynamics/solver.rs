//! The step solver: advances a [`State`] of a [`Model`] by one fixed step
//! with the implicit midpoint rule on the rotation group, solved by a
//! modified Newton iteration with the constant O(N) iteration matrix. It
//! owns only working memory (the matrices for the step and its halvings,
//! Anderson mixing, scratch space, counters); the model is read, the state
//! is written only when a (sub)step is committed.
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
//! with exp the exponential map (see [`expmap`](super::rotation::expmap)). The scheme is second
//! order, symmetric (time-reversible), unconditionally stable for the stiff
//! linear part and has no numerical damping, so energy oscillates without
//! drift when the dampers are off.

use nalgebra::Vector3;
use thiserror::Error;
use wide::f64x4;

use super::anderson::{self, Anderson};
use super::forces::{Config, Configuration, ForceEval, Forces, StepContext};
use super::iteration_matrix::{BitState, Scales, Singular};
use super::krylov::Krylov;
use super::lanes;
use super::predictor::amax;
use super::soa::{Quats, Vec3s};
use super::state::{count_wraps, State};
use super::step_matrix::StepMatrix;
use crate::inputs::Inputs;
use crate::loads::scripted::vard_phase;
use crate::model::{Chain, Model};
use crate::params::Params;

/// Deepest halving of a step that does not converge (1/8 of the step).
const MAX_SUBSTEP_DEPTH: usize = 3;
/// Corrections Anderson mixing remembers within a step.
const ANDERSON_DEPTH: usize = 3;
/// The contacts' slopes are carried at a step where a support's own
/// stiffness and damping, scaled as in S, reach this share of its body's
/// mass (see [`carries_slopes`]).
const SLOPE_SHARE: f64 = 0.25;
/// The Newton contraction rate above which the linear solve with the
/// contacts' slopes takes two steps of GMRES instead of one sweep (see
/// `solve_with_slopes`): the last rate measured (the step's last, or the
/// state's estimate for its first iteration). GMRES costs one block solve
/// more than the sweep; where the iteration already contracts fast it
/// rarely saves an iteration. On the reference well's four runs at 6 ms
/// (30 s each), thresholds of 0.02, 0.03, 0.05, 0.07, 0.1 and 0.2 and
/// GMRES never: iterations per step fell with the threshold (rotating off
/// bottom 1.78 never, 1.55 at 0.2, 1.30 at 0.05, 1.26 at 0.02); the time
/// per step was least at 0.05-0.07 rotating (0.78 of the sweep's alone,
/// farm-bench), and on the other three runs at 0.05 even with GMRES never
/// within their noise, lower thresholds costlier (docs/performance.md).
const KRYLOV_RATE: f64 = 0.05;

/// Why a step failed. The state is left as it was before the step.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum StepError {
    #[error("the state became non-finite at t = {time} s (step {step})")]
    NonFinite { time: f64, step: u64 },
    #[error(transparent)]
    Singular(#[from] Singular),
    #[error("no static equilibrium: {0}")]
    NoEquilibrium(String),
    #[error("not supported: {0}")]
    Unsupported(String),
    #[error(transparent)]
    Params(#[from] crate::params::ParamError),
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

/// The numerical settings of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Fixed step h (s).
    pub time_step: f64,
    /// Newton tolerance on the velocity correction (m/s, rad/s).
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl SolverSettings {
    pub fn new(p: &Params) -> SolverSettings {
        SolverSettings {
            time_step: p.simulation.time_step,
            tolerance: p.simulation.tolerance,
            max_iterations: p.simulation.max_iterations,
        }
    }
}

/// How one Newton iteration ended.
struct Iteration {
    converged: bool,
    /// The last correction (largest component).
    correction: f64,
    /// Largest contraction rate measured (0: only one correction).
    rate: f64,
}

/// Per-body unknowns, midpoint configuration and residual of a step.
#[derive(Debug, Clone)]
struct Scratch {
    /// The unknowns, per component like the state's bodies, so that the
    /// predictor, the midpoint and the commit run in vector lanes.
    v1: Vec3s,
    w1: Vec3s,
    /// The midpoint configuration (per component: see `Config`).
    mid: Configuration,
    rv: Vec<Vector3<f64>>,
    rw: Vec<Vector3<f64>>,
    x_flat: Vec<f64>,
    f_flat: Vec<f64>,
    /// The commit's mean angular velocities and end orientations.
    w_commit: Vec3s,
    q_commit: Quats,
    /// Working memory of the linear solve with the contacts' slopes (see
    /// `solve_with_slopes`).
    tv: Vec<Vector3<f64>>,
    tw: Vec<Vector3<f64>>,
}

impl Scratch {
    fn new(n: usize) -> Scratch {
        Scratch {
            v1: Vec3s::filled(n, Vector3::zeros()),
            w1: Vec3s::filled(n, Vector3::zeros()),
            mid: Configuration::new(n),
            rv: vec![Vector3::zeros(); n],
            rw: vec![Vector3::zeros(); n],
            x_flat: vec![0.0; 6 * n],
            f_flat: vec![0.0; 6 * n],
            w_commit: Vec3s::filled(n, Vector3::zeros()),
            q_commit: Quats::identity(n),
            tv: vec![Vector3::zeros(); n],
            tw: vec![Vector3::zeros(); n],
        }
    }

    fn config(&self) -> Config<'_> {
        self.mid.view()
    }
}

/// The least contraction rate a single Newton correction is judged by
/// (see `iterate`): the last step's measured rate can be far below what
/// this step's will be (a nearly linear step from rest measures a rate
/// far below the floor), and a remaining error estimated from it would
/// accept a correction of any size. With the floor one correction is
/// accepted only when it is below 1e4 times the tolerance; above that a
/// second measures the rate. 1e-3 cost 8 % more iterations at 300
/// bodies, 1e-4 costs 2 %, and both leave the reference wells (rates
/// 0.02-0.1) as they were.
const RATE_FLOOR: f64 = 1e-4;

/// The step solver's working memory.
#[derive(Debug, Clone)]
pub struct StepSolver {
    settings: SolverSettings,
    forces: Forces,
    /// Iteration matrices for the step and its halvings (built on demand).
    matrices: Vec<StepMatrix>,
    substeps_taken: u64,
    stats: SolverStats,
    scratch: Scratch,
    anderson: Anderson,
    /// The basis of the linear solve with the contacts' slopes.
    krylov: Krylov,
    /// Whether the step at each depth carries the contacts' slopes.
    carry_slopes: Vec<bool>,
}

/// The iteration matrix of a midpoint step of length `h`.
fn iteration_matrix(chain: &Chain, h: f64) -> Result<StepMatrix, Singular> {
    StepMatrix::new(chain, Scales::midpoint(h), None)
}

/// Whether a step of length `h` carries the contacts' slopes in its
/// linear solve (`solve_with_slopes`): in a curved hole, once some
/// support's stiffness and damping, scaled as in S (h^2/4 k + h/2 c),
/// reach [`SLOPE_SHARE`] of its body's mass. S gives that spring in every
/// direction across the axis where the contact has it along the normal
/// only, so a Newton iteration then gains less than 1/SLOPE_SHARE; below
/// it the sweep costs more than the iterations it saves (measured on the
/// reference well: docs/performance.md). The friction's slope rides along.
fn carries_slopes(chain: &Chain, h: f64) -> bool {
    let s = Scales::midpoint(h);
    chain.hole.is_some()
        && chain
            .stabilizers
            .iter()
            .chain(&chain.wall_contacts)
            .filter(|sup| sup.clearance > 0.0)
            .any(|sup| {
                s.stiffness * sup.stiffness + s.damping * sup.damping
                    >= SLOPE_SHARE * chain.bodies[sup.body].segment.mass
            })
}

/// The context of a (sub)step of length `h` from `t0` (the forces' view of
/// its midpoint), and the VARD phase at its end.
fn step_context(
    model: &Model,
    inputs: &Inputs,
    state: &State,
    t0: f64,
    h: f64,
) -> (StepContext, f64) {
    let n = model.chain.body_count();
    let vard_f = if inputs.vard.enabled {
        inputs.vard.frequency
    } else {
        0.0
    };
    let (phase_mid, phase_end) = vard_phase(state.vard_phase, vard_f, h);
    let ctx = StepContext {
        t0,
        h,
        vard_phase: phase_mid,
        hole_bottom: state.hole_bottom,
        // Only the thesis's resistant torque reads the bit's angle (an
        // atan2 each step otherwise spent for nothing).
        bit_angle: if model.setup.thesis_torque.is_some() {
            state.spin_angle(&model.chain, n - 1) + 0.5 * h * state.bodies.omega.z[n - 1]
        } else {
            0.0
        },
        // The drum moves at the step's velocity from the step's start
        // (state.time; t0 is a sub-step's start).
        drum: model.drawworks.as_ref().map(|_| {
            let v = state.hoist.velocity;
            (state.hoist.drum + v * (t0 + 0.5 * h - state.time), v)
        }),
        incidents: state.incidents,
    };
    (ctx, phase_end)
}

/// What the bit's block of S is built from, as a force evaluation and the
/// bit's midpoint angular velocity (body frame) give it.
#[inline]
fn bit_state(eval: &ForceEval, omega: Vector3<f64>) -> BitState {
    let n = eval.rotation.len();
    BitState {
        rotation: eval.rotation[n - 1],
        rotation_above: eval.rotation[n - 2],
        omega: eval.rotation[n - 1] * omega,
        contact_stiffness: eval.bit.contact_stiffness,
        contact_damping: eval.bit.contact_damping,
        torque_slope: eval.bit.tob_slope + eval.thesis_tob_slope,
        torque_per_weight: eval.bit.tob_per_wob,
        weight_slope: eval.bit.wob_slope,
    }
}

/// The largest component of a correction's two halves (velocities and
/// angular velocities).
fn largest(v: &[Vector3<f64>], w: &[Vector3<f64>]) -> f64 {
    v.iter().chain(w).fold(0.0_f64, |m, x| m.max(amax(x)))
}

/// Mass weights of the Newton unknowns (m for velocities, the principal
/// inertias for body-frame angular velocities).
fn anderson_weights(chain: &Chain) -> Vec<f64> {
    chain
        .bodies
        .iter()
        .flat_map(|b| {
            let s = b.segment;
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

impl StepSolver {
    pub fn new(model: &Model, settings: SolverSettings) -> Result<StepSolver, StepError> {
        let chain = &model.chain;
        Ok(StepSolver {
            settings,
            forces: Forces::new(chain),
            matrices: vec![iteration_matrix(chain, settings.time_step)?],
            substeps_taken: 0,
            stats: SolverStats::default(),
            scratch: Scratch::new(chain.body_count()),
            anderson: Anderson::new(anderson_weights(chain), ANDERSON_DEPTH),
            krylov: Krylov::new(chain.body_count()),
            carry_slopes: vec![carries_slopes(chain, settings.time_step)],
        })
    }

    pub fn settings(&self) -> SolverSettings {
        self.settings
    }

    pub fn stats(&self) -> SolverStats {
        self.stats
    }

    /// The forces of the last evaluation (a step's: at its midpoint).
    pub fn last_forces(&self) -> &ForceEval {
        &self.forces.eval
    }

    /// Counters back to zero.
    pub fn reset_stats(&mut self) {
        self.stats = SolverStats::default();
    }

    /// Forgets what earlier steps left in the caches (the matrices are
    /// rebuilt), so that a run from a restored state replays the first run
    /// bit for bit.
    pub fn restart(&mut self, model: &Model) -> Result<(), StepError> {
        self.matrices = vec![iteration_matrix(&model.chain, self.settings.time_step)?];
        self.carry_slopes.truncate(1);
        self.anderson.reset();
        Ok(())
    }

    /// Evaluates the forces at `state` without stepping (so that outputs
    /// describe a state that has not been stepped from, too).
    pub fn evaluate_at(&mut self, model: &Model, inputs: &Inputs, state: &State) {
        let n = model.chain.body_count();
        let sc = &mut self.scratch;
        sc.mid.clone_from(&state.bodies);
        let ctx = StepContext {
            t0: state.time,
            h: self.settings.time_step,
            vard_phase: state.vard_phase,
            hole_bottom: state.hole_bottom,
            bit_angle: state.spin_angle(&model.chain, n - 1),
            drum: model
                .drawworks
                .as_ref()
                .map(|_| (state.hoist.drum, state.hoist.velocity)),
            incidents: state.incidents,
        };
        self.forces
            .evaluate(&model.chain, &model.setup, inputs, &ctx, &sc.config());
    }

    /// Advances `state` one fixed step. A step whose Newton iteration does
    /// not meet the tolerance is redone as two half steps (recursively,
    /// down to 1/8 of the step), so hard moments (contact onsets, strongly
    /// coupled whirl) are resolved instead of accepted unconverged. On an
    /// error the state is as it was before the failing (sub)step.
    pub fn step(
        &mut self,
        model: &Model,
        inputs: &Inputs,
        state: &mut State,
    ) -> Result<(), StepError> {
        let h = self.settings.time_step;
        let t0 = state.time;
        let before = self.stats.unconverged_steps;
        let substeps_before = self.substeps_taken;
        self.advance(model, inputs, state, t0, h, 0)?;
        if self.substeps_taken > substeps_before {
            self.stats.substepped_steps += 1;
        }
        // Count a step unconverged once, however many of its sub-steps were.
        self.stats.unconverged_steps = before + u64::from(self.stats.unconverged_steps > before);
        state.steps += 1;
        state.time = state.steps as f64 * h;
        self.stats.steps += 1;
        Ok(())
    }

    fn advance(
        &mut self,
        model: &Model,
        inputs: &Inputs,
        state: &mut State,
        t0: f64,
        h: f64,
        depth: usize,
    ) -> Result<(), StepError> {
        if self.attempt(model, inputs, state, t0, h, depth)? {
            return Ok(());
        }
        self.substeps_taken += 1;
        self.advance(model, inputs, state, t0, h / 2.0, depth + 1)?;
        self.advance(model, inputs, state, t0 + h / 2.0, h / 2.0, depth + 1)
    }

    /// One (sub)step of length `h` from `t0`: predict, iterate, commit.
    /// Commits and returns true if the iteration converged (or the step
    /// cannot be halved further, [`MAX_SUBSTEP_DEPTH`]); otherwise leaves
    /// the state's bodies untouched and returns false.
    fn attempt(
        &mut self,
        model: &Model,
        inputs: &Inputs,
        state: &mut State,
        t0: f64,
        h: f64,
        depth: usize,
    ) -> Result<bool, StepError> {
        let commit_anyway = depth == MAX_SUBSTEP_DEPTH;
        while self.matrices.len() <= depth {
            let hk = self.settings.time_step / (1u64 << self.matrices.len()) as f64;
            self.matrices.push(iteration_matrix(&model.chain, hk)?);
            self.carry_slopes.push(carries_slopes(&model.chain, hk));
        }
        let (ctx, phase_end) = step_context(model, inputs, state, t0, h);
        self.predict(state, h);
        self.forces.record_slopes = self.carry_slopes[depth];
        let bodies = &state.bodies;
        self.forces.freeze(&model.chain, |i| {
            (bodies.position.get(i), bodies.orientation.get(i))
        });
        let it = self.iterate(model, inputs, state, &ctx, depth);
        self.forces.thaw();
        let it = it?;
        if it.rate > 0.0 {
            state.newton_rate = it.rate.min(1.0);
        } else {
            // Only one correction was needed: the rate was not measured.
            // Let the estimate relax towards 1 so that a second correction
            // re-measures it every 20 steps or so.
            state.newton_rate = (state.newton_rate * 1.2).min(1.0);
        }
        let sc = &self.scratch;
        let finite = it.correction.is_finite() && sc.v1.is_finite() && sc.w1.is_finite();
        if !it.converged && !commit_anyway {
            return Ok(false);
        }
        if !finite {
            return Err(StepError::NonFinite {
                time: state.time,
                step: state.steps,
            });
        }
        self.commit(&model.chain, state, h, phase_end);
        if !it.converged {
            self.stats.unconverged_steps += 1;
            self.stats.worst_correction = self.stats.worst_correction.max(it.correction);
        }
        Ok(true)
    }

    /// The start value of the end velocities: the state's predictor (see
    /// `predictor`), scaled to this step's length.
    fn predict(&mut self, state: &State, h: f64) {
        let scale = h / state.last_step;
        let sc = &mut self.scratch;
        let n = state.bodies.len();
        let b = &state.bodies;
        let pairs = [
            (&mut sc.v1, &b.velocity, state.history_v.next(n)),
            (&mut sc.w1, &b.omega, state.history_w.next(n)),
        ];
        let scale4 = f64x4::splat(scale);
        for (unknown, start, change) in pairs {
            let (ux, uy, uz) = unknown.first_mut(n);
            let (sx, sy, sz) = start.first(n);
            for ((u, s), d) in [(ux, sx), (uy, sy), (uz, sz)].into_iter().zip(change) {
                lanes::map_lanes(n, [s, d], [u], |[s, d], _| [s + d * scale4]);
            }
        }
    }

    /// The modified Newton iteration on the end velocities: plain while it
    /// contracts fast (the usual case), Anderson mixing from the first
    /// iteration that gains less than 5x.
    fn iterate(
        &mut self,
        model: &Model,
        inputs: &Inputs,
        state: &State,
        ctx: &StepContext,
        depth: usize,
    ) -> Result<Iteration, StepError> {
        let tol = self.settings.tolerance;
        let mut it = Iteration {
            converged: false,
            correction: 0.0,
            rate: 0.0,
        };
        let mut previous = f64::INFINITY;
        let mut mixing = false;
        let mut rate = state.newton_rate;
        self.anderson.reset();
        for k in 0..self.settings.max_iterations {
            self.residual(model, inputs, state, ctx, depth)?;
            self.stats.iterations += 1;
            self.solve_with_slopes(depth, ctx.h, rate > KRYLOV_RATE);
            let sc = &self.scratch;
            let correction = largest(&sc.rv, &sc.rw);
            it.correction = correction;
            if !correction.is_finite() {
                break;
            }
            // Remaining error after this correction, estimated from the
            // contraction rate theta (Hairer & Wanner, Solving ODEs II,
            // IV.8): theta / (1 - theta) * |correction|; for the first,
            // the last step's rate, at least RATE_FLOOR.
            let theta = if k == 0 {
                state.newton_rate.max(RATE_FLOOR)
            } else {
                let t = correction / previous;
                it.rate = it.rate.max(t);
                t
            };
            rate = theta;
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
                self.mix();
            } else {
                self.correct();
            }
            if correction < tol || remaining < tol {
                it.converged = true;
                break;
            }
        }
        Ok(it)
    }

    /// Solves for the Newton correction in place of the residual (rv, rw):
    /// with S alone, or, where the step carries the contacts' slopes F
    /// that S leaves out (see `contact_slopes` and [`carries_slopes`]),
    /// towards (S + F) x = -r: with one sweep of the splitting
    /// S x_1 = -(r + F x_0) from x_0 = -S^-1 r (two block solves), or
    /// where `krylov` (the iteration contracts slowly: [`KRYLOV_RATE`]) by
    /// two steps of GMRES on (I + S^-1 F) x = -S^-1 r (three; see
    /// `krylov`). The sweep leaves |S^-1 F|^2 of S's miss instead of
    /// |S^-1 F|; one that moves x by more than x itself is outside the
    /// splitting's reach (F beyond S) and is dropped.
    fn solve_with_slopes(&mut self, depth: usize, h: f64, krylov: bool) {
        let sc = &mut self.scratch;
        let slopes = &mut self.forces.eval.slopes;
        let matrix = &mut self.matrices[depth];
        if slopes.is_empty() {
            matrix.solve(&mut sc.rv, &mut sc.rw);
            return;
        }
        let scales = Scales::midpoint(h);
        if krylov {
            matrix.solve(&mut sc.rv, &mut sc.rw);
            let minus_p = |v: &[Vector3<f64>],
                           w: &[Vector3<f64>],
                           ov: &mut [Vector3<f64>],
                           ow: &mut [Vector3<f64>]| {
                ov.fill(Vector3::zeros());
                ow.fill(Vector3::zeros());
                slopes.add_products(&scales, v, w, ov, ow);
                matrix.solve(ov, ow);
            };
            self.krylov
                .solve(&mut sc.rv, &mut sc.rw, &mut sc.tv, &mut sc.tw, minus_p);
            return;
        }
        sc.tv.copy_from_slice(&sc.rv);
        sc.tw.copy_from_slice(&sc.rw);
        matrix.solve(&mut sc.rv, &mut sc.rw);
        slopes.add_products(&scales, &sc.rv, &sc.rw, &mut sc.tv, &mut sc.tw);
        matrix.solve(&mut sc.tv, &mut sc.tw);
        let size = largest(&sc.rv, &sc.rw);
        let change = sc
            .tv
            .iter()
            .zip(&sc.rv)
            .chain(sc.tw.iter().zip(&sc.rw))
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).amax()));
        if change <= size {
            std::mem::swap(&mut sc.tv, &mut sc.rv);
            std::mem::swap(&mut sc.tw, &mut sc.rw);
        }
    }

    /// Adds the Newton correction (rv, rw) to the unknowns.
    fn correct(&mut self) {
        let sc = &mut self.scratch;
        let n = sc.rv.len();
        let (rv, rw, rot) = (&sc.rv[..n], &sc.rw[..n], &self.forces.eval.rotation[..n]);
        let (vx, vy, vz) = sc.v1.first_mut(n);
        let (wx, wy, wz) = sc.w1.first_mut(n);
        for i in 0..n {
            let (dv, dw) = (rv[i], rot[i].tr_mul(&rw[i]));
            (vx[i], vy[i], vz[i]) = (vx[i] + dv.x, vy[i] + dv.y, vz[i] + dv.z);
            (wx[i], wy[i], wz[i]) = (wx[i] + dw.x, wy[i] + dw.y, wz[i] + dw.z);
        }
    }

    /// Replaces the unknowns by Anderson's mix of the recent corrections.
    fn mix(&mut self) {
        let sc = &mut self.scratch;
        let rot = &self.forces.eval.rotation;
        let (v1, w1, rv, rw) = (&sc.v1, &sc.w1, &sc.rv, &sc.rw);
        anderson::pack(&mut sc.x_flat, |i| (v1.get(i), w1.get(i)));
        anderson::pack(&mut sc.f_flat, |i| (rv[i], rot[i].transpose() * rw[i]));
        self.anderson.update(&mut sc.x_flat, &sc.f_flat);
        let (v1, w1) = (&mut sc.v1, &mut sc.w1);
        anderson::unpack(&sc.x_flat, |i, v, w| {
            v1.set(i, v);
            w1.set(i, w);
        });
    }

    /// Midpoint configuration for the current end-velocity guesses.
    fn midpoint(&mut self, state: &State, h: f64) {
        let sc = &mut self.scratch;
        let mid = &mut sc.mid;
        let n = state.bodies.len();
        let b = &state.bodies;
        // vm = (v + v1) / 2, xm = x + h/2 vm, wm = (w + w1) / 2, component
        // by component (in vector lanes).
        let (vm, xm) = (mid.velocity.first_mut(n), mid.position.first_mut(n));
        let (v, x, v1) = (b.velocity.first(n), b.position.first(n), sc.v1.first(n));
        let velocity = [
            (vm.0, xm.0, v.0, x.0, v1.0),
            (vm.1, xm.1, v.1, x.1, v1.1),
            (vm.2, xm.2, v.2, x.2, v1.2),
        ];
        let (half, half_h) = (f64x4::splat(0.5), f64x4::splat(0.5 * h));
        for (vm, xm, v, x, v1) in velocity {
            lanes::map_lanes(n, [v, x, v1], [vm, xm], |[v, x, v1], _| {
                let vm = (v + v1) * half;
                [vm, x + vm * half_h]
            });
        }
        mean(&mut mid.omega, &b.omega, &sc.w1, n);
        // qm = q exp(h wm / 2), four bodies at a time.
        lanes::turn_all(
            &b.orientation,
            &mid.omega,
            n,
            0.5 * h,
            false,
            &mut mid.orientation,
        );
    }

    /// Evaluates the forces at the midpoint of the current end-velocity
    /// guesses, updates the matrix's contact terms, and fills `rv`, `rw`
    /// with the step residual (inertial components).
    fn residual(
        &mut self,
        model: &Model,
        inputs: &Inputs,
        state: &State,
        ctx: &StepContext,
        depth: usize,
    ) -> Result<(), StepError> {
        let h = ctx.h;
        let n = model.chain.body_count();
        self.midpoint(state, h);
        let sc = &mut self.scratch;
        self.forces
            .evaluate(&model.chain, &model.setup, inputs, ctx, &sc.config());
        let eval = &self.forces.eval;
        let matrix = &mut self.matrices[depth];
        let bit = bit_state(eval, sc.mid.omega.get(n - 1));
        matrix.update(&model.chain, &eval.rotation, eval.contacts(), bit, None)?;
        // Residuals in inertial components: R (J dw + h wm x J wm) - h T.
        // Every array cut to n first (no bounds checks in the loop).
        let b = &state.bodies;
        let (v, w) = (b.velocity.first(n), b.omega.first(n));
        let (v1, w1, wm) = (sc.v1.first(n), sc.w1.first(n), sc.mid.omega.first(n));
        let (rot, force, torque) = (
            &eval.rotation[..n],
            eval.force.first(n),
            eval.torque.first(n),
        );
        let (rv, rw, bodies) = (&mut sc.rv[..n], &mut sc.rw[..n], &model.chain.bodies[..n]);
        let at = |a: (&[f64], &[f64], &[f64]), i: usize| Vector3::new(a.0[i], a.1[i], a.2[i]);
        for i in 0..n {
            let wm = at(wm, i);
            let seg = &bodies[i].segment;
            let (m, jt, jp) = (seg.mass, seg.transverse_inertia, seg.polar_inertia);
            rv[i] = (at(v1, i) - at(v, i)) * m - at(force, i) * h;
            let jwm = Vector3::new(jt * wm.x, jt * wm.y, jp * wm.z);
            let dw = at(w1, i) - at(w, i);
            let body = Vector3::new(jt * dw.x, jt * dw.y, jp * dw.z) + wm.cross(&jwm) * h;
            rw[i] = rot[i] * body - at(torque, i) * h;
        }
        Ok(())
    }

    /// Writes the converged end velocities into the state:
    /// x1 = x + h vm, q1 = q exp(h wm) (= qm exp(h wm / 2)), the predictor
    /// history, the hole bottom and the VARD phase.
    fn commit(&mut self, chain: &Chain, state: &mut State, h: f64, phase_end: f64) {
        let sc = &mut self.scratch;
        let n = state.bodies.len();
        mean(&mut sc.w_commit, &state.bodies.omega, &sc.w1, n);
        // q1 = q exp(h wm), four bodies at a time, back to unit length: the
        // product of two unit quaternions is off by e ~ 1e-16, and
        // q (3 - |q|^2) / 2 has norm 1 - O(e^2), without the square root
        // and division of a full normalisation.
        let st = &mut *state;
        lanes::turn_all(
            &st.bodies.orientation,
            &sc.w_commit,
            n,
            h,
            true,
            &mut sc.q_commit,
        );
        // Every array cut to n first (no bounds checks in the loop).
        let (old, new) = (st.bodies.orientation.first(n), sc.q_commit.first(n));
        for (i, wraps) in st.half_turn_wraps[..n].iter_mut().enumerate() {
            let (a, b) = (chain.spin_wk(i, &old.get(i)), chain.spin_wk(i, &new.get(i)));
            count_wraps(a, b, wraps);
        }
        // The predictor's history (v1 - v), and x1 = x + h (v + v1) / 2,
        // component by component (in vector lanes).
        let b = &mut st.bodies;
        let (x, v, v1) = (b.position.first_mut(n), b.velocity.first(n), sc.v1.first(n));
        let dv = st.history_v.actual_mut(n);
        let velocity = [(x.0, v.0, v1.0), (x.1, v.1, v1.1), (x.2, v.2, v1.2)];
        let (half, h4) = (f64x4::splat(0.5), f64x4::splat(h));
        for ((x, v, v1), dv) in velocity.into_iter().zip(dv) {
            lanes::map_lanes(n, [v, v1], [x, dv], |[v, v1], [x, _]| {
                [x + ((v + v1) * half) * h4, v1 - v]
            });
        }
        let (w, w1) = (b.omega.first(n), sc.w1.first(n));
        let dw = st.history_w.actual_mut(n);
        for ((w, w1), dw) in [(w.0, w1.0), (w.1, w1.1), (w.2, w1.2)].into_iter().zip(dw) {
            lanes::map_lanes(n, [w, w1], [dw], |[w, w1], _| [w1 - w]);
        }
        // The end velocities and orientations become the state's: the
        // arrays trade places (the scratch's are written afresh by the
        // next step's predictor and turn).
        std::mem::swap(&mut b.velocity, &mut sc.v1);
        std::mem::swap(&mut b.omega, &mut sc.w1);
        std::mem::swap(&mut b.orientation, &mut sc.q_commit);
        st.history_v.push();
        st.history_w.push();
        state.last_step = h;
        state.hole_bottom -= h * self.forces.eval.bit.rop;
        state.vard_phase = phase_end;
    }
}

/// out = (a + b) / 2 for the first `n` vectors, component by component.
#[inline(always)]
fn mean(out: &mut Vec3s, a: &Vec3s, b: &Vec3s, n: usize) {
    let (o, a, b) = (out.first_mut(n), a.first(n), b.first(n));
    let half = f64x4::splat(0.5);
    for (o, a, b) in [(o.0, a.0, b.0), (o.1, a.1, b.1), (o.2, a.2, b.2)] {
        lanes::map_lanes(n, [a, b], [o], |[a, b], _| [(a + b) * half]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::iteration_matrix::BIT_TURN;
    use crate::dynamics::Simulator;

    /// `Vec3s::is_finite` (the check of a step's unknowns) is false for a
    /// NaN or an infinity in any component of any vector, true otherwise
    /// (and for none).
    #[test]
    fn the_unknowns_finiteness_finds_any_non_finite_component() {
        let v = Vec3s::filled(7, Vector3::new(1.0, -2.0, 0.0));
        assert!(v.is_finite() && Vec3s::default().is_finite());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..v.len() {
                for c in 0..3 {
                    let mut w = v.clone();
                    let mut x = w.get(i);
                    x[c] = bad;
                    w.set(i, x);
                    assert!(!w.is_finite(), "{bad} at {i}, {c}");
                }
            }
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

    /// In a curved hole the coupled block matrix inverts the step's
    /// Jacobian for every body's unknowns, not only the bit's.
    #[test]
    fn the_curved_holes_matrix_inverts_the_step_jacobian() {
        let set: Vec<String> = [
            "well.survey.md=[0.0, 20.0, 60.0]",
            "well.survey.inclination=[0.0, 0.0, 40.0]",
            "well.survey.azimuth=[0.0, 0.0, 30.0]",
            "well.max_dogleg_severity=60.0",
            "initial.static_equilibrium=false",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for body in [0, 7, 15, 29] {
            jacobian_check_with(&set, 0.3, body, 0.05);
        }
    }

    /// The bit's block is kept while the bit turns by up to `BIT_TURN`:
    /// a block that far behind the spinning bit (its centre-of-gravity
    /// terms turned 0.1 rad away) still inverts the step's Jacobian at the
    /// bit within the bound a block built for the bit's own state is held
    /// to (0.05 at 30 bodies: each iteration gains at least 20x; seen
    /// 0.039, against 0.0016 fresh).
    #[test]
    fn the_bits_block_a_tenth_of_a_radian_behind_still_inverts_the_jacobian() {
        let set = ["string.segments=30".to_string()];
        let fresh = jacobian_misses("params/default.yaml", &set, 2.0, usize::MAX, Linear::Plain);
        let behind = jacobian_misses_behind(
            "params/default.yaml",
            &set,
            2.0,
            usize::MAX,
            Linear::Plain,
            0.0995,
        );
        for (dof, (miss, at)) in behind.iter().enumerate() {
            assert!(
                *miss < 0.05,
                "the bit's unknown {dof}: off by {miss} at body {at}"
            );
        }
        // The turn is felt: the block is not the fresh one.
        assert!(fresh.iter().zip(&behind).any(|(a, b)| a.0 != b.0));
    }

    fn jacobian_check(segments: usize, bound: f64) {
        let set = [format!("string.segments={segments}")];
        jacobian_check_with(&set, 2.0, usize::MAX, bound);
    }

    /// Checks -S^-1 J e_k = e_k for the six unknowns of `body` (the bit's
    /// for usize::MAX) after running `until` seconds.
    fn jacobian_check_with(set: &[String], until: f64, body: usize, bound: f64) {
        let misses = jacobian_misses("params/default.yaml", set, until, body, Linear::Plain);
        for (dof, (miss, at)) in misses.iter().enumerate() {
            assert!(
                *miss < bound,
                "{set:?}: body {body}, unknown {dof}: off by {miss} at body {at}"
            );
        }
    }

    /// In a curved hole at a 3 ms step, the wall contacts' slopes that S
    /// leaves out (its spring the same in every direction across the
    /// axis, no friction) miss the step's Jacobian by 0.1-0.3 at the bodies
    /// on the wall of the reference well: a Newton iteration gains only
    /// 3-10x. One sweep of the inner solve with the slopes leaves |S^-1 F|^2
    /// of that, about 0.04, and so the miss falls tenfold: below 0.04 at
    /// two drill pipe bodies on the low side (200 and 250, at 2000 and
    /// 2500 m) and the collar at the top stabilizer (320, at 2960 m).
    #[test]
    fn the_contacts_slopes_carry_the_wall_into_the_step() {
        let set = vec!["simulation.time_step=0.003".to_string()];
        let file = "params/wells/reference_drilling.yaml";
        for body in [200, 250, 320] {
            let without = jacobian_misses(file, &set, 1.0, body, Linear::Plain);
            let with = jacobian_misses(file, &set, 1.0, body, Linear::Sweep);
            let worst = |m: &[(f64, usize); 6]| m.iter().fold(0.0_f64, |w, (x, _)| w.max(*x));
            assert!(worst(&without) > 0.1, "body {body}: S alone {without:?}");
            assert!(worst(&with) < 0.04, "body {body}: with the slopes {with:?}");
        }
    }

    /// The rock law couples the bit's axial motion and its spin: the
    /// weight on bit follows the face's height through the contact in
    /// series with the cutting, the torque follows the weight, and a
    /// faster bit cuts thinner (`rock`). S carries those slopes
    /// (`iteration_matrix::rock_coupling`), so that -S^-1 J e_k is e_k at
    /// the bit's six unknowns, 2 s into a drilling run: within 0.05 on the
    /// vertical drilling string at 1 ms (S alone: its banded solve has no
    /// wall slopes), and within 0.1 on the reference well at its long step
    /// with the step's GMRES solve (what is left, 0.04-0.06, is the wall's
    /// slopes at the bit's contact, which S alone misses by 0.15). With
    /// the contact's own stiffness in S and no coupling the misses were
    /// 9.2 in the vertical string's axial unknown and 0.28, 0.18, 0.24 in
    /// the reference well's translations (the bit's axis there is 50 deg
    /// from the vertical).
    #[test]
    fn the_rock_laws_slopes_carry_the_cutting_into_s() {
        let long = vec!["simulation.time_step=0.006".to_string()];
        for (file, set, solve, bound) in [
            ("params/drilling.yaml", vec![], Linear::Plain, 0.05),
            (
                "params/wells/reference_drilling.yaml",
                long,
                Linear::Krylov,
                0.1,
            ),
        ] {
            let misses = jacobian_misses(file, &set, 2.0, usize::MAX, solve);
            for (dof, (miss, at)) in misses.iter().enumerate() {
                assert!(
                    *miss < bound,
                    "{file}: the bit's unknown {dof}: off by {miss} at body {at}"
                );
            }
        }
    }

    /// One correction is accepted only when the rate it is judged by is
    /// at least [`RATE_FLOOR`]. The spin-up from rest (`thesis_spin_up`)
    /// starts with a nearly linear step, whose measured rate says nothing
    /// of the next, where the top drive's torque reaches the string:
    /// without the floor that second step was accepted after one
    /// correction with the top hinge's torque at 12 999.7 N m where the
    /// converged step has 4 755.5. Over the first 20 steps each hinge
    /// torque at the default tolerance is the one at a tolerance a hundred
    /// times tighter within 1e-3 of the largest (a velocity error of
    /// 1e-9 rad/s over a 1 ms step against a torsional stiffness of
    /// 1e6-1e7 N m/rad is 1e-5 N m).
    #[test]
    fn one_correction_is_not_judged_by_a_rate_below_the_floor() {
        let torques = |set: &[String]| {
            let (p, _) = Params::load("params/thesis_spin_up.yaml", set).unwrap();
            let mut sim = Simulator::new(&p).unwrap();
            (0..20)
                .map(|_| {
                    sim.step().unwrap();
                    sim.last_forces().hinge_torque.clone()
                })
                .collect::<Vec<_>>()
        };
        let loose = torques(&[]);
        let tight = torques(&["simulation.tolerance=1e-11".to_string()]);
        let largest = tight.iter().flatten().fold(0.0_f64, |m, t| m.max(t.abs()));
        for (k, (a, b)) in loose.iter().zip(&tight).enumerate() {
            for (j, (x, y)) in a.iter().zip(b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-3 * largest,
                    "step {k}, hinge {j}: {x} against {y} N m (largest {largest})"
                );
            }
        }
    }

    /// The step's linear solve: S alone, with the slopes' sweep, with GMRES.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Linear {
        Plain,
        Sweep,
        Krylov,
    }

    /// The step after `until` s of `file` with `set`, set up as
    /// `Simulator::step` sets it up (the rig brought up to it): the model,
    /// the state, the inputs the string sees, a fresh solver and the
    /// step's context.
    fn saved_step(
        file: &str,
        set: &[String],
        until: f64,
    ) -> (Model, State, Inputs, StepSolver, StepContext) {
        let (p, _) = Params::load(file, set).unwrap();
        let mut sim = Simulator::new(&p).unwrap();
        sim.run_until(until).unwrap();
        let inputs = sim.update_rig();
        let (model, state) = (sim.model().clone(), sim.state().clone());
        let solver = StepSolver::new(&model, SolverSettings::new(&p)).unwrap();
        let h = p.simulation.time_step;
        let (ctx, _) = step_context(&model, &inputs, &state, state.time, h);
        (model, state, inputs, solver, ctx)
    }

    /// The contraction of one Newton iteration of the step after `until` s
    /// of `file` with `set` (see `saved_step`) on an error in the
    /// direction the predictor misses the converged step, scaled to 1e-5
    /// (the predictor's own miss can be too small to measure a contraction
    /// on; 1e-5 is small enough that the residual is linear in it): the
    /// size of the plain solve of the residual after the correction of
    /// `solve`, over that first correction's.
    fn contraction(file: &str, set: &[String], until: f64, solve: Linear) -> f64 {
        let (model, state, inputs, mut solver, ctx) = saved_step(file, set, until);
        let h = ctx.h;
        solver.forces.record_slopes = true;
        solver.forces.freeze(&model.chain, |i| {
            (
                state.bodies.position.get(i),
                state.bodies.orientation.get(i),
            )
        });
        solver.predict(&state, h);
        for _ in 0..30 {
            solver.residual(&model, &inputs, &state, &ctx, 0).unwrap();
            solver.solve_with_slopes(0, h, true);
            solver.correct();
            if largest(&solver.scratch.rv, &solver.scratch.rw) < 1e-13 {
                break;
            }
        }
        let sc = &mut solver.scratch;
        let (ev, ew): (Vec<_>, Vec<_>) = state
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| {
                (
                    b.velocity + state.history_v.predict(i) - sc.v1.get(i),
                    b.omega + state.history_w.predict(i) - sc.w1.get(i),
                )
            })
            .unzip();
        let scale = 1e-5 / largest(&ev, &ew);
        for i in 0..ev.len() {
            sc.v1.set(i, sc.v1.get(i) + ev[i] * scale);
            sc.w1.set(i, sc.w1.get(i) + ew[i] * scale);
        }
        solver.residual(&model, &inputs, &state, &ctx, 0).unwrap();
        solver.solve_with_slopes(0, h, false);
        let first = largest(&solver.scratch.rv, &solver.scratch.rw);
        solver.residual(&model, &inputs, &state, &ctx, 0).unwrap();
        match solve {
            Linear::Plain => {
                solver.forces.eval.slopes.clear();
                solver.solve_with_slopes(0, h, false);
            }
            _ => solver.solve_with_slopes(0, h, solve == Linear::Krylov),
        }
        solver.correct();
        solver.residual(&model, &inputs, &state, &ctx, 0).unwrap();
        solver.forces.eval.slopes.clear();
        solver.solve_with_slopes(0, h, false);
        largest(&solver.scratch.rv, &solver.scratch.rw) / first
    }

    /// On the reference well rotating off bottom at the long step (6 ms),
    /// where the drill pipe's wall contacts put S^-1 F near a half: while
    /// the string spins up (1 s, the pipe breaking free of the wall's
    /// static friction) one Newton iteration with two steps of GMRES
    /// leaves a seventh of what the splitting's sweep or S alone leave
    /// (0.068 against 0.525 and 0.482); turning steadily (3 s) the sweep
    /// and GMRES both take the wall in (0.026 and 0.027 against S alone's
    /// 0.043) down to what S leaves out besides the contacts' slopes. So
    /// GMRES is worth its third block solve only while the iteration
    /// contracts slowly (`KRYLOV_RATE`). The bounds (0.6 of the sweep's
    /// and S's while spinning up, measured 0.13; 0.8 of S's when steady,
    /// measured 0.6) leave room for rounding on another machine; a solve
    /// that gained nothing over S alone would give 1.
    #[test]
    fn gmres_takes_the_wall_into_the_step_beyond_the_sweep() {
        let set = vec!["simulation.time_step=0.006".to_string()];
        let file = "params/wells/reference_rotating_off_bottom.yaml";
        let at = |until| {
            [Linear::Plain, Linear::Sweep, Linear::Krylov]
                .map(|s| contraction(file, &set, until, s))
        };
        let [plain, sweep, krylov] = at(1.0);
        assert!(
            krylov < 0.6 * sweep && krylov < 0.6 * plain,
            "spinning up: GMRES {krylov:e}, sweep {sweep:e}, S alone {plain:e}"
        );
        let [plain, sweep, krylov] = at(3.0);
        assert!(
            sweep < 0.8 * plain && krylov < 0.8 * plain,
            "steady: GMRES {krylov:e}, sweep {sweep:e}, S alone {plain:e}"
        );
    }

    /// For each of the six unknowns of `body` (the bit's for usize::MAX)
    /// after running `until` seconds of `file` with `set`: how far
    /// -S^-1 J e_k (with the contacts' slopes: `solve_with_slopes`) is from
    /// e_k, and at which body.
    fn jacobian_misses(
        file: &str,
        set: &[String],
        until: f64,
        body: usize,
        solve: Linear,
    ) -> [(f64, usize); 6] {
        jacobian_misses_behind(file, set, until, body, solve, 0.0)
    }

    /// As `jacobian_misses`, with the bit's block of S built for the bit
    /// and the body above it turned back by `turn` rad about their axes
    /// (as a spinning bit leaves a block it keeps).
    fn jacobian_misses_behind(
        file: &str,
        set: &[String],
        until: f64,
        body: usize,
        solve: Linear,
        turn: f64,
    ) -> [(f64, usize); 6] {
        let (model, state, inputs, mut solver, ctx) = saved_step(file, set, until);
        let n = model.chain.body_count();
        let h = ctx.h;
        for i in 0..n {
            let b = state.bodies.get(i);
            let sc = &mut solver.scratch;
            sc.v1.set(i, b.velocity + state.history_v.last(i));
            sc.w1.set(i, b.omega + state.history_w.last(i));
        }
        let k = body.min(n - 1);
        solver.forces.record_slopes = solve != Linear::Plain;
        solver.forces.freeze(&model.chain, |i| {
            (
                state.bodies.position.get(i),
                state.bodies.orientation.get(i),
            )
        });
        if turn != 0.0 {
            solver.residual(&model, &inputs, &state, &ctx, 0).unwrap();
            let eval = &solver.forces.eval;
            let back = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), -turn);
            let (r, above) = (eval.rotation[n - 1], eval.rotation[n - 2]);
            let behind = BitState {
                rotation: r * back.matrix(),
                rotation_above: above * back.matrix(),
                ..bit_state(eval, solver.scratch.mid.omega.get(n - 1))
            };
            // The rule keeps this block at the true state: every entry of
            // either rotation within BIT_TURN of the block's.
            let moved = (behind.rotation - r)
                .amax()
                .max((behind.rotation_above - above).amax());
            assert!(moved < BIT_TURN, "{moved}");
            let mut m = iteration_matrix(&model.chain, h).unwrap();
            m.update(&model.chain, &eval.rotation, eval.contacts(), behind, None)
                .unwrap();
            solver.matrices[0] = m;
        }
        solver.residual(&model, &inputs, &state, &ctx, 0).unwrap();
        let (r0v, r0w) = (solver.scratch.rv.clone(), solver.scratch.rw.clone());
        let base_slopes = solver.forces.eval.slopes.clone();
        let r = solver.forces.eval.rotation[k];
        let mut misses = [(0.0, 0); 6];
        for (dof, miss) in misses.iter_mut().enumerate() {
            // Perturb one unknown by eps (rotations in the inertial frame).
            let eps = 1e-6;
            let mut unit = [Vector3::zeros(), Vector3::zeros()];
            unit[dof / 3][dof % 3] = 1.0;
            let sc = &mut solver.scratch;
            sc.v1.set(k, sc.v1.get(k) + unit[0] * eps);
            sc.w1.set(k, sc.w1.get(k) + r.transpose() * unit[1] * eps);
            solver.residual(&model, &inputs, &state, &ctx, 0).unwrap();
            let sc = &mut solver.scratch;
            for i in 0..n {
                sc.rv[i] = (sc.rv[i] - r0v[i]) / eps;
                sc.rw[i] = (sc.rw[i] - r0w[i]) / eps;
            }
            // The slopes of the unperturbed configuration.
            solver.forces.eval.slopes.clone_from(&base_slopes);
            // Both return -S^-1 J e_k.
            solver.solve_with_slopes(0, h, solve == Linear::Krylov);
            let sc = &solver.scratch;
            for i in 0..n {
                for (got, want) in [(sc.rv[i], unit[0]), (sc.rw[i], unit[1])] {
                    let want = if i == k { -want } else { Vector3::zeros() };
                    let e = (got - want).amax();
                    if e > miss.0 {
                        *miss = (e, i);
                    }
                }
            }
            let sc = &mut solver.scratch;
            sc.v1.set(k, sc.v1.get(k) - unit[0] * eps);
            sc.w1.set(k, sc.w1.get(k) - r.transpose() * unit[1] * eps);
        }
        misses
    }
}
