//! Offline runs: the node's stepping and publication schedule without DDS
//! or pacing. Inputs come from a schedule (such as the inputs of a recorded
//! bag, applied at the step boundaries they were applied at); outputs go to
//! a callback in the order the node publishes them, so a bag written here
//! matches one the node recorded, message for message.

use std::cell::RefCell;
use std::path::Path;

use crate::bag::{read_messages, BagError};
use crate::dynamics::Simulator;
use crate::msgs;
use crate::msgs::convert::stamp;
use crate::runner::{AppliedInput, Output, Publication, RunError, Runner};

/// Inputs to apply, each at the sim time (ns) of the step it starts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Schedule {
    items: Vec<(u64, AppliedInput)>,
}

impl Schedule {
    /// The inputs of a bag, by type (surface torque, hook load, VARD,
    /// speed setpoint, drawworks commands, and the injected incidents: the
    /// scripted ones come from the parameters again), at their log times,
    /// in file order.
    pub fn from_bag(path: &Path) -> Result<Schedule, BagError> {
        let mut items = Vec::new();
        for m in read_messages(path)? {
            let input = match m.type_name.as_str() {
                msgs::SurfaceTorque::TYPE_NAME => AppliedInput::SurfaceTorque(m.decode()?),
                msgs::HookLoad::TYPE_NAME => AppliedInput::HookLoad(m.decode()?),
                msgs::VardCommand::TYPE_NAME => AppliedInput::Vard(m.decode()?),
                msgs::SpeedSetpoint::TYPE_NAME => AppliedInput::SpeedSetpoint(m.decode()?),
                msgs::DrawworksCommand::TYPE_NAME => AppliedInput::Drawworks(m.decode()?),
                msgs::Incident::TYPE_NAME => {
                    let incident: msgs::Incident = m.decode()?;
                    if incident.scripted {
                        continue;
                    }
                    AppliedInput::Incident(incident)
                }
                _ => continue,
            };
            items.push((m.time_ns, input));
        }
        // Stable: inputs at the same instant keep their recorded order.
        items.sort_by_key(|(t, _)| *t);
        Ok(Schedule { items })
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

/// Runs `steps` steps of `sim` (returned at the end), calling `output` with
/// every output in the node's order and `each_step` after every step.
pub fn run(
    sim: Simulator,
    steps: u64,
    schedule: &Schedule,
    publication: Publication,
    frame_id: &str,
    mut output: impl FnMut(&Output) -> Result<(), BagError>,
    mut each_step: impl FnMut(&Simulator, u64) -> Result<(), BagError>,
) -> Result<Simulator, OfflineError> {
    let mut runner = Runner::new(sim, frame_id, publication);
    // The first failure of `output` ends the run after the current step.
    let failed: RefCell<Option<BagError>> = RefCell::new(None);
    let mut emit = |o: Output| {
        let mut f = failed.borrow_mut();
        if f.is_none() {
            if let Err(e) = output(&o) {
                *f = Some(e);
            }
        }
    };
    runner.publish_now(&mut emit)?;
    let mut next = 0usize;
    for _ in 0..steps {
        let now_ns = stamp(runner.sim().state().time).nanos().max(0) as u64;
        while next < schedule.items.len() && schedule.items[next].0 <= now_ns {
            let record = runner.latch(schedule.items[next].1.clone());
            emit(record);
            next += 1;
        }
        runner.step(&mut emit)?;
        if let Some(e) = failed.borrow_mut().take() {
            return Err(e.into());
        }
        each_step(runner.sim(), runner.sim().state().steps)?;
    }
    if let Some(e) = failed.borrow_mut().take() {
        return Err(e.into());
    }
    Ok(runner.into_sim())
}

/// Why an offline run stopped.
#[derive(Debug, thiserror::Error)]
pub enum OfflineError {
    /// A step failed or the state became non-finite.
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Bag(#[from] BagError),
}
