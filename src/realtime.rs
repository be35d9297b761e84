//! The fixed-clock physics loop that the ROS node runs on its own thread:
//! latches commands at step boundaries, paces sim time to the wall clock by
//! a real-time factor (or runs free), pauses, steps on request, resets, and
//! hands the outputs due at each sim-time instant to a bounded queue that it
//! never waits on. No DDS in here.

use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, SyncSender, TryRecvError, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::dynamics::Simulator;
use crate::output::Sample;
use crate::params::DriveController;
use crate::rig::Kpis;
use crate::runner::{AppliedInput, Output, Publication, RunError, Runner};

/// The wall clock the loop paces sim time against: the system's monotonic
/// clock in the node, a clock a test moves by hand. (The loop's work
/// slices, [`SLICE`], are a responsiveness budget and always use the
/// system clock.)
pub trait Clock: Send {
    fn now(&self) -> Instant;
}

/// The system's monotonic clock.
#[derive(Debug, Clone, Copy, Default)]
pub struct SystemClock;

impl Clock for SystemClock {
    fn now(&self) -> Instant {
        Instant::now()
    }
}

/// A clock that stands still until it is advanced (tests of pacing that do
/// not depend on how fast the machine is).
#[derive(Debug, Clone)]
pub struct ManualClock(Arc<Mutex<Instant>>);

impl Default for ManualClock {
    fn default() -> Self {
        ManualClock(Arc::new(Mutex::new(Instant::now())))
    }
}

impl ManualClock {
    /// Moves this clock and every clone of it forward by `d`.
    pub fn advance(&self, d: Duration) {
        if let Ok(mut t) = self.0.lock() {
            *t += d;
        }
    }
}

impl Clock for ManualClock {
    fn now(&self) -> Instant {
        match self.0.lock() {
            Ok(t) => *t,
            Err(poisoned) => *poisoned.into_inner(),
        }
    }
}

/// A request to the physics loop. Replies go back on the given channel.
#[derive(Debug)]
pub enum Command {
    /// A validated input, applied from the next step.
    Input(AppliedInput),
    /// The same, answered with the sim time it acts from.
    Acknowledged(AppliedInput, Sender<Result<f64, String>>),
    Reset(Sender<Result<f64, String>>),
    Pause(bool, Sender<Result<f64, String>>),
    Step(u32, Sender<Result<f64, String>>),
    RealTimeFactor(f64),
    Shutdown,
}

/// What the loop is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    Running,
    Paused,
    /// The state became non-finite; nothing is published until a reset.
    Error(String),
}

/// Live figures of the loop, for diagnostics and the status line.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopStatus {
    pub state: RunState,
    pub sim_time: f64,
    pub steps: u64,
    pub real_time_factor_target: f64,
    /// Sim seconds per wall second over the last second of running.
    pub real_time_factor: f64,
    /// Mean wall time of a step over the last second (us).
    pub step_time_us: f64,
    pub newton_iterations_per_step: f64,
    pub unconverged_steps: u64,
    pub substepped_steps: u64,
    /// Outputs dropped because the publishing side was behind.
    pub dropped_outputs: u64,
    pub last: Option<Sample>,
    /// The drilling KPIs of the window and the top drive's controller.
    pub kpis: Kpis,
    pub drive_controller: Option<DriveController>,
    /// Whether the top drive has tripped on a stall.
    pub drive_tripped: bool,
    /// The drawworks' state, with one.
    pub hoist: Option<crate::rig::HoistState>,
}

/// Rates and pacing of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    pub publication: Publication,
    pub real_time_factor: f64,
    pub start_paused: bool,
}

impl LoopConfig {
    pub fn new(publication: Publication, rtf: f64, paused: bool) -> LoopConfig {
        LoopConfig {
            publication,
            real_time_factor: rtf,
            start_paused: paused,
        }
    }
}

/// Where the loop's outputs go: a bounded queue it never waits on, except
/// while stepping on request.
struct Sink {
    out: SyncSender<Output>,
    dropped: u64,
    /// While stepping on request (paused, no pacing) outputs are handed over
    /// waiting for room, so that none is dropped.
    lossless: bool,
}

impl Sink {
    fn send(&mut self, o: Output) {
        if self.lossless {
            let _ = self.out.send(o);
            return;
        }
        match self.out.try_send(o) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) => self.dropped += 1,
            Err(TrySendError::Disconnected(_)) => {}
        }
    }
}

