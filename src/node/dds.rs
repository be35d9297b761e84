//! The DDS side of the node (ros2-client on RustDDS): participant on the
//! ROS_DOMAIN_ID domain (loopback only when ROS_AUTOMATIC_DISCOVERY_RANGE is
//! LOCALHOST), the node with rosout and parameter services, publishers,
//! subscriptions, services, diagnostics, and clean shutdown on SIGINT and
//! SIGTERM.

use std::net::Ipv4Addr;
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use futures::StreamExt;
use ros2_client::{
    log::LogLevel,
    qos::{Durability, History, WhenFull},
    rosout, Context, MessageTypeName, Name, NodeName, NodeOptions, ParameterValue, QosProfile,
    ServiceMapping, ServiceTypeName,
};
use thiserror::Error;

use super::args::NodeArgs;
use super::describe;
use super::diagnostics::{diagnostic_array, status_line, Rejections};
use super::throttle::{Throttle, WARN_PERIOD};
use crate::bag::recorder::{output_record, RecordItem, Recorder, Topics};
use crate::inputs::{InputError, InputLimits, VardCommand};
use crate::msgs;
use crate::params::qos::{self, QosOverride, Role};
use crate::params::{check_real_time_factor, ParamError, ParamSet, Params, Value};
use crate::realtime::{Command, LoopConfig, LoopStatus, PhysicsLoop};
use crate::runner::{AppliedInput, Output};
use crate::topics::{self, fully_qualified};
use crate::Simulator;

/// Why the node could not start or run.
#[derive(Debug, Error)]
pub enum NodeError {
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error("{0}")]
    Environment(String),
    #[error("building the simulator: {0}")]
    Simulator(String),
    #[error("DDS: {0}")]
    Dds(String),
}

fn dds<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> NodeError + '_ {
    move |e| NodeError::Dds(format!("{what}: {e:?}"))
}

macro_rules! ros_message {
    ($($t:ty),* $(,)?) => { $(impl ros2_client::Message for $t {})* };
}
ros_message!(
    msgs::BitState,
    msgs::SpanLateralDisplacement,
    msgs::StabilizerReactions,
    msgs::SurfaceState,
    msgs::SurfaceTorque,
    msgs::HookLoad,
    msgs::VardCommand,
    msgs::StepSimulationRequest,
    msgs::StepSimulationResponse,
    msgs::rosgraph_msgs::Clock,
    msgs::diagnostic_msgs::DiagnosticArray,
    msgs::std_srvs::TriggerRequest,
    msgs::std_srvs::TriggerResponse,
    msgs::std_srvs::SetBoolRequest,
    msgs::std_srvs::SetBoolResponse,
);

/// The parameters of the node, validated before any DDS traffic.
pub fn load_params(args: &NodeArgs) -> Result<(Params, ParamSet), NodeError> {
    let names = vec![args.node_name.clone(), args.fully_qualified()];
    let mut set = ParamSet::new();
    for f in &args.params_files {
        let text = crate::params::source::read_params_file(f)?;
        set.merge_yaml(&text, f, &names)?;
    }
    for o in &args.overrides {
        set.apply_override(o)?;
    }
    Ok((Params::from_set(&set)?, set))
}

/// The domain and interfaces ROS users expect from the environment.
fn participant() -> Result<rustdds::DomainParticipant, NodeError> {
    let domain = match std::env::var("ROS_DOMAIN_ID") {
        Ok(s) if !s.trim().is_empty() => s
            .trim()
            .parse::<u16>()
            .ok()
            .filter(|d| *d <= 232)
            .ok_or_else(|| {
                NodeError::Environment(format!(
                    "ROS_DOMAIN_ID = {s:?} is not a domain id: allowed is an integer in [0, 232]"
                ))
            })?,
        _ => 0,
    };
    let range = std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE").unwrap_or_default();
    let legacy_localhost = std::env::var("ROS_LOCALHOST_ONLY").is_ok_and(|v| v == "1");
    let mut b = rustdds::DomainParticipantBuilder::new(domain);
    match range.to_ascii_uppercase().as_str() {
        "LOCALHOST" | "OFF" => b = b.with_only_networks([Ipv4Addr::LOCALHOST]),
        "" | "SUBNET" | "SYSTEM_DEFAULT" if legacy_localhost => {
            b = b.with_only_networks([Ipv4Addr::LOCALHOST])
        }
        "" | "SUBNET" | "SYSTEM_DEFAULT" => {}
        other => {
            return Err(NodeError::Environment(format!(
                "ROS_AUTOMATIC_DISCOVERY_RANGE = {other:?}: allowed are SUBNET, LOCALHOST, OFF, SYSTEM_DEFAULT"
            )))
        }
    }
    b.build().map_err(dds("creating the DDS participant"))
}

