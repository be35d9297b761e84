//! The DDS side of the node (ros2-client on RustDDS): the participant on
//! the ROS_DOMAIN_ID domain (loopback only when ROS_AUTOMATIC_DISCOVERY_RANGE
//! is LOCALHOST), and `serve`, which sets the node up piece by piece (node
//! and parameters, endpoints, physics and publishing threads, recorder,
//! input tasks, services, diagnostics) and shuts it down cleanly on SIGINT
//! and SIGTERM.

use std::net::Ipv4Addr;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use ros2_client::{log::LogLevel, rosout, Context, Node, NodeName};
use thiserror::Error;

use super::args::NodeArgs;
use super::diagnostics::{diagnostic_array, status_line, Rejections};
use super::endpoints::{Factory, LifecycleServers, Publishers, Servers, Subscriptions};
use crate::bag::recorder::{output_record, RecordItem, Recorder, Topics};
use crate::inputs::InputLimits;
use crate::msgs;
use crate::params::qos::{QosOverride, Role};
use crate::params::{ParamError, ParamSet, Params};
use crate::realtime::{Command, LoopConfig, LoopStatus, PhysicsLoop};
use crate::runner::{Output, Publication};
use crate::topics;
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

pub(super) fn dds<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> NodeError + '_ {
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
    msgs::SpeedSetpoint,
    msgs::DrillingKpis,
    msgs::SensorReading,
    msgs::DownholeSample,
    msgs::DrawworksCommand,
    msgs::Incident,
    msgs::visualization::MarkerArray,
    msgs::lifecycle::ChangeStateRequest,
    msgs::lifecycle::ChangeStateResponse,
    msgs::lifecycle::EmptyRequest,
    msgs::lifecycle::GetStateResponse,
    msgs::lifecycle::GetAvailableStatesResponse,
    msgs::lifecycle::GetAvailableTransitionsResponse,
    msgs::lifecycle::TransitionEvent,
    msgs::describe_type::GetTypeDescriptionRequest,
    msgs::describe_type::GetTypeDescriptionResponse,
    msgs::StepSimulationRequest,
    msgs::StepSimulationResponse,
    msgs::InjectIncidentRequest,
    msgs::InjectIncidentResponse,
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
/// With `enclave`, the participant is secured by RustDDS's DDS Security
/// plugins with the files rmw reads from that enclave directory.
fn participant(enclave: Option<&std::path::Path>) -> Result<rustdds::DomainParticipant, NodeError> {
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
    if let Some(dir) = enclave {
        // sros2 writes the enclave's key unencrypted: no password.
        b = b.builtin_security(
            rustdds::DomainParticipantSecurityConfigFiles::with_ros_default_names(
                dir,
                String::new(),
            ),
        );
    }
    b.build().map_err(|e| match enclave {
        Some(dir) => NodeError::Environment(format!(
            "security: the DDS Security plugins refused the enclave in {}: {e}",
            dir.display()
        )),
        None => dds("creating the DDS participant")(e),
    })
}

/// Runs the node until SIGINT or SIGTERM. Parameters are loaded and checked
/// before any DDS traffic.
pub fn run(args: NodeArgs) -> Result<(), NodeError> {
    let (params, set) = load_params(&args)?;
    let sim = Simulator::new(&params).map_err(|e| NodeError::Simulator(e.to_string()))?;
    let security =
        super::security::Security::from_env(|k| std::env::var(k).ok(), args.enclave.as_deref());
    use super::security::Setup;
    let enclave = match security
        .check()
        .map_err(|e| NodeError::Environment(e.to_string()))?
    {
        Setup::Open => None,
        Setup::Secured(dir) => Some(dir),
        Setup::Unsecured(warning) => {
            eprintln!("warning: {warning}");
            None
        }
    };
    let dp = participant(enclave.as_deref())?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| NodeError::Environment(format!("tokio runtime: {e}")))?;
    runtime.block_on(serve(args, params, set, sim, dp))
}

