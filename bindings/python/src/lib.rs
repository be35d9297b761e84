//! Python bindings of the simulator core (`drillsim._core`): a params file
//! with overrides (the CLI's validation and messages), inputs latched as
//! the node's topics would latch them (the node's checks), steps and runs
//! through the same runner as `drillstring_sim simulate` (so the same
//! numbers, bit for bit), samples as numpy arrays, the node's rig streams
//! (KPIs, sensors, downhole, incidents) when asked for, and the natural
//! modes.

mod streams;

use drillstring_sim::dynamics::solver::StepError;
use drillstring_sim::inputs::InputLimits;
use drillstring_sim::msgs;
use drillstring_sim::output::{Sample, WallSample};
use drillstring_sim::params::Params;
use drillstring_sim::runner::{incident_of, AppliedInput, Publication, Runner};
use drillstring_sim::Simulator as Core;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    _core,
    ParamsError,
    PyValueError,
    "A params file or override that is refused (the message names the key, the value and what is allowed)."
);
create_exception!(
    _core,
    InputError,
    PyValueError,
    "An input refused as the node refuses it on its topic (field, value, what is allowed); nothing of the call is latched."
);
create_exception!(
    _core,
    SimulationError,
    PyRuntimeError,
    "A run that cannot go on: a non-finite state or a failed step."
);

fn step_error(e: StepError) -> PyErr {
    match e {
        StepError::Params(p) => ParamsError::new_err(p.to_string()),
        e => SimulationError::new_err(e.to_string()),
    }
}

/// A simulator of one params file: the string, its rig and its inputs.
#[pyclass(module = "drillsim._core")]
struct Simulator {
    runner: Runner,
    limits: InputLimits,
    /// The rig streams gathered since `streams()` last took them, when on.
    streams: Option<streams::Streams>,
}

/// Samples gathered column by column (the CSV contract's columns).
#[derive(Default)]
struct Columns {
    rows: usize,
    time: Vec<f64>,
    body: [Vec<f64>; 5],
    hinge: [Vec<f64>; 2],
    ends: [Vec<f64>; 5],
    stabilizer: [Vec<f64>; 2],
    wall: [Vec<f64>; 4],
}

const BODY: [&str; 5] = ["x", "y", "z", "phi", "omega"];
const HINGE: [&str; 2] = ["axial_force", "torque"];
const ENDS: [&str; 5] = ["wob", "tob", "rop", "surface_torque", "hook_load"];
const STABILIZER: [&str; 2] = ["stabilizer_fx", "stabilizer_fy"];

impl Columns {
    fn push(&mut self, s: &Sample) {
        self.rows += 1;
        self.time.push(s.time);
        for b in &s.bodies {
            for (col, v) in self.body.iter_mut().zip([b.x, b.y, b.z, b.phi, b.omega]) {
                col.push(v);
            }
        }
        self.hinge[0].extend_from_slice(&s.hinge_axial_force);
        self.hinge[1].extend_from_slice(&s.hinge_torque);
        for (col, v) in
            self.ends
                .iter_mut()
                .zip([s.wob, s.tob, s.rop, s.surface_torque, s.hook_load])
        {
            col.push(v);
        }
        for st in &s.stabilizers {
            self.stabilizer[0].push(st.fx);
            self.stabilizer[1].push(st.fy);
        }
        for w in &s.wall {
            for (col, v) in self.wall.iter_mut().zip(w.values()) {
                col.push(v);
            }
        }
    }

    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        let rows = self.rows;
        let matrix = |v: Vec<f64>| -> PyResult<_> {
            let cols = v.len().checked_div(rows).unwrap_or(0);
            let a = Array2::from_shape_vec((rows, cols), v)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            Ok(a.into_pyarray(py))
        };
        d.set_item("time", PyArray1::from_vec(py, self.time))?;
        for (name, v) in BODY.iter().zip(self.body) {
            d.set_item(*name, matrix(v)?)?;
        }
        for (name, v) in HINGE.iter().zip(self.hinge) {
            d.set_item(*name, matrix(v)?)?;
        }
        for (name, v) in ENDS.iter().zip(self.ends) {
            d.set_item(*name, PyArray1::from_vec(py, v))?;
        }
        for (name, v) in STABILIZER.iter().zip(self.stabilizer) {
            d.set_item(*name, matrix(v)?)?;
        }
        for (name, v) in WallSample::QUANTITIES.iter().zip(self.wall) {
            d.set_item(format!("wall_{name}"), matrix(v)?)?;
        }
        Ok(d)
    }
}