fn param_value(v: &Value) -> ParameterValue {
    match v {
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::Int(i) => ParameterValue::Integer(*i),
        Value::Float(x) => ParameterValue::Double(*x),
        Value::Str(s) => ParameterValue::String(s.clone()),
        Value::BoolList(v) => ParameterValue::BooleanArray(v.clone()),
        Value::IntList(v) => ParameterValue::IntegerArray(v.clone()),
        Value::FloatList(v) => ParameterValue::DoubleArray(v.clone()),
        Value::StrList(v) => ParameterValue::StringArray(v.clone()),
    }
}

fn qos_reliable(depth: usize) -> QosProfile {
    // A full writer waits a little (on the publishing thread, never the
    // physics thread) rather than dropping at once.
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(20)))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

fn qos_subscription(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// `base` with the policies a `qos_overrides` entry sets.
fn overridden(base: QosProfile, o: Option<&QosOverride>) -> QosProfile {
    let Some(o) = o else { return base };
    let mut q = base;
    let depth = o.depth.or(match q.history {
        History::KeepLast { depth } => Some(depth),
        History::KeepAll => None,
    });
    match (o.history, depth) {
        (Some(qos::History::KeepAll), _) => q = q.history(History::KeepAll),
        (_, Some(depth)) => q = q.history(History::KeepLast { depth }),
        (_, None) => {}
    }
    match o.reliability {
        Some(qos::Reliability::Reliable) => {
            q = q.reliability_reliable(WhenFull::Wait(Duration::from_millis(20)))
        }
        Some(qos::Reliability::BestEffort) => q = q.reliability_best_effort(),
        None => {}
    }
    match o.durability {
        Some(qos::Durability::Volatile) => q = q.durability(Durability::Volatile),
        Some(qos::Durability::TransientLocal) => q = q.durability(Durability::TransientLocal),
        None => {}
    }
    q
}

fn name(args: &NodeArgs, relative: &str) -> Result<Name, NodeError> {
    let n = args.remap(relative);
    let parsed = if n.starts_with('/') {
        Name::parse(&n)
    } else if args.namespace == "/" {
        Name::new("/", &n)
    } else {
        Name::new("", &n)
    };
    parsed.map_err(|e| NodeError::Environment(format!("name `{n}`: {e:?}")))
}

/// Answers each request of a service server with `handle`, one at a time,
/// until the node ends.
fn spawn_server<Req, Resp, F, Fut>(server: ros2_client::Server<Req, Resp>, handle: F)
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

/// Runs the node until SIGINT or SIGTERM. Parameters are loaded and checked
/// before any DDS traffic.
pub fn run(args: NodeArgs) -> Result<(), NodeError> {
    let (params, set) = load_params(&args)?;
    let sim = Simulator::new(&params).map_err(|e| NodeError::Simulator(e.to_string()))?;
    let dp = participant()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| NodeError::Environment(format!("tokio runtime: {e}")))?;
    runtime.block_on(serve(args, params, set, sim, dp))
}

