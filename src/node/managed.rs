//! The managed (lifecycle) mode's services: `~/change_state` takes a
//! transition (by id or label), acts on the physics loop as
//! [`super::lifecycle`] says and publishes rcl's two transition events on
//! `~/transition_event`; `~/get_state`, `~/get_available_states`,
//! `~/get_available_transitions` and `~/get_transition_graph` answer from
//! the state machine. Requests are taken one at a time (one task), so
//! transitions never interleave.

use std::sync::{mpsc, Arc, Mutex};

use super::endpoints::LifecycleServers;
use super::lifecycle::{Effect, Lifecycle};
use super::services::{ask, serve};
use crate::msgs::lifecycle::{
    ChangeStateRequest, ChangeStateResponse, GetAvailableStatesResponse,
    GetAvailableTransitionsResponse, GetStateResponse, TransitionEvent,
};
use crate::realtime::{Command, LoopStatus};

/// The lifecycle of the node, shared with the services it gates.
pub type Shared = Arc<Mutex<Lifecycle>>;

/// Why a run-or-step request is refused while the managed node is not
/// active, or `None` when it may go ahead.
pub fn refusal(lifecycle: Option<&Shared>) -> Option<String> {
    let state = lifecycle?.lock().ok()?.state();
    (state != super::lifecycle::Primary::Active).then(|| {
        format!(
            "the node is managed and {}: only an active node runs or steps (change_state: configure, then activate)",
            state.label()
        )
    })
}

/// Starts the task of every lifecycle server. The events are stamped with
/// the sim time of `status` (ns), as every output of the node is.
pub fn spawn(
    servers: LifecycleServers,
    lifecycle: &Shared,
    tx: &mpsc::Sender<Command>,
    log: Arc<ros2_client::NodeLoggingHandle>,
    clock: Arc<Mutex<LoopStatus>>,
) {
    let LifecycleServers {
        change_state,
        get_state,
        get_available_states,
        get_available_transitions,
        get_transition_graph,
        transition_event,
    } = servers;
    let l = lifecycle.clone();
    serve(get_state, move |_| {
        let l = l.clone();
        async move {
            GetStateResponse {
                current_state: state_of(&l).msg(),
            }
        }
    });
    serve(get_available_states, move |_| async move {
        GetAvailableStatesResponse {
            available_states: Lifecycle::all_states(),
        }
    });
    let l = lifecycle.clone();
    serve(get_available_transitions, move |_| {
        let l = l.clone();
        async move {
            GetAvailableTransitionsResponse {
                available_transitions: l
                    .lock()
                    .map(|l| l.available_descriptions())
                    .unwrap_or_default(),
            }
        }
    });
    serve(get_transition_graph, move |_| async move {
        GetAvailableTransitionsResponse {
            available_transitions: Lifecycle::graph(),
        }
    });
    let (l, tx) = (lifecycle.clone(), tx.clone());
    let events = Arc::new(transition_event);
    serve(change_state, move |req: ChangeStateRequest| {
        let (l, tx, log, clock, events) = (
            l.clone(),
            tx.clone(),
            log.clone(),
            clock.clone(),
            events.clone(),
        );
        async move {
            let Ok(current) = l.lock().map(|l| *l) else {
                return ChangeStateResponse { success: false };
            };
            let kind = match current.resolve(req.transition.id, &req.transition.label) {
                Ok(k) => k,
                Err(why) => {
                    ros2_client::rosout!(*log, ros2_client::log::LogLevel::Warn, "{why}");
                    return ChangeStateResponse { success: false };
                }
            };
            let mut next = current;
            let effect = next.take(kind);
            let done = match effect {
                Effect::None => Ok(0.0),
                Effect::Run => ask(&tx, |rtx| Command::Pause(false, rtx)).await,
                Effect::Pause => ask(&tx, |rtx| Command::Pause(true, rtx)).await,
                Effect::Reset => ask(&tx, Command::Reset).await,
            };
            if let Err(why) = done {
                ros2_client::rosout!(
                    *log,
                    ros2_client::log::LogLevel::Error,
                    "lifecycle {}: {why}",
                    kind.label()
                );
                return ChangeStateResponse { success: false };
            }
            if let Ok(mut shared) = l.lock() {
                *shared = next;
            }
            let timestamp = clock
                .lock()
                .map(|s| (s.sim_time * 1e9).round().max(0.0) as u64)
                .unwrap_or(0);
            for e in Lifecycle::events(kind) {
                let _ = events.publish(TransitionEvent {
                    timestamp,
                    transition: e.transition,
                    start_state: e.start_state,
                    goal_state: e.goal_state,
                });
            }
            ros2_client::rosout!(
                *log,
                ros2_client::log::LogLevel::Info,
                "lifecycle: {} -> {}",
                current.state().label(),
                next.state().label()
            );
            ChangeStateResponse { success: true }
        }
    });
}

fn state_of(l: &Shared) -> super::lifecycle::Primary {
    l.lock()
        .map(|l| l.state())
        .unwrap_or(super::lifecycle::Primary::Unconfigured)
}
