//! The rig streams the node publishes besides the state (drilling KPIs,
//! surface sensors, downhole samples and telemetry, incidents), gathered
//! as the runner emits them, one table per topic with one column per
//! message field: numbers as numpy arrays, flags as lists of bools, text as
//! lists of str, `time` (s) from the header's sim-time stamp.

use std::collections::BTreeMap;

use drillstring_sim::runner::{AppliedInput, Output};
use drillstring_sim::topics;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use serde_json::Value;

/// One column of a table.
enum Column {
    Number(Vec<f64>),
    Flag(Vec<bool>),
    Text(Vec<String>),
}

/// One topic's rows, column by column in field order.
#[derive(Default)]
struct Table {
    columns: Vec<(String, Column)>,
}

impl Table {
    fn column(&mut self, name: &str, make: impl FnOnce() -> Column) -> &mut Column {
        let at = match self.columns.iter().position(|(n, _)| n == name) {
            Some(i) => i,
            None => {
                self.columns.push((name.to_string(), make()));
                self.columns.len() - 1
            }
        };
        &mut self.columns[at].1
    }

    fn number(&mut self, name: &str, v: f64) {
        if let Column::Number(c) = self.column(name, || Column::Number(Vec::new())) {
            c.push(v);
        }
    }

    /// A message's scalar fields (nested ones and the header's frame are
    /// left out; the stamp is `time`).
    fn push<T: Serialize>(&mut self, m: &T, time: f64) {
        self.number("time", time);
        let Ok(Value::Object(fields)) = serde_json::to_value(m) else {
            return;
        };
        for (name, v) in fields {
            match v {
                Value::Number(n) => self.number(&name, n.as_f64().unwrap_or(f64::NAN)),
                Value::Bool(b) => {
                    if let Column::Flag(c) = self.column(&name, || Column::Flag(Vec::new())) {
                        c.push(b);
                    }
                }
                Value::String(s) => {
                    if let Column::Text(c) = self.column(&name, || Column::Text(Vec::new())) {
                        c.push(s);
                    }
                }
                _ => {}
            }
        }
    }
}

/// Sim time (s) of a header stamp.
fn seconds(t: &drillstring_sim::msgs::std_msgs::Time) -> f64 {
    t.nanos() as f64 * 1e-9
}

/// Where a run's outputs go: into `streams` when they are on, else nowhere.
pub fn sink(streams: &mut Option<Streams>) -> impl FnMut(Output) + '_ {
    move |o| {
        if let Some(s) = streams.as_mut() {
            s.take(&o)
        }
    }
}

/// The streams gathered since they were last taken.
#[derive(Default)]
pub struct Streams {
    tables: BTreeMap<&'static str, Table>,
}

impl Streams {
    /// Takes in one output of the runner (the state messages and /clock are
    /// not streams: `run` and `sample` give the state).
    pub fn take(&mut self, o: &Output) {
        match o {
            Output::Kpis(m) => self.row(topics::KPIS.name, m, seconds(&m.header.stamp)),
            Output::Sensor { channel, reading } => {
                if let Some(t) = topics::SENSORS.get(*channel) {
                    self.row(t.name, reading, seconds(&reading.header.stamp));
                }
            }
            Output::Downhole {
                telemetry,
                time,
                sample,
            } => {
                let topic = if *telemetry {
                    topics::TELEMETRY.name
                } else {
                    topics::DOWNHOLE.name
                };
                self.row(topic, sample, seconds(&sample.header.stamp));
                if *telemetry {
                    if let Some(t) = self.tables.get_mut(topic) {
                        t.number("arrival_time", *time);
                    }
                }
            }
            Output::Incident(m)
            | Output::Input {
                input: AppliedInput::Incident(m),
                ..
            } => self.row(topics::INCIDENTS.name, m, seconds(&m.header.stamp)),
            _ => {}
        }
    }

    fn row<T: Serialize>(&mut self, topic: &'static str, m: &T, time: f64) {
        self.tables.entry(topic).or_default().push(m, time);
    }

    /// The tables as a dict {topic: {column: values}}, and empties them.
    pub fn drain<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (topic, table) in std::mem::take(&mut self.tables) {
            let d = PyDict::new(py);
            for (name, column) in table.columns {
                match column {
                    Column::Number(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
                    Column::Flag(v) => d.set_item(name, v)?,
                    Column::Text(v) => d.set_item(name, v)?,
                }
            }
            out.set_item(topic, d)?;
        }
        Ok(out)
    }
}
