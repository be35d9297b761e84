//! Reading parameters: ROS 2 params YAML files (`<node>:` or `/**:` then
//! `ros__parameters:`, nested keys flattened with dots) and per-key overrides,
//! each checked against the schema as it arrives.

use std::collections::BTreeMap;

use super::error::ParamError;
use super::qos;
use super::spec::{self, Kind, Spec};
use super::typed;
use super::value::Value;

/// The node name whose section of a params file is read.
pub const NODE_NAME: &str = "drillstring_sim";

/// The node's namespace unless remapped (`-r __ns:=`).
pub const NODE_NAMESPACE: &str = "/drillstring";

/// Parameters given explicitly (file and overrides), each already checked
/// for key, type and range. Absent keys take the schema default.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParamSet {
    values: BTreeMap<String, Value>,
    /// `qos_overrides.*` keys, each checked (see [`qos`]).
    qos: BTreeMap<String, Value>,
}

impl ParamSet {
    /// An empty set: every parameter at its default.
    pub fn new() -> Self {
        Self::default()
    }

    /// Reads a params file. `node_names` are the section names that apply
    /// (besides `/**`), e.g. `drillstring_sim` and `/drillstring/drillstring_sim`.
    pub fn from_file(path: &str, node_names: &[String]) -> Result<Self, ParamError> {
        let text = read_params_file(path)?;
        let mut set = ParamSet::new();
        set.merge_yaml(&text, path, node_names)?;
        Ok(set)
    }

    /// Merges the applicable sections of a params YAML text into this set.
    pub fn merge_yaml(
        &mut self,
        text: &str,
        path: &str,
        node_names: &[String],
    ) -> Result<(), ParamError> {
        let doc: serde_yaml::Value = serde_yaml::from_str(text).map_err(|e| ParamError::Yaml {
            path: path.to_string(),
            reason: e.to_string(),
        })?;
        let layout = |reason: String| ParamError::Layout {
            path: path.to_string(),
            reason,
        };
        let top = doc
            .as_mapping()
            .ok_or_else(|| layout("the top level must be a mapping of node names".into()))?;
        // Sections whose name is a pattern (`/**`, `/**/drillstring_sim`,
        // `/drillstring/*`) apply first, in file order, then the node's own
        // names, so that node-specific values win as in rcl.
        let mut sections = Vec::new();
        for (k, v) in top {
            if let Some(name) = k.as_str() {
                if name.contains('*') && node_names.iter().any(|n| section_matches(name, n)) {
                    sections.push((name.to_string(), v));
                }
            }
        }
        for name in node_names {
            for (k, v) in top {
                if k.as_str() == Some(name.as_str()) {
                    sections.push((name.clone(), v));
                }
            }
        }
        if sections.is_empty() {
            let found: Vec<String> = top
                .keys()
                .filter_map(|k| k.as_str().map(str::to_string))
                .collect();
            let mut wanted = vec!["/**".to_string()];
            wanted.extend(node_names.iter().cloned());
            return Err(layout(format!(
                "no section for this node: expected one of {} (or a pattern with * or ** matching it) with `ros__parameters:` below it, found {:?}",
                wanted.join(", "),
                found
            )));
        }
        for (name, section) in sections {
            let params = section
                .as_mapping()
                .and_then(|m| m.get("ros__parameters"))
                .ok_or_else(|| layout(format!("section `{name}` has no `ros__parameters:`")))?;
            let mut flat = Vec::new();
            flatten(params, String::new(), &mut flat).map_err(layout)?;
            for (key, value) in flat {
                self.set(&key, value)?;
            }
        }
        Ok(())
    }

    /// Applies `key=value` (or ROS's `key:=value`); the value uses YAML syntax.
    pub fn apply_override(&mut self, text: &str) -> Result<(), ParamError> {
        let (key, raw) = text
            .split_once(":=")
            .or_else(|| text.split_once('='))
            .ok_or_else(|| ParamError::BadOverride { text: text.into() })?;
        let key = key.trim();
        if key.is_empty() {
            return Err(ParamError::BadOverride { text: text.into() });
        }
        let value = Value::parse_override(raw.trim()).ok_or_else(|| ParamError::WrongType {
            key: key.to_string(),
            value: raw.trim().to_string(),
            given: "unparseable text".into(),
            allowed: allowed_for_key(key),
        })?;
        self.set(key, value)
    }

