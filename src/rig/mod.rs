//! The rig around the string: the top drive (its inertia, torque loop and
//! speed controllers, with the design rules that tune them to the string),
//! the drawworks and auto-driller, the surface and downhole sensors, the
//! incidents a run can be given, and the drilling KPIs computed from what
//! the string does.

pub mod design;
pub mod downhole;
pub mod drawworks;
pub mod drive_loop;
pub mod incidents;
pub mod kpi;
pub mod sensors;
pub mod top_drive;

pub use drawworks::{Drawworks, HoistCommand, HoistState};
pub use incidents::{Incident, IncidentState};
pub use kpi::{KpiWindow, Kpis};
pub use top_drive::{DriveCommand, DriveState, TopDrive};
