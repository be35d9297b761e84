//! Typed, validated parameters of a simulation: built once from a
//! [`ParamSet`] (params file plus overrides), with the cross-field checks the
//! schema alone cannot make (ID < OD, stabilizers within the string, ...).

pub mod error;
pub mod qos;
pub mod source;
pub mod spec;
pub mod value;

pub use error::ParamError;
pub use source::{ParamSet, NODE_NAME, NODE_NAMESPACE};
pub use value::Value;

/// Geometry and material of the string.
#[derive(Debug, Clone, PartialEq)]
pub struct StringParams {
    pub length: f64,
    pub segments: usize,
    pub outer_diameter: f64,
    pub inner_diameter: f64,
    pub density: f64,
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
    /// `None`: derived as E / (2 (1 + nu)).
    pub shear_modulus: Option<f64>,
}

/// How the hinge (internal) dampers are set.
#[derive(Debug, Clone, PartialEq)]
pub enum HingeDamping {
    /// Stiffness-proportional, from damping ratios of the string's first modes.
    Ratio {
        axial: f64,
        torsional: f64,
        lateral: f64,
        /// Frequency (Hz) at which lateral damping has ratio `lateral`.
        lateral_reference: f64,
    },
    /// Explicit coefficients: axial N s/m, transverse N s/m, bending and
    /// torsional N m s/rad.
    Coefficients {
        axial: f64,
        transverse: f64,
        bending: f64,
        torsional: f64,
    },
}

