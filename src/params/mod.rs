//! Typed, validated parameters of a simulation: built once from a
//! [`ParamSet`] (params file plus overrides), with the cross-field checks the
//! schema alone cannot make (ID < OD, stabilizers within the string, ...).

pub mod error;
pub mod qos;
pub mod source;
pub mod spec;
mod typed;
pub mod value;

pub use error::ParamError;
pub use source::{ParamSet, NODE_NAME, NODE_NAMESPACE};
pub use value::Value;

/// The string: its sections from the top down (at least one), their total
/// length and body count.
#[derive(Debug, Clone, PartialEq)]
pub struct StringParams {
    pub length: f64,
    pub segments: usize,
    pub sections: Vec<SectionParams>,
}

impl StringParams {
    /// The top section.
    pub fn top(&self) -> &SectionParams {
        &self.sections[0]
    }

    /// The bottom section (at the bit).
    pub fn bottom(&self) -> &SectionParams {
        &self.sections[self.sections.len() - 1]
    }
}

/// What a section of the string is (a label; the physics comes from its
/// geometry and material).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SectionKind {
    DrillPipe,
    HeavyWeight,
    Collar,
    Stabilizer,
    Mwd,
    Motor,
    Jar,
    Crossover,
    BitSub,
    Other,
}

impl SectionKind {
    /// The kind of a schema name ([`spec::SECTION_KINDS`]); `Other` for an
    /// unknown one.
    pub fn from_name(name: &str) -> SectionKind {
        match name {
            "drill_pipe" => SectionKind::DrillPipe,
            "heavy_weight" => SectionKind::HeavyWeight,
            "collar" => SectionKind::Collar,
            "stabilizer" => SectionKind::Stabilizer,
            "mwd" => SectionKind::Mwd,
            "motor" => SectionKind::Motor,
            "jar" => SectionKind::Jar,
            "crossover" => SectionKind::Crossover,
            "bit_sub" => SectionKind::BitSub,
            _ => SectionKind::Other,
        }
    }
}

/// The well: the hole's axis, its diameter along it, the wall's friction.
#[derive(Debug, Clone, PartialEq)]
pub struct Well {
    pub survey: crate::well::Survey,
    pub hole: crate::well::Hole,
    pub friction: f64,
    /// Wall contact of every body, if on.
    pub wall: Option<WallContact>,
}

/// Wall contact of the bodies: the radial law and the friction law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContact {
    pub stiffness: f64,
    pub damping: f64,
    pub friction: crate::model::FrictionLaw,
}

/// One section: a length of uniform tube cut into equal bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionParams {
    pub name: String,
    pub kind: SectionKind,
    pub length: f64,
    /// Number of bodies it is cut into.
    pub segments: usize,
    pub outer_diameter: f64,
    pub inner_diameter: f64,
    /// Tool-joint outer diameter, if it has tool joints.
    pub tool_joint_diameter: Option<f64>,
    /// Adjusted mass per metre (kg/m); `None`: the tube's density x area.
    pub mass_per_length: Option<f64>,
    pub density: f64,
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
    /// `None`: derived as E / (2 (1 + nu)).
    pub shear_modulus: Option<f64>,
}

impl SectionParams {
    /// The diameter that touches the wall (m): the tool joints', else the
    /// tube's.
    pub fn contact_diameter(&self) -> f64 {
        self.tool_joint_diameter.unwrap_or(self.outer_diameter)
    }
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

/// What sets the top drive's motor torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DriveController {
    /// The surface torque input (the prototype is the speed loop).
    Torque,
    /// A stiff speed loop (the conventional drive).
    StiffPi,
    /// A PI tuned to the string (SoftSpeed / SoftTorque).
    SoftSpeed,
    /// Impedance matching (Z-Torque).
    ZTorque,
}

impl DriveController {
    /// Every controller with its parameter / message name.
    pub const NAMES: [(&'static str, DriveController); 4] = [
        ("torque", DriveController::Torque),
        ("stiff_pi", DriveController::StiffPi),
        ("soft_speed", DriveController::SoftSpeed),
        ("z_torque", DriveController::ZTorque),
    ];

    pub fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, c)| *c == self)
            .map_or("torque", |(n, _)| n)
    }

    pub fn from_name(name: &str) -> Option<DriveController> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, c)| *c)
    }
}

/// What moves the block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HoistMode {
    /// The block velocity setpoint.
    Velocity,
    /// The auto-driller: a WOB setpoint under an ROP limit.
    AutoDriller,
}

