//! The node's ROS parameters: every effective key declared with its value
//! and its descriptor from the schema, and the rules for a set at run time
//! (only `node.real_time_factor` changes, checked as at start, and applied
//! at once by the physics loop).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};

use ros2_client::{NodeOptions, ParameterValue};

use super::describe;
use crate::params::{check_real_time_factor, ParamSet, Value};
use crate::realtime::Command;

/// The node options with the parameters of `set`, their descriptors, the
/// validator and the set action. The validator accepts everything until
/// `started` is set (the declarations pass through it too).
pub fn node_options(
    set: &ParamSet,
    tx: mpsc::Sender<Command>,
    started: Arc<AtomicBool>,
) -> NodeOptions {
    let mut options = NodeOptions::new()
        .enable_rosout(true)
        .start_parameter_services(true);
    for (k, v) in set.effective() {
        options = options.declare_parameter(&k, param_value(&v));
    }
    let tx = Mutex::new(tx);
    options
        .parameter_describer(Box::new(|name, value| {
            Some(describe::descriptor(name, value))
        }))
        .parameter_validator(Box::new(move |name, value| {
            if started.load(Ordering::SeqCst) {
                validate(name, value)
            } else {
                Ok(())
            }
        }))
        .parameter_set_action(Box::new(move |name, value| {
            if let ("node.real_time_factor", ParameterValue::Double(r)) = (name, value) {
                if let Ok(tx) = tx.lock() {
                    let _ = tx.send(Command::RealTimeFactor(*r));
                }
            }
            Ok(())
        }))
}

/// Whether a set of `name` to `value` is allowed while the node runs.
fn validate(name: &str, value: &ParameterValue) -> Result<(), String> {
    match (name, value) {
        // The same check as at start.
        ("node.real_time_factor", ParameterValue::Double(r)) => {
            check_real_time_factor(*r).map(|_| ()).map_err(|e| e.to_string())
        }
        ("node.real_time_factor", v) => Err(format!(
            "node.real_time_factor = {v:?}: wrong type, expected a double (0: as fast as possible)"
        )),
        ("use_sim_time", _) => Err(
            "use_sim_time is read-only while the node runs: this node is the clock source (it publishes /clock and stamps every output with sim time whatever the value)".into()
        ),
        (n, _) => Err(format!(
            "parameter `{n}` is fixed while the node runs (only node.real_time_factor can change); restart the node with the new value"
        )),
    }
}

fn param_value(v: &Value) -> ParameterValue {
    match v {
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::Int(i) => ParameterValue::Integer(*i),
        Value::Float(x) => ParameterValue::Double(*x),
        Value::Str(s) => ParameterValue::String(s.clone()),
        Value::BoolList(v) => ParameterValue::BooleanArray(v.clone()),
        Value::IntList(v) => ParameterValue::IntegerArray(v.clone()),
        Value::FloatList(v) => ParameterValue::DoubleArray(v.clone()),
        Value::StrList(v) => ParameterValue::StringArray(v.clone()),
    }
}
