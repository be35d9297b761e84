//! drillstring_sim: a coupled axial-lateral-torsional multibody model of a
//! drillstring (after the thesis in `shared/reference`), a pure deterministic
//! physics core with an offline command line and a ROS 2 node around it.
//!
//! Layers, bottom up: [`params`] -> [`model`] -> [`dynamics`] (stepping) and
//! [`output`] -> [`runner`] (the one run loop) -> [`realtime`] (pacing) and
//! [`offline`] -> node, recorder and plots -> binaries. See
//! `docs/architecture.md`.

pub mod analysis;
pub mod bag;
pub mod dynamics;
pub mod inputs;
pub mod loads;
pub mod modal;
pub mod model;
pub mod msgs;
#[cfg(feature = "ros")]
pub mod node;
pub mod offline;
pub mod output;
pub mod params;
pub mod plot;
pub mod realtime;
pub mod rig;
pub mod runner;
pub mod sweep;
pub mod sweep_parquet;
pub mod topics;
pub mod units;
pub mod well;

pub use dynamics::Simulator;
pub use params::Params;