#[pymethods]
impl Simulator {
    /// Loads `params` (a ROS 2 params YAML file) with `overrides`
    /// ("key=value", as `drillstring_sim simulate --set`), and builds the
    /// simulator in its initial state. Raises ParamsError when refused.
    /// With `streams`, it also gathers what the node publishes besides the
    /// state, on the node's schedule (drilling KPIs at node.publish_rate,
    /// each surface sensor at its rate, downhole samples and telemetry,
    /// incidents); `streams()` takes them. The physics is the same either
    /// way.
    #[new]
    #[pyo3(signature = (params, overrides = Vec::new(), streams = false))]
    fn new(params: &str, overrides: Vec<String>, streams: bool) -> PyResult<Simulator> {
        let (p, _) =
            Params::load(params, &overrides).map_err(|e| ParamsError::new_err(e.to_string()))?;
        let sim = Core::new(&p).map_err(step_error)?;
        let limits = InputLimits::new(&p).with_drive(sim.model().top_drive.as_ref());
        let publication = if streams {
            Publication {
                markers: None,
                ..Publication::of(&p)
            }
        } else {
            Publication::NEVER
        };
        let runner = Runner::new(sim, &p.node.frame_id, publication);
        Ok(Simulator {
            runner,
            limits,
            streams: streams.then(streams::Streams::default),
        })
    }

