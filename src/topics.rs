//! The node's topics, in one table: name (relative to the node's namespace
//! unless absolute), message type, direction and history depth. The node's
//! publishers and subscriptions and the bag recorder all read it.

use crate::msgs;

/// Which way a topic flows, seen from the node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Publish,
    Subscribe,
}

/// One topic of the node. All are reliable and volatile (the QoS profile
/// built from `depth`, then any `qos_overrides.*` of the user).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Topic {
    /// As the node declares it: relative (`bit_state`) or absolute (`/clock`).
    pub name: &'static str,
    /// Full ROS type name, `pkg/msg/Type`.
    pub type_name: &'static str,
    pub direction: Direction,
    /// History depth (KeepLast).
    pub depth: usize,
}

impl Topic {
    /// The package and the type of [`type_name`](Self::type_name)
    /// (`drillstring_sim`, `BitState`).
    pub fn package_and_type(&self) -> (&'static str, &'static str) {
        let (package, rest) = self
            .type_name
            .split_once('/')
            .unwrap_or(("", self.type_name));
        (package, rest.rsplit('/').next().unwrap_or(rest))
    }
}

/// History of the state publishers: a second of output at the default rate,
/// so bursts (stepping on request) reach reliable readers whole.
const OUTPUT_DEPTH: usize = 100;

/// History of the input subscriptions.
const INPUT_DEPTH: usize = 10;

const fn publish(name: &'static str, type_name: &'static str, depth: usize) -> Topic {
    Topic {
        name,
        type_name,
        direction: Direction::Publish,
        depth,
    }
}

const fn subscribe(name: &'static str, type_name: &'static str) -> Topic {
    Topic {
        name,
        type_name,
        direction: Direction::Subscribe,
        depth: INPUT_DEPTH,
    }
}

pub const BIT_STATE: Topic = publish("bit_state", msgs::BitState::TYPE_NAME, OUTPUT_DEPTH);
pub const SPANS: Topic = publish(
    "span_lateral_displacement",
    msgs::SpanLateralDisplacement::TYPE_NAME,
    OUTPUT_DEPTH,
);
pub const STABILIZERS: Topic = publish(
    "stabilizer_reactions",
    msgs::StabilizerReactions::TYPE_NAME,
    OUTPUT_DEPTH,
);
/// Wall contact along the string (published with `well.wall_contact`).
pub const WALL_CONTACT: Topic =
    publish("wall_contact", msgs::WallContacts::TYPE_NAME, OUTPUT_DEPTH);
pub const SURFACE: Topic = publish("surface_state", msgs::SurfaceState::TYPE_NAME, OUTPUT_DEPTH);
pub const KPIS: Topic = publish("drilling_kpis", msgs::DrillingKpis::TYPE_NAME, OUTPUT_DEPTH);
pub const DOWNHOLE: Topic = publish(
    "downhole/high_rate",
    msgs::DownholeSample::TYPE_NAME,
    OUTPUT_DEPTH,
);
pub const TELEMETRY: Topic = publish(
    "downhole/telemetry",
    msgs::DownholeSample::TYPE_NAME,
    OUTPUT_DEPTH,
);
/// The surface sensors, in the order of `params::Sensors::NAMES`.
pub const SENSORS: [Topic; 4] = [
    publish(
        "sensors/torque",
        msgs::SensorReading::TYPE_NAME,
        OUTPUT_DEPTH,
    ),
    publish(
        "sensors/speed",
        msgs::SensorReading::TYPE_NAME,
        OUTPUT_DEPTH,
    ),
    publish(
        "sensors/hook_load",
        msgs::SensorReading::TYPE_NAME,
        OUTPUT_DEPTH,
    ),
    publish(
        "sensors/block_position",
        msgs::SensorReading::TYPE_NAME,
        OUTPUT_DEPTH,
    ),
];
/// Each incident as it takes effect (injected or scripted).
pub const INCIDENTS: Topic = publish("incidents", msgs::Incident::TYPE_NAME, OUTPUT_DEPTH);
/// The deflected shape and wall contacts for RViz and Foxglove (only the
/// latest matters to a viewer: a short history).
pub const SHAPE_MARKERS: Topic = publish(
    "shape_markers",
    msgs::visualization::MarkerArray::TYPE_NAME,
    10,
);
pub const CLOCK: Topic = publish("/clock", msgs::rosgraph_msgs::Clock::TYPE_NAME, 1);
pub const DIAGNOSTICS: Topic = publish(
    "/diagnostics",
    msgs::diagnostic_msgs::DiagnosticArray::TYPE_NAME,
    10,
);
pub const SURFACE_TORQUE: Topic = subscribe("surface_torque", msgs::SurfaceTorque::TYPE_NAME);
pub const HOOK_LOAD: Topic = subscribe("hook_load", msgs::HookLoad::TYPE_NAME);
pub const VARD_COMMAND: Topic = subscribe("vard_command", msgs::VardCommand::TYPE_NAME);
pub const SPEED_SETPOINT: Topic = subscribe("speed_setpoint", msgs::SpeedSetpoint::TYPE_NAME);
pub const DRAWWORKS_COMMAND: Topic =
    subscribe("drawworks_command", msgs::DrawworksCommand::TYPE_NAME);

/// Every topic of the node.
pub const ALL: [Topic; 21] = [
    BIT_STATE,
    SPANS,
    STABILIZERS,
    WALL_CONTACT,
    SURFACE,
    KPIS,
    SENSORS[0],
    SENSORS[1],
    SENSORS[2],
    SENSORS[3],
    DOWNHOLE,
    TELEMETRY,
    INCIDENTS,
    SHAPE_MARKERS,
    CLOCK,
    DIAGNOSTICS,
    SURFACE_TORQUE,
    HOOK_LOAD,
    VARD_COMMAND,
    SPEED_SETPOINT,
    DRAWWORKS_COMMAND,
];

/// A topic name resolved in `namespace` (absolute names stay as they are),
/// e.g. `bit_state` in `/drillstring` is `/drillstring/bit_state`.
pub fn fully_qualified(namespace: &str, name: &str) -> String {
    if name.starts_with('/') {
        name.to_string()
    } else if namespace == "/" {
        format!("/{name}")
    } else {
        format!("{namespace}/{name}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_types_split_into_package_and_type() {
        for (i, a) in ALL.iter().enumerate() {
            assert!(ALL[i + 1..].iter().all(|b| b.name != a.name), "{}", a.name);
            let (package, ty) = a.package_and_type();
            assert_eq!(format!("{package}/msg/{ty}"), a.type_name);
        }
        assert_eq!(fully_qualified("/", "bit_state"), "/bit_state");
        assert_eq!(fully_qualified("/a/b", "bit_state"), "/a/b/bit_state");
        assert_eq!(fully_qualified("/a", "/clock"), "/clock");
    }
}
