//! The one run loop of a simulation: latches inputs at step boundaries,
//! steps, and emits the outputs due at each sim-time instant (the state
//! messages and /clock) in the node's order. The node adds pacing and
//! commands around it (`realtime`), offline runs a schedule of inputs
//! (`offline`); both emit through this, so a bag written offline matches
//! the node's message for message.

use crate::dynamics::{Simulator, StepError};
use crate::inputs::InputError;
use crate::inputs::{Inputs, VardCommand};
use crate::msgs::convert::{stamp, MessageBuilder};
use crate::msgs::rosgraph_msgs::Clock;
use crate::msgs::shape_markers::ShapeMarkers;
use crate::msgs::visualization::MarkerArray;
use crate::msgs::{
    BitState, DownholeSample as DownholeSampleMsg, DrawworksCommand as DrawworksCommandMsg,
    DrillingKpis, HookLoad as HookLoadMsg, Incident as IncidentMsg, SensorReading,
    SpanLateralDisplacement, SpeedSetpoint as SpeedSetpointMsg, StabilizerReactions, SurfaceState,
    SurfaceTorque as SurfaceTorqueMsg, VardCommand as VardCommandMsg, WallContacts,
};
use crate::output::Sample;
use crate::params::{Downhole, DriveController, HoistMode, Params, ScriptedIncident, Sensors};
use crate::rig::downhole::DownholeSub;
use crate::rig::incidents::{Incident, IncidentFields};
use crate::rig::kpi::{BitSample, KpiWindow, Kpis};
use crate::rig::sensors::{SurfaceSensors, SurfaceTruth};

/// A published output, stamped with sim time, or an input as it was applied
/// (for the recorder: replaying these at their times reproduces a run).
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    BitState(BitState),
    Spans(SpanLateralDisplacement),
    Stabilizers(StabilizerReactions),
    /// Wall contact along the string (with `well.wall_contact`).
    Wall(WallContacts),
    Surface(SurfaceState),
    Kpis(DrillingKpis),
    /// A surface sensor's reading; `channel` indexes `Sensors::NAMES`.
    Sensor {
        channel: usize,
        reading: SensorReading,
    },
    /// A downhole sample: at high rate, or arriving through telemetry at
    /// sim time `time` (the header keeps the time it was taken).
    Downhole {
        telemetry: bool,
        time: f64,
        sample: DownholeSampleMsg,
    },
    /// A scripted incident taking effect (injected ones are inputs).
    Incident(IncidentMsg),
    /// The deflected shape and wall contacts for RViz (`shape_markers`).
    Markers(MarkerArray),
    Clock(Clock),
    /// An input taking effect from the step that starts at `time` (s).
    Input {
        time: f64,
        input: AppliedInput,
    },
}

/// A validated input message.
#[derive(Debug, Clone, PartialEq)]
pub enum AppliedInput {
    SurfaceTorque(SurfaceTorqueMsg),
    HookLoad(HookLoadMsg),
    Vard(VardCommandMsg),
    SpeedSetpoint(SpeedSetpointMsg),
    Drawworks(DrawworksCommandMsg),
    /// An injected incident (validated; see [`incident_of`]).
    Incident(IncidentMsg),
}

/// The incident a message describes, checked (fields named `prefix.*`)
/// against a string of length `string_length`.
pub fn incident_of(
    prefix: &str,
    m: &IncidentMsg,
    string_length: f64,
) -> Result<Incident, InputError> {
    let fields = IncidentFields {
        kind: &m.kind,
        value: m.value,
        depth: m.depth,
        direction: m.direction,
        sensor: &m.sensor,
        failure: &m.failure,
    };
    Incident::parse(prefix, &fields, string_length)
}

