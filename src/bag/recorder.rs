//! The recorder: a thread that drains a bounded queue of outputs and inputs
//! into a bag, so writing never stalls the physics loop (a full queue drops
//! and counts instead), flushing chunks as it goes and finishing the bag
//! when told to stop. The first write failure (a full disk) is kept and
//! reported at once through a callback; what arrives after it is counted
//! as lost, not written.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use super::writer::{to_cdr, BagWriter};
use super::BagError;
use crate::msgs;
use crate::runner::{AppliedInput, Output};
use crate::topics::fully_qualified;
use crate::topics::{self as table};

/// Full topic names of the node (the [`crate::topics`] table resolved).
#[derive(Debug, Clone, PartialEq)]
pub struct Topics {
    pub bit_state: String,
    pub spans: String,
    pub stabilizers: String,
    pub surface: String,
    pub kpis: String,
    /// The surface sensors, in the order of `Sensors::NAMES`.
    pub sensors: Vec<String>,
    pub downhole: String,
    pub telemetry: String,
    pub surface_torque: String,
    pub hook_load: String,
    pub vard_command: String,
    pub speed_setpoint: String,
    pub drawworks_command: String,
    pub incidents: String,
    pub shape_markers: String,
    pub wall_contact: String,
    pub clock: String,
    pub diagnostics: String,
    /// Every topic's full name and the history depth the node offers on it
    /// (the topic table's; for the inputs, whose publishers are not known,
    /// the subscription's).
    offered: Vec<(String, usize)>,
}

impl Topics {
    /// Names under a namespace (`/drillstring` by default), after `remap`.
    pub fn new(namespace: &str, remap: impl Fn(&str) -> String) -> Topics {
        let full = |n: &str| fully_qualified(namespace, &remap(n));
        Topics {
            bit_state: full(table::BIT_STATE.name),
            spans: full(table::SPANS.name),
            stabilizers: full(table::STABILIZERS.name),
            surface: full(table::SURFACE.name),
            kpis: full(table::KPIS.name),
            sensors: table::SENSORS.iter().map(|t| full(t.name)).collect(),
            downhole: full(table::DOWNHOLE.name),
            telemetry: full(table::TELEMETRY.name),
            surface_torque: full(table::SURFACE_TORQUE.name),
            hook_load: full(table::HOOK_LOAD.name),
            vard_command: full(table::VARD_COMMAND.name),
            speed_setpoint: full(table::SPEED_SETPOINT.name),
            drawworks_command: full(table::DRAWWORKS_COMMAND.name),
            incidents: full(table::INCIDENTS.name),
            shape_markers: full(table::SHAPE_MARKERS.name),
            wall_contact: full(table::WALL_CONTACT.name),
            clock: full(table::CLOCK.name),
            diagnostics: full(table::DIAGNOSTICS.name),
            offered: table::ALL
                .iter()
                .map(|spec| (full(spec.name), spec.depth))
                .collect(),
        }
    }

    /// Each topic's full name and the history depth the node offers on it.
    pub fn offered_depths(&self) -> &[(String, usize)] {
        &self.offered
    }
}

/// One message for the bag.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordItem {
    pub topic: String,
    pub type_name: &'static str,
    pub time_ns: u64,
    pub data: Vec<u8>,
}

fn ns(t: &msgs::std_msgs::Time) -> u64 {
    t.nanos().max(0) as u64
}

fn item<T: serde::Serialize>(
    topic: &str,
    type_name: &'static str,
    time_ns: u64,
    m: &T,
) -> Result<RecordItem, BagError> {
    Ok(RecordItem {
        topic: topic.to_string(),
        type_name,
        time_ns,
        data: to_cdr(m)?,
    })
}