/// The loop's state.
pub struct PhysicsLoop {
    runner: Runner,
    config: LoopConfig,
    sink: Sink,
    status: Arc<Mutex<LoopStatus>>,
    state: RunState,
    clock: Box<dyn Clock>,
    anchor: (Instant, f64),
    window: (Instant, f64, u64),
    /// The step request being worked off, slice by slice.
    stepping: Option<StepJob>,
}

/// The longest the loop works or waits before it looks at commands again.
pub const SLICE: Duration = Duration::from_millis(20);

/// The most steps one step request may ask for (10^4 s of sim time at the
/// default 1 ms step; a minute of wall time at full speed).
pub const MAX_STEPS_PER_REQUEST: u64 = 10_000_000;

/// A step request in progress.
#[derive(Debug)]
struct StepJob {
    requested: u32,
    remaining: u32,
    reply: Sender<Result<f64, String>>,
}

impl PhysicsLoop {
    /// The loop, paced against the system clock.
    pub fn new(
        sim: Simulator,
        frame_id: &str,
        config: LoopConfig,
        out: SyncSender<Output>,
        status: Arc<Mutex<LoopStatus>>,
    ) -> PhysicsLoop {
        Self::with_clock(sim, frame_id, config, out, status, Box::new(SystemClock))
    }

    /// The loop, paced against `clock`.
    pub fn with_clock(
        sim: Simulator,
        frame_id: &str,
        config: LoopConfig,
        out: SyncSender<Output>,
        status: Arc<Mutex<LoopStatus>>,
        clock: Box<dyn Clock>,
    ) -> PhysicsLoop {
        let state = if config.start_paused {
            RunState::Paused
        } else {
            RunState::Running
        };
        let now = clock.now();
        PhysicsLoop {
            runner: Runner::new(sim, frame_id, config.publication),
            config,
            sink: Sink {
                out,
                dropped: 0,
                lossless: false,
            },
            status,
            state,
            clock,
            anchor: (now, 0.0),
            window: (now, 0.0, 0),
            stepping: None,
        }
    }

    /// Runs until a `Shutdown` command or until the command channel closes.
    /// The loop never blocks for long: pacing waits and stepping on request
    /// run in slices of at most [`SLICE`], with commands handled between
    /// them, so services, rate changes and shutdown act at once.
    pub fn run(mut self, commands: Receiver<Command>) {
        self.publish_now();
        self.update_status(true);
        loop {
            // Commands first: inputs latch at this step boundary.
            loop {
                match commands.try_recv() {
                    Ok(c) => {
                        if !self.handle(c) {
                            return;
                        }
                    }
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => return,
                }
            }
            if self.stepping.is_some() {
                self.step_slice();
                self.update_status(false);
                continue;
            }
            let wait = match self.state {
                RunState::Running => self.time_until_due(),
                _ => Some(SLICE),
            };
            if let Some(wait) = wait {
                self.update_status(false);
                match commands.recv_timeout(wait.min(SLICE)) {
                    Ok(c) => {
                        if !self.handle(c) {
                            return;
                        }
                    }
                    Err(RecvTimeoutError::Timeout) => {}
                    Err(RecvTimeoutError::Disconnected) => return,
                }
                continue;
            }
            self.step_once();
            self.update_status(false);
        }
    }

    /// Runs steps of the pending step request for at most [`SLICE`] of wall
    /// time; answers the request when it is done or the state failed.
    fn step_slice(&mut self) {
        let Some(mut remaining) = self.stepping.as_ref().map(|j| j.remaining) else {
            return;
        };
        let start = Instant::now();
        while remaining > 0 && start.elapsed() < SLICE {
            self.step_once();
            remaining -= 1;
            if let RunState::Error(_) = self.state {
                break;
            }
        }
        if let Some(job) = self.stepping.as_mut() {
            job.remaining = remaining;
        }
        let failed = matches!(self.state, RunState::Error(_));
        if remaining == 0 || failed {
            self.finish_stepping(None);
        }
    }

