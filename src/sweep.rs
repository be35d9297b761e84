//! Parameter sweeps: a grid of overrides over one params file, each point
//! run by the same physics core as `simulate` (the same validation and
//! error messages: a point whose parameters are refused is a failed point
//! with that reason), reduced to a few metrics a drilling engineer maps.
//! The points are independent; `drillstring_sim sweep` spreads them over
//! the cores with rayon and writes one CSV row per point.

use thiserror::Error;

use crate::output::{lateral_offset, stabilizer_lateral};
use crate::params::Params;
use crate::rig::kpi::{BitSample, KpiWindow};
use crate::Simulator;

/// One axis of the grid: `KEY=START:STOP:COUNT` (COUNT values, evenly
/// spaced, both ends included; COUNT 1 is START alone).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<f64>,
}

/// A sweep that cannot be set up.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SweepError {
    #[error("--grid {0:?}: {1}")]
    Grid(String, String),
    #[error("--metric {0:?}: unknown; allowed are {1}")]
    Metric(String, String),
    #[error("{0}")]
    Resume(String),
    #[error("--duration {0}: must be a positive number of seconds")]
    Duration(f64),
    #[error(transparent)]
    Params(#[from] crate::params::ParamError),
    #[error("--grid {0}: {1}")]
    GridKey(String, crate::params::ParamError),
}

impl Axis {
    pub fn parse(text: &str) -> Result<Axis, SweepError> {
        let bad = |why: &str| SweepError::Grid(text.into(), why.into());
        let (key, range) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=START:STOP:COUNT"))?;
        let parts: Vec<&str> = range.split(':').collect();
        let [start, stop, count] = parts[..] else {
            return Err(bad("expected KEY=START:STOP:COUNT"));
        };
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(&format!("{s:?} is not a finite number")))
        };
        let (start, stop) = (num(start)?, num(stop)?);
        let count: usize = count
            .trim()
            .parse()
            .ok()
            .filter(|c| (1..=10_000).contains(c))
            .ok_or_else(|| bad("COUNT must be an integer in [1, 10000]"))?;
        let values = (0..count)
            .map(|k| {
                if count == 1 {
                    start
                } else {
                    start + (stop - start) * k as f64 / (count - 1) as f64
                }
            })
            .collect();
        Ok(Axis {
            key: key.trim().to_string(),
            values,
        })
    }
}

/// Every point of the grid, the first axis varying slowest.
pub fn points(axes: &[Axis]) -> Vec<Vec<f64>> {
    axes.iter().fold(vec![Vec::new()], |acc, axis| {
        acc.iter()
            .flat_map(|p| {
                axis.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(*v);
                    q
                })
            })
            .collect()
    })
}

/// The metrics a point can report.
pub const METRICS: &[(&str, &str)] = &[
    (
        "stick_slip_index",
        "(max - min) / (2 mean) of the bit's rotation speed over the second half of the run",
    ),
    (
        "mean_bit_rpm",
        "mean bit rotation speed over the second half (rpm)",
    ),
    (
        "max_lateral_displacement",
        "largest distance of any body's centre from the hole axis (m)",
    ),
    (
        "max_stabilizer_reaction",
        "largest stabilizer force on the string (N)",
    ),
    ("max_wob", "largest weight on bit (N)"),
    (
        "mse",
        "Teale's mechanical specific energy over the second half (Pa; the drilling KPI's definition, docs/rig.md)",
    ),
    (
        "whirl_ratio",
        "the bit's mean orbital over mean spin speed over the second half (+1 forward synchronous, negative backward whirl; the KPI's definition)",
    ),
    (
        "bit_bounces",
        "times the bit left the hole bottom in the second half",
    ),
];

/// Checks metric names.
pub fn check_metrics(names: &[String]) -> Result<(), SweepError> {
    for n in names {
        if !METRICS.iter().any(|(m, _)| m == n) {
            let all: Vec<&str> = METRICS.iter().map(|(m, _)| *m).collect();
            return Err(SweepError::Metric(n.clone(), all.join(", ")));
        }
    }
    Ok(())
}

/// The result of one point: every metric of [`METRICS`], in order, or why
/// it failed.
pub type Outcome = Result<Vec<f64>, String>;

/// The override text of one grid value: integers for integer keys.
fn override_for(key: &str, value: f64) -> String {
    let integer = matches!(
        crate::params::source::lookup(key).map(|s| s.kind),
        Ok(crate::params::spec::Kind::Int { .. })
    );
    if integer {
        format!("{key}={}", value.round() as i64)
    } else {
        format!("{key}={value:?}")
    }
}

