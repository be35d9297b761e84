//! The node's `/diagnostics` status and its one-line terminal status, both
//! made from the physics loop's live figures and the input counters.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::bag::recorder::RecordSender;
use crate::msgs::convert::stamp;
use crate::msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use crate::msgs::std_msgs::Header;
use crate::realtime::{LoopStatus, RunState};

/// Counts of refused commands, per input topic.
#[derive(Debug, Default)]
pub struct Rejections {
    pub surface_torque: AtomicU64,
    pub hook_load: AtomicU64,
    pub vard_command: AtomicU64,
    pub speed_setpoint: AtomicU64,
    pub drawworks_command: AtomicU64,
    /// Samples (on any input topic) that did not decode as their type;
    /// also counted in their topic's counter.
    pub undecodable: AtomicU64,
    pub accepted: AtomicU64,
}

impl Rejections {
    pub fn total(&self) -> u64 {
        self.surface_torque.load(Ordering::Relaxed)
            + self.hook_load.load(Ordering::Relaxed)
            + self.vard_command.load(Ordering::Relaxed)
            + self.speed_setpoint.load(Ordering::Relaxed)
            + self.drawworks_command.load(Ordering::Relaxed)
    }
}

/// The diagnostic array for the loop's status.
pub fn diagnostic_array(
    node: &str,
    frame_id: &str,
    status: &LoopStatus,
    rejected: &Rejections,
) -> DiagnosticArray {
    let (level, message) = match &status.state {
        RunState::Error(e) => (DiagnosticStatus::ERROR, format!("error: {e}")),
        RunState::Paused => (DiagnosticStatus::OK, "paused".to_string()),
        RunState::Running => {
            let target = status.real_time_factor_target;
            let behind = target > 0.0
                && status.real_time_factor > 0.0
                && status.real_time_factor < 0.9 * target;
            if behind {
                (
                    DiagnosticStatus::WARN,
                    format!(
                        "running behind: real-time factor {:.2} of {:.2} asked",
                        status.real_time_factor, target
                    ),
                )
            } else if status.unconverged_steps > 0 {
                (
                    DiagnosticStatus::WARN,
                    format!(
                        "running; {} steps did not meet the Newton tolerance",
                        status.unconverged_steps
                    ),
                )
            } else {
                (DiagnosticStatus::OK, "running".to_string())
            }
        }
    };
    let kv = |k: &str, v: String| KeyValue {
        key: k.to_string(),
        value: v,
    };
    let mut values = vec![
        kv(
            "state",
            match status.state {
                RunState::Running => "running".into(),
                RunState::Paused => "paused".into(),
                RunState::Error(_) => "error".into(),
            },
        ),
        kv("sim_time", format!("{:.6}", status.sim_time)),
        kv("steps", status.steps.to_string()),
        kv(
            "real_time_factor",
            format!("{:.3}", status.real_time_factor),
        ),
        kv(
            "real_time_factor_target",
            format!("{}", status.real_time_factor_target),
        ),
        kv("step_time_us", format!("{:.2}", status.step_time_us)),
        kv(
            "newton_iterations_per_step",
            format!("{:.3}", status.newton_iterations_per_step),
        ),
        kv("unconverged_steps", status.unconverged_steps.to_string()),
        kv("substepped_steps", status.substepped_steps.to_string()),
        kv("dropped_outputs", status.dropped_outputs.to_string()),
        // The drilling KPIs of node.kpi_window (docs/rig.md).
        kv(
            "stick_slip_index",
            format!("{:.4}", status.kpis.stick_slip_index),
        ),
        kv(
            "bit_rpm_mean",
            format!("{:.3}", crate::units::rpm(status.kpis.omega_mean)),
        ),
        kv("mse_mpa", format!("{:.3}", status.kpis.mse / 1e6)),
        kv("bit_bounces", status.kpis.bit_bounces.to_string()),
        kv(
            "top_drive_controller",
            status
                .drive_controller
                .map_or("none", |c| c.name())
                .to_string(),
        ),
        kv("top_drive_tripped", status.drive_tripped.to_string()),
        kv(
            "drawworks_mode",
            status.hoist.map_or("none", |h| h.mode.name()).to_string(),
        ),
        // The auto-driller's surface WOB (tare - hook load) and the block's
        // velocity over the last step.
        kv(
            "surface_wob_kn",
            status
                .hoist
                .map_or("none".to_string(), |h| format!("{:.3}", h.wob / 1e3)),
        ),
        kv(
            "block_velocity",
            status
                .hoist
                .map_or("none".to_string(), |h| format!("{:.6}", h.velocity)),
        ),
        kv("rejected_inputs", rejected.total().to_string()),
    ];
    let counters = [
        ("rejected_surface_torque", &rejected.surface_torque),
        ("rejected_hook_load", &rejected.hook_load),
        ("rejected_vard_command", &rejected.vard_command),
        ("rejected_speed_setpoint", &rejected.speed_setpoint),
        ("rejected_drawworks_command", &rejected.drawworks_command),
        ("undecodable_inputs", &rejected.undecodable),
        ("accepted_inputs", &rejected.accepted),
    ];
    values.extend(
        counters
            .iter()
            .map(|(k, c)| kv(k, c.load(Ordering::Relaxed).to_string())),
    );
    DiagnosticArray {
        header: Header {
            stamp: stamp(status.sim_time),
            frame_id: frame_id.to_string(),
        },
        status: vec![DiagnosticStatus {
            level,
            name: format!("{node}: physics"),
            message,
            hardware_id: "drillstring_sim".to_string(),
            values,
        }],
    }
}

/// The recorder's status, a second entry beside the physics one: ERROR
/// with the cause once a write has failed (nothing more is recorded then).
pub fn recorder_status(node: &str, record: &RecordSender) -> DiagnosticStatus {
    let (level, message) = match record.failure() {
        Some(e) => (DiagnosticStatus::ERROR, format!("recording failed: {e}")),
        None => (DiagnosticStatus::OK, "recording".to_string()),
    };
    DiagnosticStatus {
        level,
        name: format!("{node}: recorder"),
        message,
        hardware_id: "drillstring_sim".to_string(),
        values: vec![KeyValue {
            key: "dropped_messages".to_string(),
            value: record.dropped().to_string(),
        }],
    }
}

/// One terminal line: sim time, speeds, loads, real-time factor, state.
pub fn status_line(status: &LoopStatus, rejected: &Rejections) -> String {
    let state = match &status.state {
        RunState::Running => "running".to_string(),
        RunState::Paused => "paused".to_string(),
        RunState::Error(e) => format!("ERROR {e}"),
    };
    match &status.last {
        Some(s) => {
            let rpm = crate::units::rpm;
            let top = s.bodies.first().map_or(0.0, |b| b.omega);
            let bit = s.bodies.last().map_or(0.0, |b| b.omega);
            let lateral = s.bodies.last().map_or(0.0, |b| b.x.hypot(b.y));
            format!(
                "t {:8.2} s | top {:6.1} rpm | bit {:6.1} rpm | WOB {:7.1} kN | TOB {:6.2} kN m | bit lateral {:7.1} um | RTF {:5.2} | rejected {} | {}",
                status.sim_time,
                rpm(top),
                rpm(bit),
                s.wob / 1e3,
                s.tob / 1e3,
                lateral * 1e6,
                status.real_time_factor,
                rejected.total(),
                state
            )
        }
        None => format!("t {:8.2} s | {}", status.sim_time, state),
    }
}
