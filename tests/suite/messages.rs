//! The Rust message types agree with what rosidl generated from the same
//! `.msg` / `.srv` files (and, for the standard types written out by hand,
//! with the installed ROS packages): field names, types and order of the
//! definition text the MCAP schemas carry, the serde field order (the CDR
//! order), and the CDR size of a default value against the layout rosidl
//! describes; and the crate's type descriptions and RIHS01 hashes are
//! rosidl's. rosidl's type descriptions (`share/<pkg>/<kind>/<Type>.json`)
//! are written by `scripts/setup.sh`; this test needs them.

use std::path::{Path, PathBuf};

use drillstring_sim::msgs::{
    self, diagnostic_msgs, rosgraph_msgs, std_msgs, std_srvs, visualization,
};
use serde::Serialize;
use serde_json::Value;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// rosidl's type description file of `type_name` (`pkg/kind/Type`; a
/// service's `pkg/srv/Type_Request` is in `Type.json`), parsed.
fn rosidl_json(type_name: &str) -> (PathBuf, Value) {
    let mut parts = type_name.split('/');
    let (pkg, kind, ty) = (
        parts.next().unwrap(),
        parts.next().unwrap(),
        parts.next().unwrap(),
    );
    let file_ty = ty
        .strip_suffix("_Request")
        .or_else(|| ty.strip_suffix("_Response"))
        .unwrap_or(ty);
    let candidates: Vec<PathBuf> = ["install", ".venv"]
        .iter()
        .map(|prefix| {
            Path::new(ROOT)
                .join(prefix)
                .join("share")
                .join(pkg)
                .join(kind)
                .join(format!("{file_ty}.json"))
        })
        .collect();
    let path = candidates.iter().find(|p| p.exists()).unwrap_or_else(|| {
        panic!(
            "no rosidl type description for {type_name} at {candidates:?}: run scripts/setup.sh (it builds the interfaces this test compares against)"
        )
    });
    let json = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    (path.clone(), json)
}

