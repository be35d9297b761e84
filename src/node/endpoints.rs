//! The node's endpoints, made from the topic table: the output publishers
//! (and what each output goes to), the input subscriptions and the service
//! servers (and, in managed mode, the lifecycle servers and events), each
//! named in the node's namespace with its remapping and the QoS of its
//! direction and of the user's overrides.

use std::collections::BTreeMap;

use ros2_client::{MessageTypeName, Name, Node, ServiceMapping, ServiceTypeName};
use serde::{de::DeserializeOwned, Serialize};

use super::args::NodeArgs;
use super::dds::{dds, NodeError};
use super::qos;
use crate::msgs;
use crate::msgs::describe_type::{GetTypeDescriptionRequest, GetTypeDescriptionResponse};
use crate::msgs::lifecycle::{
    ChangeStateRequest, ChangeStateResponse, EmptyRequest, GetAvailableStatesResponse,
    GetAvailableTransitionsResponse, GetStateResponse, TransitionEvent,
};
use crate::params::qos::{QosOverride, Role};
use crate::runner::{AppliedInput, Output};
use crate::topics::{self, fully_qualified, Direction, Topic};

/// A topic or service name of the node, resolved against its namespace
/// and remappings.
pub fn name(args: &NodeArgs, relative: &str) -> Result<Name, NodeError> {
    let n = args.remap(relative);
    // A relative name may have its own namespace part (`sensors/torque`):
    // parsed, that stays relative to the node's namespace.
    let parsed = if args.namespace == "/" && !n.starts_with('/') {
        Name::parse(&format!("/{n}"))
    } else {
        Name::parse(&n)
    };
    parsed.map_err(|e| NodeError::Environment(format!("name `{n}`: {e:?}")))
}

/// Makes endpoints on a node.
pub struct Factory<'a> {
    pub node: &'a mut Node,
    pub args: &'a NodeArgs,
    pub overrides: &'a BTreeMap<(String, Role), QosOverride>,
}

impl Factory<'_> {
    /// The DDS topic of a table entry, with the QoS of its direction and
    /// any override of the user for that endpoint.
    fn topic(&mut self, spec: Topic) -> Result<rustdds::Topic, NodeError> {
        let (package, ty) = spec.package_and_type();
        let (role, base) = match spec.direction {
            Direction::Publish => (Role::Publisher, qos::reliable(spec.depth)),
            Direction::Subscribe => (Role::Subscription, qos::subscription(spec.depth)),
        };
        let key = (
            fully_qualified(&self.args.namespace, &self.args.remap(spec.name)),
            role,
        );
        self.node
            .create_topic(
                &name(self.args, spec.name)?,
                MessageTypeName::new(package, ty),
                &qos::overridden(base, self.overrides.get(&key)),
            )
            .map_err(dds(spec.name))
    }

    pub fn publisher<M: Serialize>(
        &mut self,
        spec: Topic,
    ) -> Result<ros2_client::Publisher<M>, NodeError> {
        let topic = self.topic(spec)?;
        self.node
            .create_publisher::<M>(&topic, None)
            .map_err(dds(spec.name))
    }

    pub fn subscription<M: DeserializeOwned + 'static>(
        &mut self,
        spec: Topic,
    ) -> Result<ros2_client::Subscription<M>, NodeError> {
        let topic = self.topic(spec)?;
        self.node
            .create_subscription::<M>(&topic, None)
            .map_err(dds(spec.name))
    }

    pub fn server<Req, Resp>(
        &mut self,
        relative: &str,
        (package, ty): (&str, &str),
    ) -> Result<ros2_client::Server<Req, Resp>, NodeError>
    where
        Req: ros2_client::Message + Clone + 'static,
        Resp: ros2_client::Message + 'static,
    {
        self.node
            .create_server::<Req, Resp>(
                ServiceMapping::Enhanced,
                &name(self.args, relative)?,
                &ServiceTypeName::new(package, ty),
                qos::service(),
                qos::service(),
            )
            .map_err(dds(relative))
    }
}

