//! The top drive: its inertia at the quill (added to the top body), the
//! motor's torque loop (a first-order lag behind the command, limited to the
//! rated torque) and the speed controllers that set the command, sampled
//! once per simulation step with the torque held over the step, as a
//! drive's digital speed loop is.
//!
//! Controllers (quill side; Omega the quill speed, T_s the string torque
//! at the top, J the drive's inertia, zeta the pipe's torsional impedance,
//! omega_s the stick-slip frequency):
//! - `stiff_pi`: T = P e + I int e, e = Omega_ref - Omega, with
//!   P = J omega_b, I = J omega_b^2 / 4: the conventional stiff drive,
//!   which reflects torsional waves back down the string.
//! - `soft_speed` (Kyllingstad & Nessjøen 2009, SPE/IADC 119660): the same
//!   PI with I = J omega_s^2, which cancels the drive's inertia at omega_s,
//!   and P = d zeta, so at omega_s the drive is a damper of impedance
//!   d zeta (d = 1 absorbs the wave).
//! - `z_torque` (impedance matching; Dwars 2015, SPE/IADC 173045): the
//!   stiff loop tracks Omega_ref = Omega_set - (T_s - mean T_s) / zeta, so
//!   the top behaves as an endless pipe above the string (no reflection);
//!   the slow mean of T_s holds the mean speed at the setpoint.
//!
//! Gains set in the parameters (`top_drive.stiff_p`, ...) replace the
//! design rule's; either way they are checked against the drive's own
//! sampled loop (`drive_loop`) and refused, with the stable range named,
//! when they would make it unstable.
//!
//! Every controller ramps its setpoint at the rated acceleration (or a
//! slower rate a setpoint asks for), stops
//! integrating while the command is at the torque limit (anti-windup), and
//! takes over without a jump in torque when switched to at run time.
//!
//! Stall protection: held at the rated torque for at least the stall time
//! with the quill's mean speed over that time below the stall speed (the
//! quill may swing on the wound-up string meanwhile), the drive trips
//! (command 0, the motor coasts) until it is given a command other than
//! the one it tripped on.

use crate::model::Chain;
use crate::params::{DriveController, ParamError, TopDriveParams};

use super::design;
use super::drive_loop::DriveLoop;

/// Gains of a PI speed controller (N m s/rad and N m/rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiGains {
    pub p: f64,
    pub i: f64,
}

/// The top drive, resolved once from the parameters and the string.
#[derive(Debug, Clone, PartialEq)]
pub struct TopDrive {
    /// Inertia at the quill (kg m^2), motor reflected through the gear.
    pub inertia: f64,
    pub gear_ratio: f64,
    /// Torque loop lag (s) and the rated torque at the quill (N m).
    pub torque_time_constant: f64,
    pub max_torque: f64,
    pub max_speed: f64,
    pub max_acceleration: f64,
    /// Torsional impedance of the pipe at the top (N m s/rad).
    pub impedance: f64,
    /// The stick-slip frequency the soft controller is tuned at (rad/s).
    pub stick_slip_frequency: f64,
    pub stiff: PiGains,
    pub soft: PiGains,
    /// Time constant of z_torque's mean string torque (s).
    pub z_torque_time_constant: f64,
    /// Stall protection: the time at the limit below the speed before it
    /// trips (s, 0: never), and that speed (rad/s).
    pub stall_time: f64,
    pub stall_speed: f64,
    /// The design rules' gains of the controllers not in use at the start
    /// that would make the loop unstable.
    pub unstable: UnstableControllers,
}

/// A controller's gains that make the drive's loop unstable, and the band
/// of P that would be stable with their I (none if no P is).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnstableGains {
    pub gains: PiGains,
    pub band: Option<(f64, f64)>,
}

impl UnstableGains {
    /// What P would do with these gains' I.
    pub fn band_text(&self) -> String {
        match self.band {
            Some((lo, hi)) => {
                format!("with that I the loop is stable for P in ({lo:.6e}, {hi:.6e}) N m s/rad")
            }
            None => "no P is stable with that I".to_string(),
        }
    }
}

/// The gain sets that make the loop unstable: the stiff one (stiff_pi
/// and z_torque's inner loop) and the soft one (soft_speed).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UnstableControllers {
    pub stiff: Option<UnstableGains>,
    pub soft: Option<UnstableGains>,
}

