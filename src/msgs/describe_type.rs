//! The answer to `type_description_interfaces/srv/GetTypeDescription` (the
//! node's `~/get_type_description`, as rcl serves it): a type's description,
//! the one its RIHS01 hash is taken over, its referenced types, and the
//! sources the crate holds, for every message type and service it defines.

use serde::{Deserialize, Serialize};

use super::type_hash::{self, IndividualType, TypeDescription};

/// `type_description_interfaces/msg/FieldType`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FieldType {
    pub type_id: u8,
    pub capacity: u64,
    pub string_capacity: u64,
    pub nested_type_name: String,
}

/// `type_description_interfaces/msg/Field`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Field {
    pub name: String,
    pub r#type: FieldType,
    pub default_value: String,
}

/// `type_description_interfaces/msg/IndividualTypeDescription`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct IndividualTypeDescription {
    pub type_name: String,
    pub fields: Vec<Field>,
}

/// `type_description_interfaces/msg/TypeDescription`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TypeDescriptionMsg {
    pub type_description: IndividualTypeDescription,
    pub referenced_type_descriptions: Vec<IndividualTypeDescription>,
}

/// `type_description_interfaces/msg/TypeSource`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TypeSource {
    pub type_name: String,
    pub encoding: String,
    pub raw_file_contents: String,
}

/// `type_description_interfaces/msg/KeyValue`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}

/// `type_description_interfaces/srv/GetTypeDescription` request.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetTypeDescriptionRequest {
    pub type_name: String,
    pub type_hash: String,
    pub include_type_sources: bool,
}

/// `type_description_interfaces/srv/GetTypeDescription` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetTypeDescriptionResponse {
    pub successful: bool,
    pub failure_reason: String,
    pub type_description: TypeDescriptionMsg,
    pub type_sources: Vec<TypeSource>,
    pub extra_information: Vec<KeyValue>,
}

fn individual(t: &IndividualType) -> IndividualTypeDescription {
    IndividualTypeDescription {
        type_name: t.type_name.clone(),
        fields: t
            .fields
            .iter()
            .map(|f| Field {
                name: f.name.clone(),
                r#type: FieldType {
                    type_id: f.ty.type_id,
                    capacity: f.ty.capacity,
                    string_capacity: f.ty.string_capacity,
                    nested_type_name: f.ty.nested_type_name.clone(),
                },
                // The crate's types have no default values.
                default_value: String::new(),
            })
            .collect(),
    }
}

/// The source of one type as rosidl lists it: a message's `.msg` text, a
/// service's `.srv` text (request, `---`, response, as the crate holds
/// them), and `implicit` (no text) for the types a service implies.
fn source(type_name: &str) -> TypeSource {
    let implicit = ["_Request", "_Response", "_Event"]
        .iter()
        .any(|s| type_name.contains("/srv/") && type_name.ends_with(s));
    let (encoding, text) = if implicit {
        ("implicit", String::new())
    } else if type_name.contains("/srv/") {
        let part = |p: &str| super::definition(&format!("{type_name}_{p}")).unwrap_or("");
        (
            "srv",
            format!("{}\n---{}", part("Request"), part("Response")),
        )
    } else {
        (
            "msg",
            super::definition(type_name).unwrap_or("").to_string(),
        )
    };
    TypeSource {
        type_name: type_name.to_string(),
        encoding: encoding.to_string(),
        raw_file_contents: text,
    }
}

fn refused(reason: String) -> GetTypeDescriptionResponse {
    GetTypeDescriptionResponse {
        successful: false,
        failure_reason: reason,
        ..Default::default()
    }
}

/// Answers a request: the description of `type_name` (`pkg/msg/Type` or
/// `pkg/srv/Service`) if the crate defines it and, when the request names
/// a hash, that hash is the type's; else a refusal that says why.
pub fn answer(req: &GetTypeDescriptionRequest) -> GetTypeDescriptionResponse {
    let description: Option<TypeDescription> = if super::is_service(&req.type_name) {
        type_hash::service_description(&req.type_name)
    } else {
        type_hash::type_description(&req.type_name)
    };
    let Some(d) = description else {
        return refused(format!(
            "type `{}` is not one this node uses (its message types: pkg/msg/Type; services: {})",
            req.type_name,
            super::all_services().collect::<Vec<_>>().join(", ")
        ));
    };
    let hash = d.rihs01();
    if !req.type_hash.is_empty() && req.type_hash != hash {
        return refused(format!(
            "type hash mismatch for `{}`: asked for {}, this node's is {hash}",
            req.type_name, req.type_hash
        ));
    }
    let type_sources = if req.include_type_sources {
        std::iter::once(&d.type_description)
            .chain(&d.referenced_type_descriptions)
            .map(|t| source(&t.type_name))
            .collect()
    } else {
        Vec::new()
    };
    GetTypeDescriptionResponse {
        successful: true,
        failure_reason: String::new(),
        type_description: TypeDescriptionMsg {
            type_description: individual(&d.type_description),
            referenced_type_descriptions: d
                .referenced_type_descriptions
                .iter()
                .map(individual)
                .collect(),
        },
        type_sources,
        extra_information: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_known_type_is_described_and_a_wrong_hash_or_unknown_type_refused() {
        let ask = |name: &str, hash: &str| {
            answer(&GetTypeDescriptionRequest {
                type_name: name.into(),
                type_hash: hash.into(),
                include_type_sources: true,
            })
        };
        let ok = ask("drillstring_sim/msg/BitState", "");
        assert!(ok.successful, "{}", ok.failure_reason);
        assert_eq!(
            ok.type_description.type_description.fields[0].name,
            "header"
        );
        // BitState references Header and Time: three sources, all .msg.
        assert_eq!(ok.type_sources.len(), 3);
        assert!(ok
            .type_sources
            .iter()
            .all(|s| s.encoding == "msg" && !s.raw_file_contents.is_empty()));
        let hash = type_hash::rihs01("drillstring_sim/msg/BitState").unwrap_or_default();
        assert!(ask("drillstring_sim/msg/BitState", &hash).successful);
        let wrong = ask("drillstring_sim/msg/BitState", "RIHS01_00");
        assert!(!wrong.successful && wrong.failure_reason.contains("mismatch"));
        let unknown = ask("nav_msgs/msg/Odometry", "");
        assert!(!unknown.successful && unknown.failure_reason.contains("nav_msgs/msg/Odometry"));
        let srv = ask("std_srvs/srv/Trigger", "");
        assert!(srv.successful);
        let encodings: Vec<&str> = srv
            .type_sources
            .iter()
            .map(|s| s.encoding.as_str())
            .collect();
        assert_eq!(encodings[0], "srv");
        assert!(encodings.contains(&"implicit"));
    }
}