    /// Ends the pending step request (if any): answers it with the time
    /// reached, the state's error, or `interrupted`.
    fn finish_stepping(&mut self, interrupted: Option<&str>) {
        let Some(job) = self.stepping.take() else {
            return;
        };
        self.sink.lossless = false;
        let r = match (&self.state, interrupted) {
            (RunState::Error(e), _) => Err(e.clone()),
            (_, Some(why)) => Err(format!(
                "interrupted by {why} after {} of {} steps (t = {} s)",
                job.requested - job.remaining,
                job.requested,
                self.runner.sim().state().time
            )),
            _ => Ok(self.runner.sim().state().time),
        };
        self.update_status(true);
        let _ = job.reply.send(r);
    }

    fn handle(&mut self, c: Command) -> bool {
        match c {
            Command::Input(input) => {
                let record = self.runner.latch(input);
                self.sink.send(record);
            }
            Command::Acknowledged(input, reply) => {
                let record = self.runner.latch(input);
                self.sink.send(record);
                let _ = reply.send(Ok(self.runner.sim().state().time));
            }
            Command::RealTimeFactor(r) => {
                self.config.real_time_factor = r;
                self.reanchor();
            }
            Command::Reset(reply) => {
                self.finish_stepping(Some("a reset"));
                let r = self.runner.reset().map_err(|e| e.to_string());
                if r.is_ok() {
                    self.state = if self.config.start_paused || self.state == RunState::Paused {
                        RunState::Paused
                    } else {
                        RunState::Running
                    };
                    self.reanchor();
                    self.publish_now();
                }
                self.update_status(true);
                let _ = reply.send(r.map(|_| self.runner.sim().state().time));
            }
            Command::Pause(pause, reply) => {
                let r = match (&self.state, pause) {
                    (RunState::Error(e), _) => {
                        Err(format!("the simulation is in error ({e}); reset it"))
                    }
                    (_, true) => {
                        self.state = RunState::Paused;
                        Ok(self.runner.sim().state().time)
                    }
                    (_, false) => {
                        self.finish_stepping(Some("resuming"));
                        self.state = RunState::Running;
                        self.reanchor();
                        Ok(self.runner.sim().state().time)
                    }
                };
                self.update_status(true);
                let _ = reply.send(r);
            }
            Command::Step(k, reply) => {
                let refused = if self.state != RunState::Paused {
                    Some("step works only while paused: pause first".to_string())
                } else if self.stepping.is_some() {
                    Some("a step request is still running: wait for its answer".to_string())
                } else if u64::from(k) > MAX_STEPS_PER_REQUEST {
                    Some(format!(
                        "steps = {k}: allowed is at most {MAX_STEPS_PER_REQUEST} steps per request (ask again to go on)"
                    ))
                } else {
                    None
                };
                match refused {
                    Some(e) => {
                        let _ = reply.send(Err(e));
                    }
                    None => {
                        self.sink.lossless = true;
                        self.stepping = Some(StepJob {
                            requested: k,
                            remaining: k,
                            reply,
                        });
                        self.step_slice();
                    }
                }
            }
            Command::Shutdown => return false,
        }
        true
    }

    fn step_once(&mut self) {
        let sink = &mut self.sink;
        match self.runner.step(&mut |o| sink.send(o)) {
            Ok(Some(sample)) => self.record_last(sample),
            Ok(None) => {}
            Err(e) => self.fail(e),
        }
    }

    /// The state and /clock of now (the start, or after a reset).
    fn publish_now(&mut self) {
        let sink = &mut self.sink;
        match self.runner.publish_now(&mut |o| sink.send(o)) {
            Ok(sample) => self.record_last(sample),
            Err(e) => self.fail(e),
        }
    }

    fn record_last(&mut self, sample: Sample) {
        if let Ok(mut st) = self.status.lock() {
            st.last = Some(sample);
        }
    }

    fn fail(&mut self, e: RunError) {
        self.state = RunState::Error(match e {
            RunError::NonFinite(_) => format!("{e}; publishing stopped until reset"),
            RunError::Step(_) => e.to_string(),
        });
    }

    fn reanchor(&mut self) {
        let sim = self.runner.sim();
        let now = self.clock.now();
        self.anchor = (now, sim.state().time);
        self.window = (now, sim.state().time, sim.stats().steps);
    }