    /// Sets one parameter after checking key, type and range.
    pub fn set(&mut self, key: &str, value: Value) -> Result<(), ParamError> {
        if key.starts_with(qos::PREFIX) {
            let value = qos::check(key, value)?;
            self.qos.insert(key.to_string(), value);
            return Ok(());
        }
        let spec = lookup(key)?;
        let value = check(key, spec, value)?;
        self.values.insert(key.to_string(), value);
        Ok(())
    }

    /// The explicitly given value of a key, if any.
    pub fn given(&self, key: &str) -> Option<&Value> {
        self.values.get(key)
    }

    /// Every key explicitly given.
    pub fn given_keys(&self) -> impl Iterator<Item = &String> {
        self.values.keys()
    }

    /// The value of a key: given, or its default (the schema's, or one that
    /// follows another key, as the VARD tool's range follows the step).
    pub fn value(&self, key: &str) -> Value {
        if let Some(v) = self.values.get(key) {
            return v.clone();
        }
        match lookup(key) {
            Ok(s) => self
                .following_default(key, s)
                .unwrap_or_else(|| default_value(s)),
            Err(_) => Value::Str(String::new()),
        }
    }

    /// The defaults that follow another key. The VARD tool's command range
    /// must keep 5 steps per period (`vard.max_frequency` at most
    /// 0.2 / `simulation.time_step`, `typed::vard_frequency_bound`): not given, it is
    /// the schema's 200 Hz or that bound if lower, and `vard.frequency` the
    /// schema's 100 Hz or that range if lower. A longer step then runs as
    /// it is asked instead of failing on a tool the user never set; a value
    /// given beyond the bound is still refused, by name.
    fn following_default(&self, key: &str, s: &Spec) -> Option<Value> {
        let schema = |s: &Spec| match default_value(s) {
            Value::Float(x) => x,
            _ => f64::INFINITY,
        };
        let bound = match key {
            "vard.max_frequency" => typed::vard_frequency_bound(self.f64("simulation.time_step")),
            "vard.frequency" => self.f64("vard.max_frequency"),
            _ => return None,
        };
        Some(Value::Float(schema(s).min(bound)))
    }

    /// All parameters with their effective values (fixed keys, then each
    /// scripted load's fields), as the ROS parameter services list them.
    pub fn effective(&self) -> Vec<(String, Value)> {
        let mut out: Vec<(String, Value)> = spec::SPECS
            .iter()
            .map(|s| (s.key.to_string(), self.value(s.key)))
            .collect();
        for g in spec::GROUPS {
            for name in self.members(g) {
                for f in g.fields {
                    let key = format!("{}.{name}.{}", g.prefix, f.key);
                    let v = self.value(&key);
                    out.push((key, v));
                }
            }
        }
        out.extend(self.qos.iter().map(|(k, v)| (k.clone(), v.clone())));
        out
    }

    /// The QoS overrides given, by topic and endpoint.
    pub fn qos_overrides(
        &self,
    ) -> Result<BTreeMap<(String, qos::Role), qos::QosOverride>, ParamError> {
        qos::collect(self.qos.iter())
    }

    /// Names of the members of a named group (`loads.names`, ...).
    pub fn members(&self, group: &spec::Group) -> Vec<String> {
        match self.value(&group.names_key()) {
            Value::StrList(v) => v,
            _ => Vec::new(),
        }
    }

    /// The value of a key the code reads. The key must be in the schema and
    /// the value of its kind (validated when merged): a key misspelt in the
    /// code or read as another type is a programming error, and panics in
    /// every test that builds parameters instead of reading as NaN, 0 or "".
    fn typed(&self, key: &str, kind: &str) -> Value {
        if lookup(key).is_err() {
            panic!("programming error: parameter `{key}` (read as {kind}) is not in the schema");
        }
        self.value(key)
    }

    fn mismatch(key: &str, kind: &str, v: &Value) -> ! {
        panic!("programming error: parameter `{key}` read as {kind} holds {v:?}")
    }

    pub(crate) fn f64(&self, key: &str) -> f64 {
        match self.typed(key, "a double") {
            Value::Float(x) => x,
            Value::Int(i) => i as f64,
            v => Self::mismatch(key, "a double", &v),
        }
    }

    pub(crate) fn i64(&self, key: &str) -> i64 {
        match self.typed(key, "an integer") {
            Value::Int(i) => i,
            v => Self::mismatch(key, "an integer", &v),
        }
    }

    pub(crate) fn bool(&self, key: &str) -> bool {
        match self.typed(key, "a bool") {
            Value::Bool(b) => b,
            v => Self::mismatch(key, "a bool", &v),
        }
    }