/// Runs one point: the params file with `set` and the point's overrides,
/// for `duration` s of sim time.
pub fn run_point(
    path: &str,
    set: &[String],
    axes: &[Axis],
    point: &[f64],
    duration: f64,
) -> Outcome {
    let mut overrides = set.to_vec();
    overrides.extend(
        axes.iter()
            .zip(point)
            .map(|(a, v)| override_for(&a.key, *v)),
    );
    let (params, _) = Params::load(path, &overrides).map_err(|e| e.to_string())?;
    let mut sim = Simulator::new(&params).map_err(|e| e.to_string())?;
    let steps = (duration / params.simulation.time_step).round() as u64;
    let n = sim.chain().body_count();
    let (mut lateral, mut reaction, mut wob) = (0.0f64, 0.0f64, 0.0f64);
    let (mut lo, mut hi, mut sum, mut count) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0u64);
    // The node's KPIs over the second half (a window that drops nothing).
    let mut kpis = KpiWindow::new(duration, sim.setup().bit_radius);
    for k in 0..steps {
        sim.step().map_err(|e| e.to_string())?;
        let (s, chain) = (sim.state(), sim.chain());
        let mut bit_offset = (0.0, 0.0);
        for i in 0..n {
            // The geometric centre, not the centre of gravity (the bit's
            // may be off axis), across the hole's axis as the outputs give it.
            let (x, y, _) = lateral_offset(chain, &s.centre(chain, i), i);
            lateral = lateral.max(x.hypot(y));
            bit_offset = (x, y);
        }
        let f = sim.last_forces();
        for (a, st) in chain.stabilizers.iter().zip(&f.stabilizers) {
            let (fx, fy) = stabilizer_lateral(chain, a, st);
            reaction = reaction.max(fx.hypot(fy));
        }
        wob = wob.max(f.bit.wob);
        if 2 * k >= steps {
            let w = s.bodies.omega.z[n - 1];
            lo = lo.min(w);
            hi = hi.max(w);
            sum += w;
            count += 1;
            // What Sample::capture gives for the bit, without building
            // the whole sample every step.
            let bit_wob = f.bit_axial_load(sim.setup());
            kpis.push(BitSample {
                time: s.time,
                omega: w,
                wob: bit_wob,
                tob: f.tob(),
                rop: f.bit.rop,
                on_bottom: bit_wob > 0.0,
                lateral_x: bit_offset.0,
                lateral_y: bit_offset.1,
            });
        }
    }
    let k = kpis.kpis();
    let mean = if count > 0 {
        sum / count as f64
    } else {
        f64::NAN
    };
    let index = if mean.abs() > 0.0 {
        (hi - lo) / (2.0 * mean.abs())
    } else {
        f64::NAN
    };
    Ok(vec![
        index,
        crate::units::rpm(mean),
        lateral,
        reaction,
        wob,
        k.mse,
        k.whirl_ratio,
        f64::from(k.bit_bounces),
    ])
}

/// A sweep over one params file.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub params: String,
    pub set: Vec<String>,
    pub axes: Vec<Axis>,
    pub duration: f64,
    /// Metrics written, in this order (names from [`METRICS`]).
    pub metrics: Vec<String>,
}

/// What a run of a sweep did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Summary {
    pub points: usize,
    pub run: usize,
    pub skipped: usize,
    pub failed: usize,
}

