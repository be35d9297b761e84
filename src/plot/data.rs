//! The time series a set of figures is drawn from, read from the simulator's
//! CSV or from a bag (the node's or an offline one).

use std::collections::BTreeMap;
use std::path::Path;

use thiserror::Error;

use crate::bag::{read_messages, BagError};
use crate::msgs;

/// Why a run could not be read for plotting.
#[derive(Debug, Error)]
pub enum PlotError {
    #[error("{0}: {1}")]
    Io(String, String),
    #[error("{0}: {1}")]
    Format(String, String),
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error("drawing {0}: {1}")]
    Draw(String, String),
}

/// One stabilizer's reaction over time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StabilizerSeries {
    pub depth: Option<f64>,
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
}

/// What the figures need, on one time base.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotData {
    pub source: String,
    pub time: Vec<f64>,
    pub bit_rpm: Vec<f64>,
    pub surface_rpm: Vec<f64>,
    /// Bit angular velocity (rad/s), for the torsional spectrum.
    pub bit_omega: Vec<f64>,
    pub wob: Vec<f64>,
    pub tob: Vec<f64>,
    /// Axial displacement of the bit from its first value (m).
    pub bit_axial: Vec<f64>,
    /// Depth (m) of each body, when known.
    pub body_depth: Vec<Option<f64>>,
    /// Lateral position of each body over time (m): `[body][time]`.
    pub x: Vec<Vec<f64>>,
    pub y: Vec<Vec<f64>>,
    /// Spans between supports: (top depth, bottom depth, bodies), when known.
    pub spans: Vec<(f64, f64, Vec<usize>)>,
    pub stabilizers: Vec<StabilizerSeries>,
    /// Axial force in each hinge over time (N, compression +): `[hinge][time]`.
    /// From a CSV only (bags do not carry it).
    pub hinge_axial_force: Vec<Vec<f64>>,
    /// The drilling KPIs: the node's own from a bag; from a CSV computed
    /// here with the node's definitions (`rig::kpi`) over `KpiSettings`.
    /// Their times (s), the stick-slip index and MSE (Pa).
    pub kpi_time: Vec<f64>,
    pub stick_slip_index: Vec<f64>,
    pub mse: Vec<f64>,
}

const RPM: f64 = 60.0 / (2.0 * std::f64::consts::PI);

/// What a CSV's KPIs are computed with (a CSV does not carry them): the
/// window (s), the bit radius (m) MSE is per, and how often (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KpiSettings {
    pub window: f64,
    pub bit_radius: f64,
    pub every: f64,
}

impl Default for KpiSettings {
    /// The parameters' defaults (`node.kpi_window`, `bit.radius`), every 0.1 s.
    fn default() -> Self {
        let p = crate::params::Params::default();
        KpiSettings {
            window: p.node.kpi_window,
            bit_radius: p.bit.radius,
            every: 0.1,
        }
    }
}

impl PlotData {
    /// Reads a CSV written by `simulate`, a bag directory or a `.mcap` file.
    pub fn read(path: &Path) -> Result<PlotData, PlotError> {
        Self::read_with(path, KpiSettings::default())
    }

    /// The same, a CSV's KPIs computed with `kpi`.
    pub fn read_with(path: &Path, kpi: KpiSettings) -> Result<PlotData, PlotError> {
        if path.extension().and_then(|e| e.to_str()) == Some("csv") {
            Self::from_csv(path, kpi)
        } else {
            Self::from_bag(path)
        }
    }

