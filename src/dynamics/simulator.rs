//! The simulator: a model, its state and the step solver together, the
//! convenience most callers want (`Simulator::new(&params)`, `step()`,
//! `reset()`). The model is immutable; the solver owns only working memory;
//! the state is everything the next step depends on.

use nalgebra::Vector3;

use super::forces::ForceEval;
use super::soa::Vec3s;
use super::solver::{SolverSettings, SolverStats, StepError, StepSolver};
use super::state::State;
use crate::inputs::Inputs;
use crate::model::{Chain, LoadSetup, Model};
use crate::params::Params;
use crate::rig::incidents::StuckBit;
use crate::rig::{DriveState, HoistState, Incident};

/// The drillstring simulator.
#[derive(Debug, Clone)]
pub struct Simulator {
    model: Model,
    state: State,
    initial_state: State,
    inputs: Inputs,
    initial_inputs: Inputs,
    solver: StepSolver,
}

impl Simulator {
    /// Builds the simulator in its initial state (static equilibrium first
    /// if the parameters ask for it).
    pub fn new(params: &Params) -> Result<Simulator, StepError> {
        Simulator::with_model(params, Model::new(params)?)
    }

    /// The simulator of `params` on a model the caller built from them and
    /// may have altered (a study's variant, a gain `Model::new` would
    /// refuse): what `Model::new` checks is then the caller's to keep.
    pub fn with_model(params: &Params, model: Model) -> Result<Simulator, StepError> {
        let settings = SolverSettings::new(params);
        let solver = StepSolver::new(&model, settings)?;
        let mut state = State::initial(&model.chain, 0.0);
        if params.initial.static_equilibrium {
            state = super::statics::equilibrium(
                &model,
                params.top.hook_load,
                settings.time_step,
                &state,
            )?;
        }
        set_spin(&model.chain, &mut state, params.initial.angular_velocity);
        state.drive = DriveState::initial(
            params.top_drive.controller,
            params.initial.angular_velocity,
            0.0,
        );
        if model.drawworks.is_some() {
            // The line's drum end where it carries the initial hook load.
            let hook = state.top_hinge_height(&model.chain);
            let k = params.drawworks.line_stiffness;
            state.hoist =
                HoistState::initial(params.drawworks.mode, hook + params.top.hook_load / k);
        }
        let inputs = Inputs::initial(params);
        let mut sim = Simulator {
            model,
            initial_state: state.clone(),
            state,
            inputs,
            initial_inputs: inputs,
            solver,
        };
        if sim.model.drawworks.as_ref().is_some_and(|d| d.tare == 0.0) {
            // The hung weight: what the hook carries plus what the bit
            // does, at rest (turning, the rock law's cutting over the
            // step already eases the bit's load).
            let mut at_rest = sim.state.clone();
            let n = at_rest.bodies.len();
            at_rest.bodies.omega = Vec3s::filled(n, Vector3::zeros());
            at_rest.bodies.velocity = Vec3s::filled(n, Vector3::zeros());
            sim.solver.evaluate_at(&sim.model, &inputs, &at_rest);
            let eval = sim.solver.last_forces();
            let tare = eval.top_axial_force + eval.bit_axial_load(&sim.model.setup);
            if let Some(dw) = &mut sim.model.drawworks {
                dw.tare = tare;
            }
        }
        sim.refresh_outputs();
        Ok(sim)
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn chain(&self) -> &Chain {
        &self.model.chain
    }

    pub fn setup(&self) -> &LoadSetup {
        &self.model.setup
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
        self.solver.last_forces()
    }

    pub fn stats(&self) -> SolverStats {
        self.solver.stats()
    }

    pub fn time_step(&self) -> f64 {
        self.solver.settings().time_step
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
        self.inputs = self.initial_inputs;
        self.solver.reset_stats();
        self.solver.restart(&self.model)?;
        self.refresh_outputs();
        Ok(())
    }

    /// Replaces the state (e.g. a snapshot); the solver's caches start anew.
    pub fn set_state(&mut self, state: State) -> Result<(), StepError> {
        self.state = state;
        self.solver.restart(&self.model)?;
        self.refresh_outputs();
        Ok(())
    }

    /// Energy of the current state (J): kinetic, elastic, gravitational and
    /// the potential of constant end forces.
    pub fn energy(&self) -> f64 {
        let cfg = self.state.bodies.view();
        super::forces::energy(
            &self.model.chain,
            &self.model.setup,
            &cfg,
            self.state.hole_bottom,
        )
    }

    /// Evaluates the forces at the current state without stepping, so that
    /// the outputs describe the initial state too.
    fn refresh_outputs(&mut self) {
        let inputs = self.applied_inputs();
        self.solver.evaluate_at(&self.model, &inputs, &self.state);
    }

    /// The inputs the string sees: with a top drive, its motor torque in
    /// place of the surface torque input.
    fn applied_inputs(&self) -> Inputs {
        let mut inputs = self.inputs;
        if self.model.top_drive.is_some() {
            inputs.surface_torque = self.state.drive.torque;
        }
        inputs
    }

    /// Brings the top drive and the drawworks up to the step about to be
    /// taken (from the last step's string torque and hook load) and
    /// returns the inputs the string sees in it.
    pub(crate) fn update_rig(&mut self) -> Inputs {
        if let Some(td) = &self.model.top_drive {
            let h = self.solver.settings().time_step;
            let omega = self.state.bodies.omega.z[0];
            let string_torque = self
                .solver
                .last_forces()
                .hinge_torque
                .first()
                .copied()
                .unwrap_or(0.0);
            td.update(
                &mut self.state.drive,
                self.inputs.drive,
                self.inputs.surface_torque,
                omega,
                string_torque,
                h,
            );
        }
        if let Some(dw) = &self.model.drawworks {
            let h = self.solver.settings().time_step;
            let hook = self.solver.last_forces().top_axial_force;
            dw.update(&mut self.state.hoist, self.inputs.hoist, hook, h);
        }
        self.applied_inputs()
    }

    /// Advances one fixed step (see [`StepSolver::step`]); with a top
    /// drive, its controller and torque loop first set the torque held
    /// over the step, from the quill speed and the string torque at the
    /// step's start.
    pub fn step(&mut self) -> Result<(), StepError> {
        let inputs = self.update_rig();
        self.solver.step(&self.model, &inputs, &mut self.state)?;
        let h = self.solver.settings().time_step;
        self.state.hoist.drum += self.state.hoist.velocity * h;
        self.state.incidents.impulse = None;
        if let Some(stuck) = self.state.incidents.stuck {
            let torque = self.solver.last_forces().stuck_torque;
            if stuck.holding_torque > 0.0 && torque.abs() > stuck.holding_torque {
                self.state.incidents.stuck = None;
            }
        }
        Ok(())
    }

    /// Applies an incident from the next step on (a sensor failure is the
    /// sensors' business and changes nothing here).
    pub fn inject(&mut self, incident: &Incident) {
        let inc = &mut self.state.incidents;
        let chain = &self.model.chain;
        match *incident {
            Incident::FormationChange { factor } => inc.rock_strength = factor,
            Incident::FrictionChange { factor } => inc.bit_friction = factor,
            Incident::StuckBit { holding_torque } => {
                // Stuck where it is; already stuck, only the hold changes.
                let bit = self.state.bodies.orientation.get(chain.body_count() - 1);
                let orientation = inc.stuck.map_or(bit, |s| s.orientation);
                inc.stuck = Some(StuckBit {
                    orientation,
                    holding_torque,
                });
            }
            Incident::FreeBit => inc.stuck = None,
            Incident::LateralImpulse {
                depth,
                impulse,
                direction,
            } => {
                let f = impulse / self.solver.settings().time_step;
                let force = Vector3::new(f * direction.cos(), f * direction.sin(), 0.0);
                inc.impulse = Some((chain.body_at(depth), force));
            }
            Incident::SensorFailure { .. } | Incident::SensorRepair { .. } => {}
        }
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

/// Sets every body spinning about the string axis at `spin` rad/s.
pub fn set_spin(chain: &Chain, state: &mut State, spin: f64) {
    if spin == 0.0 {
        return;
    }
    for (i, body) in chain.bodies.iter().enumerate() {
        let mut b = state.bodies.get(i);
        b.omega = Vector3::new(0.0, 0.0, spin);
        let e = b.orientation * body.cg_offset;
        b.velocity = (b.orientation * b.omega).cross(&e);
        state.bodies.set(i, &b);
    }
}