impl UnstableControllers {
    /// The gains of controller `c` if they make the loop unstable (a
    /// switch to it is then refused).
    pub fn of(&self, c: DriveController) -> Option<UnstableGains> {
        match c {
            DriveController::Torque => None,
            DriveController::StiffPi | DriveController::ZTorque => self.stiff,
            DriveController::SoftSpeed => self.soft,
        }
    }
}

/// What the rig asks of the drive (latched with the other inputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveCommand {
    pub controller: DriveController,
    /// Quill speed setpoint (rad/s).
    pub setpoint: f64,
    /// The rate to ramp to it (rad/s^2, at most the rated one; 0: rated).
    pub acceleration: f64,
}

/// The drive's own state: part of the simulator's state, so that a
/// snapshot or a reset replays it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveState {
    /// Torque the motor delivers at the quill (N m) and its command.
    pub torque: f64,
    pub command: f64,
    /// The PI's integral term (N m).
    pub integral: f64,
    /// The setpoint after the ramp limit (rad/s).
    pub setpoint: f64,
    /// z_torque's slow mean of the string torque (N m).
    pub torque_mean: f64,
    /// The controller of the last step (a change is a switch).
    pub controller: DriveController,
    /// Whether the command was at the torque limit in the last step.
    pub saturated: bool,
    /// How long it has been at the torque limit (s), the quill's rotation
    /// meanwhile (rad), and the command it tripped on.
    pub stalled_for: f64,
    pub stall_angle: f64,
    pub tripped: Option<DriveCommand>,
}

impl DriveState {
    /// At rest or spinning at `omega` with no torque, under `controller`.
    pub fn initial(controller: DriveController, omega: f64, torque: f64) -> DriveState {
        DriveState {
            torque,
            command: torque,
            integral: torque,
            setpoint: omega,
            torque_mean: 0.0,
            controller,
            saturated: false,
            stalled_for: 0.0,
            stall_angle: 0.0,
            tripped: None,
        }
    }
}

impl TopDrive {
    /// The drive for `p` on `chain` (the chain without the drive's inertia),
    /// its speed loop sampled every `time_step` s; refused if the gains
    /// (set or from the rules) make that loop unstable.
    pub fn new(
        p: &TopDriveParams,
        max_torque: f64,
        chain: &Chain,
        time_step: f64,
    ) -> Result<TopDrive, ParamError> {
        let j = p.inertia();
        let zeta = design::torsional_impedance(chain);
        let omega_s = if p.stick_slip_frequency > 0.0 {
            p.stick_slip_frequency
        } else {
            design::clamped_free_torsional_frequency(chain)
        };
        let z_tau = if p.z_torque_time_constant > 0.0 {
            p.z_torque_time_constant
        } else {
            2.0 * std::f64::consts::PI / omega_s
        };
        let or = |given: f64, rule: f64| if given > 0.0 { given } else { rule };
        let stiff_rule = |wb: f64| PiGains {
            p: or(p.stiff_p, j * wb),
            i: or(p.stiff_i, j * wb * wb / 4.0),
        };
        let stiff = stiff_rule(p.stiff_bandwidth);
        let soft = PiGains {
            p: or(p.soft_p, p.soft_speed_damping * zeta),
            i: or(p.soft_i, j * omega_s * omega_s),
        };
        let drive_loop = DriveLoop {
            inertia: j + chain.bodies[0].segment.polar_inertia,
            torque_time_constant: p.torque_time_constant,
            time_step,
        };
        // Both rule gains scale with the bandwidth, stable as it goes to 0.
        // Both rule gains scale with the bandwidth, stable as it goes to 0.
        let stiff_hint = |_| {
            if p.stiff_i > 0.0 {
                "the design P = J stiff_bandwidth; set top_drive.stiff_p inside the band"
                    .to_string()
            } else {
                format!(
                    "the largest stable top_drive.stiff_bandwidth is {:.6e} rad/s",
                    drive_loop.max_scale(p.stiff_bandwidth, stiff_rule)
                )
            }
        };
        let soft_hint = |(lo, hi): (f64, f64)| {
            format!(
                "P = top_drive.soft_speed_damping * {zeta:.6e} (the pipe's impedance) is stable for soft_speed_damping in ({:.6e}, {:.6e})",
                lo / zeta,
                hi / zeta
            )
        };
        let stiff_check = check_gains(
            &drive_loop,
            stiff,
            [
                gain("stiff_p", p.stiff_p, "stiff_bandwidth", p.stiff_bandwidth),
                gain("stiff_i", p.stiff_i, "stiff_bandwidth", p.stiff_bandwidth),
            ],
            &stiff_hint,
        );
        let soft_check = check_gains(
            &drive_loop,
            soft,
            [
                gain(
                    "soft_p",
                    p.soft_p,
                    "soft_speed_damping",
                    p.soft_speed_damping,
                ),
                gain("soft_i", p.soft_i, "stick_slip_frequency", omega_s),
            ],
            &soft_hint,
        );
        // Gains set by hand must be stable, and so must the gains of the
        // controller the run starts with; a rule's gains for a controller
        // not in use only refuse a switch to it.
        let mut unstable = UnstableControllers::default();
        let uses = |c: DriveController| p.controller == c;
        for (check, given, in_use, slot) in [
            (
                stiff_check,
                p.stiff_p > 0.0 || p.stiff_i > 0.0,
                uses(DriveController::StiffPi) || uses(DriveController::ZTorque),
                &mut unstable.stiff,
            ),
            (
                soft_check,
                p.soft_p > 0.0 || p.soft_i > 0.0,
                uses(DriveController::SoftSpeed),
                &mut unstable.soft,
            ),
        ] {
            if let Some((error, gains)) = check {
                if given || in_use {
                    return Err(error);
                }
                *slot = Some(gains);
            }
        }
        Ok(TopDrive {
            inertia: j,
            gear_ratio: p.gear_ratio,
            torque_time_constant: p.torque_time_constant,
            max_torque,
            max_speed: p.max_speed,
            max_acceleration: p.max_acceleration,
            impedance: zeta,
            stick_slip_frequency: omega_s,
            stiff,
            soft,
            z_torque_time_constant: z_tau,
            stall_time: p.stall_time,
            stall_speed: p.stall_speed,
            unstable,
        })
    }

