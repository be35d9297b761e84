//! Offline runs: the node's stepping and publication schedule without DDS
//! or pacing. Inputs come from a schedule (such as the inputs of a recorded
//! bag, applied at the step boundaries they were applied at); outputs go to
//! a callback in the order the node publishes them, so a bag written here
//! matches one the node recorded, message for message.

use std::path::Path;

use crate::bag::{read_messages, BagError};
use crate::dynamics::{Simulator, StepError};
use crate::msgs;
use crate::msgs::convert::{stamp, MessageBuilder};
use crate::msgs::rosgraph_msgs::Clock;
use crate::output::Sample;
use crate::realtime::{state_outputs, AppliedInput, Output};

/// Inputs to apply, each at the sim time (ns) of the step it starts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Schedule {
    items: Vec<(u64, AppliedInput)>,
}

impl Schedule {
    /// The surface torque, hook load and VARD messages of a bag, by type,
    /// at their log times, in file order.
    pub fn from_bag(path: &Path) -> Result<Schedule, BagError> {
        let mut items = Vec::new();
        for m in read_messages(path)? {
            let input = match m.type_name.as_str() {
                msgs::SurfaceTorque::TYPE_NAME => AppliedInput::SurfaceTorque(m.decode()?),
                msgs::HookLoad::TYPE_NAME => AppliedInput::HookLoad(m.decode()?),
                msgs::VardCommand::TYPE_NAME => AppliedInput::Vard(m.decode()?),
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

/// Publication schedule, as the node's: state every `publish_every` steps,
/// /clock every `clock_every` steps, both also at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Publication {
    pub publish_every: u64,
    pub clock_every: u64,
}

/// Runs `steps` steps, calling `output` with every output in the node's
/// order and `each_step` after every step.
pub fn run(
    sim: &mut Simulator,
    steps: u64,
    schedule: &Schedule,
    publication: Publication,
    frame_id: &str,
    mut output: impl FnMut(&Output) -> Result<(), BagError>,
    mut each_step: impl FnMut(&Simulator, u64) -> Result<(), BagError>,
) -> Result<(), OfflineError> {
    let first = Sample::capture(sim);
    let builder = MessageBuilder::new(sim.chain(), frame_id, first.bit_height);
    let publish_state = |s: &Sample, output: &mut dyn FnMut(&Output) -> Result<(), BagError>| {
        state_outputs(&builder, s).iter().try_for_each(&mut *output)
    };
    publish_state(&first, &mut output)?;
    output(&Output::Clock(Clock {
        clock: stamp(sim.state().time),
    }))?;
    let mut next = 0usize;
    let mut inputs = *sim.inputs();
    for _ in 0..steps {
        let now_ns = stamp(sim.state().time).nanos().max(0) as u64;
        while next < schedule.items.len() && schedule.items[next].0 <= now_ns {
            let input = schedule.items[next].1.clone();
            input.apply(&mut inputs);
            output(&Output::Input {
                time: sim.state().time,
                input,
            })?;
            next += 1;
        }
        if *sim.inputs() != inputs {
            sim.set_inputs(inputs);
        }
        sim.step()?;
        let k = sim.state().steps;
        if k % publication.publish_every == 0 {
            let s = Sample::capture(sim);
            if !s.is_finite() {
                return Err(OfflineError::NonFinite(s.time));
            }
            publish_state(&s, &mut output)?;
        }
        if k % publication.clock_every == 0 {
            output(&Output::Clock(Clock {
                clock: stamp(sim.state().time),
            }))?;
        }
        each_step(sim, k)?;
    }
    Ok(())
}

/// Why an offline run stopped.
#[derive(Debug, thiserror::Error)]
pub enum OfflineError {
    #[error(transparent)]
    Step(#[from] StepError),
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error("the state became non-finite at t = {0} s")]
    NonFinite(f64),
}
