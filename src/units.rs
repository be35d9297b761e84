//! Unit conversions the outputs share (one definition each).

/// Revolutions per minute of an angular speed in rad/s.
pub fn rpm(rad_per_s: f64) -> f64 {
    rad_per_s * 60.0 / (2.0 * std::f64::consts::PI)
}