/// The bag record of an output (or applied input), stamped with sim time.
pub fn output_record(o: &Output, t: &Topics) -> Result<RecordItem, BagError> {
    match o {
        Output::BitState(m) => item(
            &t.bit_state,
            table::BIT_STATE.type_name,
            ns(&m.header.stamp),
            m,
        ),
        Output::Spans(m) => item(&t.spans, table::SPANS.type_name, ns(&m.header.stamp), m),
        Output::Stabilizers(m) => item(
            &t.stabilizers,
            table::STABILIZERS.type_name,
            ns(&m.header.stamp),
            m,
        ),
        Output::Wall(m) => item(
            &t.wall_contact,
            table::WALL_CONTACT.type_name,
            ns(&m.header.stamp),
            m,
        ),
        Output::Surface(m) => item(&t.surface, table::SURFACE.type_name, ns(&m.header.stamp), m),
        Output::Kpis(m) => item(&t.kpis, table::KPIS.type_name, ns(&m.header.stamp), m),
        Output::Markers(m) => item(
            &t.shape_markers,
            table::SHAPE_MARKERS.type_name,
            m.markers.first().map_or(0, |k| ns(&k.header.stamp)),
            m,
        ),
        Output::Downhole {
            telemetry,
            time,
            sample,
        } => item(
            if *telemetry {
                &t.telemetry
            } else {
                &t.downhole
            },
            table::DOWNHOLE.type_name,
            // Logged when it arrives (a telemetry sample's header keeps the
            // time it was taken).
            ns(&msgs::convert::stamp(*time)),
            sample,
        ),
        Output::Sensor { channel, reading } => item(
            t.sensors.get(*channel).map_or("", String::as_str),
            table::SENSORS[0].type_name,
            ns(&reading.header.stamp),
            reading,
        ),
        Output::Incident(m) => item(
            &t.incidents,
            table::INCIDENTS.type_name,
            ns(&m.header.stamp),
            m,
        ),
        Output::Clock(m) => item(&t.clock, table::CLOCK.type_name, ns(&m.clock), m),
        Output::Input { time, input } => {
            let time_ns = ns(&msgs::convert::stamp(*time));
            match input {
                AppliedInput::SurfaceTorque(m) => item(
                    &t.surface_torque,
                    table::SURFACE_TORQUE.type_name,
                    time_ns,
                    m,
                ),
                AppliedInput::HookLoad(m) => {
                    item(&t.hook_load, table::HOOK_LOAD.type_name, time_ns, m)
                }
                AppliedInput::Vard(m) => {
                    item(&t.vard_command, table::VARD_COMMAND.type_name, time_ns, m)
                }
                AppliedInput::SpeedSetpoint(m) => item(
                    &t.speed_setpoint,
                    table::SPEED_SETPOINT.type_name,
                    time_ns,
                    m,
                ),
                AppliedInput::Drawworks(m) => item(
                    &t.drawworks_command,
                    table::DRAWWORKS_COMMAND.type_name,
                    time_ns,
                    m,
                ),
                AppliedInput::Incident(m) => {
                    item(&t.incidents, table::INCIDENTS.type_name, time_ns, m)
                }
            }
        }
    }
}

/// Handle of a running recorder.
pub struct Recorder {
    queue: SyncSender<RecordItem>,
    stop: Arc<AtomicBool>,
    dropped: Arc<AtomicU64>,
    failure: Arc<OnceLock<BagError>>,
    thread: std::thread::JoinHandle<Result<PathBuf, BagError>>,
}

/// Queue length: about two seconds of every topic at 1 kHz, bounded.
const QUEUE: usize = 8192;