/// Mud: hydraulic end forces and external viscous drag.
#[derive(Debug, Clone, PartialEq)]
pub struct Mud {
    pub hydraulic_forces: bool,
    pub density: f64,
    pub pipe_length: f64,
    pub pipe_area: f64,
    pub lateral_drag: f64,
    pub axial_drag: f64,
    pub torsional_drag: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopAxial {
    Held,
    Free,
    HookLoad,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopLateral {
    Pinned,
    Free,
    Clamped,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopTorsional {
    Driven,
    Held,
    Free,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BitAxial {
    Free,
    Held,
    Load,
    Rock,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BitLateral {
    Free,
    Pinned,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BitTorsional {
    Free,
    Held,
}

/// Top of the string: boundary conditions and rig inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Top {
    pub axial: TopAxial,
    pub lateral: TopLateral,
    pub torsional: TopTorsional,
    pub surface_torque: f64,
    pub hook_load: f64,
    pub max_surface_torque: f64,
    pub max_hook_load: f64,
}

/// Bottom of the string (the bit).
#[derive(Debug, Clone, PartialEq)]
pub struct Bit {
    pub axial: BitAxial,
    pub lateral: BitLateral,
    pub torsional: BitTorsional,
    pub axial_load: f64,
    pub cg_offset: f64,
    pub radius: f64,
}

/// The thesis's resistant torque at the bit (4.2.8).
#[derive(Debug, Clone, PartialEq)]
pub struct ThesisTorque {
    pub start_time: f64,
    pub mean: f64,
    pub amplitude: f64,
    pub harmonic: u32,
}

/// Rock-bit interaction.
#[derive(Debug, Clone, PartialEq)]
pub struct Rock {
    pub thesis_torque: Option<ThesisTorque>,
    pub regularization_speed: f64,
    pub intrinsic_specific_energy: f64,
    pub cutting_force_ratio: f64,
    pub contact_strength: f64,
    pub wearflat_length: f64,
    pub friction_coefficient: f64,
    pub bit_geometry: f64,
    pub contact_stiffness: f64,
    pub contact_damping: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Stabilizers {
    pub depths: Vec<f64>,
    pub stiffness: f64,
    pub damping: f64,
    pub clearance: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Vard {
    pub enabled: bool,
    pub amplitude: f64,
    pub frequency: f64,
    pub depth: f64,
    pub max_amplitude: f64,
    pub max_frequency: f64,
}

/// An inertial axis of the hole frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// The component index of the axis in an inertial vector (0, 1, 2).
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadKind {
    Force,
    Torque,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadProfile {
    Impulse,
    Step,
    Harmonic,
}

/// A scripted experiment load.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptedLoad {
    pub name: String,
    pub kind: LoadKind,
    pub profile: LoadProfile,
    pub depth: f64,
    /// Inertial direction of the force or of the torque's axis.
    pub axis: Axis,
    pub magnitude: f64,
    pub start_time: f64,
    pub duration: f64,
    pub frequency: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Initial {
    pub angular_velocity: f64,
    pub static_equilibrium: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Numerics {
    pub time_step: f64,
    pub max_iterations: usize,
    pub tolerance: f64,
}

/// Parameters of the ROS node shell (ignored by the offline CLI).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeParams {
    pub publish_rate: f64,
    pub clock_rate: f64,
    pub diagnostics_rate: f64,
    pub real_time_factor: f64,
    pub start_paused: bool,
    pub frame_id: String,
    pub record: bool,
    pub record_path: String,
}

/// Every parameter of a simulation, typed and validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    pub string: StringParams,
    pub hinge_damping: HingeDamping,
    /// Gravitational acceleration, 0 when gravity is off.
    pub gravity: f64,
    pub mud: Mud,
    pub top: Top,
    pub bit: Bit,
    pub rock: Rock,
    pub stabilizers: Stabilizers,
    pub vard: Vard,
    pub loads: Vec<ScriptedLoad>,
    pub initial: Initial,
    pub simulation: Numerics,
    pub node: NodeParams,
}

impl Default for Params {
    /// The schema defaults (the thesis collar, no loads but gravity).
    fn default() -> Self {
        // The schema defaults are valid by construction (a test checks it).
        match Params::from_set(&ParamSet::new()) {
            Ok(p) => p,
            Err(e) => panic!("schema defaults are invalid: {e}"),
        }
    }
}

impl Params {
    /// Reads a params file, applies `key=value` overrides, validates.
    pub fn load(path: &str, overrides: &[String]) -> Result<(Params, ParamSet), ParamError> {
        let names = vec![
            NODE_NAME.to_string(),
            format!("{NODE_NAMESPACE}/{NODE_NAME}"),
        ];
        let mut set = ParamSet::from_file(path, &names)?;
        for o in overrides {
            set.apply_override(o)?;
        }
        Ok((Params::from_set(&set)?, set))
    }

    /// Builds typed parameters and runs the cross-field checks.
    pub fn from_set(set: &ParamSet) -> Result<Params, ParamError> {
        let string = StringParams {
            length: set.f64("string.length"),
            segments: set.i64("string.segments") as usize,
            outer_diameter: set.f64("string.outer_diameter"),
            inner_diameter: set.f64("string.inner_diameter"),
            density: set.f64("string.density"),
            youngs_modulus: set.f64("string.youngs_modulus"),
            poisson_ratio: set.f64("string.poisson_ratio"),
            shear_modulus: Some(set.f64("string.shear_modulus")).filter(|g| *g > 0.0),
        };
        if string.inner_diameter >= string.outer_diameter {
            return Err(invalid(
                "string.inner_diameter",
                string.inner_diameter,
                format!(
                    "must be smaller than string.outer_diameter = {:?}",
                    string.outer_diameter
                ),
            ));
        }
        let hinge_damping = if set.str("hinge_damping.mode") == "ratio" {
            HingeDamping::Ratio {
                axial: set.f64("hinge_damping.axial_ratio"),
                torsional: set.f64("hinge_damping.torsional_ratio"),
                lateral: set.f64("hinge_damping.lateral_ratio"),
                lateral_reference: set.f64("hinge_damping.lateral_reference_frequency"),
            }
        } else {
            HingeDamping::Coefficients {
                axial: set.f64("hinge_damping.axial_coefficient"),
                transverse: set.f64("hinge_damping.transverse_coefficient"),
                bending: set.f64("hinge_damping.bending_coefficient"),
                torsional: set.f64("hinge_damping.torsional_coefficient"),
            }
        };
        let gravity = if set.bool("gravity.enabled") {
            set.f64("gravity.acceleration")
        } else {
            0.0
        };
        let mud = Mud {
            hydraulic_forces: set.bool("mud.hydraulic_forces"),
            density: set.f64("mud.density"),
            pipe_length: set.f64("mud.pipe_length"),
            pipe_area: set.f64("mud.pipe_area"),
            lateral_drag: set.f64("mud.lateral_drag"),
            axial_drag: set.f64("mud.axial_drag"),
            torsional_drag: set.f64("mud.torsional_drag"),
        };
        let top = Top {
            axial: set.choice(
                "top.axial",
                &[
                    ("held", TopAxial::Held),
                    ("free", TopAxial::Free),
                    ("hook_load", TopAxial::HookLoad),
                ],
            ),
            lateral: set.choice(
                "top.lateral",
                &[
                    ("pinned", TopLateral::Pinned),
                    ("free", TopLateral::Free),
                    ("clamped", TopLateral::Clamped),
                ],
            ),
            torsional: set.choice(
                "top.torsional",
                &[
                    ("driven", TopTorsional::Driven),
                    ("held", TopTorsional::Held),
                    ("free", TopTorsional::Free),
                ],
            ),
            surface_torque: set.f64("top.surface_torque"),
            hook_load: set.f64("top.hook_load"),
            max_surface_torque: set.f64("top.max_surface_torque"),
            max_hook_load: set.f64("top.max_hook_load"),
        };
        if top.surface_torque.abs() > top.max_surface_torque {
            return Err(invalid(
                "top.surface_torque",
                top.surface_torque,
                format!(
                    "exceeds the rated top.max_surface_torque = {:?} N m",
                    top.max_surface_torque
                ),
            ));
        }
        if top.hook_load > top.max_hook_load {
            return Err(invalid(
                "top.hook_load",
                top.hook_load,
                format!(
                    "exceeds the rated top.max_hook_load = {:?} N",
                    top.max_hook_load
                ),
            ));
        }
        let bit = Bit {
            axial: set.choice(
                "bit.axial",
                &[
                    ("free", BitAxial::Free),
                    ("held", BitAxial::Held),
                    ("load", BitAxial::Load),
                    ("rock", BitAxial::Rock),
                ],
            ),
            lateral: set.choice(
                "bit.lateral",
                &[("pinned", BitLateral::Pinned), ("free", BitLateral::Free)],
            ),
            torsional: set.choice(
                "bit.torsional",
                &[("held", BitTorsional::Held), ("free", BitTorsional::Free)],
            ),
            axial_load: set.f64("bit.axial_load"),
            cg_offset: set.f64("bit.cg_offset"),
            radius: set.f64("bit.radius"),
        };
        if bit.cg_offset.abs() >= string.outer_diameter / 2.0 {
            return Err(invalid(
                "bit.cg_offset",
                bit.cg_offset,
                format!(
                    "must lie inside the collar, |offset| < outer radius {:?} m",
                    string.outer_diameter / 2.0
                ),
            ));
        }
        let rock = Rock {
            thesis_torque: set
                .bool("rock.thesis_torque.enabled")
                .then(|| ThesisTorque {
                    start_time: set.f64("rock.thesis_torque.start_time"),
                    mean: set.f64("rock.thesis_torque.mean"),
                    amplitude: set.f64("rock.thesis_torque.amplitude"),
                    harmonic: set.i64("rock.thesis_torque.harmonic") as u32,
                }),
            regularization_speed: set.f64("rock.regularization_speed"),
            intrinsic_specific_energy: set.f64("rock.intrinsic_specific_energy"),
            cutting_force_ratio: set.f64("rock.cutting_force_ratio"),
            contact_strength: set.f64("rock.contact_strength"),
            wearflat_length: set.f64("rock.wearflat_length"),
            friction_coefficient: set.f64("rock.friction_coefficient"),
            bit_geometry: set.f64("rock.bit_geometry"),
            contact_stiffness: set.f64("rock.contact_stiffness"),
            contact_damping: set.f64("rock.contact_damping"),
        };
        let stabilizers = Stabilizers {
            depths: set.f64_list("stabilizers.depths"),
            stiffness: set.f64("stabilizers.stiffness"),
            damping: set.f64("stabilizers.damping"),
            clearance: set.f64("stabilizers.clearance"),
        };
        let depths_text = Value::FloatList(stabilizers.depths.clone()).to_string();
        if stabilizers.depths.len() > string.segments {
            return Err(ParamError::Invalid {
                key: "stabilizers.depths".into(),
                value: format!("a list of {} depths", stabilizers.depths.len()),
                reason: format!(
                    "more stabilizers than bodies (string.segments = {}): each stabilizer supports the body at its depth, and a rigid body is held by one support as well as by several; allowed are at most {} stabilizers",
                    string.segments, string.segments
                ),
            });
        }
        for (i, d) in stabilizers.depths.iter().enumerate() {
            if *d <= 0.0 || *d > string.length {
                return Err(ParamError::Invalid {
                    key: "stabilizers.depths".into(),
                    value: depths_text,
                    reason: format!(
                        "depth {d:?} m is outside the string (0, {:?}] m: a stabilizer below the bit or at the top",
                        string.length
                    ),
                });
            }
            if i > 0 && *d <= stabilizers.depths[i - 1] {
                return Err(ParamError::Invalid {
                    key: "stabilizers.depths".into(),
                    value: depths_text,
                    reason: "depths must be strictly increasing".into(),
                });
            }
        }
        let vard = Vard {
            enabled: set.bool("vard.enabled"),
            amplitude: set.f64("vard.amplitude"),
            frequency: set.f64("vard.frequency"),
            depth: set.f64("vard.depth"),
            max_amplitude: set.f64("vard.max_amplitude"),
            max_frequency: set.f64("vard.max_frequency"),
        };
        if vard.depth > string.length {
            return Err(invalid(
                "vard.depth",
                vard.depth,
                format!("is below the bit (string.length = {:?} m)", string.length),
            ));
        }
        if vard.amplitude > vard.max_amplitude {
            return Err(invalid(
                "vard.amplitude",
                vard.amplitude,
                format!("exceeds vard.max_amplitude = {:?} N", vard.max_amplitude),
            ));
        }
        if vard.frequency > vard.max_frequency {
            return Err(invalid(
                "vard.frequency",
                vard.frequency,
                format!("exceeds vard.max_frequency = {:?} Hz", vard.max_frequency),
            ));
        }
        let simulation = Numerics {
            time_step: set.f64("simulation.time_step"),
            max_iterations: set.i64("simulation.max_iterations") as usize,
            tolerance: set.f64("simulation.tolerance"),
        };
        let nyquist_guard = 0.2 / simulation.time_step;
        if vard.max_frequency > nyquist_guard {
            return Err(invalid(
                "vard.max_frequency",
                vard.max_frequency,
                format!(
                    "must be at most 0.2 / simulation.time_step = {nyquist_guard:?} Hz (5 steps per period)"
                ),
            ));
        }
        let mut loads = Vec::new();
        let names = set.names();
        for key in set.given_keys() {
            if let Some(rest) = key.strip_prefix("loads.") {
                if let Some((name, _)) = rest.split_once('.') {
                    if !names.iter().any(|n| n == name) {
                        return Err(ParamError::Invalid {
                            key: key.clone(),
                            value: set.value(key).to_string(),
                            reason: format!(
                                "load `{name}` is not listed in loads.names = {}",
                                set.value("loads.names")
                            ),
                        });
                    }
                }
            }
        }
        for name in &names {
            let k = |f: &str| format!("loads.{name}.{f}");
            let load = ScriptedLoad {
                name: name.clone(),
                kind: set.choice(
                    &k("kind"),
                    &[("force", LoadKind::Force), ("torque", LoadKind::Torque)],
                ),
                profile: set.choice(
                    &k("profile"),
                    &[
                        ("impulse", LoadProfile::Impulse),
                        ("step", LoadProfile::Step),
                        ("harmonic", LoadProfile::Harmonic),
                    ],
                ),
                depth: set.f64(&k("depth")),
                axis: set.choice(
                    &k("direction"),
                    &[("x", Axis::X), ("y", Axis::Y), ("z", Axis::Z)],
                ),
                magnitude: set.f64(&k("magnitude")),
                start_time: set.f64(&k("start_time")),
                duration: set.f64(&k("duration")),
                frequency: set.f64(&k("frequency")),
            };
            if load.depth > string.length {
                return Err(invalid(
                    &k("depth"),
                    load.depth,
                    format!("is below the bit (string.length = {:?} m)", string.length),
                ));
            }
            if load.profile == LoadProfile::Impulse && load.duration <= 0.0 {
                return Err(invalid(
                    &k("duration"),
                    load.duration,
                    "an impulse needs a positive duration".into(),
                ));
            }
            loads.push(load);
        }
        let initial = Initial {
            angular_velocity: set.f64("initial.angular_velocity"),
            static_equilibrium: set.bool("initial.static_equilibrium"),
        };
        let node = NodeParams {
            publish_rate: set.f64("node.publish_rate"),
            clock_rate: set.f64("node.clock_rate"),
            diagnostics_rate: set.f64("node.diagnostics_rate"),
            real_time_factor: check_real_time_factor(set.f64("node.real_time_factor"))?,
            start_paused: set.bool("node.start_paused"),
            frame_id: set.str("node.frame_id"),
            record: set.bool("node.record"),
            record_path: set.str("node.record_path"),
        };
        Ok(Params {
            string,
            hinge_damping,
            gravity,
            mud,
            top,
            bit,
            rock,
            stabilizers,
            vard,
            loads,
            initial,
            simulation,
            node,
        })
    }
}

/// The smallest positive real-time factor: one sim second per 11.6 wall
/// days; below it a run makes no visible progress, which no one means (0 is
/// "as fast as possible").
pub const MIN_REAL_TIME_FACTOR: f64 = 1.0e-6;

/// Checks a real-time factor the same way at start and at run time: the
/// schema's range, and 0 or at least [`MIN_REAL_TIME_FACTOR`].
pub fn check_real_time_factor(rtf: f64) -> Result<f64, ParamError> {
    const KEY: &str = "node.real_time_factor";
    let spec = source::lookup(KEY)?;
    source::check(KEY, spec, Value::Float(rtf))?;
    if rtf != 0.0 && rtf < MIN_REAL_TIME_FACTOR {
        let max = match spec.kind {
            spec::Kind::Float { max, .. } => max,
            _ => f64::INFINITY,
        };
        return Err(ParamError::OutOfRange {
            key: KEY.into(),
            value: format!("{rtf:?}"),
            allowed: format!(
                "0 (as fast as possible) or a double in [{MIN_REAL_TIME_FACTOR:e}, {max:e}]"
            ),
        });
    }
    Ok(rtf)
}

fn invalid(key: &str, value: f64, reason: String) -> ParamError {
    ParamError::Invalid {
        key: key.into(),
        value: format!("{value:?}"),
        reason,
    }
}
