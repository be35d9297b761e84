//! rosbag2 bags with MCAP storage: writing them (the node's recorder and the
//! offline `simulate --output *.mcap`) and reading them back (replay of
//! recorded inputs, plots). No DDS in here.

pub mod reader;
pub mod recorder;
pub mod repair;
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

/// An MCAP error with its cause: the crate's I/O error says only "I/O
/// error from writing"; the OS error under it ("File too large", "No space
/// left on device") is what the user needs.
pub(crate) fn mcap_error(e: mcap::McapError) -> BagError {
    let mut text = e.to_string();
    let mut source = std::error::Error::source(&e);
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    BagError::Mcap(text)
}
