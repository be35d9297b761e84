//! The rig inputs from DDS: one task per input topic decodes each sample,
//! checks it against the rated limits, counts it, and forwards it to the
//! physics loop or warns (throttled) that it was refused.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};

use futures::StreamExt;
use ros2_client::{log::LogLevel, rosout};

use super::diagnostics::Rejections;
use super::endpoints::Subscriptions;
use super::throttle::{Throttle, WARN_PERIOD};
use crate::inputs::{InputError, InputLimits, VardCommand};
use crate::msgs;
use crate::realtime::Command;
use crate::runner::AppliedInput;
use crate::topics;

/// Starts the forwarding task of every input subscription.
pub fn spawn_forwarders(
    subs: Subscriptions,
    tx: &mpsc::Sender<Command>,
    rejected: &Arc<Rejections>,
    limits: InputLimits,
    log: Arc<ros2_client::rosout::NodeLoggingHandle>,
) {
    let warner = |topic: &'static str| warner(log.clone(), topic);
    forward(
        subs.surface_torque,
        tx.clone(),
        rejected.clone(),
        |r| &r.surface_torque,
        warner(topics::SURFACE_TORQUE.name),
        move |m: msgs::SurfaceTorque| {
            limits.surface_torque("surface_torque.torque", m.torque)?;
            Ok(AppliedInput::SurfaceTorque(m))
        },
    );
    forward(
        subs.hook_load,
        tx.clone(),
        rejected.clone(),
        |r| &r.hook_load,
        warner(topics::HOOK_LOAD.name),
        move |m: msgs::HookLoad| {
            limits.hook_load("hook_load.load", m.load)?;
            Ok(AppliedInput::HookLoad(m))
        },
    );
    forward(
        subs.vard,
        tx.clone(),
        rejected.clone(),
        |r| &r.vard_command,
        warner(topics::VARD_COMMAND.name),
        move |m: msgs::VardCommand| {
            let cmd = VardCommand {
                enabled: m.enabled,
                amplitude: m.amplitude,
                frequency: m.frequency,
            };
            limits.vard(topics::VARD_COMMAND.name, cmd)?;
            Ok(AppliedInput::Vard(m))
        },
    );
    forward(
        subs.speed_setpoint,
        tx.clone(),
        rejected.clone(),
        |r| &r.speed_setpoint,
        warner(topics::SPEED_SETPOINT.name),
        move |m: msgs::SpeedSetpoint| {
            limits.speed_setpoint(
                topics::SPEED_SETPOINT.name,
                m.speed,
                m.acceleration,
                &m.controller,
            )?;
            Ok(AppliedInput::SpeedSetpoint(m))
        },
    );
    forward(
        subs.drawworks,
        tx.clone(),
        rejected.clone(),
        |r| &r.drawworks_command,
        warner(topics::DRAWWORKS_COMMAND.name),
        move |m: msgs::DrawworksCommand| {
            limits.drawworks(
                topics::DRAWWORKS_COMMAND.name,
                &m.mode,
                m.block_velocity,
                m.wob,
                m.rop,
            )?;
            Ok(AppliedInput::Drawworks(m))
        },
    );
}

/// A rosout warning for one topic, at most one per [`WARN_PERIOD`] (the
/// next says how many were held back).
fn warner(
    log: Arc<ros2_client::rosout::NodeLoggingHandle>,
    topic: &'static str,
) -> impl Fn(String) + Send + 'static {
    let throttle = Mutex::new(Throttle::new(WARN_PERIOD));
    move |text: String| {
        let Ok(mut t) = throttle.lock() else { return };
        if let Some(suppressed) = t.admit(std::time::Instant::now()) {
            let more = if suppressed > 0 {
                format!(" ({suppressed} more on {topic} since the last warning)")
            } else {
                String::new()
            };
            rosout!(
                *log,
                LogLevel::Warn,
                "{topic}: {text}; the last good input stays in force{more}"
            );
        }
    }
}

/// One task per input topic: decode, check, count, forward or warn.
fn forward<M, F>(
    sub: ros2_client::Subscription<M>,
    tx: mpsc::Sender<Command>,
    rejected: Arc<Rejections>,
    counter: fn(&Rejections) -> &AtomicU64,
    warn: impl Fn(String) + Send + 'static,
    check: F,
) where
    M: ros2_client::Message + Send + Sync + 'static,
    F: Fn(M) -> Result<AppliedInput, InputError> + Send + 'static,
{
    tokio::spawn(async move {
        let s = sub.async_stream();
        futures::pin_mut!(s);
        while let Some(r) = s.next().await {
            // A sample that does not decode (truncated, garbage, empty)
            // is counted and warned about like a refused value; the
            // next sample is unaffected.
            let m = match r {
                Ok((m, _)) => m,
                Err(e) => {
                    counter(&rejected).fetch_add(1, Ordering::Relaxed);
                    rejected.undecodable.fetch_add(1, Ordering::Relaxed);
                    warn(format!("a sample does not decode as its type: {e}"));
                    continue;
                }
            };
            match check(m) {
                Ok(input) => {
                    rejected.accepted.fetch_add(1, Ordering::Relaxed);
                    let _ = tx.send(Command::Input(input));
                }
                Err(e) => {
                    counter(&rejected).fetch_add(1, Ordering::Relaxed);
                    warn(e.to_string());
                }
            }
        }
    });
}