impl Sweep {
    /// A sweep of `params` with `set`, over `grid` (`KEY=START:STOP:COUNT`
    /// each), for `duration` s, writing `metrics` (empty: all). The file
    /// and overrides are checked once here: a typo there is not a failed
    /// point but a sweep that cannot start.
    pub fn new(
        params: &str,
        set: &[String],
        grid: &[String],
        duration: f64,
        metrics: &[String],
    ) -> Result<Sweep, SweepError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(SweepError::Duration(duration));
        }
        Params::load(params, set)?;
        let axes = grid
            .iter()
            .map(|g| Axis::parse(g))
            .collect::<Result<Vec<_>, _>>()?;
        for a in &axes {
            crate::params::source::lookup(&a.key)
                .map_err(|e| SweepError::GridKey(a.key.clone(), e))?;
        }
        let metrics: Vec<String> = if metrics.is_empty() {
            METRICS.iter().map(|(m, _)| m.to_string()).collect()
        } else {
            check_metrics(metrics)?;
            metrics.to_vec()
        };
        Ok(Sweep {
            params: params.to_string(),
            set: set.to_vec(),
            axes,
            duration,
            metrics,
        })
    }

    /// Runs point `index` of the grid (`None` past its end) and returns its
    /// CSV row.
    pub fn point_row(&self, index: usize) -> Option<String> {
        let all = points(&self.axes);
        let point = all.get(index)?;
        let outcome = run_point(&self.params, &self.set, &self.axes, point, self.duration);
        Some(self.row(index, point, &outcome))
    }

    /// The rows of `output` (written by an earlier run of this sweep, cut
    /// short or not) that are points of this grid, by index; none if there
    /// is no such file. A file of another sweep is an error.
    pub fn done(
        &self,
        output: &std::path::Path,
    ) -> Result<std::collections::BTreeMap<usize, String>, SweepError> {
        let io = |e: std::io::Error| SweepError::Resume(format!("{}: {e}", output.display()));
        let header = self.header();
        let all = points(&self.axes);
        let mut done = std::collections::BTreeMap::new();
        if output.exists() {
            let text = std::fs::read_to_string(output).map_err(io)?;
            let mut lines = text.split_inclusive('\n');
            match lines.next() {
                Some(h) if h.trim_end() == header => {}
                _ => {
                    return Err(SweepError::Resume(format!(
                        "{} exists and was written for another sweep (its header is not {header:?}); move it or choose another --output",
                        output.display()
                    )))
                }
            }
            for line in lines.filter(|l| l.ends_with('\n')) {
                let index = line.split(',').next().and_then(|i| i.parse::<usize>().ok());
                if let Some(i) = index.filter(|i| *i < all.len()) {
                    if self.row_matches(line, &all[i]) {
                        done.insert(i, line.trim_end().to_string());
                    }
                }
            }
        }
        Ok(done)
    }

    /// The CSV header.
    pub fn header(&self) -> String {
        let mut h = vec!["index".to_string()];
        h.extend(self.axes.iter().map(|a| a.key.clone()));
        h.push("status".into());
        h.extend(self.metrics.iter().cloned());
        h.push("reason".into());
        h.join(",")
    }

    /// The CSV row of point `index`.
    pub fn row(&self, index: usize, point: &[f64], outcome: &Outcome) -> String {
        let mut r = vec![index.to_string()];
        r.extend(point.iter().map(|v| format!("{v:?}")));
        match outcome {
            Ok(values) => {
                r.push("ok".into());
                for m in &self.metrics {
                    let k = METRICS.iter().position(|(n, _)| n == m).unwrap_or(0);
                    r.push(format!("{:?}", values[k]));
                }
                r.push(String::new());
            }
            Err(why) => {
                r.push("failed".into());
                r.extend(self.metrics.iter().map(|_| String::new()));
                // The reason is the last field, quoted as CSV quotes.
                let why = why.replace('\n', " ").replace('"', "\"\"");
                r.push(format!("\"{why}\""));
            }
        }
        r.join(",")
    }

    /// Runs the points not yet in `output` (resuming a sweep that was cut
    /// short: rows are appended as points finish) on `jobs` threads, calling
    /// `progress` after each; then rewrites `output` in point order.
    pub fn run(
        &self,
        output: &std::path::Path,
        jobs: usize,
        progress: impl Fn() + Sync,
    ) -> Result<Summary, SweepError> {
        use rayon::prelude::*;
        use std::io::Write;
        let io = |e: std::io::Error| SweepError::Resume(format!("{}: {e}", output.display()));
        let header = self.header();
        let all = points(&self.axes);
        let done = self.done(output)?;
        // Start the file afresh with what is kept (a torn last line goes).
        let mut file = std::fs::File::create(output).map_err(io)?;
        writeln!(file, "{header}").map_err(io)?;
        for line in done.values() {
            writeln!(file, "{line}").map_err(io)?;
        }
        file.flush().map_err(io)?;
        let todo: Vec<usize> = (0..all.len()).filter(|i| !done.contains_key(i)).collect();
        let file = std::sync::Mutex::new(file);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.max(1))
            .build()
            .map_err(|e| SweepError::Resume(format!("thread pool: {e}")))?;
        let failed = std::sync::atomic::AtomicUsize::new(0);
        let written: Result<(), std::io::Error> = pool.install(|| {
            todo.par_iter().try_for_each(|&i| {
                let outcome =
                    run_point(&self.params, &self.set, &self.axes, &all[i], self.duration);
                if outcome.is_err() {
                    failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                }
                let row = self.row(i, &all[i], &outcome);
                let mut f = file
                    .lock()
                    .map_err(|_| std::io::Error::other("writer poisoned"))?;
                writeln!(f, "{row}")?;
                f.flush()?;
                drop(f);
                progress();
                Ok(())
            })
        });
        written.map_err(io)?;
        drop(file);
        self.write_sorted(output)?;
        Ok(Summary {
            points: all.len(),
            run: todo.len(),
            skipped: done.len(),
            failed: failed.into_inner(),
        })
    }

    /// Rewrites `output` in point order, so that the same sweep gives the
    /// same file whatever order its points finished in.
    pub fn write_sorted(&self, output: &std::path::Path) -> Result<(), SweepError> {
        let io = |e: std::io::Error| SweepError::Resume(format!("{}: {e}", output.display()));
        let text = std::fs::read_to_string(output).map_err(io)?;
        let mut rows: Vec<(usize, &str)> = text
            .lines()
            .skip(1)
            .filter_map(|l| Some((l.split(',').next()?.parse().ok()?, l)))
            .collect();
        rows.sort_by_key(|r| r.0);
        let mut sorted = format!("{}\n", self.header());
        for (_, l) in rows {
            sorted.push_str(l);
            sorted.push('\n');
        }
        let tmp = output.with_extension("csv.tmp");
        std::fs::write(&tmp, sorted)
            .and_then(|()| std::fs::rename(&tmp, output))
            .map_err(io)
    }

    /// Whether a kept row is the point it claims (the grid values match).
    fn row_matches(&self, line: &str, point: &[f64]) -> bool {
        let fields: Vec<&str> = line.trim_end().split(',').collect();
        fields.len() > self.axes.len() + 1
            && point
                .iter()
                .zip(&fields[1..])
                .all(|(v, f)| f.parse::<f64>().ok() == Some(*v))
            && matches!(fields[self.axes.len() + 1], "ok" | "failed")
    }
}
