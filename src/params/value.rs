//! Parameter values as ROS 2 knows them: bool, integer, double, string and
//! homogeneous arrays of those, plus their YAML spelling for error messages.

use std::fmt;

/// One ROS 2 parameter value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    BoolList(Vec<bool>),
    IntList(Vec<i64>),
    FloatList(Vec<f64>),
    StrList(Vec<String>),
}

impl Value {
    /// The ROS 2 type name, as used in error messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Bool(_) => "bool",
            Value::Int(_) => "integer",
            Value::Float(_) => "double",
            Value::Str(_) => "string",
            Value::BoolList(_) => "bool array",
            Value::IntList(_) => "integer array",
            Value::FloatList(_) => "double array",
            Value::StrList(_) => "string array",
        }
    }

    /// Converts a YAML scalar or sequence. Nested mappings are not values
    /// (they are flattened into dotted keys by the caller).
    pub fn from_yaml(v: &serde_yaml::Value) -> Option<Value> {
        use serde_yaml::Value as Y;
        match v {
            Y::Bool(b) => Some(Value::Bool(*b)),
            Y::Number(n) => {
                if let Some(i) = n.as_i64() {
                    Some(Value::Int(i))
                } else {
                    n.as_f64().map(Value::Float)
                }
            }
            Y::String(s) => Some(Value::Str(s.clone())),
            Y::Sequence(items) => {
                let scalars: Option<Vec<Value>> = items.iter().map(Value::from_yaml).collect();
                let scalars = scalars?;
                Value::list_from(scalars)
            }
            Y::Tagged(t) => Value::from_yaml(&t.value),
            Y::Null | Y::Mapping(_) => None,
        }
    }

    fn list_from(items: Vec<Value>) -> Option<Value> {
        if items.is_empty() {
            // An empty YAML list has no element type; arrays of strings are the
            // only empty lists the schema expects to be empty (names), and the
            // checker accepts an empty list for any array type.
            return Some(Value::StrList(Vec::new()));
        }
        if items.iter().all(|v| matches!(v, Value::Bool(_))) {
            return Some(Value::BoolList(
                items
                    .into_iter()
                    .filter_map(|v| match v {
                        Value::Bool(b) => Some(b),
                        _ => None,
                    })
                    .collect(),
            ));
        }
        if items.iter().all(|v| matches!(v, Value::Int(_))) {
            return Some(Value::IntList(
                items
                    .into_iter()
                    .filter_map(|v| match v {
                        Value::Int(i) => Some(i),
                        _ => None,
                    })
                    .collect(),
            ));
        }
        if items
            .iter()
            .all(|v| matches!(v, Value::Int(_) | Value::Float(_)))
        {
            return Some(Value::FloatList(
                items
                    .into_iter()
                    .filter_map(|v| match v {
                        Value::Int(i) => Some(i as f64),
                        Value::Float(f) => Some(f),
                        _ => None,
                    })
                    .collect(),
            ));
        }
        if items.iter().all(|v| matches!(v, Value::Str(_))) {
            return Some(Value::StrList(
                items
                    .into_iter()
                    .filter_map(|v| match v {
                        Value::Str(s) => Some(s),
                        _ => None,
                    })
                    .collect(),
            ));
        }
        None
    }

    /// Parses the text of a `--set key=value` or `-p key:=value` override with
    /// YAML rules, so `3`, `2.5e3`, `true`, `held` and `[20.0, 30.0]` all work.
    pub fn parse_override(text: &str) -> Option<Value> {
        let y: serde_yaml::Value = serde_yaml::from_str(text).ok()?;
        Value::from_yaml(&y)
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn list<T: fmt::Display>(f: &mut fmt::Formatter<'_>, v: &[T]) -> fmt::Result {
            write!(f, "[")?;
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    write!(f, ", ")?;
                }
                write!(f, "{x}")?;
            }
            write!(f, "]")
        }
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{x:?}"),
            Value::Str(s) => write!(f, "\"{s}\""),
            Value::BoolList(v) => list(f, v),
            Value::IntList(v) => list(f, v),
            Value::FloatList(v) => {
                let shown: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
                list(f, &shown)
            }
            Value::StrList(v) => {
                let shown: Vec<String> = v.iter().map(|x| format!("\"{x}\"")).collect();
                list(f, &shown)
            }
        }
    }
}