    /// The reflection coefficient of torsional waves at the top for a PI
    /// drive of gains `g` at frequency `w`: (zeta - Z) / (zeta + Z), Z the
    /// drive's impedance P + I / (i w) + i w J (0: absorbed; modulus 1:
    /// all reflected). Returned as its modulus.
    pub fn reflection(&self, g: PiGains, w: f64) -> f64 {
        let (re, im) = (g.p, w * self.inertia - g.i / w);
        let z = self.impedance;
        (((z - re).powi(2) + im * im) / ((z + re).powi(2) + im * im)).sqrt()
    }

    /// One step of the drive: from the command, the quill speed `omega` and
    /// the string torque at the top `string_torque` at the step's start,
    /// the torque the motor holds over the step of length `h` (N m, at the
    /// quill). `torque_input` is the surface torque input, the command of
    /// the `torque` controller.
    pub fn update(
        &self,
        st: &mut DriveState,
        cmd: DriveCommand,
        torque_input: f64,
        omega: f64,
        string_torque: f64,
        h: f64,
    ) -> f64 {
        let switched = cmd.controller != st.controller;
        st.controller = cmd.controller;
        if cmd.controller == DriveController::Torque {
            // The speed loop is outside; the ramp follows the quill so that
            // a switch to a speed controller starts from the speed it finds.
            st.setpoint = omega;
        } else {
            let rate = if cmd.acceleration > 0.0 {
                cmd.acceleration.min(self.max_acceleration)
            } else {
                self.max_acceleration
            };
            let step = rate * h;
            st.setpoint += (cmd.setpoint - st.setpoint).clamp(-step, step);
        }
        if switched || cmd.controller != DriveController::ZTorque {
            st.torque_mean = string_torque;
        }
        let gains = match cmd.controller {
            DriveController::SoftSpeed => self.soft,
            _ => self.stiff,
        };
        let raw = match cmd.controller {
            DriveController::Torque => torque_input,
            c => {
                let reference = if c == DriveController::ZTorque {
                    let a = 1.0 - (-h / self.z_torque_time_constant).exp();
                    st.torque_mean += a * (string_torque - st.torque_mean);
                    st.setpoint - (string_torque - st.torque_mean) / self.impedance
                } else {
                    st.setpoint
                };
                let e = reference - omega;
                if switched {
                    // Bumpless: the integral takes the command over.
                    st.integral = st.command - gains.p * e;
                }
                let unsaturated = gains.p * e + st.integral + gains.i * e * h;
                // Integrate only while that does not push further into the limit.
                if unsaturated.abs() <= self.max_torque || unsaturated.signum() != e.signum() {
                    st.integral += gains.i * e * h;
                }
                gains.p * e + st.integral
            }
        };
        let mut command = raw.clamp(-self.max_torque, self.max_torque);
        st.saturated = command != raw;
        if command.abs() >= self.max_torque {
            st.stalled_for += h;
            st.stall_angle += omega * h;
        } else {
            st.stalled_for = 0.0;
            st.stall_angle = 0.0;
        }
        if st.tripped.is_some_and(|on| on != cmd) {
            // Re-armed by a new command: the integral starts from rest.
            st.tripped = None;
            st.integral = 0.0;
            st.stalled_for = 0.0;
            st.stall_angle = 0.0;
        }
        if self.stall_time > 0.0
            && st.stalled_for >= self.stall_time
            && st.stall_angle.abs() < self.stall_speed * st.stalled_for
        {
            st.tripped = Some(cmd);
        }
        if st.tripped.is_some() {
            command = 0.0;
            st.integral = 0.0;
        }
        st.command = command;
        let a = if self.torque_time_constant > 0.0 {
            1.0 - (-h / self.torque_time_constant).exp()
        } else {
            1.0
        };
        st.torque += a * (command - st.torque);
        st.torque
    }
}