async fn serve(
    args: NodeArgs,
    params: Params,
    set: ParamSet,
    sim: Simulator,
    dp: rustdds::DomainParticipant,
) -> Result<(), NodeError> {
    let context = Context::from_domain_participant(dp).map_err(dds("context"))?;
    let (cmd_tx, cmd_rx) = mpsc::channel::<Command>();
    let cmd_for_params = Mutex::new(cmd_tx.clone());
    let mut options = NodeOptions::new()
        .enable_rosout(true)
        .start_parameter_services(true);
    for (k, v) in set.effective() {
        options = options.declare_parameter(&k, param_value(&v));
    }
    // The validator also sees the declarations: it accepts everything until
    // the node exists, then only node.real_time_factor.
    let started = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let started_v = started.clone();
    let options = options
        .parameter_describer(Box::new(|name, value| Some(describe::descriptor(name, value))))
        .parameter_validator(Box::new(move |name, value| match (name, value) {
            _ if !started_v.load(Ordering::SeqCst) => Ok(()),
            // The same check as at start.
            ("node.real_time_factor", ParameterValue::Double(r)) => {
                check_real_time_factor(*r).map(|_| ()).map_err(|e| e.to_string())
            }
            ("node.real_time_factor", v) => Err(format!(
                "node.real_time_factor = {v:?}: wrong type, expected a double (0: as fast as possible)"
            )),
            ("use_sim_time", _) => Err(
                "use_sim_time is read-only while the node runs: this node is the clock source (it publishes /clock and stamps every output with sim time whatever the value)".into()
            ),
            (n, _) => Err(format!(
                "parameter `{n}` is fixed while the node runs (only node.real_time_factor can change); restart the node with the new value"
            )),
        }))
        .parameter_set_action(Box::new(move |name, value| {
            if let ("node.real_time_factor", ParameterValue::Double(r)) = (name, value) {
                if let Ok(tx) = cmd_for_params.lock() {
                    let _ = tx.send(Command::RealTimeFactor(*r));
                }
            }
            Ok(())
        }));
    let node_name = NodeName::new(&args.namespace, &args.node_name).map_err(|e| {
        NodeError::Environment(format!("node name {}: {e:?}", args.fully_qualified()))
    })?;
    let mut node = context.new_node(node_name, options).map_err(dds("node"))?;
    started.store(true, Ordering::SeqCst);
    let spinner = node.spinner().map_err(dds("spinner"))?;
    tokio::spawn(spinner.spin());
    let log = node.logging_handle();

    // Publishers.
    let qos_overrides = set.qos_overrides()?;
    let qos_for = |relative: &str, role: Role, base: QosProfile| {
        overridden(
            base,
            qos_overrides.get(&(
                fully_qualified(&args.namespace, &args.remap(relative)),
                role,
            )),
        )
    };
    // The DDS topic of a table entry, with the QoS of its direction and any
    // override of the user for that endpoint.
    macro_rules! ros_topic {
        ($spec:expr) => {{
            let spec: topics::Topic = $spec;
            let (package, ty) = spec.package_and_type();
            let (role, base) = match spec.direction {
                topics::Direction::Publish => (Role::Publisher, qos_reliable(spec.depth)),
                topics::Direction::Subscribe => (Role::Subscription, qos_subscription(spec.depth)),
            };
            node.create_topic(
                &name(&args, spec.name)?,
                MessageTypeName::new(package, ty),
                &qos_for(spec.name, role, base),
            )
            .map_err(dds(spec.name))?
        }};
    }
    macro_rules! publisher {
        ($t:ty, $spec:expr) => {{
            let topic = ros_topic!($spec);
            node.create_publisher::<$t>(&topic, None)
                .map_err(dds($spec.name))?
        }};
    }
    let pub_bit = publisher!(msgs::BitState, topics::BIT_STATE);
    let pub_spans = publisher!(msgs::SpanLateralDisplacement, topics::SPANS);
    let pub_stab = publisher!(msgs::StabilizerReactions, topics::STABILIZERS);
    let pub_surf = publisher!(msgs::SurfaceState, topics::SURFACE);
    let pub_clock = publisher!(msgs::rosgraph_msgs::Clock, topics::CLOCK);
    let pub_diag = publisher!(msgs::diagnostic_msgs::DiagnosticArray, topics::DIAGNOSTICS);

    // Subscriptions.
    macro_rules! subscription {
        ($t:ty, $spec:expr) => {{
            let topic = ros_topic!($spec);
            node.create_subscription::<$t>(&topic, None)
                .map_err(dds($spec.name))?
        }};
    }
    let sub_torque = subscription!(msgs::SurfaceTorque, topics::SURFACE_TORQUE);
    let sub_hook = subscription!(msgs::HookLoad, topics::HOOK_LOAD);
    let sub_vard = subscription!(msgs::VardCommand, topics::VARD_COMMAND);

    // Services.
    let srv_qos = qos_reliable(10).reliability_reliable(WhenFull::DEFAULT);
    let srv_reset = node
        .create_server::<msgs::std_srvs::TriggerRequest, msgs::std_srvs::TriggerResponse>(
            ServiceMapping::Enhanced,
            &name(&args, "reset")?,
            &ServiceTypeName::new("std_srvs", "Trigger"),
            srv_qos.clone(),
            srv_qos.clone(),
        )
        .map_err(dds("reset service"))?;
    let srv_pause = node
        .create_server::<msgs::std_srvs::SetBoolRequest, msgs::std_srvs::SetBoolResponse>(
            ServiceMapping::Enhanced,
            &name(&args, "pause")?,
            &ServiceTypeName::new("std_srvs", "SetBool"),
            srv_qos.clone(),
            srv_qos.clone(),
        )
        .map_err(dds("pause service"))?;
    let srv_step = node
        .create_server::<msgs::StepSimulationRequest, msgs::StepSimulationResponse>(
            ServiceMapping::Enhanced,
            &name(&args, "step")?,
            &ServiceTypeName::new("drillstring_sim", "StepSimulation"),
            srv_qos.clone(),
            srv_qos,
        )
        .map_err(dds("step service"))?;

    // The physics thread and the publishing thread.
    let status = Arc::new(Mutex::new(LoopStatus::new(params.node.real_time_factor)));
    let (out_tx, out_rx) = mpsc::sync_channel::<Output>(256);
    let config = LoopConfig::new(
        params.simulation.time_step,
        params.node.publish_rate,
        params.node.clock_rate,
        params.node.real_time_factor,
        params.node.start_paused,
    );
    let physics = PhysicsLoop::new(sim, &params.node.frame_id, config, out_tx, status.clone());
    // The recorder, when asked for: every output and applied input, in sim time.
    let topics = Topics::new(&args.namespace, |n| args.remap(n));
    let recorder = if params.node.record {
        let dir = if params.node.record_path.is_empty() {
            std::path::PathBuf::from(format!(
                "drillstring_{}",
                chrono::Utc::now().format("%Y_%m_%d-%H_%M_%S")
            ))
        } else {
            std::path::PathBuf::from(&params.node.record_path)
        };
        let r = Recorder::start(dir.clone())
            .map_err(|e| NodeError::Environment(format!("recording: {e}")))?;
        rosout!(log, LogLevel::Info, "recording to {}", dir.display());
        Some(r)
    } else {
        None
    };
    let record_out = recorder.as_ref().map(|r| r.sender());
    let record_diag = recorder.as_ref().map(|r| r.sender());
    let topics_out = topics.clone();
    let physics_thread = std::thread::Builder::new()
        .name("physics".into())
        .spawn(move || physics.run(cmd_rx))
        .map_err(|e| NodeError::Environment(format!("physics thread: {e}")))?;
    let publisher_thread = std::thread::Builder::new()
        .name("publisher".into())
        .spawn(move || {
            // DDS writes happen here, never on the physics thread; a full
            // writer fails fast (WhenFull::Fail) instead of blocking.
            for o in out_rx {
                if let Some(rec) = &record_out {
                    if let Ok(item) = output_record(&o, &topics_out) {
                        rec.send(item);
                    }
                }
                let _ = match o {
                    Output::BitState(m) => pub_bit.publish(m).map_err(|_| ()),
                    Output::Spans(m) => pub_spans.publish(m).map_err(|_| ()),
                    Output::Stabilizers(m) => pub_stab.publish(m).map_err(|_| ()),
                    Output::Surface(m) => pub_surf.publish(m).map_err(|_| ()),
                    Output::Clock(m) => pub_clock.publish(m).map_err(|_| ()),
                    Output::Input { .. } => Ok(()),
                };
            }
        })
        .map_err(|e| NodeError::Environment(format!("publisher thread: {e}")))?;

    // Inputs: validated here, latched by the physics loop at the next step.
    let rejected = Arc::new(Rejections::default());
    let limits = InputLimits::new(&params);
    let log_handle = Arc::new(node.logging_handle());
    let warner = |topic: &'static str| {
        let log = log_handle.clone();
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
    };
    // One task per input topic: check, count, forward or warn.
    fn forward<M, F>(
        sub: ros2_client::Subscription<M>,
        tx: mpsc::Sender<Command>,
        rejected: Arc<Rejections>,
        counter: fn(&Rejections) -> &std::sync::atomic::AtomicU64,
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
    forward(
        sub_torque,
        cmd_tx.clone(),
        rejected.clone(),
        |r| &r.surface_torque,
        warner(topics::SURFACE_TORQUE.name),
        move |m: msgs::SurfaceTorque| {
            limits.surface_torque("surface_torque.torque", m.torque)?;
            Ok(AppliedInput::SurfaceTorque(m))
        },
    );
    forward(
        sub_hook,
        cmd_tx.clone(),
        rejected.clone(),
        |r| &r.hook_load,
        warner(topics::HOOK_LOAD.name),
        move |m: msgs::HookLoad| {
            limits.hook_load("hook_load.load", m.load)?;
            Ok(AppliedInput::HookLoad(m))
        },
    );
    forward(
        sub_vard,
        cmd_tx.clone(),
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

    // Services: forwarded to the physics loop, answered when it has acted.
    async fn ask(
        tx: &mpsc::Sender<Command>,
        make: impl FnOnce(mpsc::Sender<Result<f64, String>>) -> Command,
    ) -> Result<f64, String> {
        let (rtx, rrx) = mpsc::channel();
        tx.send(make(rtx))
            .map_err(|_| "the physics loop has stopped".to_string())?;
        tokio::task::spawn_blocking(move || rrx.recv_timeout(Duration::from_secs(600)))
            .await
            .map_err(|e| e.to_string())?
            .map_err(|_| "no answer from the physics loop".to_string())?
    }
    {
        let tx = cmd_tx.clone();
        spawn_server(srv_reset, move |_| {
            let tx = tx.clone();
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
    }
    {
        let tx = cmd_tx.clone();
        spawn_server(srv_pause, move |req: msgs::std_srvs::SetBoolRequest| {
            let tx = tx.clone();
            async move {
                let res = ask(&tx, |rtx| Command::Pause(req.data, rtx)).await;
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
    }
    {
        let tx = cmd_tx.clone();
        spawn_server(srv_step, move |req: msgs::StepSimulationRequest| {
            let tx = tx.clone();
            async move {
                match ask(&tx, |rtx| Command::Step(req.steps, rtx)).await {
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
    }

    // Diagnostics (wall-clock rate) and the optional status line.
    {
        let (status, rejected) = (status.clone(), rejected.clone());
        let fq = args.fully_qualified();
        let frame = params.node.frame_id.clone();
        let period = Duration::from_secs_f64(1.0 / params.node.diagnostics_rate);
        tokio::spawn(async move {
            let mut tick = tokio::time::interval(period);
            loop {
                tick.tick().await;
                let snapshot = status.lock().map(|s| s.clone()).ok();
                if let Some(s) = snapshot {
                    let d = diagnostic_array(&fq, &frame, &s, &rejected);
                    if let Some(rec) = &record_diag {
                        let t = d.header.stamp.nanos().max(0) as u64;
                        if let Ok(data) = crate::bag::writer::to_cdr(&d) {
                            rec.send(RecordItem {
                                topic: topics.diagnostics.clone(),
                                type_name: msgs::diagnostic_msgs::DiagnosticArray::TYPE_NAME,
                                time_ns: t,
                                data,
                            });
                        }
                    }
                    let _ = pub_diag.publish(d);
                }
            }
        });
    }
    if args.status {
        let (status, rejected) = (status.clone(), rejected.clone());
        tokio::spawn(async move {
            let mut tick = tokio::time::interval(Duration::from_millis(500));
            loop {
                tick.tick().await;
                if let Ok(s) = status.lock() {
                    eprint!("\r{}\x1b[K", status_line(&s, &rejected));
                }
            }
        });
    }
    rosout!(
        log,
        LogLevel::Info,
        "{} running: {} bodies, step {} s, publishing at {} Hz sim time, real-time factor {}",
        args.fully_qualified(),
        params.string.segments,
        params.simulation.time_step,
        params.node.publish_rate,
        params.node.real_time_factor
    );

    // Until SIGINT or SIGTERM (or the physics thread ending).
    let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
        .map_err(|e| NodeError::Environment(format!("signal handler: {e}")))?;
    let physics_done = tokio::task::spawn_blocking(move || {
        let _ = physics_thread.join();
    });
    tokio::select! {
        _ = tokio::signal::ctrl_c() => {}
        _ = term.recv() => {}
        _ = physics_done => {}
    }
    let _ = cmd_tx.send(Command::Shutdown);
    // The physics thread ends on Shutdown and drops its output queue; the
    // publisher thread then drains what is left and ends.
    let _ = tokio::task::spawn_blocking(move || publisher_thread.join()).await;
    if let Some(r) = recorder {
        let dropped = r.dropped();
        match r.finish() {
            Ok(dir) => eprintln!(
                "bag written: {} ({dropped} messages dropped)",
                dir.display()
            ),
            Err(e) => eprintln!("error: finishing the bag: {e}"),
        }
    }
    if args.status {
        eprintln!();
    }
    node.stop_spinner();
    Ok(())
}
