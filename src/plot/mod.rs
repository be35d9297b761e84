//! Figures from a run (a CSV or a bag): what a drilling engineer reads.

pub mod data;
pub mod drag;
pub mod figures;
pub mod sweep_map;

pub use data::{KpiSettings, PlotData, PlotError};
pub use figures::draw_all;