    /// How long to wait before the next step is due at the real-time
    /// factor, or `None` if it is due now. Falling more than a quarter
    /// second behind re-anchors instead of bursting.
    fn time_until_due(&mut self) -> Option<Duration> {
        let rtf = self.config.real_time_factor;
        if rtf <= 0.0 {
            return None;
        }
        let sim_elapsed = (self.runner.sim().state().time - self.anchor.1).max(0.0);
        let now = self.clock.now();
        // A tiny factor makes the due time overflow a Duration: then the
        // step is simply not due within any wait.
        let Ok(offset) = Duration::try_from_secs_f64(sim_elapsed / rtf) else {
            return Some(SLICE);
        };
        let Some(target) = self.anchor.0.checked_add(offset) else {
            return Some(SLICE);
        };
        if target > now {
            Some(target - now)
        } else {
            if now - target > Duration::from_millis(250) {
                self.reanchor();
            }
            None
        }
    }

    fn update_status(&mut self, force: bool) {
        let now = self.clock.now();
        let elapsed = now - self.window.0;
        if !force && elapsed < Duration::from_millis(500) {
            return;
        }
        let sim = self.runner.sim();
        let st = sim.state();
        let stats = sim.stats();
        let wall = elapsed.as_secs_f64().max(1e-9);
        let steps = stats.steps.saturating_sub(self.window.2);
        let (rtf, step_us) = if steps > 0 && self.state == RunState::Running {
            ((st.time - self.window.1) / wall, wall * 1e6 / steps as f64)
        } else {
            (0.0, 0.0)
        };
        if let Ok(mut s) = self.status.lock() {
            s.state = self.state.clone();
            s.sim_time = st.time;
            s.steps = st.steps;
            s.real_time_factor_target = self.config.real_time_factor;
            if steps > 0 || self.state != RunState::Running {
                s.real_time_factor = rtf;
                s.step_time_us = step_us;
            }
            s.newton_iterations_per_step = stats.iterations as f64 / stats.steps.max(1) as f64;
            s.unconverged_steps = stats.unconverged_steps;
            s.substepped_steps = stats.substepped_steps;
            s.dropped_outputs = self.sink.dropped;
            s.kpis = self.runner.kpis();
            s.drive_controller = sim.model().top_drive.as_ref().map(|_| st.drive.controller);
            s.hoist = sim.model().drawworks.as_ref().map(|_| st.hoist);
            s.drive_tripped = st.drive.tripped.is_some();
        }
        self.window = (now, st.time, stats.steps);
    }
}

