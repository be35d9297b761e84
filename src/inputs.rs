//! Run-time inputs of the simulator (what a rig actuates and what the VARD
//! tool is told) and their validation: a rejected command names the field,
//! the value and the allowed range, and leaves the last good input in force.

use thiserror::Error;

use crate::params::{DriveController, HoistMode, Params};
use crate::rig::top_drive::UnstableControllers;
use crate::rig::{DriveCommand, HoistCommand, TopDrive};

/// The VARD tool command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VardCommand {
    pub enabled: bool,
    /// Force amplitude (N).
    pub amplitude: f64,
    /// Frequency (Hz).
    pub frequency: f64,
}

/// Inputs latched by the simulator and applied from the next step on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Surface torque about +Z (N m), used when the top is driven.
    pub surface_torque: f64,
    /// Hook load (N), used when the top hangs on the hook.
    pub hook_load: f64,
    pub vard: VardCommand,
    /// The top drive's controller and speed setpoint (with a top drive).
    pub drive: DriveCommand,
    /// The drawworks' mode and setpoints (with a drawworks).
    pub hoist: HoistCommand,
}

impl Inputs {
    /// The inputs a parameter set starts with.
    pub fn initial(p: &Params) -> Inputs {
        Inputs {
            surface_torque: p.top.surface_torque,
            hook_load: p.top.hook_load,
            vard: VardCommand {
                enabled: p.vard.enabled,
                amplitude: p.vard.amplitude,
                frequency: p.vard.frequency,
            },
            drive: DriveCommand {
                controller: p.top_drive.controller,
                setpoint: p.top_drive.speed_setpoint,
                acceleration: 0.0,
            },
            hoist: HoistCommand {
                mode: p.drawworks.mode,
                velocity: p.drawworks.block_velocity,
                wob: p.drawworks.wob_setpoint,
                rop: p.drawworks.rop_limit,
            },
        }
    }
}

impl Inputs {
    /// No surface torque, the VARD tool off, the given hook load: what a
    /// static solve or a linearisation holds the string with.
    pub fn quiet(hook_load: f64) -> Inputs {
        Inputs {
            surface_torque: 0.0,
            hook_load,
            vard: VardCommand {
                enabled: false,
                amplitude: 0.0,
                frequency: 0.0,
            },
            drive: DriveCommand {
                controller: DriveController::Torque,
                setpoint: 0.0,
                acceleration: 0.0,
            },
            hoist: HoistCommand {
                mode: HoistMode::Velocity,
                velocity: 0.0,
                wob: 0.0,
                rop: 0.0,
            },
        }
    }
}

/// A command refused by validation.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("rejected {field} = {value}: allowed is {allowed}")]
pub struct InputError {
    /// The message field, e.g. `surface_torque.torque`.
    pub field: String,
    pub value: String,
    pub allowed: String,
}

/// Limits that commands are checked against (rated capacities).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputLimits {
    pub max_surface_torque: f64,
    pub max_hook_load: f64,
    pub max_vard_amplitude: f64,
    pub max_vard_frequency: f64,
    /// The rated quill speed and ramp, if there is a top drive to take a
    /// setpoint.
    pub drive: Option<DriveLimits>,
    /// The rated block speed, WOB setpoint and ROP limit, if there is a
    /// drawworks to take a command.
    pub hoist: Option<HoistLimits>,
}

/// The top drive's rated speed (rad/s) and acceleration (rad/s^2), and
/// the controllers whose gains would make its loop unstable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveLimits {
    pub max_speed: f64,
    pub max_acceleration: f64,
    pub unstable: UnstableControllers,
}

/// The drawworks' rated limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoistLimits {
    pub max_velocity: f64,
    pub max_wob: f64,
    pub max_rop: f64,
}

impl InputLimits {
    pub fn new(p: &Params) -> InputLimits {
        InputLimits {
            max_surface_torque: p.top.max_surface_torque,
            max_hook_load: p.top.max_hook_load,
            max_vard_amplitude: p.vard.max_amplitude,
            max_vard_frequency: p.vard.max_frequency,
            drive: p.top_drive.enabled.then_some(DriveLimits {
                max_speed: p.top_drive.max_speed,
                max_acceleration: p.top_drive.max_acceleration,
                unstable: UnstableControllers::default(),
            }),
            hoist: p.drawworks.enabled.then_some(HoistLimits {
                max_velocity: p.drawworks.max_block_velocity,
                max_wob: p.drawworks.max_wob,
                max_rop: p.drawworks.max_rop,
            }),
        }
    }

    /// The limits with the top drive's unstable controllers (from the
    /// model, which checks the gains) refused as switch targets.
    pub fn with_drive(mut self, td: Option<&TopDrive>) -> InputLimits {
        if let (Some(d), Some(td)) = (&mut self.drive, td) {
            d.unstable = td.unstable;
        }
        self
    }

