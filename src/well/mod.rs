//! The well: the hole's axis from a directional survey (minimum curvature),
//! the hole's diameter along it, and the classic soft-string torque and
//! drag along a string in it. Pure geometry and statics, no dynamics.

pub mod drag;
pub mod hole;
pub mod soft_string;
pub mod survey;

pub use hole::Hole;
pub use survey::{Station, Survey, SurveyError};