impl AppliedInput {
    /// Latches the input into `inputs`.
    pub fn apply(&self, inputs: &mut Inputs) {
        match self {
            AppliedInput::SurfaceTorque(m) => inputs.surface_torque = m.torque,
            AppliedInput::HookLoad(m) => inputs.hook_load = m.load,
            AppliedInput::Vard(m) => {
                inputs.vard = VardCommand {
                    enabled: m.enabled,
                    amplitude: m.amplitude,
                    frequency: m.frequency,
                }
            }
            AppliedInput::SpeedSetpoint(m) => {
                inputs.drive.setpoint = m.speed;
                inputs.drive.acceleration = m.acceleration;
                // Checked on the way in; an unknown name keeps the current one.
                if let Some(c) = DriveController::from_name(&m.controller) {
                    inputs.drive.controller = c;
                }
            }
            AppliedInput::Drawworks(m) => {
                inputs.hoist.velocity = m.block_velocity;
                inputs.hoist.wob = m.wob;
                inputs.hoist.rop = m.rop;
                if let Some(mode) = HoistMode::from_name(&m.mode) {
                    inputs.hoist.mode = mode;
                }
            }
            // Not a latched input: the runner applies it to the simulator
            // and the sensors.
            AppliedInput::Incident(_) => {}
        }
    }
}

/// When outputs are due: the state every `publish_every` steps, /clock every
/// `clock_every` steps, both also at the start and after a reset; the
/// drilling KPIs with the state, over the last `kpi_window` s of it; the
/// surface sensors, if any, each at its own rate; the shape markers, if
/// any, every `markers_every` steps (and with the state at the start and
/// after a reset).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Publication {
    pub publish_every: u64,
    pub clock_every: u64,
    /// Steps between two shape markers, and their lateral magnification.
    pub markers: Option<(u64, f64)>,
    pub kpi_window: f64,
    pub sensors: Option<Sensors>,
    pub downhole: Option<Downhole>,
    /// The seed of the sensors' noise (`sensors.seed`), the downhole sub's too.
    pub seed: u64,
}

impl Publication {
    /// The schedule a parameter set asks for (`node.*` rates, the KPI
    /// window, `sensors.*`).
    pub fn of(p: &Params) -> Publication {
        Publication {
            sensors: p.sensors.enabled.then_some(p.sensors),
            downhole: p.downhole.enabled.then_some(p.downhole),
            seed: p.sensors.seed,
            markers: (p.node.marker_rate > 0.0).then(|| {
                (
                    steps_per_period(p.node.marker_rate, p.simulation.time_step),
                    p.node.marker_lateral_scale,
                )
            }),
            ..Publication::from_rates(
                p.simulation.time_step,
                p.node.publish_rate,
                p.node.clock_rate,
                p.node.kpi_window,
            )
        }
    }

    /// The schedule for rates in sim-time Hz at time step `h`.
    pub fn from_rates(h: f64, publish_rate: f64, clock_rate: f64, kpi_window: f64) -> Publication {
        Publication {
            publish_every: steps_per_period(publish_rate, h),
            clock_every: steps_per_period(clock_rate, h),
            markers: None,
            kpi_window,
            sensors: None,
            downhole: None,
            seed: 1,
        }
    }

    /// Never (a run that samples by other means).
    pub const NEVER: Publication = Publication {
        publish_every: u64::MAX,
        clock_every: u64::MAX,
        markers: None,
        kpi_window: 0.0,
        sensors: None,
        downhole: None,
        seed: 1,
    };
}

/// Steps between two outputs at `rate` sim-time Hz (at least one).
pub fn steps_per_period(rate: f64, h: f64) -> u64 {
    ((1.0 / (rate * h)).round() as u64).max(1)
}

/// Why a run cannot go on.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Step(#[from] StepError),
    #[error("the state became non-finite at t = {0} s")]
    NonFinite(f64),
}

/// A simulator with its latched inputs and publication schedule.
pub struct Runner {
    sim: Simulator,
    builder: MessageBuilder,
    markers: Option<ShapeMarkers>,
    publication: Publication,
    inputs: Inputs,
    kpis: KpiWindow,
    sensors: Option<SurfaceSensors>,
    downhole: Option<DownholeSub>,
    /// Scripted incidents by time, and the next one due.
    scripted: Vec<ScriptedIncident>,
    next_scripted: usize,
}

