//! The model: section properties and the chain of rigid segments built from
//! the parameters.

pub mod chain;
pub mod section;

pub use chain::{Chain, Joint, StabilizerAttachment};
pub use section::{Section, Segment};