    /// Checks a surface torque command (N m).
    pub fn surface_torque(&self, field: &str, torque: f64) -> Result<f64, InputError> {
        within(
            field,
            torque,
            -self.max_surface_torque,
            self.max_surface_torque,
            "N m",
        )
    }

    /// Checks a speed setpoint (rad/s), the ramp it asks for (rad/s^2, 0:
    /// the rated one) and the controller it names (empty: keep the current
    /// one).
    pub fn speed_setpoint(
        &self,
        prefix: &str,
        speed: f64,
        acceleration: f64,
        controller: &str,
    ) -> Result<(), InputError> {
        let Some(DriveLimits {
            max_speed: max,
            max_acceleration,
            unstable,
        }) = self.drive
        else {
            return Err(InputError {
                field: format!("{prefix}.speed"),
                value: format!("{speed:?}"),
                allowed: "no setpoint: this run has no top drive (top_drive.enabled = false); the surface_torque topic drives the top".into(),
            });
        };
        within(&format!("{prefix}.speed"), speed, -max, max, "rad/s")?;
        within(
            &format!("{prefix}.acceleration"),
            acceleration,
            0.0,
            max_acceleration,
            "rad/s^2 (the rated top_drive.max_acceleration; 0: ramp at it)",
        )?;
        if controller.is_empty() {
            return Ok(());
        }
        let field = format!("{prefix}.controller");
        let chosen = match DriveController::from_name(controller) {
            Some(c) => c,
            None => {
                let names: Vec<&str> = DriveController::NAMES.iter().map(|(n, _)| *n).collect();
                return Err(InputError {
                    field,
                    value: format!("{controller:?}"),
                    allowed: format!(
                        "one of {}, or empty to keep the current one",
                        names.join(", ")
                    ),
                });
            }
        };
        if let Some(u) = unstable.of(chosen) {
            let band = u.band_text();
            return Err(InputError {
                field,
                value: format!("{controller:?}"),
                allowed: format!(
                    "a controller whose gains keep the drive's speed loop stable: this one's design gains on this string, P = {:.6e} N m s/rad and I = {:.6e} N m/rad, make it unstable ({band}; set the top_drive gains, see docs/rig.md)",
                    u.gains.p, u.gains.i
                ),
            });
        }
        Ok(())
    }

    /// Checks a hook load command (N): a cable pulls, it cannot push.
    /// With a drawworks the line's tension is the hook load, and the
    /// command is refused.
    pub fn hook_load(&self, field: &str, load: f64) -> Result<f64, InputError> {
        if self.hoist.is_some() {
            return Err(InputError {
                field: field.to_string(),
                value: format!("{load:?}"),
                allowed: "no hook load: this run has a drawworks (drawworks.enabled = true), whose drill line carries the string; the drawworks_command topic moves the block".into(),
            });
        }
        within(field, load, 0.0, self.max_hook_load, "N")
    }

    /// Checks a drawworks command: the mode it names (empty: keep the
    /// current one), the block velocity (m/s), the WOB setpoint (N) and
    /// the ROP limit (m/s), each against its rated limit.
    pub fn drawworks(
        &self,
        prefix: &str,
        mode: &str,
        velocity: f64,
        wob: f64,
        rop: f64,
    ) -> Result<(), InputError> {
        let Some(l) = self.hoist else {
            return Err(InputError {
                field: format!("{prefix}.mode"),
                value: format!("{mode:?}"),
                allowed: "no command: this run has no drawworks (drawworks.enabled = false); the hook_load topic sets the force at the top".into(),
            });
        };
        if !mode.is_empty() && HoistMode::from_name(mode).is_none() {
            return Err(InputError {
                field: format!("{prefix}.mode"),
                value: format!("{mode:?}"),
                allowed: "one of velocity, auto_driller, or empty to keep the current one".into(),
            });
        }
        within(
            &format!("{prefix}.block_velocity"),
            velocity,
            -l.max_velocity,
            l.max_velocity,
            "m/s",
        )?;
        within(&format!("{prefix}.wob"), wob, 0.0, l.max_wob, "N")?;
        within(&format!("{prefix}.rop"), rop, 0.0, l.max_rop, "m/s")?;
        Ok(())
    }

    /// Checks a VARD command.
    pub fn vard(&self, prefix: &str, cmd: VardCommand) -> Result<VardCommand, InputError> {
        within(
            &format!("{prefix}.amplitude"),
            cmd.amplitude,
            0.0,
            self.max_vard_amplitude,
            "N",
        )?;
        within(
            &format!("{prefix}.frequency"),
            cmd.frequency,
            0.0,
            self.max_vard_frequency,
            "Hz",
        )?;
        Ok(cmd)
    }
}

fn within(field: &str, x: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, InputError> {
    if x.is_finite() && x >= lo && x <= hi {
        Ok(x)
    } else {
        Err(InputError {
            field: field.to_string(),
            value: format!("{x:?}"),
            allowed: format!("a finite value in [{lo:?}, {hi:?}] {unit}"),
        })
    }
}