impl Runner {
    pub fn new(sim: Simulator, frame_id: &str, publication: Publication) -> Runner {
        let first = Sample::capture(&sim);
        let builder = MessageBuilder::new(sim.chain(), frame_id, first.bit_height);
        let markers = publication
            .markers
            .map(|(_, scale)| ShapeMarkers::new(sim.chain(), frame_id, scale));
        let inputs = *sim.inputs();
        let kpis = KpiWindow::new(publication.kpi_window, sim.setup().bit_radius);
        let sensors = publication
            .sensors
            .map(|s| SurfaceSensors::new(&s.channels, sim.time_step(), s.seed));
        let downhole = publication
            .downhole
            .map(|d| DownholeSub::new(&d, &sim, sim.setup().gravity, publication.seed));
        // Each applied before the step that starts at its time (rounded to
        // the step grid).
        let scripted = sim.setup().incidents.clone();
        Runner {
            sim,
            builder,
            markers,
            publication,
            inputs,
            kpis,
            sensors,
            downhole,
            scripted,
            next_scripted: 0,
        }
    }

    pub fn sim(&self) -> &Simulator {
        &self.sim
    }

    /// The inputs latched for the next step.
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }

    /// The drilling KPIs of the window so far.
    pub fn kpis(&self) -> Kpis {
        self.kpis.kpis()
    }

    pub fn into_sim(self) -> Simulator {
        self.sim
    }

    /// Latches `input` for the next step and returns its record.
    pub fn latch(&mut self, mut input: AppliedInput) -> Output {
        input.apply(&mut self.inputs);
        if let AppliedInput::Incident(m) = &mut input {
            // Stamped with the time it acts from, marked as injected.
            m.header = self.builder.header_at(self.sim.state().time);
            m.scripted = false;
            // Checked on the way in; one that no longer parses (an edited
            // bag) is recorded but does nothing.
            if let Ok(incident) = incident_of("incident", m, self.sim.chain().length()) {
                self.apply_incident(&incident);
            }
        }
        Output::Input {
            time: self.sim.state().time,
            input,
        }
    }

    /// Emits the state and /clock of now (the start, or after a reset);
    /// returns the sample the state was built from.
    pub fn publish_now(&mut self, emit: &mut impl FnMut(Output)) -> Result<Sample, RunError> {
        self.read_sensors(emit);
        let s = self.publish_state(emit)?;
        self.publish_markers(&s, emit);
        self.publish_clock(emit);
        Ok(s)
    }

    /// One step with the latched inputs, then what is due at its end;
    /// returns the sample of the state published, if it was due.
    pub fn step(&mut self, emit: &mut impl FnMut(Output)) -> Result<Option<Sample>, RunError> {
        self.scripted_incidents(emit);
        if *self.sim.inputs() != self.inputs {
            self.sim.set_inputs(self.inputs);
        }
        self.sim.step()?;
        self.read_sensors(emit);
        let k = self.sim.state().steps;
        let published = if k.is_multiple_of(self.publication.publish_every) {
            Some(self.publish_state(emit)?)
        } else {
            None
        };
        if self
            .publication
            .markers
            .is_some_and(|(every, _)| k.is_multiple_of(every))
        {
            match &published {
                Some(s) => self.publish_markers(s, emit),
                None => {
                    let s = self.finite_sample()?;
                    self.publish_markers(&s, emit);
                }
            }
        }
        if k.is_multiple_of(self.publication.clock_every) {
            self.publish_clock(emit);
        }
        Ok(published)
    }

    /// Back to the initial state and inputs.
    pub fn reset(&mut self) -> Result<(), StepError> {
        let r = self.sim.reset();
        self.inputs = *self.sim.inputs();
        self.kpis.clear();
        if let Some(s) = &mut self.sensors {
            s.reset();
        }
        if let Some(d) = &mut self.downhole {
            d.reset();
        }
        self.next_scripted = 0;
        r
    }

    /// Applies an incident to the simulator or the sensors from now on.
    fn apply_incident(&mut self, incident: &Incident) {
        let time = self.sim.state().time;
        match *incident {
            Incident::SensorFailure { sensor, failure } => {
                if let Some(s) = &mut self.sensors {
                    s.fail(sensor, Some(failure), time);
                }
            }
            Incident::SensorRepair { sensor } => {
                if let Some(s) = &mut self.sensors {
                    s.fail(sensor, None, time);
                }
            }
            _ => self.sim.inject(incident),
        }
    }

    /// Applies the scripted incidents due before the next step and
    /// announces each.
    fn scripted_incidents(&mut self, emit: &mut impl FnMut(Output)) {
        let h = self.sim.time_step();
        let steps = self.sim.state().steps;
        while let Some(s) = self.scripted.get(self.next_scripted) {
            if ((s.time / h).round() as u64) > steps {
                break;
            }
            let incident = s.incident;
            self.next_scripted += 1;
            self.apply_incident(&incident);
            let f = incident.fields();
            emit(Output::Incident(IncidentMsg {
                header: self.builder.header_at(self.sim.state().time),
                kind: f.kind.into(),
                value: f.value,
                depth: f.depth,
                direction: f.direction,
                sensor: f.sensor.into(),
                failure: f.failure.into(),
                scripted: true,
            }));
        }
    }

    /// Feeds the downhole sub and the surface sensors the state at the end
    /// of this step and emits the samples and readings due. A non-finite
    /// truth is not fed (the state check after it ends the run).
    fn read_sensors(&mut self, emit: &mut impl FnMut(Output)) {
        if let Some(d) = &mut self.downhole {
            let out = d.update(&self.sim);
            for (telemetry, s) in [(false, out.sample), (true, out.telemetry)] {
                if let Some(s) = s.filter(|s| s.acceleration.iter().all(|x| x.is_finite())) {
                    emit(Output::Downhole {
                        telemetry,
                        time: self.sim.state().time,
                        sample: self.builder.downhole(&s),
                    });
                }
            }
        }
        let Some(sensors) = &mut self.sensors else {
            return;
        };
        let truth = SurfaceTruth::capture(&self.sim);
        if !truth.values().iter().all(|x| x.is_finite()) {
            return;
        }
        let state = self.sim.state();
        let readings = sensors.update(state.steps, state.time, truth);
        for (channel, reading) in readings.iter().enumerate() {
            if let Some(reading) = reading {
                emit(Output::Sensor {
                    channel,
                    reading: self.builder.sensor(reading),
                });
            }
        }
    }

    /// The sample of now, or why there is none to publish.
    fn finite_sample(&self) -> Result<Sample, RunError> {
        let s = Sample::capture(&self.sim);
        if s.is_finite() {
            Ok(s)
        } else {
            Err(RunError::NonFinite(s.time))
        }
    }

    fn publish_state(&mut self, emit: &mut impl FnMut(Output)) -> Result<Sample, RunError> {
        let s = self.finite_sample()?;
        let bit = self.builder.bit_state(&s);
        self.kpis.push(BitSample {
            time: s.time,
            omega: bit.angular_velocity,
            wob: bit.wob,
            tob: bit.tob,
            rop: bit.rop,
            on_bottom: bit.wob > 0.0,
            lateral_x: bit.lateral_x,
            lateral_y: bit.lateral_y,
        });
        let drive = self.sim.model().top_drive.as_ref().map(|_| {
            let d = &self.sim.state().drive;
            (d.controller, d.setpoint)
        });
        let kpis = self.builder.kpis(s.time, &self.kpis.kpis(), drive);
        emit(Output::BitState(bit));
        emit(Output::Spans(self.builder.spans(&s)));
        emit(Output::Stabilizers(self.builder.stabilizers(&s)));
        if let Some(w) = self.builder.wall(&s) {
            emit(Output::Wall(w));
        }
        emit(Output::Surface(self.builder.surface(&s)));
        emit(Output::Kpis(kpis));
        Ok(s)
    }

    fn publish_markers(&self, s: &Sample, emit: &mut impl FnMut(Output)) {
        if let Some(m) = &self.markers {
            emit(Output::Markers(m.markers(s)));
        }
    }

    fn publish_clock(&self, emit: &mut impl FnMut(Output)) {
        emit(Output::Clock(Clock {
            clock: stamp(self.sim.state().time),
        }));
    }
}
