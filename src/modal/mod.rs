//! Modal analysis of the simulated model: linearisation about the static
//! equilibrium, natural frequencies, damping ratios and mode shapes, buckling
//! detection, and the Campbell diagram with critical speeds.

pub mod campbell;
pub mod linear;
pub mod modes;

pub use campbell::{
    campbell, critical_speeds, lateral_growth_rate, CampbellPoint, CriticalSpeed, Whirl,
};
pub use linear::{Group, LinearModel, OperatingPoint};
pub use modes::{natural_modes, Direction, ModalError, Mode};
