//! rosbag2 bags with MCAP storage: writing them (the node's recorder and the
//! offline `simulate --output *.mcap`) and reading them back (replay of
//! recorded inputs, plots). No DDS in here.

pub mod reader;
pub mod recorder;
pub mod writer;

use thiserror::Error;

pub use reader::{read_messages, BagMessage};
pub use writer::BagWriter;

/// A bag that could not be written or read.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BagError {
    #[error("bag directory {0} already exists (rosbag2 does not overwrite bags)")]
    Exists(String),
    #[error("{0}: {1}")]
    Io(String, String),
    #[error("MCAP: {0}")]
    Mcap(String),
    #[error("encoding a message: {0}")]
    Encode(String),
    #[error("decoding a message on {0}: {1}")]
    Decode(String, String),
    #[error("no message definition for type {0}")]
    UnknownType(String),
    #[error("topic {0} already has type {1}, not {2}")]
    TypeMismatch(String, String, String),
    #[error("the bag is already closed")]
    Closed,
}