/// Where one gain came from: its own key and value (0: not set), and the
/// design rule's key and value it was computed from otherwise.
struct Gain {
    key: &'static str,
    value: f64,
    rule_key: &'static str,
    rule_value: f64,
}

fn gain(key: &'static str, value: f64, rule_key: &'static str, rule_value: f64) -> Gain {
    Gain {
        key,
        value,
        rule_key,
        rule_value,
    }
}

impl Gain {
    fn given(&self) -> bool {
        self.value > 0.0
    }

    /// The parameter to name: the gain's own if set, else its rule's.
    fn refuse(&self, reason: String) -> ParamError {
        let (key, value) = if self.given() {
            (self.key, self.value)
        } else {
            (self.rule_key, self.rule_value)
        };
        ParamError::Invalid {
            key: format!("top_drive.{key}"),
            value: format!("{value:?}"),
            reason,
        }
    }
}

/// Refuses gains `g` (P from `keys[0]`, I from `keys[1]`) that make the
/// drive's loop unstable, naming the parameter to change and how far:
/// the largest stable I for the P if the I was set and the P is stable
/// alone, else the stable band of P for the I (with `rule_hint` on it when
/// the P came from the design rule), else the I, which no P can hold.
/// The refusal (none if stable) comes with the gains and their band.
fn check_gains(
    l: &DriveLoop,
    g: PiGains,
    keys: [Gain; 2],
    rule_hint: &dyn Fn((f64, f64)) -> String,
) -> Option<(ParamError, UnstableGains)> {
    if l.is_stable(g) {
        return None;
    }
    let unstable = UnstableGains {
        gains: g,
        band: l.p_range(g.i),
    };
    Some((refusal(l, unstable, keys, rule_hint), unstable))
}

/// The error for `u`, named as `check_gains` says.
fn refusal(
    l: &DriveLoop,
    u: UnstableGains,
    [kp, ki]: [Gain; 2],
    rule_hint: &dyn Fn((f64, f64)) -> String,
) -> ParamError {
    let g = u.gains;
    let what = format!(
        "with P = {:.6e} N m s/rad and I = {:.6e} N m/rad the top drive's speed loop, sampled every {} s with a torque lag of {} s on {:.6e} kg m^2, is unstable (spectral radius {:.6})",
        g.p,
        g.i,
        l.time_step,
        l.torque_time_constant,
        l.inertia,
        l.spectral_radius(g)
    );
    if ki.given() {
        if let Some(max) = l.max_i(g.p) {
            return ki.refuse(format!(
                "{what}; with that P the largest stable I is {max:.6e} N m/rad"
            ));
        }
    }
    match u.band {
        Some(band) => {
            let hint = if kp.given() {
                String::new()
            } else {
                format!(" ({})", rule_hint(band))
            };
            kp.refuse(format!("{what}; {}{hint}", u.band_text()))
        }
        None => ki.refuse(format!("{what}; {}", u.band_text())),
    }
}
