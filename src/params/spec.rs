//! The parameter schema: every key the simulator accepts, with its type,
//! unit, default, allowed range and meaning. Parsing, validation, the ROS
//! parameter services and `docs/parameters.md` are all generated from it.

/// Allowed values of a parameter.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// A double in [min, max] (`min_open`/`max_open` exclude the bound).
    Float {
        min: f64,
        max: f64,
        min_open: bool,
        max_open: bool,
    },
    /// An integer in [min, max].
    Int {
        min: i64,
        max: i64,
    },
    Bool,
    /// One of the listed strings.
    Choice(&'static [&'static str]),
    /// A list of doubles, each in [min, max].
    FloatList {
        min: f64,
        max: f64,
    },
    /// A list of names (identifiers).
    NameList,
    /// Any string.
    Text,
}

/// A default value, in the parameter's own type.
#[derive(Debug, Clone, Copy)]
pub enum DefaultValue {
    Float(f64),
    Int(i64),
    Bool(bool),
    Str(&'static str),
    FloatList(&'static [f64]),
    NameList,
}

/// One parameter of the schema.
#[derive(Debug, Clone, Copy)]
pub struct Spec {
    pub key: &'static str,
    pub kind: Kind,
    pub default: DefaultValue,
    pub unit: &'static str,
    pub doc: &'static str,
}

const INF: f64 = f64::INFINITY;

const fn pos(max: f64) -> Kind {
    Kind::Float {
        min: 0.0,
        max,
        min_open: true,
        max_open: false,
    }
}

const fn nonneg(max: f64) -> Kind {
    Kind::Float {
        min: 0.0,
        max,
        min_open: false,
        max_open: false,
    }
}

const fn range(min: f64, max: f64) -> Kind {
    Kind::Float {
        min,
        max,
        min_open: false,
        max_open: false,
    }
}

const fn spec(
    key: &'static str,
    kind: Kind,
    default: DefaultValue,
    unit: &'static str,
    doc: &'static str,
) -> Spec {
    Spec {
        key,
        kind,
        default,
        unit,
        doc,
    }
}

use DefaultValue as D;

/// Every fixed key of the schema. Scripted loads and string sections are
/// named groups, see [`GROUPS`].
pub const SPECS: &[Spec] = &[
    // --- the string (thesis Table 2) ---
    spec("string.length", pos(1.0e5), D::Float(60.0), "m", "Length of the modelled string (the thesis's drill collar)."),
    spec("string.segments", Kind::Int { min: 2, max: 5000 }, D::Int(30), "-", "Number of rigid bodies N the string is cut into (thesis: 30)."),
    spec("string.outer_diameter", pos(5.0), D::Float(0.2), "m", "Outer diameter of the collar."),
    spec("string.inner_diameter", nonneg(5.0), D::Float(0.08), "m", "Inner (bore) diameter; must be smaller than the outer diameter."),
    spec("string.density", pos(1.0e5), D::Float(7860.0), "kg/m^3", "Density of the steel."),
    spec("string.youngs_modulus", pos(1.0e13), D::Float(210.0e9), "Pa", "Young's modulus E."),
    spec("string.poisson_ratio", Kind::Float { min: -1.0, max: 0.5, min_open: true, max_open: true }, D::Float(0.3), "-", "Poisson's ratio; gives G = E/(2(1+nu)) and the shear coefficient (thesis eq 57)."),
    spec("string.shear_modulus", nonneg(1.0e13), D::Float(0.0), "Pa", "Shear modulus G; 0 derives it from E and nu (the thesis's Table 2 used 81 GPa)."),
    spec("string.sections.names", Kind::NameList, D::NameList, "-", "Sections of the string from the top down, each with its group string.sections.<name>.* (see below). Empty: one section made of the string.* keys above (the thesis collar). With sections, string.length and string.segments follow from them, and the one-section keys must not be given."),
    // --- the well ---
    spec("well.survey.md", Kind::FloatList { min: 0.0, max: 1.0e5 }, D::FloatList(&[]), "m", "Measured depths of the survey stations, from 0 at the surface, strictly increasing (empty: a vertical hole). The hole's axis follows them by minimum curvature."),
    spec("well.survey.inclination", Kind::FloatList { min: 0.0, max: 180.0 }, D::FloatList(&[]), "deg", "Inclination from vertical at each station (one per well.survey.md)."),
    spec("well.survey.azimuth", Kind::FloatList { min: 0.0, max: 360.0 }, D::FloatList(&[]), "deg", "Azimuth from north towards east at each station (one per well.survey.md)."),
    spec("well.max_dogleg_severity", pos(180.0), D::Float(30.0), "deg/30 m", "Largest dogleg severity accepted between two stations: beyond it the string could not pass (a typing error in a survey, usually)."),
    spec("well.hole.bottoms", Kind::FloatList { min: 0.0, max: 1.0e5 }, D::FloatList(&[]), "m", "Bottom measured depth of each hole interval but the last (casing shoes), increasing."),
    spec("well.hole.diameters", Kind::FloatList { min: 0.01, max: 5.0 }, D::FloatList(&[0.3]), "m", "Hole diameter of each interval (one more than well.hole.bottoms): casing inner diameter, then open hole. Larger than the string's contact diameter everywhere."),
    spec("well.friction", nonneg(2.0), D::Float(0.25), "-", "Friction factor between string and wall: the soft-string model of drillstring_sim drag, and the dynamic (sliding) coefficient of wall contact."),
    spec("well.wall_contact", Kind::Bool, D::Bool(false), "-", "Contact of every body with the hole wall: a radial spring-damper beyond the body's clearance (hole radius less its contact radius, the tool joints' where it has them) that only pushes, and friction at the contact point against its sliding velocity (drag along the axis, torque round it), so the string can slide, roll, stick and slip. Stabilizers with clearance then rub the wall too. Off: the thesis's string, free between its stabilizers."),
    spec("well.wall_stiffness", pos(1.0e12), D::Float(1.0e7), "N/m", "Radial stiffness of a body's wall contact (the formation's and the tube's local compliance, per contact)."),
    spec("well.wall_damping", nonneg(1.0e12), D::Float(1.0e4), "N s/m", "Radial damping of a body's wall contact (acts only while the contact pushes)."),
    spec("well.static_friction", nonneg(2.0), D::Float(0.0), "-", "Static friction coefficient of wall contact, reached at zero sliding speed and decaying to well.friction over well.stribeck_velocity (Stribeck); 0: the same as well.friction. Not below well.friction."),
    spec("well.stribeck_velocity", pos(100.0), D::Float(0.1), "m/s", "Sliding speed over which wall friction falls from well.static_friction to well.friction: mu(v) = mu_d + (mu_s - mu_d) exp(-(v/v_s)^2)."),
    spec("well.friction_velocity", pos(10.0), D::Float(0.02), "m/s", "Regularisation of wall friction: the force is mu N v / sqrt(v^2 + v_r^2), so sticking is a stiff viscous law below v_r (keeps the implicit step smooth; see docs/model.md)."),
    // --- internal (hinge) damping ---
    spec("hinge_damping.mode", Kind::Choice(&["ratio", "coefficients"]), D::Str("ratio"), "-", "ratio: derive the four hinge damping coefficients from damping ratios (stiffness-proportional, see docs/model.md); coefficients: use the *_coefficient values."),
    spec("hinge_damping.axial_ratio", range(0.0, 2.0), D::Float(0.10), "-", "Damping ratio of the first fixed-free axial mode (thesis: about 10 %)."),
    spec("hinge_damping.torsional_ratio", range(0.0, 2.0), D::Float(0.10), "-", "Damping ratio of the first fixed-free torsional mode."),
    spec("hinge_damping.lateral_ratio", range(0.0, 2.0), D::Float(0.01), "-", "Damping ratio of lateral (bending and shear) hinge damping at hinge_damping.lateral_reference_frequency. Internal damping: it destabilises whirl above a critical speed."),
    spec("hinge_damping.lateral_reference_frequency", Kind::Float { min: 0.0, max: 1.0e4, min_open: true, max_open: false }, D::Float(10.0), "Hz", "Frequency at which lateral hinge damping has hinge_damping.lateral_ratio (stiffness-proportional: the ratio grows in proportion to frequency)."),
    spec("hinge_damping.axial_coefficient", nonneg(INF), D::Float(0.0), "N s/m", "Axial hinge damper c_a (mode = coefficients)."),
    spec("hinge_damping.transverse_coefficient", nonneg(INF), D::Float(0.0), "N s/m", "Transverse (shear) hinge damper c_t (mode = coefficients)."),
    spec("hinge_damping.bending_coefficient", nonneg(INF), D::Float(0.0), "N m s/rad", "Bending hinge damper c_b (mode = coefficients)."),
    spec("hinge_damping.torsional_coefficient", nonneg(INF), D::Float(0.0), "N m s/rad", "Torsional hinge damper c_tor (mode = coefficients)."),
    // --- gravity and mud ---
    spec("gravity.enabled", Kind::Bool, D::Bool(true), "-", "Gravity -m g Z on every body."),
    spec("gravity.acceleration", nonneg(100.0), D::Float(9.81), "m/s^2", "Gravitational acceleration g."),
    spec("mud.hydraulic_forces", Kind::Bool, D::Bool(false), "-", "Mud pressure end forces (thesis 4.2.7): F_top = rho_mud g l_pipe (A_collar - A_pipe) down at the top, F_bottom = rho_mud g (l_pipe + L) A_collar up at the bit."),
    spec("mud.density", nonneg(5.0e3), D::Float(1500.0), "kg/m^3", "Mud density rho_mud."),
    spec("mud.pipe_length", nonneg(2.0e4), D::Float(700.0), "m", "Length of drill pipe above the modelled collar (thesis: 700 m)."),
    spec("mud.pipe_area", nonneg(1.0), D::Float(0.004712), "m^2", "Steel cross-section of that drill pipe; the default reproduces the thesis's F_top = 223284 N."),
    spec("mud.lateral_drag", nonneg(INF), D::Float(0.0), "N s/m per m", "External viscous drag on lateral motion relative to the hole, per metre of string. Stabilises whirl."),
    spec("mud.axial_drag", nonneg(INF), D::Float(0.0), "N s/m per m", "External viscous drag on axial motion, per metre."),
    spec("mud.torsional_drag", nonneg(INF), D::Float(0.0), "N m s/rad per m", "External viscous drag on rotation about the string axis, per metre (mud and wall contact, lumped)."),
    // --- top boundary ---
    spec("top.axial", Kind::Choice(&["held", "free", "hook_load"]), D::Str("held"), "-", "Top axial condition: held (anchor spring k_a, thesis), free, or carried by the hook load."),
    spec("top.lateral", Kind::Choice(&["pinned", "free", "clamped"]), D::Str("pinned"), "-", "Top lateral condition: pinned (position held, tilt free), free, or clamped (position and tilt held)."),
    spec("top.torsional", Kind::Choice(&["driven", "held", "free"]), D::Str("driven"), "-", "Top torsional condition: driven by the surface torque, held (anchor spring k_tor) or free."),
    spec("top.surface_torque", range(-1.0e7, 1.0e7), D::Float(0.0), "N m", "Initial surface (rotary table / top drive) torque about +Z, applied when top.torsional = driven."),
    spec("top.hook_load", nonneg(1.0e8), D::Float(0.0), "N", "Initial hook load (upward force at the top) when top.axial = hook_load."),
    spec("top.max_surface_torque", pos(1.0e7), D::Float(60000.0), "N m", "Rated torque of the top drive: larger commands are rejected."),
    spec("top.max_hook_load", pos(1.0e8), D::Float(5.0e6), "N", "Rated hook load: larger commands are rejected."),
    // --- top drive (issue 13) ---
    spec("top_drive.enabled", Kind::Bool, D::Bool(false), "-", "Model the top drive (needs top.torsional = driven): its inertia turns with the top of the string, its motor torque follows the command through a first-order lag and is limited to top.max_surface_torque, and a built-in speed controller can close the speed loop (off: the surface torque acts on the string directly, as in the thesis)."),
    spec("top_drive.motor_inertia", nonneg(1.0e5), D::Float(30.0), "kg m^2", "Inertia of the motor rotor(s), motor side."),
    spec("top_drive.gear_ratio", Kind::Float { min: 1.0, max: 100.0, min_open: false, max_open: false }, D::Float(9.0), "-", "Motor turns per quill turn: the motor's inertia reflects to the quill as motor_inertia * gear_ratio^2."),
    spec("top_drive.quill_inertia", nonneg(1.0e5), D::Float(70.0), "kg m^2", "Inertia of the gearbox output, quill and saver sub, string side. With the defaults the top drive's inertia at the quill is 30 * 81 + 70 = 2500 kg m^2."),
    spec("top_drive.torque_time_constant", nonneg(10.0), D::Float(0.01), "s", "Lag of the drive's torque loop (VFD current loop): the motor torque follows its command as a first-order lag (0: at once)."),
    spec("top_drive.controller", Kind::Choice(&["torque", "stiff_pi", "soft_speed", "z_torque"]), D::Str("stiff_pi"), "-", "What sets the motor torque: torque (the surface_torque topic: the prototype is the speed loop), stiff_pi (a stiff speed loop, the conventional drive), soft_speed (a PI tuned to the string: SoftSpeed/SoftTorque) or z_torque (impedance matching); also switched at run time by the speed_setpoint topic. See docs/rig.md for the design rules."),
    spec("top_drive.speed_setpoint", range(-1.0e3, 1.0e3), D::Float(0.0), "rad/s", "Initial quill speed setpoint of the speed controllers (later ones come on the speed_setpoint topic)."),
    spec("top_drive.max_speed", pos(1.0e3), D::Float(25.0), "rad/s", "Rated quill speed: larger setpoints are rejected (25 rad/s = 239 rpm)."),
    spec("top_drive.max_acceleration", pos(1.0e4), D::Float(2.0), "rad/s^2", "The speed controllers ramp their setpoint at this rate (the drive's rated ramp); a speed_setpoint message may ask for a slower one, a faster one is refused."),
    spec("top_drive.stiff_bandwidth", pos(1.0e3), D::Float(10.0), "rad/s", "stiff_pi design: P = J omega_b, I = J omega_b^2 / 4 (the drive's inertia J alone would close with a double pole at omega_b / 2)."),
    spec("top_drive.stiff_p", nonneg(1.0e12), D::Float(0.0), "N m s/rad", "stiff_pi (and z_torque's inner loop) proportional gain, replacing the design rule's J omega_b (0: the rule). Refused if it makes the drive's sampled speed loop unstable; the error names the stable range."),
    spec("top_drive.stiff_i", nonneg(1.0e15), D::Float(0.0), "N m/rad", "stiff_pi (and z_torque's inner loop) integral gain, replacing the design rule's J omega_b^2 / 4 (0: the rule). Refused if it makes the drive's sampled speed loop unstable; the error names the largest stable value."),
    spec("top_drive.soft_p", nonneg(1.0e12), D::Float(0.0), "N m s/rad", "soft_speed proportional gain, replacing the design rule's soft_speed_damping * zeta (0: the rule). Checked for stability as top_drive.stiff_p."),
    spec("top_drive.soft_i", nonneg(1.0e15), D::Float(0.0), "N m/rad", "soft_speed integral gain, replacing the design rule's J omega_s^2 (0: the rule). Checked for stability as top_drive.stiff_i."),
    spec("top_drive.stick_slip_frequency", nonneg(1.0e3), D::Float(0.0), "rad/s", "soft_speed design frequency omega_s (I = J omega_s^2 cancels the drive's inertia there); 0: the string's lowest torsional mode with the top clamped and the bit free, computed at start."),
    spec("top_drive.soft_speed_damping", pos(100.0), D::Float(1.0), "-", "soft_speed design: P = this * zeta, zeta the torsional impedance of the top section (1: the drive absorbs the string's torsional waves at omega_s)."),
    spec("top_drive.stall_time", nonneg(1.0e4), D::Float(3.0), "s", "Stall protection: a drive held at its rated torque for at least this long, with the quill's mean speed over that time below top_drive.stall_speed, trips (its torque command goes to 0, the motor coasts) until a speed setpoint or controller other than the one it tripped on arrives (0: never trips)."),
    spec("top_drive.stall_speed", nonneg(1.0e3), D::Float(0.5), "rad/s", "A drive at its torque limit whose quill's mean speed since it reached the limit is below this counts as stalled (5 rpm)."),
    spec("top_drive.z_torque_time_constant", nonneg(1.0e4), D::Float(0.0), "s", "z_torque: time constant of the low-pass mean the string torque is measured against (the slow loop that holds the mean speed); 0: one period of the stick-slip frequency (the absorber acts from there up)."),
    // --- drawworks and auto-driller (issue 13) ---
    spec("drawworks.enabled", Kind::Bool, D::Bool(false), "-", "Model the drawworks (needs top.axial = hook_load): the hook load is then the tension of the drill line, a spring-damper between the drum and the top of the string, and the drum pays out or reels in at a block velocity setpoint (drawworks_command topic), ramped and limited, or at the auto-driller's rate, which holds a WOB setpoint under an ROP limit (off: the hook_load topic sets the force at the top, as in the thesis)."),
    spec("drawworks.line_stiffness", pos(1.0e10), D::Float(2.0e7), "N/m", "Stiffness of the drill line between drum and hook: n E A / L of its falls (10 falls of 1 3/8 in rope, E A about 7e7 N, over 30 m: about 2e7)."),
    spec("drawworks.line_damping", nonneg(1.0e9), D::Float(1.0e5), "N s/m", "Damping of the drill line (a rope only pulls: tension = max(0, k stretch + c stretch rate))."),
    spec("drawworks.mode", Kind::Choice(&["velocity", "auto_driller"]), D::Str("velocity"), "-", "What moves the block: velocity (the block velocity setpoint) or auto_driller (lowers the block to hold the WOB setpoint, never faster than the ROP limit; WOB measured at the surface as tare - hook load); also switched at run time on the drawworks_command topic. See docs/rig.md."),
    spec("drawworks.block_velocity", range(-100.0, 100.0), D::Float(0.0), "m/s", "Initial block velocity setpoint (+ up, hoisting; - lowering)."),
    spec("drawworks.max_block_velocity", pos(100.0), D::Float(1.5), "m/s", "Rated block speed: larger setpoints are rejected."),
    spec("drawworks.max_block_acceleration", pos(100.0), D::Float(0.5), "m/s^2", "The block's velocity ramps at this rate at most (drawworks motor and brake)."),
    spec("drawworks.wob_setpoint", nonneg(1.0e8), D::Float(0.0), "N", "Initial WOB setpoint of the auto-driller."),
    spec("drawworks.rop_limit", nonneg(1.0), D::Float(0.01), "m/s", "Initial ROP limit of the auto-driller: it lowers the block no faster than this (0.01 m/s = 36 m/h)."),
    spec("drawworks.max_wob", pos(1.0e8), D::Float(5.0e5), "N", "Rated WOB setpoint: larger ones are rejected."),
    spec("drawworks.max_rop", pos(1.0), D::Float(0.1), "m/s", "Largest ROP limit a command may set (0.1 m/s = 360 m/h)."),
    spec("drawworks.auto_driller_time_constant", pos(1.0e4), D::Float(5.0), "s", "Auto-driller design: its PI puts the WOB loop's slow pole at 1 / this, the gains computed from the series stiffness of the line and the string and the rock's drillability (docs/rig.md)."),
    spec("drawworks.auto_driller_design_speed", nonneg(1.0e3), D::Float(0.0), "rad/s", "Bit speed the auto-driller's gains assume for the rock's drillability d ROP / d WOB (Detournay law: Omega / (2 pi zeta eps a)); 0: the top drive's speed setpoint with a top drive, else initial.angular_velocity."),
    spec("drawworks.tare", nonneg(1.0e9), D::Float(0.0), "N", "Off-bottom hook load the auto-driller measures WOB against (WOB = tare - hook load); 0: the initial hook load plus the initial WOB, the string's hung weight."),
    // --- surface sensors (issue 13) ---
    spec("sensors.enabled", Kind::Bool, D::Bool(true), "-", "Publish the surface sensors' readings (sensors/torque, sensors/speed, sensors/hook_load, sensors/block_position): each the true value through a first-order lag, with seeded noise, quantised, at its own rate, beside the true value."),
    spec("sensors.seed", Kind::Int { min: 0, max: i64::MAX }, D::Int(1), "-", "Seed of the sensors' noise and dropouts: the same seed, parameters and inputs give the same readings, bit for bit."),
    spec("sensors.torque.rate", Kind::Float { min: 0.0, max: 1.0e5, min_open: true, max_open: false }, D::Float(100.0), "Hz (sim time)", "Surface torque sensor (from the motor current: the drive's torque at the quill): sample rate (on the step grid)."),
    spec("sensors.torque.time_constant", nonneg(1.0e3), D::Float(0.05), "s", "Surface torque sensor (from the motor current: the drive's torque at the quill): first-order filter lag."),
    spec("sensors.torque.resolution", nonneg(1.0e9), D::Float(10.0), "N m", "Surface torque sensor (from the motor current: the drive's torque at the quill): quantisation step (0: none)."),
    spec("sensors.torque.noise", nonneg(1.0e9), D::Float(50.0), "N m", "Surface torque sensor (from the motor current: the drive's torque at the quill): standard deviation of its Gaussian noise."),
    spec("sensors.torque.dropout", range(0.0, 1.0), D::Float(0.0), "-", "Surface torque sensor (from the motor current: the drive's torque at the quill): probability that a sample is lost (not published)."),
    spec("sensors.speed.rate", Kind::Float { min: 0.0, max: 1.0e5, min_open: true, max_open: false }, D::Float(100.0), "Hz (sim time)", "Quill speed (the motor encoder through the gear): sample rate (on the step grid)."),
    spec("sensors.speed.time_constant", nonneg(1.0e3), D::Float(0.01), "s", "Quill speed (the motor encoder through the gear): first-order filter lag."),
    spec("sensors.speed.resolution", nonneg(1.0e9), D::Float(0.001), "rad/s", "Quill speed (the motor encoder through the gear): quantisation step (0: none)."),
    spec("sensors.speed.noise", nonneg(1.0e9), D::Float(0.005), "rad/s", "Quill speed (the motor encoder through the gear): standard deviation of its Gaussian noise."),
    spec("sensors.speed.dropout", range(0.0, 1.0), D::Float(0.0), "-", "Quill speed (the motor encoder through the gear): probability that a sample is lost (not published)."),
    spec("sensors.hook_load.rate", Kind::Float { min: 0.0, max: 1.0e5, min_open: true, max_open: false }, D::Float(10.0), "Hz (sim time)", "Hook load (dead-line sensor): sample rate (on the step grid)."),
    spec("sensors.hook_load.time_constant", nonneg(1.0e3), D::Float(0.5), "s", "Hook load (dead-line sensor): first-order filter lag."),
    spec("sensors.hook_load.resolution", nonneg(1.0e9), D::Float(100.0), "N", "Hook load (dead-line sensor): quantisation step (0: none)."),
    spec("sensors.hook_load.noise", nonneg(1.0e9), D::Float(500.0), "N", "Hook load (dead-line sensor): standard deviation of its Gaussian noise."),
    spec("sensors.hook_load.dropout", range(0.0, 1.0), D::Float(0.0), "-", "Hook load (dead-line sensor): probability that a sample is lost (not published)."),
    spec("sensors.block_position.rate", Kind::Float { min: 0.0, max: 1.0e5, min_open: true, max_open: false }, D::Float(10.0), "Hz (sim time)", "Block position: height of the top of the string (drawworks encoder): sample rate (on the step grid)."),
    spec("sensors.block_position.time_constant", nonneg(1.0e3), D::Float(0.0), "s", "Block position: height of the top of the string (drawworks encoder): first-order filter lag."),
    spec("sensors.block_position.resolution", nonneg(1.0e9), D::Float(0.001), "m", "Block position: height of the top of the string (drawworks encoder): quantisation step (0: none)."),
    spec("sensors.block_position.noise", nonneg(1.0e9), D::Float(0.0005), "m", "Block position: height of the top of the string (drawworks encoder): standard deviation of its Gaussian noise."),
    spec("sensors.block_position.dropout", range(0.0, 1.0), D::Float(0.0), "-", "Block position: height of the top of the string (drawworks encoder): probability that a sample is lost (not published)."),
    // --- downhole sensor sub (issue 13) ---
    spec("downhole.enabled", Kind::Bool, D::Bool(true), "-", "Publish the downhole sensor sub's samples (downhole/high_rate) and the same through mud-pulse telemetry (downhole/telemetry)."),
    spec("downhole.distance_above_bit", nonneg(1.0e5), D::Float(5.0), "m", "Where the sub is: this far above the bit (at most string.length)."),
    spec("downhole.rate", Kind::Float { min: 0.0, max: 1.0e5, min_open: true, max_open: false }, D::Float(500.0), "Hz (sim time)", "Sample rate of downhole/high_rate, on the step grid: every round(1 / (rate time_step)) steps (500 Hz: every 2nd step at 1 ms)."),
    spec("downhole.telemetry_interval", Kind::Float { min: 0.0, max: 1.0e5, min_open: true, max_open: false }, D::Float(12.0), "s", "Telemetry sends one sample every this much sim time (12 s: five a minute)."),
    spec("downhole.acceleration_noise", nonneg(1.0e6), D::Float(0.0), "m/s^2", "Standard deviation of the seeded Gaussian noise on each axis of the sub's accelerometer (0: none; the seed is sensors.seed)."),
    spec("downhole.speed_noise", nonneg(1.0e6), D::Float(0.0), "rad/s", "Standard deviation of the noise on the sub's rotation speed."),
    spec("downhole.bending_noise", nonneg(1.0e9), D::Float(0.0), "N m", "Standard deviation of the noise on the sub's bending moment."),
    spec("downhole.wob_noise", nonneg(1.0e9), D::Float(0.0), "N", "Standard deviation of the noise on the sub's axial compression (downhole WOB)."),
    spec("downhole.tob_noise", nonneg(1.0e9), D::Float(0.0), "N m", "Standard deviation of the noise on the sub's torque (downhole TOB)."),
    spec("downhole.telemetry_dropout", range(0.0, 1.0), D::Float(0.0), "-", "Probability that a telemetry frame is lost on its way up (never published)."),
    spec("downhole.telemetry_latency", nonneg(1.0e5), D::Float(5.0), "s", "A telemetry sample arrives at the surface this much sim time after it was taken."),
    // --- bit boundary ---
    spec("bit.axial", Kind::Choice(&["free", "held", "load", "rock"]), D::Str("free"), "-", "Bit axial condition: free, held (anchor spring), load (constant upward force bit.axial_load, e.g. a WOB), or rock (unilateral contact with the hole bottom and the Detournay bit-rock law)."),
    spec("bit.lateral", Kind::Choice(&["free", "pinned"]), D::Str("free"), "-", "Bit lateral condition: free or pinned to the hole axis."),
    spec("bit.torsional", Kind::Choice(&["free", "held"]), D::Str("free"), "-", "Bit torsional condition: free or held."),
    spec("bit.axial_load", range(-1.0e8, 1.0e8), D::Float(0.0), "N", "Constant upward force on the bit when bit.axial = load (the thesis's 50 kN WOB)."),
    spec("bit.cg_offset", range(-0.5, 0.5), D::Float(0.0), "m", "Lateral offset of the bit body's centre of gravity from the string axis (unbalance; thesis 4.2.3: 0.005)."),
    spec("bit.radius", pos(2.0), D::Float(0.108), "m", "Bit radius a (Detournay law)."),
    // --- rock-bit interaction ---
    spec("rock.thesis_torque.enabled", Kind::Bool, D::Bool(false), "-", "The thesis's resistant torque at the bit (4.2.8): T = (mean + amplitude sin(harmonic * phi_bit)) opposing rotation."),
    spec("rock.thesis_torque.start_time", nonneg(INF), D::Float(2.0), "s", "Sim time at which the thesis torque switches on."),
    spec("rock.thesis_torque.mean", nonneg(1.0e7), D::Float(5000.0), "N m", "Mean resistant torque."),
    spec("rock.thesis_torque.amplitude", nonneg(1.0e7), D::Float(1000.0), "N m", "Amplitude of its harmonic part."),
    spec("rock.thesis_torque.harmonic", Kind::Int { min: 0, max: 100 }, D::Int(3), "-", "Harmonic of the bit's rotation angle (3 for a tri-cone bit)."),
    spec("rock.regularization_speed", pos(100.0), D::Float(0.2), "rad/s", "Speed below which friction-type bit torques fade to zero as tanh(omega/this) (makes reversal smooth)."),
    spec("rock.intrinsic_specific_energy", pos(1.0e10), D::Float(60.0e6), "Pa", "Detournay: intrinsic specific energy epsilon of the rock."),
    spec("rock.cutting_force_ratio", pos(10.0), D::Float(0.6), "-", "Detournay: zeta, ratio of vertical to horizontal cutting force."),
    spec("rock.contact_strength", nonneg(1.0e10), D::Float(60.0e6), "Pa", "Detournay: contact strength sigma under the wear flats."),
    spec("rock.wearflat_length", nonneg(1.0), D::Float(0.001), "m", "Detournay: total wear-flat length l (frictional contact force W_f = sigma a l)."),
    spec("rock.friction_coefficient", nonneg(10.0), D::Float(0.6), "-", "Detournay: friction coefficient mu at the wear flats (the static one, with velocity weakening)."),
    spec("rock.velocity_weakening", Kind::Bool, D::Bool(false), "-", "Velocity-weakening bit friction, the common stick-slip driver: the wear flats' coefficient falls from rock.friction_coefficient at rest to rock.dynamic_friction_coefficient as mu_d + (mu_s - mu_d) exp(-|omega| / rock.weakening_speed)."),
    spec("rock.dynamic_friction_coefficient", nonneg(10.0), D::Float(0.4), "-", "Velocity weakening: the coefficient at speed (mu_d)."),
    spec("rock.weakening_speed", pos(1.0e3), D::Float(1.0), "rad/s", "Velocity weakening: the bit speed over which the coefficient falls by 1/e of the way."),
    spec("rock.bit_geometry", pos(10.0), D::Float(1.0), "-", "Detournay: bit geometry number gamma (T_f = mu gamma a W_f / 2)."),
    spec("rock.contact_stiffness", pos(1.0e13), D::Float(1.0e9), "N/m", "Stiffness of the unilateral bit-rock contact."),
    spec("rock.contact_damping", nonneg(1.0e12), D::Float(1.0e6), "N s/m", "Damping of the bit-rock contact (acts only in contact, never pulls)."),
    // --- stabilizers ---
    spec("stabilizers.depths", Kind::FloatList { min: 0.0, max: 1.0e5 }, D::FloatList(&[20.0, 30.0, 59.0]), "m", "Depths below the top of the string of the stabilizers (empty: none). Increasing, within (0, string.length]."),
    spec("stabilizers.stiffness", pos(1.0e13), D::Float(1.0e9), "N/m", "Lateral contact stiffness of each stabilizer to the hole axis."),
    spec("stabilizers.damping", nonneg(1.0e12), D::Float(2.0e5), "N s/m", "Lateral damping of each stabilizer (in contact)."),
    spec("stabilizers.clearance", nonneg(1.0), D::Float(0.0), "m", "Radial clearance: contact only beyond it (0: the thesis's always-engaged spring)."),
    // --- VARD tool ---
    spec("vard.enabled", Kind::Bool, D::Bool(false), "-", "VARD tool on at start (also commanded at run time)."),
    spec("vard.amplitude", nonneg(1.0e7), D::Float(10000.0), "N", "Axial force amplitude A of A sin(2 pi f t) (thesis: 10 kN)."),
    spec("vard.frequency", nonneg(1.0e4), D::Float(100.0), "Hz", "Frequency f (thesis: 100 Hz). Not given: 100 Hz, or vard.max_frequency if that is lower."),
    spec("vard.depth", nonneg(1.0e5), D::Float(59.0), "m", "Depth of the tool; the force acts on the body containing it, along its axis."),
    spec("vard.max_amplitude", pos(1.0e8), D::Float(100000.0), "N", "Largest amplitude a command may ask for."),
    spec("vard.max_frequency", pos(1.0e5), D::Float(200.0), "Hz", "Largest frequency a command may ask for; at most 0.2/simulation.time_step (5 steps per period). Not given: 200 Hz, or that bound if it is lower (40 Hz at a 5 ms step)."),
    // --- scripted experiment loads ---
    spec("incidents.names", Kind::NameList, D::NameList, "-", "Names of scripted incidents; each name has its own group incidents.<name>.* (see below). They happen at their times, as if injected by the inject_incident service, and are published on the incidents topic."),
    spec("loads.names", Kind::NameList, D::NameList, "-", "Names of scripted loads; each name has its own group loads.<name>.* (see below)."),
    // --- initial state ---
    spec("initial.angular_velocity", range(-1.0e4, 1.0e4), D::Float(0.0), "rad/s", "Initial rotation speed of the whole string about its axis."),
    spec("initial.static_equilibrium", Kind::Bool, D::Bool(false), "-", "Start from the static equilibrium under gravity, mud and end loads (otherwise from the unloaded straight string, as the thesis)."),
    // --- numerics ---
    spec("simulation.time_step", Kind::Float { min: 1.0e-7, max: 0.01, min_open: false, max_open: false }, D::Float(0.001), "s", "Fixed integration step (implicit midpoint rule; chosen for accuracy, see docs/performance.md)."),
    spec("simulation.max_iterations", Kind::Int { min: 1, max: 50 }, D::Int(8), "-", "Largest number of Newton iterations per step."),
    spec("simulation.tolerance", pos(1.0), D::Float(1.0e-9), "m/s, rad/s", "Newton iterations stop when the largest velocity correction is below this."),
    // --- ROS node ---
    spec("node.publish_rate", Kind::Float { min: 0.0, max: 1.0e5, min_open: true, max_open: false }, D::Float(100.0), "Hz (sim time)", "Rate of bit_state, span_lateral_displacement, stabilizer_reactions, wall_contact (with well.wall_contact) and surface_state."),
    spec("node.clock_rate", Kind::Float { min: 0.0, max: 1.0e5, min_open: true, max_open: false }, D::Float(100.0), "Hz (sim time)", "Rate of /clock."),
    spec("node.diagnostics_rate", Kind::Float { min: 0.0, max: 1.0e3, min_open: true, max_open: false }, D::Float(1.0), "Hz (wall time)", "Rate of /diagnostics."),
    spec("node.real_time_factor", nonneg(1.0e6), D::Float(1.0), "-", "Sim seconds per wall second: 1 paces to the wall clock, 0 runs as fast as possible; a positive value must be at least 1e-6 (one sim second per 11.6 wall days). Can be changed while running."),
    spec("node.kpi_window", Kind::Float { min: 0.0, max: 1.0e4, min_open: true, max_open: false }, D::Float(20.0), "s (sim time)", "Sliding window of the drilling_kpis topic (stick-slip index, MSE, bit bounces), over the bit's published samples; longer than a stick-slip period (seconds on a long string)."),
    spec("node.start_paused", Kind::Bool, D::Bool(false), "-", "Start paused (step with the step service)."),
    spec("node.frame_id", Kind::Choice(&["hole"]), D::Str("hole"), "-", "frame_id in the headers: the inertial hole frame, Z up along the hole axis."),
    spec("node.marker_rate", Kind::Float { min: 0.0, max: 1.0e5, min_open: false, max_open: false }, D::Float(10.0), "Hz (sim time)", "Rate of shape_markers (visualization_msgs/MarkerArray for RViz and Foxglove: the deflected string, the stabilizers red in wall contact, their reaction forces, the hole wall at each stabilizer); 0: not published."),
    spec("node.marker_lateral_scale", Kind::Float { min: 1.0, max: 1.0e5, min_open: false, max_open: false }, D::Float(100.0), "-", "Magnification of lateral displacements (and of the hole wall's clearance) in shape_markers; depths are drawn to scale, since millimetres of deflection on tens of metres of string would not show."),
    spec("node.record", Kind::Bool, D::Bool(false), "-", "Record every input and output into a rosbag2 MCAP bag."),
    spec("node.record_path", Kind::Text, D::Str(""), "-", "Bag directory to create (empty: drillstring_<UTC time>)."),
    // --- ROS ---
    spec("use_sim_time", Kind::Bool, D::Bool(false), "-", "ROS's use_sim_time (launch files set it on every node). This node is the clock source: it stamps every output with sim time and publishes /clock whatever the value, so true (what a sim-time system sets) and false are both accepted at start; it is read-only while running."),
];

/// The keys that may change while the node runs (through the parameter
/// services); every other key is read-only there.
pub const RUNTIME_KEYS: &[&str] = &["node.real_time_factor"];

/// Fields of each scripted load `loads.<name>.<field>`.
pub const LOAD_FIELDS: &[Spec] = &[
    spec("kind", Kind::Choice(&["force", "torque"]), D::Str("force"), "-", "A point force at the material point at the given depth, or a torque on the body containing it."),
    spec("profile", Kind::Choice(&["impulse", "step", "harmonic"]), D::Str("impulse"), "-", "impulse: magnitude for duration seconds; step: magnitude from start_time on; harmonic: magnitude sin(2 pi frequency (t - start_time)) from start_time on."),
    spec("depth", nonneg(1.0e5), D::Float(30.0), "m", "Depth of the loaded body along the string."),
    spec("direction", Kind::Choice(&["x", "y", "z"]), D::Str("x"), "-", "Inertial direction of the force or torque axis."),
    spec("magnitude", range(-1.0e9, 1.0e9), D::Float(0.0), "N or N m", "Magnitude."),
    spec("start_time", nonneg(INF), D::Float(0.0), "s", "Sim time at which the load starts."),
    spec("duration", nonneg(INF), D::Float(0.01), "s", "Duration of an impulse."),
    spec("frequency", nonneg(1.0e5), D::Float(0.0), "Hz", "Frequency of a harmonic load."),
];

/// Fields of each string section `string.sections.<name>.<field>`.
pub const SECTION_FIELDS: &[Spec] = &[
    spec("kind", Kind::Choice(SECTION_KINDS), D::Str("collar"), "-", "What the section is (drill_pipe, heavy_weight, collar, stabilizer, mwd, motor, jar, crossover, bit_sub, other): a label for outputs and tools; the physics comes from the fields below."),
    spec("length", pos(1.0e5), D::Float(10.0), "m", "Length of the section."),
    spec("segment_length", pos(1.0e4), D::Float(2.0), "m", "Target body length in this section (e.g. 10 m in pipe, 1-2 m in the BHA): it gets round(length / segment_length) equal bodies (at least one); must not exceed the section's length."),
    spec("outer_diameter", pos(5.0), D::Float(0.2), "m", "Outer diameter of the tube."),
    spec("inner_diameter", nonneg(5.0), D::Float(0.08), "m", "Inner (bore) diameter; below the outer diameter."),
    spec("tool_joint_diameter", nonneg(5.0), D::Float(0.0), "m", "Outer diameter of the tool joints (0: none); at least the outer diameter. Where the section touches the wall."),
    spec("mass_per_length", nonneg(1.0e5), D::Float(0.0), "kg/m", "Adjusted mass per metre including tool joints, as pipe tables give it (0: the tube's density x area). Buoyancy displaces mass_per_length / density of steel."),
    spec("density", pos(1.0e5), D::Float(7860.0), "kg/m^3", "Density of the steel."),
    spec("youngs_modulus", pos(1.0e13), D::Float(210.0e9), "Pa", "Young's modulus E."),
    spec("poisson_ratio", Kind::Float { min: -1.0, max: 0.5, min_open: true, max_open: true }, D::Float(0.3), "-", "Poisson's ratio."),
    spec("shear_modulus", nonneg(1.0e13), D::Float(0.0), "Pa", "Shear modulus G; 0 derives it from E and nu."),
];

/// Fields of each scripted incident `incidents.<name>.<field>` (the same
/// fields as the inject_incident service's request).
pub const INCIDENT_FIELDS: &[Spec] = &[
    spec("time", nonneg(INF), D::Float(0.0), "s", "Sim time at which the incident happens (on the step grid)."),
    spec("kind", Kind::Choice(INCIDENT_KINDS), D::Str("formation_change"), "-", "formation_change (value: rock strength factor), stuck_bit (value: holding torque, 0 = until free_bit), free_bit, lateral_impulse (value: impulse N s at depth, in direction), friction_change (value: bit friction factor), sensor_failure (sensor, failure; value: drift rate per second), sensor_repair (sensor). See docs/rig.md."),
    spec("value", range(-1.0e9, 1.0e9), D::Float(1.0), "-", "The incident's magnitude; its unit depends on kind."),
    spec("depth", nonneg(1.0e5), D::Float(0.0), "m", "lateral_impulse: depth along the string of the body struck."),
    spec("direction", range(-1.0e3, 1.0e3), D::Float(0.0), "rad", "lateral_impulse: direction of the impulse in the horizontal plane, from +X towards +Y."),
    spec("sensor", Kind::Choice(&["torque", "speed", "hook_load", "block_position"]), D::Str("torque"), "-", "sensor_failure, sensor_repair: which surface sensor."),
    spec("failure", Kind::Choice(&["frozen", "drift", "dropout"]), D::Str("frozen"), "-", "sensor_failure: frozen (repeats its last reading), drift (adds value per second from now), dropout (publishes nothing)."),
];

/// The kinds of incident.
pub const INCIDENT_KINDS: &[&str] = &[
    "formation_change",
    "stuck_bit",
    "free_bit",
    "lateral_impulse",
    "friction_change",
    "sensor_failure",
    "sensor_repair",
];

/// The kinds of string section.
pub const SECTION_KINDS: &[&str] = &[
    "drill_pipe",
    "heavy_weight",
    "collar",
    "stabilizer",
    "mwd",
    "motor",
    "jar",
    "crossover",
    "bit_sub",
    "other",
];

/// A named group of keys: `<prefix>.names` lists the members, each with
/// the fields `<prefix>.<name>.<field>`.
#[derive(Debug, Clone, Copy)]
pub struct Group {
    pub prefix: &'static str,
    pub fields: &'static [Spec],
    /// What one member is, for messages ("a scripted load").
    pub member: &'static str,
}

impl Group {
    /// The key listing the members.
    pub fn names_key(&self) -> String {
        format!("{}.names", self.prefix)
    }
}

/// The scripted loads: `loads.names`, `loads.<name>.*`.
pub const LOADS: Group = Group {
    prefix: "loads",
    fields: LOAD_FIELDS,
    member: "a scripted load",
};

/// The string's sections: `string.sections.names`, `string.sections.<name>.*`.
pub const SECTIONS: Group = Group {
    prefix: "string.sections",
    fields: SECTION_FIELDS,
    member: "a string section",
};

/// The scripted incidents: `incidents.names`, `incidents.<name>.*`.
pub const INCIDENTS: Group = Group {
    prefix: "incidents",
    fields: INCIDENT_FIELDS,
    member: "a scripted incident",
};

/// The named groups of the schema.
pub const GROUPS: &[Group] = &[LOADS, SECTIONS, INCIDENTS];

/// The spec of a fixed key, if it is one.
pub fn find(key: &str) -> Option<&'static Spec> {
    SPECS.iter().find(|s| s.key == key)
}

/// The group whose member `key` would belong to, with the member's name
/// and the field (`loads.kick.depth` -> loads, "kick", "depth").
pub fn group_of(key: &str) -> Option<(&'static Group, &str, &str)> {
    GROUPS.iter().find_map(|g| {
        let rest = key.strip_prefix(g.prefix)?.strip_prefix('.')?;
        let (name, field) = rest.split_once('.')?;
        Some((g, name, field))
    })
}

/// Human-readable allowed range of a spec.
pub fn allowed(kind: &Kind) -> String {
    match kind {
        Kind::Float {
            min,
            max,
            min_open,
            max_open,
        } => {
            // An infinite bound is never allowed (values must be finite).
            let lo = if *min_open || min.is_infinite() {
                "("
            } else {
                "["
            };
            let hi = if *max_open || max.is_infinite() {
                ")"
            } else {
                "]"
            };
            format!("a double in {lo}{}, {}{hi}", fmt_num(*min), fmt_num(*max))
        }
        Kind::Int { min, max } => format!("an integer in [{min}, {max}]"),
        Kind::Bool => "true or false".into(),
        Kind::Text => "a string".into(),
        Kind::Choice(c) => format!("one of {}", c.join(", ")),
        Kind::FloatList { min, max } => {
            format!(
                "a list of doubles in [{}, {}]",
                fmt_num(*min),
                fmt_num(*max)
            )
        }
        Kind::NameList => "a list of names ([A-Za-z][A-Za-z0-9_]*)".into(),
    }
}

fn fmt_num(x: f64) -> String {
    if x.is_infinite() {
        if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{x:?}")
    }
}

/// Default shown in the docs.
pub fn default_text(d: &DefaultValue) -> String {
    match d {
        DefaultValue::Float(x) => format!("{x:?}"),
        DefaultValue::Int(i) => i.to_string(),
        DefaultValue::Bool(b) => b.to_string(),
        DefaultValue::Str(s) => format!("`{s}`"),
        DefaultValue::FloatList(v) => format!("{v:?}"),
        DefaultValue::NameList => "[]".into(),
    }
}

/// The parameter table of `docs/parameters.md`, generated from the schema
/// (a test keeps the committed file equal to this).
pub fn markdown_table() -> String {
    let mut out = String::new();
    out.push_str("| key | type / allowed | unit | default | meaning |\n");
    out.push_str("|---|---|---|---|---|\n");
    for s in SPECS {
        out.push_str(&row(s.key, s));
    }
    for g in GROUPS {
        for s in g.fields {
            out.push_str(&row(&format!("{}.<name>.{}", g.prefix, s.key), s));
        }
    }
    out
}

fn row(key: &str, s: &Spec) -> String {
    format!(
        "| `{}` | {} | {} | {} | {} |\n",
        key,
        allowed(&s.kind),
        s.unit,
        default_text(&s.default),
        s.doc
    )
}
