//! The recorder: a thread that drains a bounded queue of outputs and inputs
//! into a bag, so writing never stalls the physics loop (a full queue drops
//! and counts instead), flushing chunks as it goes and finishing the bag
//! when told to stop.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::Arc;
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
    pub surface_torque: String,
    pub hook_load: String,
    pub vard_command: String,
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
            surface_torque: full(table::SURFACE_TORQUE.name),
            hook_load: full(table::HOOK_LOAD.name),
            vard_command: full(table::VARD_COMMAND.name),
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
        Output::Surface(m) => item(&t.surface, table::SURFACE.type_name, ns(&m.header.stamp), m),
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
            }
        }
    }
}

/// Handle of a running recorder.
pub struct Recorder {
    queue: SyncSender<RecordItem>,
    stop: Arc<AtomicBool>,
    dropped: Arc<AtomicU64>,
    thread: std::thread::JoinHandle<Result<PathBuf, BagError>>,
}

/// Queue length: about two seconds of every topic at 1 kHz, bounded.
const QUEUE: usize = 8192;

impl Recorder {
    /// Creates the bag and starts the recorder thread; `offered` gives each
    /// topic's offered history depth.
    pub fn start(dir: PathBuf, offered: &[(String, usize)]) -> Result<Recorder, BagError> {
        let mut bag = BagWriter::create(&dir)?;
        for (topic, depth) in offered {
            bag.set_offered_depth(topic, *depth);
        }
        let (tx, rx): (SyncSender<RecordItem>, Receiver<RecordItem>) =
            std::sync::mpsc::sync_channel(QUEUE);
        let stop = Arc::new(AtomicBool::new(false));
        let stop_t = stop.clone();
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                loop {
                    match rx.recv_timeout(Duration::from_millis(200)) {
                        Ok(it) => bag.write_cdr(&it.topic, it.type_name, it.time_ns, &it.data)?,
                        Err(RecvTimeoutError::Timeout) => {
                            if stop_t.load(Ordering::SeqCst) {
                                break;
                            }
                            // Idle: make what is buffered durable.
                            bag.flush()?;
                        }
                        Err(RecvTimeoutError::Disconnected) => break,
                    }
                }
                // Whatever is still queued goes in before the bag closes.
                while let Ok(it) = rx.try_recv() {
                    bag.write_cdr(&it.topic, it.type_name, it.time_ns, &it.data)?;
                }
                bag.finish()
            })
            .map_err(|e| BagError::Io("recorder thread".into(), e.to_string()))?;
        Ok(Recorder {
            queue: tx,
            stop,
            dropped: Arc::new(AtomicU64::new(0)),
            thread,
        })
    }

    /// A sender for other threads.
    pub fn sender(&self) -> RecordSender {
        RecordSender {
            queue: self.queue.clone(),
            dropped: self.dropped.clone(),
        }
    }

    /// Messages dropped because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    /// Writes what is queued, finishes the bag, returns its directory.
    pub fn finish(self) -> Result<PathBuf, BagError> {
        self.stop.store(true, Ordering::SeqCst);
        drop(self.queue);
        self.thread
            .join()
            .map_err(|_| BagError::Io("recorder thread".into(), "panicked".into()))?
    }
}

/// Enqueues records without ever blocking.
#[derive(Clone)]
pub struct RecordSender {
    queue: SyncSender<RecordItem>,
    dropped: Arc<AtomicU64>,
}

impl RecordSender {
    pub fn send(&self, item: RecordItem) {
        match self.queue.try_send(item) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}