    /// The streams gathered since the last call, and empties them: a dict
    /// {topic: {column: values}} keyed by the node's topic names
    /// (`drilling_kpis`, `sensors/torque`, `sensors/speed`,
    /// `sensors/hook_load`, `sensors/block_position`, `downhole/high_rate`,
    /// `downhole/telemetry`, `incidents`; a topic that emitted nothing is
    /// absent), each with `time` (s, the message's stamp) and one column per
    /// field of its message (telemetry also `arrival_time`). Raises
    /// ValueError unless built with `streams=True`.
    fn streams<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &mut self.streams {
            Some(s) => s.drain(py),
            None => Err(PyValueError::new_err(
                "streams are off: build the simulator with Simulator(params, overrides, streams=True)",
            )),
        }
    }

    /// Injects an incident from the next step, checked as the
    /// inject_incident service checks it (kind: formation_change,
    /// stuck_bit, free_bit, lateral_impulse, friction_change,
    /// sensor_failure, sensor_repair; see docs/rig.md); raises InputError
    /// naming the field.
    #[pyo3(signature = (kind, value = 1.0, depth = 0.0, direction = 0.0, sensor = "torque".to_string(), failure = "frozen".to_string()))]
    fn inject_incident(
        &mut self,
        kind: String,
        value: f64,
        depth: f64,
        direction: f64,
        sensor: String,
        failure: String,
    ) -> PyResult<()> {
        let m = msgs::Incident {
            kind,
            value,
            depth,
            direction,
            sensor,
            failure,
            ..Default::default()
        };
        incident_of("inject_incident", &m, self.runner.sim().chain().length())
            .map_err(|e| InputError::new_err(e.to_string()))?;
        let record = self.runner.latch(AppliedInput::Incident(m));
        streams::sink(&mut self.streams)(record);
        Ok(())
    }

    /// Sim time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.runner.sim().state().time
    }

    /// Steps taken since the start (or the last reset).
    #[getter]
    fn steps(&self) -> u64 {
        self.runner.sim().state().steps
    }

    /// The fixed step h (s).
    #[getter]
    fn time_step(&self) -> f64 {
        self.runner.sim().time_step()
    }

    /// Depth of each body's centre below the top (m).
    #[getter]
    fn body_depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let depths = self.runner.sim().chain().bodies.iter();
        PyArray1::from_vec(py, depths.map(|b| b.centre_depth).collect())
    }

    /// Depth of each stabilizer below the top (m).
    #[getter]
    fn stabilizer_depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let depths = self.runner.sim().chain().stabilizers.iter();
        PyArray1::from_vec(py, depths.map(|s| s.depth).collect())
    }

    /// Latches inputs for the next step, each checked as the node checks
    /// its topic (surface_torque, hook_load, speed_setpoint with its
    /// controller and ramp, vard_command); raises InputError naming the
    /// field, and then latches nothing of the call.
    #[pyo3(signature = (*, surface_torque=None, hook_load=None, speed_setpoint=None, controller=None, acceleration=None, vard_enabled=None, vard_amplitude=0.0, vard_frequency=0.0, drawworks_mode=None, block_velocity=None, wob_setpoint=None, rop_limit=None))]
    #[allow(clippy::too_many_arguments)]
    fn set_inputs(
        &mut self,
        surface_torque: Option<f64>,
        hook_load: Option<f64>,
        speed_setpoint: Option<f64>,
        controller: Option<String>,
        acceleration: Option<f64>,
        vard_enabled: Option<bool>,
        vard_amplitude: f64,
        vard_frequency: f64,
        drawworks_mode: Option<String>,
        block_velocity: Option<f64>,
        wob_setpoint: Option<f64>,
        rop_limit: Option<f64>,
    ) -> PyResult<()> {
        let refuse = |e: drillstring_sim::inputs::InputError| InputError::new_err(e.to_string());
        let mut latch = Vec::new();
        if let Some(torque) = surface_torque {
            self.limits
                .surface_torque("surface_torque.torque", torque)
                .map_err(refuse)?;
            latch.push(AppliedInput::SurfaceTorque(msgs::SurfaceTorque {
                torque,
                ..Default::default()
            }));
        }
        if let Some(load) = hook_load {
            self.limits
                .hook_load("hook_load.load", load)
                .map_err(refuse)?;
            latch.push(AppliedInput::HookLoad(msgs::HookLoad {
                load,
                ..Default::default()
            }));
        }
        match speed_setpoint {
            Some(speed) => {
                let controller = controller.unwrap_or_default();
                let acceleration = acceleration.unwrap_or(0.0);
                self.limits
                    .speed_setpoint("speed_setpoint", speed, acceleration, &controller)
                    .map_err(refuse)?;
                latch.push(AppliedInput::SpeedSetpoint(msgs::SpeedSetpoint {
                    speed,
                    controller,
                    acceleration,
                    ..Default::default()
                }));
            }
            None if controller.is_some() || acceleration.is_some() => {
                return Err(InputError::new_err(
                    "controller and acceleration come with a speed_setpoint (as on the speed_setpoint topic)",
                ));
            }
            None => {}
        }
        if let Some(enabled) = vard_enabled {
            let cmd = drillstring_sim::inputs::VardCommand {
                enabled,
                amplitude: vard_amplitude,
                frequency: vard_frequency,
            };
            self.limits.vard("vard_command", cmd).map_err(refuse)?;
            latch.push(AppliedInput::Vard(msgs::VardCommand {
                enabled,
                amplitude: vard_amplitude,
                frequency: vard_frequency,
                ..Default::default()
            }));
        }
        if drawworks_mode.is_some()
            || block_velocity.is_some()
            || wob_setpoint.is_some()
            || rop_limit.is_some()
        {
            // What the call leaves out keeps its latched value (the topic
            // carries all four; an empty mode keeps the current one).
            let now = self.runner.inputs().hoist;
            let mode = drawworks_mode.unwrap_or_default();
            let velocity = block_velocity.unwrap_or(now.velocity);
            let wob = wob_setpoint.unwrap_or(now.wob);
            let rop = rop_limit.unwrap_or(now.rop);
            self.limits
                .drawworks("drawworks_command", &mode, velocity, wob, rop)
                .map_err(refuse)?;
            latch.push(AppliedInput::Drawworks(msgs::DrawworksCommand {
                mode,
                block_velocity: velocity,
                wob,
                rop,
                ..Default::default()
            }));
        }
        for input in latch {
            self.runner.latch(input);
        }
        Ok(())
    }

    /// Takes `steps` steps.
    #[pyo3(signature = (steps = 1))]
    fn step(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let (runner, streams) = (&mut self.runner, &mut self.streams);
        py.allow_threads(|| {
            let mut emit = streams::sink(streams);
            for _ in 0..steps {
                runner.step(&mut emit)?;
            }
            Ok::<_, drillstring_sim::runner::RunError>(())
        })
        .map_err(|e| SimulationError::new_err(e.to_string()))
    }

    /// Runs for `duration` s of sim time (rounded to whole steps) and
    /// returns the samples taken every `every` steps (counted from the
    /// start, as `simulate --rate` does) as a dict of numpy arrays: `time`
    /// (n,); `x`, `y`, `z` (m; z from the initial position), `phi` (rad),
    /// `omega` (rad/s) (n, bodies); `axial_force` (N, compression +) and
    /// `torque` (N m) (n, hinges); `wob`, `tob`, `rop`, `surface_torque`,
    /// `hook_load` (n,); `stabilizer_fx`, `stabilizer_fy` (N)
    /// (n, stabilizers).
    #[pyo3(signature = (duration, every = 1))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        duration: f64,
        every: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "duration = {duration:?}: a finite, non-negative number of seconds"
            )));
        }
        if every == 0 {
            return Err(PyValueError::new_err("every = 0: at least 1 step"));
        }
        let total = (duration / self.runner.sim().time_step()).round() as u64;
        let (runner, streams) = (&mut self.runner, &mut self.streams);
        let columns = py
            .allow_threads(|| {
                let mut c = Columns::default();
                let mut emit = streams::sink(streams);
                for _ in 0..total {
                    runner.step(&mut emit)?;
                    if runner.sim().state().steps % every == 0 {
                        c.push(&Sample::capture(runner.sim()));
                    }
                }
                Ok::<_, drillstring_sim::runner::RunError>(c)
            })
            .map_err(|e| SimulationError::new_err(e.to_string()))?;
        columns.into_dict(py)
    }

    /// The current sample, as `run` returns them (one row).
    fn sample<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut c = Columns::default();
        c.push(&Sample::capture(self.runner.sim()));
        c.into_dict(py)
    }

    /// Back to the initial state and inputs.
    fn reset(&mut self) -> PyResult<()> {
        self.runner.reset().map_err(step_error)
    }
}

