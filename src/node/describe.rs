//! Parameter descriptors served by `describe_parameters` (`ros2 param
//! describe`): each parameter's meaning, unit and allowed values from the
//! schema, its numeric range, and whether it is read-only while running.

use ros2_client::parameters::{NumericRange, ParameterDescriptor};
use ros2_client::ParameterValue;

use crate::params::qos;
use crate::params::source::lookup;
use crate::params::spec::{allowed, Kind, RUNTIME_KEYS};

/// The descriptor of parameter `name` holding `value`.
pub fn descriptor(name: &str, value: &ParameterValue) -> ParameterDescriptor {
    let read_only = !RUNTIME_KEYS.contains(&name);
    let base = ParameterDescriptor {
        name: name.to_string(),
        param_type: value.to_parameter_type(),
        description: String::new(),
        additional_constraints: String::new(),
        read_only,
        dynamic_typing: false,
        range: NumericRange::NotSpecified,
    };
    if name.starts_with(qos::PREFIX) {
        return ParameterDescriptor {
            description: "QoS override of one endpoint (rcl's qos_overrides.<topic>.<publisher|subscription>.<policy>), applied when the endpoint is created".into(),
            additional_constraints: "history: keep_last | keep_all; depth: 1..10000; reliability: reliable | best_effort; durability: volatile | transient_local".into(),
            ..base
        };
    }
    let Ok(spec) = lookup(name) else {
        return base;
    };
    let unit = if spec.unit == "-" {
        String::new()
    } else {
        format!(" [{}]", spec.unit)
    };
    let mut constraints = format!("allowed: {}", allowed(&spec.kind));
    if !read_only {
        constraints.push_str("; can be set while the node runs");
    } else {
        constraints.push_str("; read-only while the node runs (restart with the new value)");
    }
    let range = match spec.kind {
        // Open or infinite bounds cannot be said in a FloatingPointRange: the
        // range then holds the nearest representable bound and the
        // constraints text says which bounds are excluded.
        Kind::Float { min, max, .. } => NumericRange::FloatingPointRange {
            from_value: if min.is_finite() { min } else { f64::MIN },
            to_value: if max.is_finite() { max } else { f64::MAX },
            step: 0.0,
        },
        Kind::Int { min, max } => NumericRange::IntegerRange {
            from_value: min,
            to_value: max,
            step: 1,
        },
        _ => NumericRange::NotSpecified,
    };
    ParameterDescriptor {
        description: format!("{}{unit}", spec.doc),
        additional_constraints: constraints,
        range,
        ..base
    }
}