/// The node's whole life: set up, run until SIGINT or SIGTERM (or the
/// physics thread ending), shut down.
async fn serve(
    args: NodeArgs,
    params: Params,
    set: ParamSet,
    sim: Simulator,
    dp: rustdds::DomainParticipant,
) -> Result<(), NodeError> {
    // The signal handlers go in before any endpoint exists: once a peer can
    // see the node (a parameter service answers), SIGINT and SIGTERM must
    // mean a clean stop, never the default action of dying by the signal.
    let signals = Signals::install()?;
    let limits = InputLimits::new(&params).with_drive(sim.model().top_drive.as_ref());
    let (cmd_tx, cmd_rx) = mpsc::channel::<Command>();
    let (mut node, own) = start_node(&args, &set, dp, &cmd_tx)?;
    let (refuse_tx, mut refuse_rx) = tokio::sync::mpsc::channel::<String>(1);
    let started = std::time::Instant::now();
    watch_for_duplicates(&node, own, args.fully_qualified(), started, refuse_tx);
    // The simulation (and with it /clock and every output) starts only once
    // the window in which this node yields to a running one of its name has
    // passed: a newcomer that refuses never puts a /clock of its own beside
    // the running node's, which would go backwards at every subscriber.
    let hold_until = tokio::time::Instant::from_std(started + DUPLICATE_WINDOW);
    let log = node.logging_handle();
    let overrides = set.qos_overrides()?;
    let mut factory = Factory {
        node: &mut node,
        args: &args,
        overrides: &overrides,
    };
    let publishers = Publishers::new(&mut factory)?;
    let pub_diag =
        factory.publisher::<msgs::diagnostic_msgs::DiagnosticArray>(topics::DIAGNOSTICS)?;
    let subscriptions = Subscriptions::new(&mut factory)?;
    let servers = Servers::new(&mut factory)?;
    let managed = if args.lifecycle {
        Some(LifecycleServers::new(&mut factory)?)
    } else {
        None
    };

    let status = Arc::new(Mutex::new(LoopStatus::new(params.node.real_time_factor)));
    let (out_tx, out_rx) = mpsc::sync_channel::<Output>(256);
    let config = LoopConfig::new(
        Publication::of(&params),
        params.node.real_time_factor,
        // A managed node starts unconfigured: paused until activated.
        params.node.start_paused || args.lifecycle,
    );
    let physics = PhysicsLoop::new(sim, &params.node.frame_id, config, out_tx, status.clone());
    let topics = Topics::new(&args.namespace, |n| args.remap(n));
    let recorder = start_recorder(
        &params,
        &log,
        node.logging_handle(),
        &offered_depths(&topics, &overrides),
    )?;
    // The physics thread runs once `go` is sent, and ends without a step if
    // its sender is dropped first (a refusal or a signal during the hold).
    let (go, go_rx) = mpsc::channel::<()>();
    let physics_thread = spawn_thread("physics", move || {
        if go_rx.recv().is_ok() {
            physics.run(cmd_rx);
        }
    })?;
    let record = recorder.as_ref().map(|r| r.sender());
    let topics_out = topics.clone();
    let publisher_thread = spawn_thread("publisher", move || {
        // DDS writes happen here, never on the physics thread.
        for o in out_rx {
            if let Some(rec) = &record {
                if let Ok(item) = output_record(&o, &topics_out) {
                    rec.send(item);
                }
            }
            publishers.publish(o);
        }
    })?;

    let rejected = Arc::new(Rejections::default());
    let log_handle = Arc::new(node.logging_handle());
    super::inputs::spawn_forwarders(
        subscriptions,
        &cmd_tx,
        &rejected,
        limits,
        log_handle.clone(),
    );
    let lifecycle = managed.map(|servers| {
        let shared = super::managed::Shared::default();
        super::managed::spawn(
            servers,
            &shared,
            &cmd_tx,
            log_handle.clone(),
            status.clone(),
        );
        shared
    });
    super::services::spawn(servers, &cmd_tx, params.string.length, lifecycle);
    let record = recorder.as_ref().map(|r| r.sender());
    spawn_diagnostics(&args, &params, &status, &rejected, pub_diag, record, topics);
    if args.status {
        spawn_status_line(&status, &rejected);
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

    let refused =
        wait_for_shutdown(signals, physics_thread, &mut refuse_rx, (hold_until, go)).await;
    let _ = cmd_tx.send(Command::Shutdown);
    // The physics thread ends on Shutdown and drops its output queue; the
    // publisher thread then drains what is left and ends.
    let _ = tokio::task::spawn_blocking(move || publisher_thread.join()).await;
    let mut recording_failed = None;
    if let Some(r) = recorder {
        match r.finish() {
            (Ok(dir), dropped) => eprintln!(
                "bag written: {} ({dropped} messages dropped)",
                dir.display()
            ),
            (Err(e), _) => recording_failed = Some(format!("recording failed: {e}")),
        }
    }
    if args.status {
        eprintln!();
    }
    node.stop_spinner();
    match refused.or(recording_failed) {
        Some(why) => Err(NodeError::Environment(why)),
        None => Ok(()),
    }
}

/// The ROS node with rosout and its parameters, its spinner running.
fn start_node(
    args: &NodeArgs,
    set: &ParamSet,
    dp: rustdds::DomainParticipant,
    cmd_tx: &mpsc::Sender<Command>,
) -> Result<(Node, ros2_client::Gid), NodeError> {
    let own = ros2_client::Gid::from(rustdds::RTPSEntity::guid(&dp));
    announce_type_hashes(&dp);
    let context = Context::from_domain_participant(dp).map_err(dds("context"))?;
    let started = Arc::new(AtomicBool::new(false));
    let options = super::parameters::node_options(set, cmd_tx.clone(), started.clone());
    let node_name = NodeName::new(&args.namespace, &args.node_name).map_err(|e| {
        NodeError::Environment(format!("node name {}: {e:?}", args.fully_qualified()))
    })?;
    let mut node = context.new_node(node_name, options).map_err(dds("node"))?;
    started.store(true, std::sync::atomic::Ordering::SeqCst);
    let spinner = node.spinner().map_err(dds("spinner"))?;
    tokio::spawn(spinner.spin());
    Ok((node, own))
}

/// Announces each topic type's RIHS01 hash in discovery as rmw does: the
/// USER_DATA of every reader and writer of the type holds
/// `typehash=RIHS01_<hex>;` (rmw_dds_common's encoding), which the ROS graph
/// API reads back (`ros2 topic info -v`, `TopicEndpointInfo.topic_type_hash`)
/// and rosbag2 records. A service's request and response topics both carry
/// the service type's hash, as rmw does. The endpoints ros2-client makes
/// for every node (`/rosout`, `/parameter_events`, the parameter services)
/// are in the same participant and get their hashes the same way.
fn announce_type_hashes(dp: &rustdds::DomainParticipant) {
    let announce = |dds_type: &str, hash: String| {
        dp.set_user_data_for_type(dds_type, format!("typehash={hash};").into_bytes())
    };
    let messages = topics::ALL
        .iter()
        .map(|spec| spec.type_name)
        .chain(msgs::builtin_endpoints::MESSAGES)
        .chain([msgs::lifecycle::TransitionEvent::TYPE_NAME]);
    for type_name in messages {
        let (Some(hash), Some((package, ty))) = (
            msgs::type_hash::rihs01(type_name),
            type_name.split_once("/msg/"),
        ) else {
            continue;
        };
        announce(
            &ros2_client::MessageTypeName::new(package, ty).dds_msg_type(),
            hash,
        );
    }
    for service in msgs::all_services() {
        let (Some(hash), Some((package, ty))) = (
            msgs::type_hash::service_rihs01(service),
            service.split_once("/srv/"),
        ) else {
            continue;
        };
        // ros2-client's DDS names of the two types (`dds_request_type` is
        // private to it): `pkg::srv::dds_::Service_Request_`.
        for part in ["Request", "Response"] {
            announce(&format!("{package}::srv::dds_::{ty}_{part}_"), hash.clone());
        }
    }
}

/// How long after its start a node yields to another live node of the same
/// full name: the newcomer yields, the node found later is warned about.
/// ROS discovery on loopback finds a running node in ~0.1 s; two nodes
/// started within this window of each other both refuse (a configuration
/// error either way, reported by both).
const DUPLICATE_WINDOW: Duration = Duration::from_secs(1);

/// Watches the ROS graph for another node of this node's full name. Within
/// [`DUPLICATE_WINDOW`] of `started` this node is the newcomer: it logs an
/// error and sends the reason on `refuse` (two would both publish `/clock`,
/// interleaved and so going backwards, and answer the same services).
/// Later, a newcomer is warned about once per participant.
fn watch_for_duplicates(
    node: &Node,
    own: ros2_client::Gid,
    fq: String,
    started: std::time::Instant,
    refuse: tokio::sync::mpsc::Sender<String>,
) {
    let Some(events) = node.status_receiver() else {
        return;
    };
    let log = node.logging_handle();
    tokio::spawn(async move {
        let mut warned = std::collections::BTreeSet::new();
        while let Ok(event) = events.recv().await {
            let ros2_client::NodeEvent::ParticipantEntities(info) = event else {
                continue;
            };
            if info.gid() == own || !info.nodes().iter().any(|n| n.fully_qualified_name() == fq) {
                continue;
            }
            let other = format!("{:?}", info.gid());
            if started.elapsed() < DUPLICATE_WINDOW {
                let why = format!(
                    "another node named {fq} is already running (DDS participant {other}): two would both publish /clock (interleaved, so going backwards) and answer the same services; start this one under another name (-r __node:=NAME) or namespace (-r __ns:=/NS)"
                );
                rosout!(log, LogLevel::Error, "{why}");
                let _ = refuse.send(why).await;
                return;
            }
            if warned.insert(other.clone()) {
                rosout!(
                    log,
                    LogLevel::Warn,
                    "a second node named {fq} appeared (DDS participant {other}); it should stop itself, as this one would"
                );
            }
        }
    });
}

/// The bag recorder, when `node.record` asks for one: every output and
/// applied input, in sim time.
/// Starts the recorder if `node.record` asks for it; its first write
/// failure is logged at once on `failure_log` (rosout ERROR), shows in
/// `/diagnostics` and makes the node's exit status non-zero.
fn start_recorder(
    params: &Params,
    log: &ros2_client::rosout::NodeLoggingHandle,
    failure_log: ros2_client::rosout::NodeLoggingHandle,
    offered: &[(String, usize)],
) -> Result<Option<Recorder>, NodeError> {
    if !params.node.record {
        return Ok(None);
    }
    let dir = if params.node.record_path.is_empty() {
        std::path::PathBuf::from(format!(
            "drillstring_{}",
            chrono::Utc::now().format("%Y_%m_%d-%H_%M_%S")
        ))
    } else {
        std::path::PathBuf::from(&params.node.record_path)
    };
    let shown = dir.display().to_string();
    let on_failure = move |e: &crate::bag::BagError| {
        rosout!(
            failure_log,
            LogLevel::Error,
            "recording to {shown} failed: {e}; the simulation runs on, nothing more is recorded, and the node will exit non-zero (the bag holds what was written before; `drillstring_sim bag repair` completes it)"
        );
    };
    let r = Recorder::start(dir.clone(), offered, on_failure)
        .map_err(|e| NodeError::Environment(format!("recording: {e}")))?;
    rosout!(*log, LogLevel::Info, "recording to {}", dir.display());
    Ok(Some(r))
}

/// The history depth of each recorded topic as the node's endpoint has it:
/// the topic table's, or a `qos_overrides` depth for that endpoint.
fn offered_depths(
    topics: &Topics,
    overrides: &std::collections::BTreeMap<(String, Role), QosOverride>,
) -> Vec<(String, usize)> {
    topics
        .offered_depths()
        .iter()
        .map(|(name, depth)| {
            let depth = [Role::Publisher, Role::Subscription]
                .into_iter()
                .find_map(|role| overrides.get(&(name.clone(), role)).and_then(|o| o.depth))
                .unwrap_or(*depth);
            (name.clone(), depth)
        })
        .collect()
}

fn spawn_thread(
    name: &str,
    f: impl FnOnce() + Send + 'static,
) -> Result<std::thread::JoinHandle<()>, NodeError> {
    std::thread::Builder::new()
        .name(name.into())
        .spawn(f)
        .map_err(|e| NodeError::Environment(format!("{name} thread: {e}")))
}

/// /diagnostics at its wall-clock rate (recorded too, when recording).
fn spawn_diagnostics(
    args: &NodeArgs,
    params: &Params,
    status: &Arc<Mutex<LoopStatus>>,
    rejected: &Arc<Rejections>,
    publisher: ros2_client::Publisher<msgs::diagnostic_msgs::DiagnosticArray>,
    record: Option<crate::bag::recorder::RecordSender>,
    topics: Topics,
) {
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
                let mut d = diagnostic_array(&fq, &frame, &s, &rejected);
                if let Some(rec) = &record {
                    d.status.push(super::diagnostics::recorder_status(&fq, rec));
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
                let _ = publisher.publish(d);
            }
        }
    });
}