impl Recorder {
    /// Creates the bag and starts the recorder thread; `offered` gives each
    /// topic's offered history depth; `on_failure` is called once, from the
    /// recorder thread, with the first write failure.
    pub fn start(
        dir: PathBuf,
        offered: &[(String, usize)],
        on_failure: impl Fn(&BagError) + Send + 'static,
    ) -> Result<Recorder, BagError> {
        let mut bag = BagWriter::create(&dir)?;
        for (topic, depth) in offered {
            bag.set_offered_depth(topic, *depth);
        }
        let (tx, rx): (SyncSender<RecordItem>, Receiver<RecordItem>) =
            std::sync::mpsc::sync_channel(QUEUE);
        let stop = Arc::new(AtomicBool::new(false));
        let dropped = Arc::new(AtomicU64::new(0));
        let failure = Arc::new(OnceLock::new());
        let worker = Worker {
            dir,
            rx,
            stop: stop.clone(),
            dropped: dropped.clone(),
            failure: failure.clone(),
            on_failure: Box::new(on_failure),
        };
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || worker.run(bag))
            .map_err(|e| BagError::Io("recorder thread".into(), e.to_string()))?;
        Ok(Recorder {
            queue: tx,
            stop,
            dropped,
            failure,
            thread,
        })
    }

    /// A sender for other threads.
    pub fn sender(&self) -> RecordSender {
        RecordSender {
            queue: self.queue.clone(),
            dropped: self.dropped.clone(),
            failure: self.failure.clone(),
        }
    }

    /// Messages dropped because the queue was full or the bag had failed.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    /// Writes what is queued, finishes the bag, returns its directory (or
    /// the first write failure, if there was one) and how many messages
    /// were dropped in all.
    pub fn finish(self) -> (Result<PathBuf, BagError>, u64) {
        self.stop.store(true, Ordering::SeqCst);
        drop(self.queue);
        let result = self
            .thread
            .join()
            .unwrap_or_else(|_| Err(BagError::Io("recorder thread".into(), "panicked".into())));
        (result, self.dropped.load(Ordering::Relaxed))
    }
}

/// The recorder thread's side.
struct Worker {
    dir: PathBuf,
    rx: Receiver<RecordItem>,
    stop: Arc<AtomicBool>,
    dropped: Arc<AtomicU64>,
    failure: Arc<OnceLock<BagError>>,
    on_failure: Box<dyn Fn(&BagError) + Send>,
}

impl Worker {
    fn run(self, mut bag: BagWriter) -> Result<PathBuf, BagError> {
        if let Err(e) = self.write_until_stopped(&mut bag) {
            self.fail(e);
            // Nothing more is written; what comes is counted as lost until
            // the node stops. The bag is still finished as far as it goes.
            while !self.stop.load(Ordering::SeqCst) {
                match self.rx.recv_timeout(Duration::from_millis(200)) {
                    Ok(_) => {
                        self.dropped.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(RecvTimeoutError::Timeout) => {}
                    Err(RecvTimeoutError::Disconnected) => break,
                }
            }
            let lost = self.rx.try_iter().count() as u64;
            self.dropped.fetch_add(lost, Ordering::Relaxed);
            let _ = bag.finish();
        } else if let Err(e) = bag.finish() {
            self.fail(e);
        }
        match self.failure.get() {
            Some(e) => Err(e.clone()),
            None => Ok(self.dir),
        }
    }

    /// Writes what arrives (flushing when idle) until told to stop, then
    /// whatever is still queued.
    fn write_until_stopped(&self, bag: &mut BagWriter) -> Result<(), BagError> {
        loop {
            match self.rx.recv_timeout(Duration::from_millis(200)) {
                Ok(it) => bag.write_cdr(&it.topic, it.type_name, it.time_ns, &it.data)?,
                Err(RecvTimeoutError::Timeout) => {
                    if self.stop.load(Ordering::SeqCst) {
                        break;
                    }
                    // Idle: make what is buffered durable.
                    bag.flush()?;
                }
                Err(RecvTimeoutError::Disconnected) => break,
            }
        }
        while let Ok(it) = self.rx.try_recv() {
            bag.write_cdr(&it.topic, it.type_name, it.time_ns, &it.data)?;
        }
        Ok(())
    }

    fn fail(&self, e: BagError) {
        if self.failure.set(e.clone()).is_ok() {
            (self.on_failure)(&e);
        }
    }
}

/// Enqueues records without ever blocking.
#[derive(Clone)]
pub struct RecordSender {
    queue: SyncSender<RecordItem>,
    dropped: Arc<AtomicU64>,
    failure: Arc<OnceLock<BagError>>,
}

impl RecordSender {
    /// The first write failure of the bag, if it has failed.
    pub fn failure(&self) -> Option<&BagError> {
        self.failure.get()
    }

    /// Messages dropped so far (queue full, or after a failure).
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    pub fn send(&self, item: RecordItem) {
        match self.queue.try_send(item) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}
