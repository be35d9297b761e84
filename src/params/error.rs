//! Parameter errors: each names the key, the value given and what is allowed.

use thiserror::Error;

/// Why a parameter set was refused. Nothing runs on a refused set.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ParamError {
    #[error("cannot read params file {path}: {reason}")]
    File { path: String, reason: String },
    #[error("params file {path} is not valid YAML: {reason}")]
    Yaml { path: String, reason: String },
    #[error("params file {path}: {reason}")]
    Layout { path: String, reason: String },
    #[error("unknown parameter `{key}`{hint}")]
    UnknownKey { key: String, hint: String },
    #[error("parameter `{key}` = {value}: wrong type {given}, expected {allowed}")]
    WrongType {
        key: String,
        value: String,
        given: String,
        allowed: String,
    },
    #[error("parameter `{key}` = {value} is out of range: allowed is {allowed}")]
    OutOfRange {
        key: String,
        value: String,
        allowed: String,
    },
    #[error("parameter `{key}` = {value} is invalid: {reason}")]
    Invalid {
        key: String,
        value: String,
        reason: String,
    },
    #[error("override `{text}` is not of the form key=value (or key:=value)")]
    BadOverride { text: String },
}

impl ParamError {
    /// The key the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ParamError::UnknownKey { key, .. }
            | ParamError::WrongType { key, .. }
            | ParamError::OutOfRange { key, .. }
            | ParamError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}