    pub(crate) fn str(&self, key: &str) -> String {
        match self.typed(key, "a string") {
            Value::Str(s) => s,
            v => Self::mismatch(key, "a string", &v),
        }
    }

    pub(crate) fn f64_list(&self, key: &str) -> Vec<f64> {
        match self.typed(key, "a list of doubles") {
            // Validation stores every list of doubles as one (`check`).
            Value::FloatList(v) => v,
            v => Self::mismatch(key, "a list of doubles", &v),
        }
    }

    /// The value of a choice key, mapped by `map`, which must cover every
    /// choice the schema allows (a choice added to the schema without code
    /// panics here; a test sets every choice of every key).
    pub(crate) fn choice<T: Copy>(&self, key: &str, map: &[(&str, T)]) -> T {
        let v = self.str(key);
        match map.iter().find(|(name, _)| *name == v) {
            Some((_, t)) => *t,
            None => {
                panic!("programming error: `{key}` = {v:?} is allowed by the schema but not mapped")
            }
        }
    }
}

fn flatten(
    v: &serde_yaml::Value,
    prefix: String,
    out: &mut Vec<(String, Value)>,
) -> Result<(), String> {
    match v {
        serde_yaml::Value::Mapping(m) => {
            for (k, child) in m {
                let k = k
                    .as_str()
                    .ok_or_else(|| format!("key {k:?} under `{prefix}` is not a string"))?;
                let key = if prefix.is_empty() {
                    k.to_string()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(child, key, out)?;
            }
            Ok(())
        }
        other => {
            let value = Value::from_yaml(other).ok_or_else(|| {
                format!("`{prefix}` has no usable value (null, or a list mixing types)")
            })?;
            out.push((prefix, value));
            Ok(())
        }
    }
}

/// Reads a params file, refusing what is not a regular file (a FIFO or a
/// device would block the reader forever).
pub fn read_params_file(path: &str) -> Result<String, ParamError> {
    let file_error = |reason: String| ParamError::File {
        path: path.to_string(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(|e| file_error(e.to_string()))?;
    if !meta.is_file() {
        return Err(file_error(
            "not a regular file (a params file must be a YAML file, not a FIFO, device or directory)"
                .into(),
        ));
    }
    std::fs::read_to_string(path).map_err(|e| file_error(e.to_string()))
}

/// Whether a params-file section name applies to the node named `name`
/// (its fully qualified name, or its bare name). As in rcl, `*` stands for
/// one name token and `**` for any number of them (including none).
pub fn section_matches(pattern: &str, name: &str) -> bool {
    fn tokens(s: &str) -> Vec<&str> {
        s.split('/').filter(|t| !t.is_empty()).collect()
    }
    fn rec(p: &[&str], n: &[&str]) -> bool {
        match p.split_first() {
            None => n.is_empty(),
            Some((&"**", rest)) => (0..=n.len()).any(|i| rec(rest, &n[i..])),
            Some((t, rest)) => match n.split_first() {
                Some((first, tail)) => (*t == "*" || t == first) && rec(rest, tail),
                None => false,
            },
        }
    }
    // An absolute pattern matches the fully qualified name, a bare one the
    // bare name; a pattern starting with `/**` covers every namespace and so
    // the bare name too.
    rec(&tokens(pattern), &tokens(name))
        && (pattern.starts_with('/') == name.starts_with('/') || pattern.starts_with("/**"))
}

/// The spec governing a key: a fixed key or a scripted-load field.
pub fn lookup(key: &str) -> Result<&'static Spec, ParamError> {
    if let Some(s) = spec::find(key) {
        return Ok(s);
    }
    if let Some((group, name, field)) = spec::group_of(key) {
        if valid_name(name) {
            if let Some(s) = group.fields.iter().find(|s| s.key == field) {
                return Ok(s);
            }
            return Err(ParamError::UnknownKey {
                key: key.into(),
                hint: format!(
                    " ({} has the fields {})",
                    group.member,
                    group
                        .fields
                        .iter()
                        .map(|s| s.key)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
    }
    Err(ParamError::UnknownKey {
        key: key.into(),
        hint: suggestion(key),
    })
}

fn allowed_for_key(key: &str) -> String {
    lookup(key)
        .map(|s| spec::allowed(&s.kind))
        .unwrap_or_else(|_| "a known key".into())
}

fn suggestion(key: &str) -> String {
    let best = spec::SPECS
        .iter()
        .map(|s| (edit_distance(key, s.key), s.key))
        .min_by_key(|(d, _)| *d);
    match best {
        Some((d, k)) if d <= 4 => format!(" (did you mean `{k}`?)"),
        _ => " (see docs/parameters.md for the accepted keys)".into(),
    }
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

fn valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn default_value(s: &Spec) -> Value {
    match s.default {
        spec::DefaultValue::Float(x) => Value::Float(x),
        spec::DefaultValue::Int(i) => Value::Int(i),
        spec::DefaultValue::Bool(b) => Value::Bool(b),
        spec::DefaultValue::Str(t) => Value::Str(t.to_string()),
        spec::DefaultValue::FloatList(v) => Value::FloatList(v.to_vec()),
        spec::DefaultValue::NameList => Value::StrList(Vec::new()),
    }
}

/// Checks a value against its spec, converting integers given for doubles.
pub fn check(key: &str, spec: &Spec, value: Value) -> Result<Value, ParamError> {
    let wrong = |v: &Value| ParamError::WrongType {
        key: key.into(),
        value: v.to_string(),
        given: v.type_name().into(),
        allowed: spec::allowed(&spec.kind),
    };
    let out_of_range = |v: &Value| ParamError::OutOfRange {
        key: key.into(),
        value: v.to_string(),
        allowed: spec::allowed(&spec.kind),
    };
    match spec.kind {
        Kind::Float {
            min,
            max,
            min_open,
            max_open,
        } => {
            let x = match value {
                Value::Float(x) => x,
                Value::Int(i) => i as f64,
                ref v => return Err(wrong(v)),
            };
            let v = Value::Float(x);
            let below = if min_open { x <= min } else { x < min };
            let above = if max_open { x >= max } else { x > max };
            if !x.is_finite() || below || above {
                return Err(out_of_range(&v));
            }
            Ok(v)
        }
        Kind::Int { min, max } => match value {
            Value::Int(i) if (min..=max).contains(&i) => Ok(Value::Int(i)),
            Value::Int(_) => Err(out_of_range(&value)),
            ref v => Err(wrong(v)),
        },
        Kind::Bool => match value {
            Value::Bool(_) => Ok(value),
            ref v => Err(wrong(v)),
        },
        Kind::Choice(choices) => match value {
            Value::Str(ref s) if choices.contains(&s.as_str()) => Ok(value),
            Value::Str(_) => Err(out_of_range(&value)),
            ref v => Err(wrong(v)),
        },
        Kind::Text => match value {
            Value::Str(_) => Ok(value),
            ref v => Err(wrong(v)),
        },
        Kind::FloatList { min, max } => {
            let list = match value {
                Value::FloatList(v) => v,
                Value::IntList(v) => v.into_iter().map(|i| i as f64).collect(),
                Value::StrList(ref v) if v.is_empty() => Vec::new(),
                ref v => return Err(wrong(v)),
            };
            let v = Value::FloatList(list.clone());
            if list.iter().any(|x| !x.is_finite() || *x < min || *x > max) {
                return Err(out_of_range(&v));
            }
            Ok(v)
        }
        Kind::NameList => match value {
            Value::StrList(ref names) => {
                if let Some(bad) = names.iter().find(|n| !valid_name(n)) {
                    return Err(ParamError::Invalid {
                        key: key.into(),
                        value: value.to_string(),
                        reason: format!("`{bad}` is not a name ([A-Za-z][A-Za-z0-9_]*)"),
                    });
                }
                let mut sorted = names.clone();
                sorted.sort();
                sorted.dedup();
                if sorted.len() != names.len() {
                    return Err(ParamError::Invalid {
                        key: key.into(),
                        value: value.to_string(),
                        reason: "names must be unique".into(),
                    });
                }
                Ok(value)
            }
            ref v => Err(wrong(v)),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::section_matches;

    #[test]
    fn section_patterns_match_as_rcl_wildcards() {
        let fq = "/drillstring/drillstring_sim";
        for p in [
            "/**",
            "/**/drillstring_sim",
            "/drillstring/*",
            "/*/drillstring_sim",
            "/drillstring/**",
        ] {
            assert!(section_matches(p, fq), "{p}");
        }
        for p in [
            "/*",
            "/other/*",
            "/**/other",
            "/drillstring/*/drillstring_sim",
        ] {
            assert!(!section_matches(p, fq), "{p}");
        }
        assert!(section_matches("/**", "drillstring_sim"));
        assert!(section_matches("*", "drillstring_sim"));
        assert!(!section_matches("/*", "drillstring_sim"));
    }
}
