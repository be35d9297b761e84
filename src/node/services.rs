//! The reset, pause, step and inject_incident services: each request goes
//! to the physics loop, and is answered when the loop has acted on it (an
//! incident is checked first and refused with the field named); and
//! `~/get_type_description`, answered from the type descriptions.

use std::sync::mpsc;
use std::time::Duration;

use futures::StreamExt;

use super::endpoints::Servers;
use crate::msgs;
use crate::realtime::Command;
use crate::runner::{incident_of, AppliedInput};

/// The longest a service waits for the physics loop's answer.
const ANSWER_WAIT: Duration = Duration::from_secs(600);

/// Starts the task of every server.
/// `string_length` bounds the depth of an injected impulse. A managed node
/// (`lifecycle`) refuses to resume or step unless it is active.
pub fn spawn(
    servers: Servers,
    tx: &mpsc::Sender<Command>,
    string_length: f64,
    lifecycle: Option<super::managed::Shared>,
) {
    serve(
        servers.describe_type,
        |req: msgs::describe_type::GetTypeDescriptionRequest| async move {
            msgs::describe_type::answer(&req)
        },
    );
    let t = tx.clone();
    serve(servers.reset, move |_| {
        let tx = t.clone();
        async move {
            let res = ask(&tx, Command::Reset).await;
            msgs::std_srvs::TriggerResponse {
                success: res.is_ok(),
                message: match res {
                    Ok(t) => format!("reset to the initial state (t = {t} s)"),
                    Err(e) => e,
                },
            }
        }
    });
    let (t, gate) = (tx.clone(), lifecycle.clone());
    serve(servers.pause, move |req: msgs::std_srvs::SetBoolRequest| {
        let tx = t.clone();
        let refused = if req.data {
            None
        } else {
            super::managed::refusal(gate.as_ref())
        };
        async move {
            let res = match refused {
                Some(why) => Err(why),
                None => ask(&tx, |rtx| Command::Pause(req.data, rtx)).await,
            };
            msgs::std_srvs::SetBoolResponse {
                success: res.is_ok(),
                message: match res {
                    Ok(t) => format!(
                        "{} at t = {t} s",
                        if req.data { "paused" } else { "running" }
                    ),
                    Err(e) => e,
                },
            }
        }
    });
    let (t, gate) = (tx.clone(), lifecycle);
    serve(servers.step, move |req: msgs::StepSimulationRequest| {
        let tx = t.clone();
        let refused = super::managed::refusal(gate.as_ref());
        async move {
            let res = match refused {
                Some(why) => Err(why),
                None => ask(&tx, |rtx| Command::Step(req.steps, rtx)).await,
            };
            match res {
                Ok(t) => msgs::StepSimulationResponse {
                    success: true,
                    message: format!("stepped {} steps", req.steps),
                    sim_time: t,
                },
                Err(e) => msgs::StepSimulationResponse {
                    success: false,
                    message: e,
                    sim_time: f64::NAN,
                },
            }
        }
    });
    let t = tx.clone();
    serve(
        servers.inject_incident,
        move |req: msgs::InjectIncidentRequest| {
            let tx = t.clone();
            async move {
                let m = msgs::Incident {
                    header: Default::default(),
                    kind: req.kind,
                    value: req.value,
                    depth: req.depth,
                    direction: req.direction,
                    sensor: req.sensor,
                    failure: req.failure,
                    scripted: false,
                };
                let res = match incident_of("inject_incident", &m, string_length) {
                    Err(e) => Err(e.to_string()),
                    Ok(_) => {
                        let kind = m.kind.clone();
                        ask(&tx, |rtx| {
                            Command::Acknowledged(AppliedInput::Incident(m), rtx)
                        })
                        .await
                        .map(|t| (t, kind))
                    }
                };
                match res {
                    Ok((t, kind)) => msgs::InjectIncidentResponse {
                        success: true,
                        message: format!("{kind} from t = {t} s"),
                        sim_time: t,
                    },
                    Err(e) => msgs::InjectIncidentResponse {
                        success: false,
                        message: e,
                        sim_time: f64::NAN,
                    },
                }
            }
        },
    );
}

/// Sends the physics loop a command and waits (off the async workers) for
/// its answer.
pub(super) async fn ask(
    tx: &mpsc::Sender<Command>,
    make: impl FnOnce(mpsc::Sender<Result<f64, String>>) -> Command,
) -> Result<f64, String> {
    let (rtx, rrx) = mpsc::channel();
    tx.send(make(rtx))
        .map_err(|_| "the physics loop has stopped".to_string())?;
    tokio::task::spawn_blocking(move || rrx.recv_timeout(ANSWER_WAIT))
        .await
        .map_err(|e| e.to_string())?
        .map_err(|_| "no answer from the physics loop".to_string())?
}

/// Answers each request of a service server with `handle`, one at a time,
/// until the node ends.
pub(super) fn serve<Req, Resp, F, Fut>(server: ros2_client::Server<Req, Resp>, handle: F)
where
    Req: ros2_client::Message + Send + Sync + 'static,
    Resp: ros2_client::Message + Send + Sync + 'static,
    F: Fn(Req) -> Fut + Send + 'static,
    Fut: std::future::Future<Output = Resp> + Send,
{
    tokio::spawn(async move {
        let requests = server.receive_request_stream();
        futures::pin_mut!(requests);
        while let Some(r) = requests.next().await {
            if let Ok((id, req)) = r {
                let resp = handle(req).await;
                let _ = server.async_send_response(id, resp).await;
            }
        }
    });
}
