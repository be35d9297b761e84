//! Loads that are not elastic joints: bit-rock interaction, scripted
//! experiment loads and the VARD tool.

pub mod rock;
pub mod scripted;