/// The natural modes of the non-spinning string of `params` with
/// `overrides`, lowest first (at most `count`): a list of dicts with
/// `frequency_hz`, `omega`, `direction` ("axial", "torsional", "lateral"),
/// `damping_ratio` (or None), `rigid`, and `shape` ((bodies, 6) array:
/// x, y, z, rx, ry, rz).
#[pyfunction]
#[pyo3(signature = (params, overrides = Vec::new(), count = None))]
fn modes<'py>(
    py: Python<'py>,
    params: &str,
    overrides: Vec<String>,
    count: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let (p, _) =
        Params::load(params, &overrides).map_err(|e| ParamsError::new_err(e.to_string()))?;
    let modes = py
        .allow_threads(|| drillstring_sim::modal::natural_modes(&p))
        .map_err(|e| SimulationError::new_err(e.to_string()))?;
    let n = count.unwrap_or(modes.len());
    modes
        .into_iter()
        .take(n)
        .map(|m| {
            let d = PyDict::new(py);
            d.set_item("frequency_hz", m.frequency_hz)?;
            d.set_item("omega", m.omega)?;
            d.set_item("direction", m.direction.to_string())?;
            d.set_item("damping_ratio", m.damping_ratio)?;
            d.set_item("rigid", m.rigid)?;
            let rows = m.shape.len();
            let flat: Vec<f64> = m.shape.iter().flatten().copied().collect();
            let shape = Array2::from_shape_vec((rows, 6), flat)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            d.set_item("shape", shape.into_pyarray(py))?;
            Ok(d)
        })
        .collect()
}