/// The publishers of the physics loop's outputs.
pub struct Publishers {
    bit: ros2_client::Publisher<msgs::BitState>,
    spans: ros2_client::Publisher<msgs::SpanLateralDisplacement>,
    stabilizers: ros2_client::Publisher<msgs::StabilizerReactions>,
    wall: ros2_client::Publisher<msgs::WallContacts>,
    surface: ros2_client::Publisher<msgs::SurfaceState>,
    kpis: ros2_client::Publisher<msgs::DrillingKpis>,
    sensors: Vec<ros2_client::Publisher<msgs::SensorReading>>,
    downhole: ros2_client::Publisher<msgs::DownholeSample>,
    telemetry: ros2_client::Publisher<msgs::DownholeSample>,
    incidents: ros2_client::Publisher<msgs::Incident>,
    markers: ros2_client::Publisher<msgs::visualization::MarkerArray>,
    clock: ros2_client::Publisher<msgs::rosgraph_msgs::Clock>,
}

impl Publishers {
    pub fn new(f: &mut Factory) -> Result<Publishers, NodeError> {
        Ok(Publishers {
            bit: f.publisher(topics::BIT_STATE)?,
            spans: f.publisher(topics::SPANS)?,
            stabilizers: f.publisher(topics::STABILIZERS)?,
            wall: f.publisher(topics::WALL_CONTACT)?,
            surface: f.publisher(topics::SURFACE)?,
            kpis: f.publisher(topics::KPIS)?,
            sensors: topics::SENSORS
                .iter()
                .map(|t| f.publisher(*t))
                .collect::<Result<_, _>>()?,
            downhole: f.publisher(topics::DOWNHOLE)?,
            telemetry: f.publisher(topics::TELEMETRY)?,
            incidents: f.publisher(topics::INCIDENTS)?,
            markers: f.publisher(topics::SHAPE_MARKERS)?,
            clock: f.publisher(topics::CLOCK)?,
        })
    }

    /// Writes an output to its topic. A sample a full writer could not take
    /// within its wait is dropped (the reader is too slow to keep up; the
    /// next sample supersedes it).
    pub fn publish(&self, o: Output) {
        let _ = match o {
            Output::BitState(m) => self.bit.publish(m).map_err(drop),
            Output::Spans(m) => self.spans.publish(m).map_err(drop),
            Output::Stabilizers(m) => self.stabilizers.publish(m).map_err(drop),
            Output::Wall(m) => self.wall.publish(m).map_err(drop),
            Output::Surface(m) => self.surface.publish(m).map_err(drop),
            Output::Kpis(m) => self.kpis.publish(m).map_err(drop),
            Output::Downhole {
                telemetry, sample, ..
            } => if telemetry {
                self.telemetry.publish(sample)
            } else {
                self.downhole.publish(sample)
            }
            .map_err(drop),
            Output::Sensor { channel, reading } => match self.sensors.get(channel) {
                Some(p) => p.publish(reading).map_err(drop),
                None => Ok(()),
            },
            Output::Clock(m) => self.clock.publish(m).map_err(drop),
            Output::Markers(m) => self.markers.publish(m).map_err(drop),
            // Every incident is announced: scripted, or injected (an input).
            Output::Incident(m)
            | Output::Input {
                input: AppliedInput::Incident(m),
                ..
            } => self.incidents.publish(m).map_err(drop),
            Output::Input { .. } => Ok(()),
        };
    }
}

/// The subscriptions of the rig inputs.
pub struct Subscriptions {
    pub surface_torque: ros2_client::Subscription<msgs::SurfaceTorque>,
    pub hook_load: ros2_client::Subscription<msgs::HookLoad>,
    pub vard: ros2_client::Subscription<msgs::VardCommand>,
    pub speed_setpoint: ros2_client::Subscription<msgs::SpeedSetpoint>,
    pub drawworks: ros2_client::Subscription<msgs::DrawworksCommand>,
}