impl LoopStatus {
    pub fn new(rtf: f64) -> LoopStatus {
        LoopStatus {
            state: RunState::Running,
            sim_time: 0.0,
            steps: 0,
            real_time_factor_target: rtf,
            real_time_factor: 0.0,
            step_time_us: 0.0,
            newton_iterations_per_step: 0.0,
            unconverged_steps: 0,
            substepped_steps: 0,
            dropped_outputs: 0,
            last: None,
            kpis: Kpis::default(),
            drive_controller: None,
            drive_tripped: false,
            hoist: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use std::sync::mpsc;

    /// If the state ever becomes non-finite, the loop reports the error,
    /// publishes no state until reset, and a reset recovers.
    #[test]
    fn a_non_finite_state_stops_state_publication_until_reset() {
        let p = Params::default();
        let mut sim = Simulator::new(&p).unwrap();
        let mut broken = sim.state().clone();
        broken.bodies.velocity.x[3] = f64::NAN;
        sim.set_state(broken).unwrap();
        let status = Arc::new(Mutex::new(LoopStatus::new(0.0)));
        let (out_tx, out_rx) = mpsc::sync_channel(10_000);
        let (cmd_tx, cmd_rx) = mpsc::channel();
        let config = LoopConfig::new(
            Publication::from_rates(p.simulation.time_step, 100.0, 100.0, 20.0),
            0.0,
            false,
        );
        let lp = PhysicsLoop::new(sim, "hole", config, out_tx, status.clone());
        let thread = std::thread::spawn(move || lp.run(cmd_rx));
        // Bounded wait for the loop to notice.
        let deadline = Instant::now() + Duration::from_secs(10);
        while !matches!(status.lock().unwrap().state, RunState::Error(_)) {
            assert!(Instant::now() < deadline, "no error reported");
            std::thread::sleep(Duration::from_millis(5));
        }
        // Whatever was published before the error is drained; then nothing.
        while out_rx.try_recv().is_ok() {}
        std::thread::sleep(Duration::from_millis(100));
        let leaked: Vec<Output> = out_rx
            .try_iter()
            .filter(|o| !matches!(o, Output::Clock(_)))
            .collect();
        assert!(leaked.is_empty(), "state published in error: {leaked:?}");
        let (rtx, rrx) = mpsc::channel();
        cmd_tx.send(Command::Reset(rtx)).unwrap();
        assert_eq!(rrx.recv_timeout(Duration::from_secs(10)).unwrap(), Ok(0.0));
        // After the reset: running, and finite states again.
        let mut states = 0;
        let deadline = Instant::now() + Duration::from_secs(10);
        while states < 5 {
            assert!(Instant::now() < deadline, "no states after reset");
            if let Ok(Output::BitState(b)) = out_rx.recv_timeout(Duration::from_secs(1)) {
                assert!(b.angular_velocity.is_finite() && b.axial_position.is_finite());
                states += 1;
            }
        }
        assert_eq!(status.lock().unwrap().state, RunState::Running);
        cmd_tx.send(Command::Shutdown).unwrap();
        thread.join().unwrap();
    }

    /// Sim time follows the injected clock at the real-time factor: after
    /// the clock moves by d, the loop steps until sim time is rtf * d
    /// further on and stops there, however fast the machine (a step is
    /// due as soon as its start is; d is chosen off the step grid so
    /// rounding cannot move the count); a jump
    /// of more than a quarter second re-anchors instead of bursting; a new
    /// factor applies from the next step. Steps are counted on /clock,
    /// published every step.
    #[test]
    fn sim_time_follows_the_injected_clock_at_the_real_time_factor() {
        let p = Params::default();
        let h = p.simulation.time_step;
        let sim = Simulator::new(&p).unwrap();
        let status = Arc::new(Mutex::new(LoopStatus::new(2.0)));
        let (out_tx, out_rx) = mpsc::sync_channel(1_000_000);
        let (cmd_tx, cmd_rx) = mpsc::channel();
        let config = LoopConfig::new(Publication::from_rates(h, 10.0, 1.0 / h, 20.0), 2.0, false);
        let clock = ManualClock::default();
        let lp = PhysicsLoop::with_clock(
            sim,
            "hole",
            config,
            out_tx,
            status.clone(),
            Box::new(clock.clone()),
        );
        let thread = std::thread::spawn(move || lp.run(cmd_rx));
        let mut steps = 0u64;
        // Bounded wait until `want` steps are seen on /clock, then three of
        // the loop's slices more to see that it stops there.
        let mut settle_at = |want: u64| {
            let deadline = Instant::now() + Duration::from_secs(20);
            while steps < want {
                let left = deadline.saturating_duration_since(Instant::now());
                assert!(!left.is_zero(), "stuck at {steps} of {want} steps");
                if let Ok(Output::Clock(c)) = out_rx.recv_timeout(left) {
                    let t = c.clock.sec as f64 + c.clock.nanosec as f64 * 1e-9;
                    steps = (t / h).round() as u64;
                }
            }
            std::thread::sleep(3 * SLICE);
            for o in out_rx.try_iter() {
                assert!(!matches!(o, Output::Clock(_)), "stepped beyond {want}");
            }
            steps
        };
        let mut reached = settle_at(1);
        for _ in 0..3 {
            clock.advance(Duration::from_nanos(100_002_500));
            // 0.1000025 s more of clock at factor 2: 200 steps more (the
            // clock stays 5 us of sim time past a step's start, never on it).
            reached = settle_at(reached + 200);
        }
        assert_eq!(reached, 601);
        // A jump of 10 s re-anchors: one step, not 20 000.
        clock.advance(Duration::from_secs(10));
        reached = settle_at(reached + 1);
        // A new factor re-anchors (one step due at once) and applies: 0.1 s
        // at factor 0.5 is 50 steps.
        cmd_tx.send(Command::RealTimeFactor(0.5)).unwrap();
        reached = settle_at(reached + 1);
        clock.advance(Duration::from_nanos(100_002_500));
        reached = settle_at(reached + 50);
        assert_eq!(reached, 653);
        cmd_tx.send(Command::Shutdown).unwrap();
        thread.join().unwrap();
    }
}