impl HoistMode {
    /// Every mode with its parameter / message name.
    pub const NAMES: [(&'static str, HoistMode); 2] = [
        ("velocity", HoistMode::Velocity),
        ("auto_driller", HoistMode::AutoDriller),
    ];

    pub fn name(self) -> &'static str {
        match self {
            HoistMode::Velocity => "velocity",
            HoistMode::AutoDriller => "auto_driller",
        }
    }

    pub fn from_name(name: &str) -> Option<HoistMode> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, m)| *m)
    }
}

/// The drawworks, drill line and auto-driller (`drawworks.*`).
#[derive(Debug, Clone, PartialEq)]
pub struct DrawworksParams {
    pub enabled: bool,
    pub line_stiffness: f64,
    pub line_damping: f64,
    pub mode: HoistMode,
    pub block_velocity: f64,
    pub max_block_velocity: f64,
    pub max_block_acceleration: f64,
    pub wob_setpoint: f64,
    pub rop_limit: f64,
    pub max_wob: f64,
    pub max_rop: f64,
    pub auto_driller_time_constant: f64,
    pub auto_driller_design_speed: f64,
    pub tare: f64,
}

/// A scripted incident (`incidents.<name>.*`).
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptedIncident {
    pub name: String,
    /// Sim time it happens (s).
    pub time: f64,
    pub incident: crate::rig::incidents::Incident,
}

/// The top drive: inertia, torque loop and speed controllers (`top_drive.*`).
#[derive(Debug, Clone, PartialEq)]
pub struct TopDriveParams {
    pub enabled: bool,
    pub motor_inertia: f64,
    pub gear_ratio: f64,
    pub quill_inertia: f64,
    pub torque_time_constant: f64,
    pub controller: DriveController,
    pub speed_setpoint: f64,
    pub max_speed: f64,
    pub max_acceleration: f64,
    pub stiff_bandwidth: f64,
    /// Gains replacing the design rules' (0: the rule's).
    pub stiff_p: f64,
    pub stiff_i: f64,
    pub soft_p: f64,
    pub soft_i: f64,
    pub stick_slip_frequency: f64,
    pub soft_speed_damping: f64,
    pub z_torque_time_constant: f64,
    pub stall_time: f64,
    pub stall_speed: f64,
}

impl TopDriveParams {
    /// The drive's inertia at the quill (kg m^2).
    pub fn inertia(&self) -> f64 {
        self.motor_inertia * self.gear_ratio * self.gear_ratio + self.quill_inertia
    }
}

/// One surface sensor (`sensors.<name>.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorParams {
    pub rate: f64,
    pub time_constant: f64,
    pub resolution: f64,
    pub noise: f64,
    pub dropout: f64,
}

/// The surface sensors: torque, speed, hook load, block position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    pub enabled: bool,
    pub seed: u64,
    /// In the order of [`Sensors::NAMES`].
    pub channels: [SensorParams; 4],
}

impl Sensors {
    pub const NAMES: [&'static str; 4] = ["torque", "speed", "hook_load", "block_position"];
}

/// The downhole sensor sub and its telemetry (`downhole.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Downhole {
    pub enabled: bool,
    pub distance_above_bit: f64,
    pub rate: f64,
    pub telemetry_interval: f64,
    pub telemetry_latency: f64,
    /// Noise standard deviations: acceleration (each axis), speed,
    /// bending moment, compression, torque; and the telemetry frame loss.
    pub acceleration_noise: f64,
    pub speed_noise: f64,
    pub bending_noise: f64,
    pub wob_noise: f64,
    pub tob_noise: f64,
    pub telemetry_dropout: f64,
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
    /// Velocity weakening: (dynamic coefficient, weakening speed rad/s).
    pub velocity_weakening: Option<(f64, f64)>,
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
    pub kpi_window: f64,
    pub diagnostics_rate: f64,
    pub real_time_factor: f64,
    pub start_paused: bool,
    pub frame_id: String,
    /// Rate of the shape markers (sim-time Hz); 0: none.
    pub marker_rate: f64,
    /// Magnification of lateral displacements in the shape markers.
    pub marker_lateral_scale: f64,
    pub record: bool,
    pub record_path: String,
}

/// Every parameter of a simulation, typed and validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    pub string: StringParams,
    pub well: Well,
    pub hinge_damping: HingeDamping,
    /// Gravitational acceleration, 0 when gravity is off.
    pub gravity: f64,
    pub mud: Mud,
    pub top: Top,
    pub top_drive: TopDriveParams,
    pub drawworks: DrawworksParams,
    pub sensors: Sensors,
    pub downhole: Downhole,
    pub bit: Bit,
    pub rock: Rock,
    pub stabilizers: Stabilizers,
    pub vard: Vard,
    pub loads: Vec<ScriptedLoad>,
    pub incidents: Vec<ScriptedIncident>,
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