impl Subscriptions {
    pub fn new(f: &mut Factory) -> Result<Subscriptions, NodeError> {
        Ok(Subscriptions {
            surface_torque: f.subscription(topics::SURFACE_TORQUE)?,
            hook_load: f.subscription(topics::HOOK_LOAD)?,
            vard: f.subscription(topics::VARD_COMMAND)?,
            speed_setpoint: f.subscription(topics::SPEED_SETPOINT)?,
            drawworks: f.subscription(topics::DRAWWORKS_COMMAND)?,
        })
    }
}

/// The reset, pause, step, inject_incident and get_type_description servers.
pub struct Servers {
    pub reset: ros2_client::Server<msgs::std_srvs::TriggerRequest, msgs::std_srvs::TriggerResponse>,
    pub pause: ros2_client::Server<msgs::std_srvs::SetBoolRequest, msgs::std_srvs::SetBoolResponse>,
    pub step: ros2_client::Server<msgs::StepSimulationRequest, msgs::StepSimulationResponse>,
    pub inject_incident:
        ros2_client::Server<msgs::InjectIncidentRequest, msgs::InjectIncidentResponse>,
    /// `~/get_type_description`, as rcl serves it.
    pub describe_type: ros2_client::Server<GetTypeDescriptionRequest, GetTypeDescriptionResponse>,
}

impl Servers {
    pub fn new(f: &mut Factory) -> Result<Servers, NodeError> {
        Ok(Servers {
            reset: f.server("reset", ("std_srvs", "Trigger"))?,
            pause: f.server("pause", ("std_srvs", "SetBool"))?,
            step: f.server("step", ("drillstring_sim", "StepSimulation"))?,
            inject_incident: f.server("inject_incident", ("drillstring_sim", "InjectIncident"))?,
            describe_type: f.server(
                &format!("{}/get_type_description", f.args.fully_qualified()),
                ("type_description_interfaces", "GetTypeDescription"),
            )?,
        })
    }
}

/// The services and event topic of the managed (lifecycle) mode, under the
/// node's name as rclcpp_lifecycle names them.
pub struct LifecycleServers {
    pub change_state: ros2_client::Server<ChangeStateRequest, ChangeStateResponse>,
    pub get_state: ros2_client::Server<EmptyRequest, GetStateResponse>,
    pub get_available_states: ros2_client::Server<EmptyRequest, GetAvailableStatesResponse>,
    pub get_available_transitions:
        ros2_client::Server<EmptyRequest, GetAvailableTransitionsResponse>,
    pub get_transition_graph: ros2_client::Server<EmptyRequest, GetAvailableTransitionsResponse>,
    pub transition_event: ros2_client::Publisher<TransitionEvent>,
}

impl LifecycleServers {
    pub fn new(f: &mut Factory) -> Result<LifecycleServers, NodeError> {
        let node = f.args.fully_qualified();
        let event_topic = f
            .node
            .create_topic(
                &name(f.args, &format!("{node}/transition_event"))?,
                MessageTypeName::new("lifecycle_msgs", "TransitionEvent"),
                &qos::reliable(10),
            )
            .map_err(dds("transition_event"))?;
        let own = |s: &str| format!("{node}/{s}");
        Ok(LifecycleServers {
            change_state: f.server(&own("change_state"), ("lifecycle_msgs", "ChangeState"))?,
            get_state: f.server(&own("get_state"), ("lifecycle_msgs", "GetState"))?,
            get_available_states: f.server(
                &own("get_available_states"),
                ("lifecycle_msgs", "GetAvailableStates"),
            )?,
            get_available_transitions: f.server(
                &own("get_available_transitions"),
                ("lifecycle_msgs", "GetAvailableTransitions"),
            )?,
            get_transition_graph: f.server(
                &own("get_transition_graph"),
                ("lifecycle_msgs", "GetAvailableTransitions"),
            )?,
            transition_event: f
                .node
                .create_publisher(&event_topic, None)
                .map_err(dds("transition_event"))?,
        })
    }
}
