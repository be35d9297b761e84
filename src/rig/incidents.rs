//! Incidents injected into a run (by the inject_incident service or the
//! `incidents.*` parameters): what each kind means, its validation (the
//! field, the value and what is allowed), and the state they leave in the
//! physics (rock strength and friction factors, a stuck bit, a pending
//! impulse) and in the surface sensors (a failure per channel).

use nalgebra::{UnitQuaternion, Vector3};

use crate::inputs::InputError;
use crate::params::Sensors;

/// How a surface sensor fails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorFailure {
    /// Repeats its last reading.
    Frozen,
    /// Adds `rate` (its unit per second) from the failure on.
    Drift { rate: f64 },
    /// Publishes nothing.
    Dropout,
}

/// One incident.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Incident {
    /// The rock's strength (intrinsic specific energy and contact strength
    /// of the bit-rock law) becomes `factor` times the parameters' value.
    FormationChange {
        factor: f64,
    },
    /// The bit is held in rotation where it is (a torsional spring to the
    /// hole), until the spring's torque on it exceeds `holding_torque` (0:
    /// until a `FreeBit`); on a stuck bit, only the holding torque changes.
    StuckBit {
        holding_torque: f64,
    },
    FreeBit,
    /// An impulse (N s) on the body at `depth`, horizontal, at `direction`
    /// (rad from +X towards +Y), delivered over one step.
    LateralImpulse {
        depth: f64,
        impulse: f64,
        direction: f64,
    },
    /// The bit's wear-flat friction coefficients become `factor` times the
    /// parameters' values.
    FrictionChange {
        factor: f64,
    },
    /// Surface sensor `sensor` (index in `Sensors::NAMES`) fails.
    SensorFailure {
        sensor: usize,
        failure: SensorFailure,
    },
    SensorRepair {
        sensor: usize,
    },
}

/// The fields an incident is written with (the service request, the
/// message, a params group), before validation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IncidentFields<'a> {
    pub kind: &'a str,
    pub value: f64,
    pub depth: f64,
    pub direction: f64,
    pub sensor: &'a str,
    pub failure: &'a str,
}

impl Incident {
    /// Validates `f` (field names prefixed with `prefix`); `string_length`
    /// bounds the depth of an impulse.
    pub fn parse(
        prefix: &str,
        f: &IncidentFields,
        string_length: f64,
    ) -> Result<Incident, InputError> {
        let err = |field: &str, value: String, allowed: String| InputError {
            field: format!("{prefix}.{field}"),
            value,
            allowed,
        };
        let value = |lo: f64, hi: f64, what: &str| {
            if f.value.is_finite() && f.value >= lo && f.value <= hi {
                Ok(f.value)
            } else {
                Err(err(
                    "value",
                    format!("{:?}", f.value),
                    format!("{what}: a finite value in [{lo:?}, {hi:?}]"),
                ))
            }
        };
        let sensor = || {
            Sensors::NAMES
                .iter()
                .position(|n| *n == f.sensor)
                .ok_or_else(|| {
                    err(
                        "sensor",
                        format!("{:?}", f.sensor),
                        format!("one of {}", Sensors::NAMES.join(", ")),
                    )
                })
        };
        Ok(match f.kind {
            "formation_change" => Incident::FormationChange {
                factor: value(1e-3, 1e3, "the rock strength factor")?,
            },
            "stuck_bit" => Incident::StuckBit {
                holding_torque: value(0.0, 1e9, "the holding torque (N m, 0: until free_bit)")?,
            },
            "free_bit" => Incident::FreeBit,
            "lateral_impulse" => {
                if !(f.depth.is_finite() && f.depth >= 0.0 && f.depth <= string_length) {
                    return Err(err(
                        "depth",
                        format!("{:?}", f.depth),
                        format!("a depth along the string in [0, {string_length:?}] m"),
                    ));
                }
                if !f.direction.is_finite() {
                    return Err(err(
                        "direction",
                        format!("{:?}", f.direction),
                        "a finite angle (rad)".into(),
                    ));
                }
                Incident::LateralImpulse {
                    depth: f.depth,
                    impulse: value(-1e7, 1e7, "the impulse (N s)")?,
                    direction: f.direction,
                }
            }
            "friction_change" => Incident::FrictionChange {
                factor: value(0.0, 100.0, "the friction factor")?,
            },
            "sensor_failure" => {
                let sensor = sensor()?;
                let failure = match f.failure {
                    "frozen" => SensorFailure::Frozen,
                    "dropout" => SensorFailure::Dropout,
                    "drift" => SensorFailure::Drift {
                        rate: value(-1e9, 1e9, "the drift rate per second")?,
                    },
                    other => {
                        return Err(err(
                            "failure",
                            format!("{other:?}"),
                            "one of frozen, drift, dropout".into(),
                        ))
                    }
                };
                Incident::SensorFailure { sensor, failure }
            }
            "sensor_repair" => Incident::SensorRepair { sensor: sensor()? },
            other => {
                return Err(err(
                    "kind",
                    format!("{other:?}"),
                    format!("one of {}", crate::params::spec::INCIDENT_KINDS.join(", ")),
                ))
            }
        })
    }
}

