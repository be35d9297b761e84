//! QoS overrides from parameters, as rcl reads them:
//! `qos_overrides.<fully qualified topic>.<publisher|subscription>.<policy>`
//! (e.g. `qos_overrides./drillstring/bit_state.publisher.depth: 10`). Each is
//! checked when it arrives; the node applies history, depth, reliability and
//! durability to the endpoint of that topic.

use std::collections::BTreeMap;

use super::error::ParamError;
use super::value::Value;

/// The prefix of every QoS override key.
pub const PREFIX: &str = "qos_overrides.";

/// Which endpoint of a topic an override is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Role {
    Publisher,
    Subscription,
}

/// History kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum History {
    KeepLast,
    KeepAll,
}

/// Reliability kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reliability {
    Reliable,
    BestEffort,
}

/// Durability kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    Volatile,
    TransientLocal,
}

/// The overrides given for one endpoint; `None` keeps the node's default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct QosOverride {
    pub history: Option<History>,
    pub depth: Option<usize>,
    pub reliability: Option<Reliability>,
    pub durability: Option<Durability>,
}

const POLICIES: &str = "history, depth, reliability, durability";

/// One policy setting of an override.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Policy {
    History(History),
    Depth(usize),
    Reliability(Reliability),
    Durability(Durability),
}

/// Checks one `qos_overrides.*` key and its value; returns the value to keep.
pub fn check(key: &str, value: Value) -> Result<Value, ParamError> {
    parse(key, &value)?;
    Ok(value)
}

/// The overrides of every endpoint named in `entries` (key, value).
pub fn collect<'a>(
    entries: impl IntoIterator<Item = (&'a String, &'a Value)>,
) -> Result<BTreeMap<(String, Role), QosOverride>, ParamError> {
    let mut out: BTreeMap<(String, Role), QosOverride> = BTreeMap::new();
    for (key, value) in entries {
        let (topic, role, policy) = parse(key, value)?;
        let o = out.entry((topic, role)).or_default();
        match policy {
            Policy::History(h) => o.history = Some(h),
            Policy::Depth(d) => o.depth = Some(d),
            Policy::Reliability(r) => o.reliability = Some(r),
            Policy::Durability(d) => o.durability = Some(d),
        }
    }
    Ok(out)
}

fn parse(key: &str, value: &Value) -> Result<(String, Role, Policy), ParamError> {
    let invalid = |reason: String| ParamError::Invalid {
        key: key.to_string(),
        value: value.to_string(),
        reason,
    };
    let rest = key
        .strip_prefix(PREFIX)
        .ok_or_else(|| invalid("not a qos_overrides key".into()))?;
    // Topic names hold no dots, so the last two dot-separated parts are the
    // endpoint and the policy.
    let mut parts = rest.rsplitn(3, '.');
    let (policy, role, topic) = match (parts.next(), parts.next(), parts.next()) {
        (Some(p), Some(r), Some(t)) if !t.is_empty() => (p, r, t),
        _ => {
            return Err(invalid(
                "expected qos_overrides.<topic>.<publisher|subscription>.<policy>".into(),
            ))
        }
    };
    if !topic.starts_with('/') {
        return Err(invalid(format!(
            "the topic `{topic}` must be fully qualified (start with /), as rcl resolves it"
        )));
    }
    let role = match role {
        "publisher" => Role::Publisher,
        "subscription" => Role::Subscription,
        other => {
            return Err(invalid(format!(
                "`{other}` is not an endpoint: allowed are publisher, subscription"
            )))
        }
    };
    let policy = match policy {
        "depth" => {
            let allowed = "an integer in [1, 10000]";
            match value {
                Value::Int(d) if (1..=10_000).contains(d) => Policy::Depth(*d as usize),
                Value::Int(_) => return Err(out_of_range(key, value, allowed)),
                v => return Err(wrong_type(key, v, allowed)),
            }
        }
        "history" => Policy::History(choice(
            key,
            value,
            &[
                ("keep_last", History::KeepLast),
                ("keep_all", History::KeepAll),
                ("system_default", History::KeepLast),
            ],
        )?),
        "reliability" => Policy::Reliability(choice(
            key,
            value,
            &[
                ("reliable", Reliability::Reliable),
                ("best_effort", Reliability::BestEffort),
                ("system_default", Reliability::Reliable),
            ],
        )?),
        "durability" => Policy::Durability(choice(
            key,
            value,
            &[
                ("volatile", Durability::Volatile),
                ("transient_local", Durability::TransientLocal),
                ("system_default", Durability::Volatile),
            ],
        )?),
        other => {
            return Err(invalid(format!(
                "`{other}` is not a QoS policy this node overrides: allowed are {POLICIES}"
            )))
        }
    };
    Ok((topic.to_string(), role, policy))
}

/// The value of a string policy from its named choices; the error lists
/// them (`system_default`, rcl's spelling of the default, is the last and
/// not listed).
fn choice<T: Copy>(key: &str, value: &Value, choices: &[(&str, T)]) -> Result<T, ParamError> {
    let names: Vec<&str> = choices
        .iter()
        .map(|(n, _)| *n)
        .filter(|n| *n != "system_default")
        .collect();
    let allowed = format!("one of {}", names.join(", "));
    match value {
        Value::Str(s) => choices
            .iter()
            .find(|(n, _)| n == s)
            .map(|(_, t)| *t)
            .ok_or_else(|| out_of_range(key, value, &allowed)),
        v => Err(wrong_type(key, v, &allowed)),
    }
}

fn wrong_type(key: &str, value: &Value, allowed: &str) -> ParamError {
    ParamError::WrongType {
        key: key.to_string(),
        value: value.to_string(),
        given: value.type_name().into(),
        allowed: allowed.into(),
    }
}

fn out_of_range(key: &str, value: &Value, allowed: &str) -> ParamError {
    ParamError::OutOfRange {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_override_names_topic_endpoint_and_policy() {
        let k = "qos_overrides./drillstring/bit_state.publisher.depth".to_string();
        let v = Value::Int(5);
        let m = collect([(&k, &v)]).unwrap();
        let o = m[&("/drillstring/bit_state".to_string(), Role::Publisher)];
        assert_eq!(o.depth, Some(5));
        assert_eq!(o.reliability, None);
    }

    #[test]
    fn bad_overrides_name_the_key_and_what_is_allowed() {
        let cases = [
            (
                "qos_overrides./a.publisher.depth",
                Value::Int(0),
                "[1, 10000]",
            ),
            (
                "qos_overrides./a.publisher.reliability",
                Value::Str("sometimes".into()),
                "reliable, best_effort",
            ),
            (
                "qos_overrides./a.writer.depth",
                Value::Int(3),
                "publisher, subscription",
            ),
            (
                "qos_overrides./a.publisher.deadline",
                Value::Int(3),
                "history, depth",
            ),
            (
                "qos_overrides.a.publisher.depth",
                Value::Int(3),
                "fully qualified",
            ),
        ];
        for (k, v, needle) in cases {
            let e = check(k, v).unwrap_err().to_string();
            assert!(e.contains(k) && e.contains(needle), "{k}: {e}");
        }
    }
}