/// A parameter sweep, as `drillstring_sim sweep` sets it up and writes it:
/// the grid, the CSV header, and one point's row at a time, so that any
/// engine (the CLI's rayon pool, Ray tasks) can spread the points.
#[pyclass(module = "drillsim._core", name = "Sweep")]
struct PySweep {
    sweep: drillstring_sim::sweep::Sweep,
}

#[pymethods]
impl PySweep {
    /// The sweep of `params` with `overrides` over `grid`
    /// ("KEY=START:STOP:COUNT" each) for `duration` s, writing `metrics`
    /// (empty: all); refused as the CLI refuses it (ParamsError).
    #[new]
    #[pyo3(signature = (params, grid, duration, metrics = Vec::new(), overrides = Vec::new()))]
    fn new(
        params: &str,
        grid: Vec<String>,
        duration: f64,
        metrics: Vec<String>,
        overrides: Vec<String>,
    ) -> PyResult<PySweep> {
        drillstring_sim::sweep::Sweep::new(params, &overrides, &grid, duration, &metrics)
            .map(|sweep| PySweep { sweep })
            .map_err(|e| ParamsError::new_err(e.to_string()))
    }

    /// Every point of the grid (the first axis varying slowest).
    fn points(&self) -> Vec<Vec<f64>> {
        drillstring_sim::sweep::points(&self.sweep.axes)
    }

    /// The CSV header.
    fn header(&self) -> String {
        self.sweep.header()
    }

    /// Runs point `index` and returns its CSV row (a failed point is a row
    /// that says so, with the reason).
    fn row(&self, py: Python<'_>, index: usize) -> PyResult<String> {
        let sweep = &self.sweep;
        py.allow_threads(|| sweep.point_row(index))
            .ok_or_else(|| PyValueError::new_err(format!("index = {index}: past the grid's end")))
    }

    /// Rewrites `output` in point order, as the CLI does at a sweep's end.
    fn write_sorted(&self, output: &str) -> PyResult<()> {
        self.sweep
            .write_sorted(std::path::Path::new(output))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// Writes the sweep's CSV table `csv` (a path) as Parquet to `path`, as
    /// `drillstring_sim sweep --output FILE.parquet` does.
    fn write_parquet(&self, csv: &str, path: &str) -> PyResult<()> {
        let text = std::fs::read_to_string(csv)
            .map_err(|e| PyRuntimeError::new_err(format!("{csv}: {e}")))?;
        drillstring_sim::sweep_parquet::write(&self.sweep, &text, std::path::Path::new(path))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The rows already in `output` that are points of this grid, by index
    /// (resuming a sweep cut short); a file of another sweep is an error.
    fn done(&self, output: &str) -> PyResult<std::collections::BTreeMap<usize, String>> {
        self.sweep
            .done(std::path::Path::new(output))
            .map_err(|e| ParamsError::new_err(e.to_string()))
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Simulator>()?;
    m.add_class::<PySweep>()?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add("ParamsError", m.py().get_type::<ParamsError>())?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    Ok(())
}