impl Incident {
    /// The fields this incident is written with (what `parse` reads back).
    pub fn fields(&self) -> IncidentFields<'static> {
        let f = |kind| IncidentFields {
            kind,
            ..Default::default()
        };
        let sensor = |k: usize| Sensors::NAMES.get(k).copied().unwrap_or("");
        match *self {
            Incident::FormationChange { factor } => IncidentFields {
                value: factor,
                ..f("formation_change")
            },
            Incident::StuckBit { holding_torque } => IncidentFields {
                value: holding_torque,
                ..f("stuck_bit")
            },
            Incident::FreeBit => f("free_bit"),
            Incident::LateralImpulse {
                depth,
                impulse,
                direction,
            } => IncidentFields {
                value: impulse,
                depth,
                direction,
                ..f("lateral_impulse")
            },
            Incident::FrictionChange { factor } => IncidentFields {
                value: factor,
                ..f("friction_change")
            },
            Incident::SensorFailure { sensor: k, failure } => {
                let (failure, value) = match failure {
                    SensorFailure::Frozen => ("frozen", 0.0),
                    SensorFailure::Drift { rate } => ("drift", rate),
                    SensorFailure::Dropout => ("dropout", 0.0),
                };
                IncidentFields {
                    value,
                    sensor: sensor(k),
                    failure,
                    ..f("sensor_failure")
                }
            }
            Incident::SensorRepair { sensor: k } => IncidentFields {
                sensor: sensor(k),
                ..f("sensor_repair")
            },
        }
    }
}

/// A stuck bit: held at this orientation by a torsional spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StuckBit {
    pub orientation: UnitQuaternion<f64>,
    pub holding_torque: f64,
}

/// What incidents leave in the physics: part of the simulator's state, so
/// that a snapshot or a reset carries or clears it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IncidentState {
    /// Factors on the rock strength and on the bit friction (1: as set).
    pub rock_strength: f64,
    pub bit_friction: f64,
    pub stuck: Option<StuckBit>,
    /// A force on a body over the next step (body, N, inertial).
    pub impulse: Option<(usize, Vector3<f64>)>,
}

impl Default for IncidentState {
    fn default() -> Self {
        IncidentState {
            rock_strength: 1.0,
            bit_friction: 1.0,
            stuck: None,
            impulse: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(kind: &str) -> IncidentFields<'_> {
        IncidentFields {
            kind,
            value: 2.0,
            sensor: "torque",
            failure: "frozen",
            ..Default::default()
        }
    }

    #[test]
    fn each_kind_parses_and_bad_fields_are_named() {
        for kind in crate::params::spec::INCIDENT_KINDS {
            let i = Incident::parse("r", &fields(kind), 60.0).unwrap();
            // Written back, it reads the same.
            assert_eq!(Incident::parse("r", &i.fields(), 60.0), Ok(i), "{kind}");
        }
        let e = Incident::parse("r", &fields("earthquake"), 60.0).unwrap_err();
        assert_eq!(e.field, "r.kind");
        assert!(e.allowed.contains("stuck_bit"), "{e}");
        let mut f = fields("lateral_impulse");
        f.depth = 61.0;
        assert_eq!(Incident::parse("r", &f, 60.0).unwrap_err().field, "r.depth");
        let mut f = fields("formation_change");
        f.value = f64::NAN;
        assert_eq!(Incident::parse("r", &f, 60.0).unwrap_err().field, "r.value");
        let mut f = fields("sensor_failure");
        f.sensor = "mud_pit";
        let e = Incident::parse("r", &f, 60.0).unwrap_err();
        assert!(
            e.field == "r.sensor" && e.allowed.contains("hook_load"),
            "{e}"
        );
        f.sensor = "speed";
        f.failure = "melted";
        assert_eq!(
            Incident::parse("r", &f, 60.0).unwrap_err().field,
            "r.failure"
        );
    }
}
