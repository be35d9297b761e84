//! The model: section properties, the chain of rigid bodies and the fixed
//! loads, built once from validated parameters and never changed by a run.

pub mod chain;
pub mod section;
pub mod setup;

pub use chain::{Body, Chain, Joint, Restraint, Stretch, Support};
pub use section::{Section, Segment};
pub use setup::LoadSetup;

use crate::params::Params;
use crate::rig::TopDrive;

/// The immutable model a run integrates: the chain, its fixed loads and
/// the top drive, if there is one.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub chain: Chain,
    pub setup: LoadSetup,
    pub top_drive: Option<TopDrive>,
}

impl Model {
    pub fn new(p: &Params) -> Model {
        let mut chain = Chain::new(p);
        let setup = LoadSetup::new(p, &chain);
        // Designed on the bare string; then the drive's inertia turns with
        // the top body (the quill is stiff next to kilometres of pipe).
        let top_drive = p
            .top_drive
            .enabled
            .then(|| TopDrive::new(&p.top_drive, p.top.max_surface_torque, &chain));
        if let Some(td) = &top_drive {
            chain.bodies[0].segment.polar_inertia += td.inertia;
        }
        Model {
            chain,
            setup,
            top_drive,
        }
    }
}