/// The status line on stderr (`--status`), twice a second.
fn spawn_status_line(status: &Arc<Mutex<LoopStatus>>, rejected: &Arc<Rejections>) {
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

/// SIGINT and SIGTERM, caught from the moment this is made (tokio keeps a
/// delivery that arrives before the first `recv`).
struct Signals {
    interrupt: tokio::signal::unix::Signal,
    terminate: tokio::signal::unix::Signal,
}

impl Signals {
    fn install() -> Result<Self, NodeError> {
        use tokio::signal::unix::{signal, SignalKind};
        let handler =
            |kind| signal(kind).map_err(|e| NodeError::Environment(format!("signal handler: {e}")));
        Ok(Self {
            interrupt: handler(SignalKind::interrupt())?,
            terminate: handler(SignalKind::terminate())?,
        })
    }
}

/// Until SIGINT or SIGTERM, the physics thread ending, or a reason to
/// refuse to run (returned). At `start.0` the physics thread is let go
/// (`start.1`); returning before then drops the sender, and the thread ends
/// without a step.
async fn wait_for_shutdown(
    mut signals: Signals,
    physics: std::thread::JoinHandle<()>,
    refuse: &mut tokio::sync::mpsc::Receiver<String>,
    start: (tokio::time::Instant, mpsc::Sender<()>),
) -> Option<String> {
    let physics_done = tokio::task::spawn_blocking(move || {
        let _ = physics.join();
    });
    tokio::pin!(physics_done);
    let hold = tokio::time::sleep_until(start.0);
    tokio::pin!(hold);
    let mut go = Some(start.1);
    loop {
        tokio::select! {
            _ = signals.interrupt.recv() => return None,
            _ = signals.terminate.recv() => return None,
            _ = &mut physics_done => return None,
            Some(why) = refuse.recv() => return Some(why),
            _ = &mut hold, if go.is_some() => {
                if let Some(go) = go.take() {
                    let _ = go.send(());
                }
            }
        }
    }
}
