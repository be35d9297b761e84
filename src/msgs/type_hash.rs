//! Type descriptions and RIHS01 type hashes of the message types (REP 2011,
//! as rosidl computes them): each type's fields from its definition text,
//! the referenced types in name order, the description serialized as
//! rosidl's hashing JSON (`json.dumps` with `", "` and `": "` separators,
//! no default values), and `RIHS01_` + its SHA-256 in hex. rmw announces
//! these in discovery; rosbag2 records them in the bag.

use std::collections::BTreeMap;

use sha2::{Digest, Sha256};

use super::definition;

/// `type_description_interfaces/msg/FieldType` ids.
const NESTED_TYPE: u8 = 1;
const STRING: u8 = 17;
const WSTRING: u8 = 18;
const BOUNDED_STRING: u8 = 21;
const BOUNDED_WSTRING: u8 = 22;
/// Offsets of the array kinds: fixed size, bounded and unbounded sequences.
const ARRAY: u8 = 48;
const BOUNDED_SEQUENCE: u8 = 96;
const UNBOUNDED_SEQUENCE: u8 = 144;

/// The field type id of a `.msg` primitive.
fn primitive_id(ros: &str) -> Option<u8> {
    Some(match ros {
        "int8" => 2,
        "uint8" | "char" => 3,
        "int16" => 4,
        "uint16" => 5,
        "int32" => 6,
        "uint32" => 7,
        "int64" => 8,
        "uint64" => 9,
        "float32" => 10,
        "float64" => 11,
        "bool" => 15,
        "byte" => 16,
        "string" => STRING,
        "wstring" => WSTRING,
        _ => return None,
    })
}

/// One field's type as a type description carries it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldType {
    pub type_id: u8,
    /// Array size or sequence bound (0: none).
    pub capacity: u64,
    /// Bound of a bounded string (0: none).
    pub string_capacity: u64,
    /// `pkg/msg/Type` of a nested type, else empty.
    pub nested_type_name: String,
}

/// One field: its name and type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    pub name: String,
    pub ty: FieldType,
}

/// One type's description: its full name and its fields in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IndividualType {
    pub type_name: String,
    pub fields: Vec<Field>,
}

/// A type and every type it references (transitively), the latter in name
/// order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TypeDescription {
    pub type_description: IndividualType,
    pub referenced_type_descriptions: Vec<IndividualType>,
}

/// The type of one field from its `.msg` type word (`float64`,
/// `string<=8`, `pkg/Type[]`, `Type[<=4]`, `int32[3]`) in `package`.
fn field_type(package: &str, word: &str) -> Option<FieldType> {
    let (base, offset, capacity) = match word.split_once('[') {
        None => (word, 0, 0),
        Some((b, "]")) => (b, UNBOUNDED_SEQUENCE, 0),
        Some((b, rest)) => {
            let n = rest.strip_suffix(']')?;
            match n.strip_prefix("<=") {
                Some(n) => (b, BOUNDED_SEQUENCE, n.parse().ok()?),
                None => (b, ARRAY, n.parse().ok()?),
            }
        }
    };
    let (base, string_capacity) = match base.split_once("<=") {
        Some((b, n)) => (b, n.parse().ok()?),
        None => (base, 0),
    };
    let (id, nested) = match primitive_id(base) {
        Some(STRING) if string_capacity > 0 => (BOUNDED_STRING, String::new()),
        Some(WSTRING) if string_capacity > 0 => (BOUNDED_WSTRING, String::new()),
        Some(id) => (id, String::new()),
        None => {
            let nested = match base.split_once('/') {
                Some((p, t)) => format!("{p}/msg/{t}"),
                None => format!("{package}/msg/{base}"),
            };
            (NESTED_TYPE, nested)
        }
    };
    Some(FieldType {
        type_id: id + offset,
        capacity,
        string_capacity,
        nested_type_name: nested,
    })
}

/// The fields of a definition text (constants and comments skipped), or
/// `None` if a line is not a field rosidl would accept.
pub fn fields(type_name: &str, text: &str) -> Option<Vec<Field>> {
    let package = type_name.split('/').next().unwrap_or("");
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else {
            if line.is_empty() {
                continue;
            }
            return None;
        };
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue; // a constant
        }
        out.push(Field {
            name: name.to_string(),
            ty: field_type(package, ty)?,
        });
    }
    Some(out)
}

/// The description of a message type the crate defines, with every type
/// it references.
pub fn type_description(type_name: &str) -> Option<TypeDescription> {
    let individual = |name: &str| {
        Some(IndividualType {
            type_name: name.to_string(),
            fields: fields(name, definition(name)?)?,
        })
    };
    let main = individual(type_name)?;
    let mut referenced = BTreeMap::new();
    let mut pending: Vec<String> = nested_names(&main);
    while let Some(name) = pending.pop() {
        if referenced.contains_key(&name) || name == type_name {
            continue;
        }
        let t = individual(&name)?;
        pending.extend(nested_names(&t));
        referenced.insert(name, t);
    }
    Some(TypeDescription {
        type_description: main,
        referenced_type_descriptions: referenced.into_values().collect(),
    })
}