/// rosidl's description of `type_name` (`pkg/kind/Type`, or a service's
/// `pkg/srv/Type_Request`): its fields as (name, type_id, capacity, nested).
fn rosidl_fields(type_name: &str) -> Vec<(String, u64, u64, String)> {
    let (path, json) = rosidl_json(type_name);
    let msg = &json["type_description_msg"];
    let all = std::iter::once(&msg["type_description"])
        .chain(msg["referenced_type_descriptions"].as_array().unwrap());
    let description = all
        .into_iter()
        .find(|d| d["type_name"] == type_name)
        .unwrap_or_else(|| panic!("{type_name} not described in {}", path.display()));
    description["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let t = &f["type"];
            (
                f["name"].as_str().unwrap().to_string(),
                t["type_id"].as_u64().unwrap(),
                t["capacity"].as_u64().unwrap(),
                t["nested_type_name"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

/// The fields of a definition text as the crate describes them (the same
/// description its type hashes are computed from): name, type id,
/// capacity, nested type.
fn definition_fields(type_name: &str, text: &str) -> Vec<(String, u64, u64, String)> {
    msgs::type_hash::fields(type_name, text)
        .unwrap_or_else(|| panic!("{type_name}: a line is not a field: {text:?}"))
        .into_iter()
        .map(|f| {
            (
                f.name,
                u64::from(f.ty.type_id),
                f.ty.capacity,
                f.ty.nested_type_name,
            )
        })
        .collect()
}

/// The serde field names of a value, in serialization (CDR) order.
fn serde_order<T: Serialize>(v: &T) -> Vec<String> {
    match serde_yaml::to_value(v).unwrap() {
        serde_yaml::Value::Mapping(m) => {
            m.keys().map(|k| k.as_str().unwrap().to_string()).collect()
        }
        other => panic!("not a struct: {other:?}"),
    }
}

/// The CDR size of a default value of `type_name` (zeros, empty strings and
/// sequences) from rosidl's layout: primitives aligned to their size,
/// strings and sequences a 4-byte length (strings also their NUL).
fn default_cdr_size(type_name: &str, offset: usize) -> usize {
    let align = |at: usize, n: usize| at.div_ceil(n) * n;
    let mut at = offset;
    for (_, id, capacity, nested) in rosidl_fields(type_name) {
        let (base, array) = (id % 48, id / 48);
        let element = |at: usize| -> usize {
            match base {
                1 => default_cdr_size(&nested, at),
                2 | 3 | 15 | 16 => at + 1,
                4 | 5 => align(at, 2) + 2,
                6 | 7 | 10 => align(at, 4) + 4,
                8 | 9 | 11 => align(at, 8) + 8,
                17 => align(at, 4) + 5,
                other => panic!("{type_name}: field type {other} not handled"),
            }
        };
        at = match array {
            0 => element(at),
            1 => (0..capacity).fold(at, |a, _| element(a)),
            _ => align(at, 4) + 4,
        };
    }
    at
}

fn check<T: Serialize + Default>(type_name: &str, definition: &str) {
    let expected = rosidl_fields(type_name);
    assert_eq!(
        definition_fields(type_name, definition),
        expected,
        "{type_name}: the definition text differs from rosidl's"
    );
    let names: Vec<String> = expected.iter().map(|f| f.0.clone()).collect();
    assert_eq!(
        serde_order(&T::default()),
        names,
        "{type_name}: Rust fields (CDR order) differ from rosidl's"
    );
    let body = cdr_encoding::to_vec::<T, byteorder::LittleEndian>(&T::default()).unwrap();
    assert_eq!(
        body.len(),
        default_cdr_size(type_name, 0),
        "{type_name}: CDR size of a default value differs from rosidl's layout (a field of another width?)"
    );
}

/// `check` of a type that carries its own name and definition text.
macro_rules! check_own {
    ($t:ty) => {
        check::<$t>(<$t>::TYPE_NAME, <$t>::DEFINITION)
    };
}

#[test]
fn every_message_type_matches_rosidl() {
    use msgs::*;
    check_own!(BitState);
    check_own!(SpanLateral);
    check_own!(SpanLateralDisplacement);
    check_own!(StabilizerReaction);
    check_own!(StabilizerReactions);
    check_own!(WallContact);
    check_own!(WallContacts);
    check_own!(SurfaceState);
    check_own!(SurfaceTorque);
    check_own!(HookLoad);
    check_own!(VardCommand);
    check_own!(SpeedSetpoint);
    check_own!(DrillingKpis);
    check_own!(SensorReading);
    check_own!(DownholeSample);
    check_own!(DrawworksCommand);
    check_own!(Incident);
    check_own!(StepSimulationRequest);
    check_own!(StepSimulationResponse);
    check_own!(InjectIncidentRequest);
    check_own!(InjectIncidentResponse);
}

#[test]
fn the_standard_types_written_out_here_match_their_ros_packages() {
    check_own!(std_msgs::Time);
    check_own!(std_msgs::Header);
    check_own!(rosgraph_msgs::Clock);
    check_own!(diagnostic_msgs::KeyValue);
    check_own!(diagnostic_msgs::DiagnosticStatus);
    check_own!(diagnostic_msgs::DiagnosticArray);
    check_own!(visualization::Duration);
    check_own!(visualization::ColorRgba);
    check_own!(visualization::Point);
    check_own!(visualization::Vector3);
    check_own!(visualization::Quaternion);
    check_own!(visualization::Pose);
    check_own!(visualization::CompressedImage);
    check_own!(visualization::UvCoordinate);
    check_own!(visualization::MeshFile);
    check_own!(visualization::Marker);
    check_own!(visualization::MarkerArray);
    use msgs::lifecycle as lc;
    check_own!(lc::State);
    check_own!(lc::Transition);
    check_own!(lc::TransitionDescription);
    check_own!(lc::TransitionEvent);
    check_own!(lc::ChangeStateRequest);
    check_own!(lc::ChangeStateResponse);
    check_own!(lc::GetStateResponse);
    check_own!(lc::GetAvailableStatesResponse);
    check_own!(lc::GetAvailableTransitionsResponse);
    for service in ["GetState", "GetAvailableStates", "GetAvailableTransitions"] {
        check::<lc::EmptyRequest>(
            &format!("lifecycle_msgs/srv/{service}_Request"),
            lc::EmptyRequest::DEFINITION,
        );
    }
    check::<std_srvs::TriggerRequest>(
        "std_srvs/srv/Trigger_Request",
        "uint8 structure_needs_at_least_one_member\n",
    );
    check::<std_srvs::TriggerResponse>(
        "std_srvs/srv/Trigger_Response",
        "bool success\nstring message\n",
    );
    check::<std_srvs::SetBoolRequest>("std_srvs/srv/SetBool_Request", "bool data\n");
    check::<std_srvs::SetBoolResponse>(
        "std_srvs/srv/SetBool_Response",
        "bool success\nstring message\n",
    );
}

/// rosidl's RIHS01 hash of a message type, from its own type description
/// file.
fn rosidl_hash(type_name: &str) -> String {
    let (path, json) = rosidl_json(type_name);
    json["type_hashes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["type_name"] == type_name)
        .and_then(|h| h["hash_string"].as_str())
        .unwrap_or_else(|| panic!("{} has no hash for {type_name}", path.display()))
        .to_string()
}

/// The RIHS01 hashes the crate computes for every message type it defines
/// equal rosidl's (a hash is all or nothing: one field name, type, bound,
/// order or referenced type off, or one byte of the JSON layout, and it
/// differs).
#[test]
fn type_hashes_equal_rosidls() {
    let types = [
        std_msgs::Time::TYPE_NAME,
        std_msgs::Header::TYPE_NAME,
        rosgraph_msgs::Clock::TYPE_NAME,
        diagnostic_msgs::KeyValue::TYPE_NAME,
        diagnostic_msgs::DiagnosticStatus::TYPE_NAME,
        diagnostic_msgs::DiagnosticArray::TYPE_NAME,
        msgs::BitState::TYPE_NAME,
        msgs::SpanLateral::TYPE_NAME,
        msgs::SpanLateralDisplacement::TYPE_NAME,
        msgs::StabilizerReaction::TYPE_NAME,
        msgs::StabilizerReactions::TYPE_NAME,
        msgs::WallContact::TYPE_NAME,
        msgs::WallContacts::TYPE_NAME,
        msgs::SurfaceState::TYPE_NAME,
        msgs::SurfaceTorque::TYPE_NAME,
        msgs::HookLoad::TYPE_NAME,
        msgs::VardCommand::TYPE_NAME,
        msgs::SpeedSetpoint::TYPE_NAME,
        msgs::DrillingKpis::TYPE_NAME,
        msgs::SensorReading::TYPE_NAME,
        msgs::DownholeSample::TYPE_NAME,
        msgs::DrawworksCommand::TYPE_NAME,
        msgs::Incident::TYPE_NAME,
        visualization::Marker::TYPE_NAME,
        visualization::MarkerArray::TYPE_NAME,
        visualization::Pose::TYPE_NAME,
        visualization::CompressedImage::TYPE_NAME,
        msgs::lifecycle::TransitionEvent::TYPE_NAME,
    ];
    for t in types.into_iter().chain(msgs::builtin_endpoints::MESSAGES) {
        let ours = msgs::type_hash::rihs01(t).unwrap_or_else(|| panic!("no description of {t}"));
        assert_eq!(ours, rosidl_hash(t), "{t}");
    }
    // Every topic's type is among them.
    for topic in drillstring_sim::topics::ALL {
        assert!(types.contains(&topic.type_name), "{}", topic.type_name);
    }
}

/// The same for the services the node serves (the service type, with its
/// `_Request`, `_Response`, `_Event` and `service_msgs/ServiceEventInfo`),
/// against rosidl's files for the project's services and std_srvs.
#[test]
fn service_type_hashes_equal_rosidls() {
    for service in msgs::all_services() {
        let ours = msgs::type_hash::service_rihs01(service)
            .unwrap_or_else(|| panic!("no description of {service}"));
        assert_eq!(ours, rosidl_hash(service), "{service}");
    }
}
