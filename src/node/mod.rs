//! The ROS 2 node: the physics loop (see [`crate::realtime`]) on its own
//! thread, wrapped in ros2-client on RustDDS: subscriptions for the rig
//! inputs, publications of the outputs, /clock and /diagnostics, the reset,
//! pause and step services, parameter services, rosout warnings for refused
//! commands, a bag recorder when asked for, and a managed (lifecycle) mode.

pub mod args;
mod dds;
mod describe;
mod diagnostics;
mod endpoints;
mod inputs;
pub mod lifecycle;
mod managed;
mod parameters;
mod qos;
pub mod security;
mod services;
mod throttle;

pub use dds::{run, NodeError};