/// A field holding a nested type (`array`: a sequence bounded to 1).
fn nested_field(name: &str, type_name: &str, bounded_to_one: bool) -> Field {
    Field {
        name: name.to_string(),
        ty: FieldType {
            type_id: NESTED_TYPE + if bounded_to_one { BOUNDED_SEQUENCE } else { 0 },
            capacity: u64::from(bounded_to_one),
            string_capacity: 0,
            nested_type_name: type_name.to_string(),
        },
    }
}

/// The description of a service (`pkg/srv/Service`) as rosidl makes it:
/// the service type holds `request_message`, `response_message` and
/// `event_message`; `Service_Event` holds a `service_msgs/ServiceEventInfo`
/// and a request and a response each as a sequence bounded to 1 (REP 2011,
/// rosidl's `generate_type_description` for services). rmw announces this
/// hash on both of the service's topics.
pub fn service_description(service: &str) -> Option<TypeDescription> {
    let (request, response, event) = (
        format!("{service}_Request"),
        format!("{service}_Response"),
        format!("{service}_Event"),
    );
    let main = IndividualType {
        type_name: service.to_string(),
        fields: vec![
            nested_field("request_message", &request, false),
            nested_field("response_message", &response, false),
            nested_field("event_message", &event, false),
        ],
    };
    let event_type = IndividualType {
        type_name: event.clone(),
        fields: vec![
            nested_field(
                "info",
                super::service_msgs::ServiceEventInfo::TYPE_NAME,
                false,
            ),
            nested_field("request", &request, true),
            nested_field("response", &response, true),
        ],
    };
    let mut referenced = BTreeMap::new();
    for name in [
        &request,
        &response,
        super::service_msgs::ServiceEventInfo::TYPE_NAME,
    ] {
        let d = type_description(name)?;
        for t in d.referenced_type_descriptions {
            referenced.insert(t.type_name.clone(), t);
        }
        referenced.insert(name.to_string(), d.type_description);
    }
    referenced.insert(event, event_type);
    Some(TypeDescription {
        type_description: main,
        referenced_type_descriptions: referenced.into_values().collect(),
    })
}

/// The RIHS01 hash of a service the node serves (`pkg/srv/Service`).
pub fn service_rihs01(service: &str) -> Option<String> {
    service_description(service).map(|d| d.rihs01())
}

fn nested_names(t: &IndividualType) -> Vec<String> {
    t.fields
        .iter()
        .filter(|f| !f.ty.nested_type_name.is_empty())
        .map(|f| f.ty.nested_type_name.clone())
        .collect()
}

/// A JSON string literal as Python's `json.dumps` writes an ASCII name.
fn quoted(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

fn individual_json(t: &IndividualType) -> String {
    let fields: Vec<String> = t
        .fields
        .iter()
        .map(|f| {
            format!(
                "{{\"name\": {}, \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \"nested_type_name\": {}}}}}",
                quoted(&f.name),
                f.ty.type_id,
                f.ty.capacity,
                f.ty.string_capacity,
                quoted(&f.ty.nested_type_name)
            )
        })
        .collect();
    format!(
        "{{\"type_name\": {}, \"fields\": [{}]}}",
        quoted(&t.type_name),
        fields.join(", ")
    )
}

impl TypeDescription {
    /// The text rosidl hashes: the description as `json.dumps` writes it
    /// with `separators=(', ', ': ')`, field default values left out.
    pub fn hashing_json(&self) -> String {
        let referenced: Vec<String> = self
            .referenced_type_descriptions
            .iter()
            .map(individual_json)
            .collect();
        format!(
            "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
            individual_json(&self.type_description),
            referenced.join(", ")
        )
    }

    /// The RIHS01 hash: `RIHS01_` and the SHA-256 of [`hashing_json`](Self::hashing_json) in hex.
    pub fn rihs01(&self) -> String {
        let digest = Sha256::digest(self.hashing_json().as_bytes());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        format!("RIHS01_{hex}")
    }
}

/// The RIHS01 hash of a message type the crate defines.
pub fn rihs01(type_name: &str) -> Option<String> {
    type_description(type_name).map(|d| d.rihs01())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_types_cover_arrays_sequences_and_bounded_strings() {
        let f = fields(
            "p/msg/T",
            "int32[3] a\nstring<=8 b\nOther[<=2] c\nq/U[] d\nbyte K=1\nfloat64 x # comment\n",
        )
        .unwrap();
        let ids: Vec<(u8, u64, u64, &str)> = f
            .iter()
            .map(|f| {
                (
                    f.ty.type_id,
                    f.ty.capacity,
                    f.ty.string_capacity,
                    f.ty.nested_type_name.as_str(),
                )
            })
            .collect();
        assert_eq!(
            ids,
            vec![
                (6 + 48, 3, 0, ""),
                (21, 0, 8, ""),
                (1 + 96, 2, 0, "p/msg/Other"),
                (1 + 144, 0, 0, "q/msg/U"),
                (11, 0, 0, ""),
            ]
        );
    }
}
