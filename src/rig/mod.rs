//! The rig around the string: the top drive (its inertia, torque loop and
//! speed controllers, with the design rules that tune them to the string)
//! and the drilling KPIs computed from what the string does.

pub mod design;
pub mod downhole;
pub mod kpi;
pub mod sensors;
pub mod top_drive;

pub use kpi::{KpiWindow, Kpis};
pub use top_drive::{DriveCommand, DriveState, TopDrive};