    fn from_csv(path: &Path, kpi: KpiSettings) -> Result<PlotData, PlotError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| PlotError::Io(name.clone(), e.to_string()))?;
        let mut lines = text.lines();
        let header: Vec<&str> = lines
            .next()
            .ok_or_else(|| PlotError::Format(name.clone(), "empty file".into()))?
            .split(',')
            .collect();
        let col: BTreeMap<&str, usize> = header.iter().enumerate().map(|(i, h)| (*h, i)).collect();
        let need = |k: &str| {
            col.get(k)
                .copied()
                .ok_or_else(|| PlotError::Format(name.clone(), format!("no column `{k}`")))
        };
        let bodies = (0..)
            .take_while(|i| col.contains_key(format!("x_{i}").as_str()))
            .count();
        let hinges = (0..)
            .take_while(|j| col.contains_key(format!("axial_force_{j}").as_str()))
            .count();
        let stabs = (0..)
            .take_while(|k| col.contains_key(format!("stab_{k}_fx").as_str()))
            .count();
        if bodies == 0 {
            return Err(PlotError::Format(name, "no body columns (x_0, ...)".into()));
        }
        let (ct, cw, ctob) = (need("time")?, need("wob")?, need("tob")?);
        let top_w = need("omega_0")?;
        let bit_w = need(&format!("omega_{}", bodies - 1))?;
        let bit_z = need(&format!("z_{}", bodies - 1))?;
        let cx: Vec<usize> = (0..bodies)
            .map(|i| col[format!("x_{i}").as_str()])
            .collect();
        let cy: Vec<usize> = (0..bodies)
            .map(|i| col[format!("y_{i}").as_str()])
            .collect();
        let mut d = PlotData {
            source: name.clone(),
            body_depth: vec![None; bodies],
            x: vec![Vec::new(); bodies],
            y: vec![Vec::new(); bodies],
            stabilizers: vec![StabilizerSeries::default(); stabs],
            hinge_axial_force: vec![Vec::new(); hinges],
            ..Default::default()
        };
        let rop = col.get("rop").copied();
        let mut window = crate::rig::KpiWindow::new(kpi.window, kpi.bit_radius);
        let mut next_kpi = f64::NEG_INFINITY;
        let mut z0 = None;
        for (row, line) in lines.enumerate() {
            let v: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
            let v = v.map_err(|_| {
                PlotError::Format(name.clone(), format!("row {}: not numbers", row + 2))
            })?;
            if v.len() != header.len() {
                return Err(PlotError::Format(
                    name.clone(),
                    format!(
                        "row {}: {} columns, header has {}",
                        row + 2,
                        v.len(),
                        header.len()
                    ),
                ));
            }
            d.time.push(v[ct]);
            d.surface_rpm.push(v[top_w] * RPM);
            d.bit_rpm.push(v[bit_w] * RPM);
            d.bit_omega.push(v[bit_w]);
            d.wob.push(v[cw]);
            d.tob.push(v[ctob]);
            let z = v[bit_z];
            d.bit_axial.push(z - *z0.get_or_insert(z));
            for i in 0..bodies {
                d.x[i].push(v[cx[i]]);
                d.y[i].push(v[cy[i]]);
            }
            for j in 0..hinges {
                d.hinge_axial_force[j].push(v[col[format!("axial_force_{j}").as_str()]]);
            }
            for k in 0..stabs {
                d.stabilizers[k]
                    .fx
                    .push(v[col[format!("stab_{k}_fx").as_str()]]);
                d.stabilizers[k]
                    .fy
                    .push(v[col[format!("stab_{k}_fy").as_str()]]);
            }
            if let Some(c) = rop {
                let t = v[ct];
                window.push(crate::rig::kpi::BitSample {
                    time: t,
                    omega: v[bit_w],
                    wob: v[cw],
                    tob: v[ctob],
                    rop: v[c],
                    on_bottom: v[cw] > 0.0,
                    lateral_x: v[cx[bodies - 1]],
                    lateral_y: v[cy[bodies - 1]],
                });
                if t >= next_kpi {
                    let k = window.kpis();
                    d.kpi_time.push(t);
                    d.stick_slip_index.push(k.stick_slip_index);
                    d.mse.push(k.mse);
                    next_kpi = t + kpi.every - 1e-9;
                }
            }
        }
        Ok(d)
    }

    fn from_bag(path: &Path) -> Result<PlotData, PlotError> {
        let mut d = PlotData {
            source: path.display().to_string(),
            ..Default::default()
        };
        // Rows keyed by sim time (ns): the state topics share their stamps.
        let mut bits: BTreeMap<u64, msgs::BitState> = BTreeMap::new();
        let mut surf: BTreeMap<u64, msgs::SurfaceState> = BTreeMap::new();
        let mut spans: BTreeMap<u64, msgs::SpanLateralDisplacement> = BTreeMap::new();
        let mut stabs: BTreeMap<u64, msgs::StabilizerReactions> = BTreeMap::new();
        for m in read_messages(path)? {
            match m.type_name.as_str() {
                msgs::BitState::TYPE_NAME => {
                    bits.insert(m.time_ns, m.decode()?);
                }
                msgs::SurfaceState::TYPE_NAME => {
                    surf.insert(m.time_ns, m.decode()?);
                }
                msgs::SpanLateralDisplacement::TYPE_NAME => {
                    spans.insert(m.time_ns, m.decode()?);
                }
                msgs::StabilizerReactions::TYPE_NAME => {
                    stabs.insert(m.time_ns, m.decode()?);
                }
                msgs::DrillingKpis::TYPE_NAME => {
                    let k: msgs::DrillingKpis = m.decode()?;
                    d.kpi_time.push(m.time_ns as f64 * 1e-9);
                    d.stick_slip_index.push(k.stick_slip_index);
                    d.mse.push(k.mse);
                }
                _ => {}
            }
        }
        let mut z0 = None;
        for (t, b) in &bits {
            let (Some(s), Some(sp), Some(st)) = (surf.get(t), spans.get(t), stabs.get(t)) else {
                continue;
            };
            d.time.push(*t as f64 * 1e-9);
            d.bit_rpm.push(b.rpm);
            d.bit_omega.push(b.angular_velocity);
            d.surface_rpm.push(s.rotation_speed_rpm);
            d.wob.push(b.wob);
            d.tob.push(b.tob);
            d.bit_axial
                .push(b.axial_position - *z0.get_or_insert(b.axial_position));
            if d.x.is_empty() {
                let mut body = 0;
                for span in &sp.spans {
                    let idx: Vec<usize> = (body..body + span.x.len()).collect();
                    d.body_depth
                        .extend(span.body_depth.iter().map(|z| Some(*z)));
                    d.spans.push((span.top_depth, span.bottom_depth, idx));
                    body += span.x.len();
                }
                d.x = vec![Vec::new(); body];
                d.y = vec![Vec::new(); body];
                d.stabilizers = st
                    .stabilizers
                    .iter()
                    .map(|s| StabilizerSeries {
                        depth: Some(s.depth),
                        ..Default::default()
                    })
                    .collect();
            }
            let mut body = 0;
            for span in &sp.spans {
                for (x, y) in span.x.iter().zip(&span.y) {
                    if body < d.x.len() {
                        d.x[body].push(*x);
                        d.y[body].push(*y);
                    }
                    body += 1;
                }
            }
            for (k, s) in st.stabilizers.iter().enumerate().take(d.stabilizers.len()) {
                d.stabilizers[k].fx.push(s.fx);
                d.stabilizers[k].fy.push(s.fy);
            }
        }
        if d.time.is_empty() {
            return Err(PlotError::Format(
                d.source,
                "no drillstring state messages in the bag".into(),
            ));
        }
        Ok(d)
    }
}
