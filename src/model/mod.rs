//! The model: section properties, the chain of rigid bodies and the fixed
//! loads, built once from validated parameters and never changed by a run.

pub mod chain;
pub mod section;
pub mod setup;

pub use chain::{Body, Chain, Joint, Restraint, Stretch, Support};
pub use section::{Section, Segment};
pub use setup::LoadSetup;

use crate::params::Params;

/// The immutable model a run integrates: the chain and its fixed loads.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub chain: Chain,
    pub setup: LoadSetup,
}

impl Model {
    pub fn new(p: &Params) -> Model {
        let chain = Chain::new(p);
        let setup = LoadSetup::new(p, &chain);
        Model { chain, setup }
    }
}
