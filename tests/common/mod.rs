//! Helpers shared by the validation tests: load a scenario with overrides,
//! run it and record samples.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use drillstring_sim::bag::recorder::{output_record, Topics};
use drillstring_sim::bag::BagWriter;
use drillstring_sim::offline::{self, Schedule};
use drillstring_sim::output::Sample;
use drillstring_sim::runner::Publication;
use drillstring_sim::{Params, Simulator};

/// The reference well's long step: 6 ms, with the Newton iteration
/// stopped at 1e-7 m/s (rad/s) instead of 1e-9, at which it keeps its
/// validation (its figures those of 1 ms to three digits) and runs
/// about four times faster than at 1 ms; the step's and the tolerance's
/// effects on the outputs are each within 1e-3 of their ranges, the wall's
/// axial friction's within 1e-2 (docs/performance.md). The VARD tool's
/// defaults follow the step.
pub const LONG_STEP: [&str; 2] = ["simulation.time_step=0.006", "simulation.tolerance=1e-7"];

/// Loads `params/<name>.yaml` with `key=value` overrides.
pub fn scenario(name: &str, sets: &[&str]) -> Params {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match Params::load(&format!("params/{name}.yaml"), &sets) {
        Ok((p, _)) => p,
        Err(e) => panic!("params/{name}.yaml {sets:?}: {e}"),
    }
}

/// The collar held at the top (anchor springs in every direction), free at
/// the bit, no gravity, with axial and torsional hinge damping `ratio`,
/// kicked axially (1e5 N) and in torsion (1e3 N m) at the bit for 1 ms.
pub fn fixed_free_kicked(segments: usize, ratio: f64) -> Params {
    let sets = [
        format!("string.segments={segments}"),
        "gravity.enabled=false".into(),
        "top.torsional=held".into(),
        format!("hinge_damping.axial_ratio={ratio}"),
        format!("hinge_damping.torsional_ratio={ratio}"),
        "loads.names=[push, twist]".into(),
        "loads.push.direction=z".into(),
        "loads.push.depth=60.0".into(),
        "loads.push.magnitude=1.0e5".into(),
        "loads.push.duration=0.001".into(),
        "loads.twist.kind=torque".into(),
        "loads.twist.direction=z".into(),
        "loads.twist.depth=60.0".into(),
        "loads.twist.magnitude=1.0e3".into(),
        "loads.twist.duration=0.001".into(),
    ];
    let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
    scenario("thesis_spin_up", &refs)
}

/// Runs `p` for `duration` sim seconds and returns a sample every `every`
/// steps (the initial state included).
pub fn run(p: &Params, duration: f64, every: u64) -> Vec<Sample> {
    let mut sim = Simulator::new(p).expect("simulator");
    run_sim(&mut sim, duration, every)
}

/// Same, on an existing simulator.
pub fn run_sim(sim: &mut Simulator, duration: f64, every: u64) -> Vec<Sample> {
    let h = sim.time_step();
    let steps = (duration / h).round() as u64;
    let mut out = vec![Sample::capture(sim)];
    for k in 1..=steps {
        sim.step().expect("step");
        if k % every == 0 {
            out.push(Sample::capture(sim));
        }
    }
    out
}

/// One quantity of every sample.
pub fn series(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<f64> {
    samples.iter().map(f).collect()
}

/// Samples with time in [t0, t1].
pub fn window(samples: &[Sample], t0: f64, t1: f64) -> Vec<Sample> {
    samples
        .iter()
        .filter(|s| s.time >= t0 - 1e-12 && s.time <= t1 + 1e-12)
        .cloned()
        .collect()
}

/// Runs `sim` to sim time `t` and returns (time, bit speed about its axis)
/// every 10 steps.
pub fn bit_speeds_to(sim: &mut Simulator, t: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let h = sim.time_step();
    while sim.state().time < t - h / 2.0 {
        sim.step().expect("step");
        if sim.state().steps.is_multiple_of(10) {
            let bit = sim.state().bodies.last().map_or(f64::NAN, |b| b.omega.z);
            out.push((sim.state().time, bit));
        }
    }
    out
}

/// Relative difference |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Times of upward zero crossings of `x` (linear interpolation).
pub fn upward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 1..x.len() {
        if x[k - 1] < 0.0 && x[k] >= 0.0 {
            let f = x[k - 1] / (x[k - 1] - x[k]);
            out.push(t[k - 1] + f * (t[k] - t[k - 1]));
        }
    }
    out
}

/// Mean period from upward zero crossings (least-squares slope of the
/// crossing times against their index), as a frequency in Hz.
pub fn crossing_frequency(t: &[f64], x: &[f64]) -> f64 {
    let c = upward_crossings(t, x);
    assert!(c.len() >= 3, "too few zero crossings ({})", c.len());
    let idx: Vec<f64> = (0..c.len()).map(|k| k as f64).collect();
    let (period, _) = drillstring_sim::analysis::fit::linear_fit(&idx, &c);
    1.0 / period
}

/// DDS test helpers for the tests that drive RustDDS directly: a domain of
/// the test's own, participants on loopback, the reliable volatile QoS of
/// ROS endpoints, and a bounded poll.
#[cfg(feature = "ros")]
pub mod dds {
    use std::time::{Duration, Instant};

    use rustdds::{
        policy, DomainParticipant, DomainParticipantBuilder, QosPolicies, QosPolicyBuilder,
    };

    /// A domain in 1..=200 `offset` away from the rclpy run's
    /// (`DRILLSTRING_TEST_DOMAIN`, else this process's id), so that test
    /// binaries given different offsets never share one.
    pub fn test_domain(offset: u32) -> u16 {
        let base = std::env::var("DRILLSTRING_TEST_DOMAIN")
            .ok()
            .and_then(|d| d.parse::<u32>().ok())
            .unwrap_or_else(std::process::id);
        (base.wrapping_add(offset) % 200 + 1) as u16
    }

    /// A participant in `domain`, on loopback only.
    pub fn participant(domain: u16) -> DomainParticipant {
        DomainParticipantBuilder::new(domain)
            .with_only_networks([std::net::Ipv4Addr::LOCALHOST])
            .build()
            .expect("a DDS participant on loopback")
    }

    /// Reliable (blocking up to 100 ms), volatile, keep last `depth`.
    pub fn reliable_qos(depth: i32) -> QosPolicies {
        QosPolicyBuilder::new()
            .reliability(policy::Reliability::Reliable {
                max_blocking_time: rustdds::Duration::from_millis(100),
            })
            .durability(policy::Durability::Volatile)
            .history(policy::History::KeepLast { depth })
            .build()
    }

    /// Calls `f` every 10 ms until it gives a value or `timeout` has passed.
    pub fn poll<T>(timeout: Duration, mut f: impl FnMut() -> Option<T>) -> Option<T> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(v) = f() {
                return Some(v);
            }
            if Instant::now() >= deadline {
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

/// A fresh path under the temp directory, unique to this test process.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ds_{}_{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `p` offline for `steps` steps with `schedule` and `publication`,
/// into a bag at `dir` (the node's topics under /drillstring), as
/// `simulate --output x.mcap` does.
pub fn run_to_bag(
    p: &Params,
    steps: u64,
    schedule: &Schedule,
    publication: Publication,
    dir: &Path,
) {
    let sim = Simulator::new(p).expect("simulator");
    let mut bag = BagWriter::create(dir).expect("bag");
    let topics = Topics::new("/drillstring", |n| n.to_string());
    offline::run(
        sim,
        steps,
        schedule,
        publication,
        "hole",
        |o| {
            let it = output_record(o, &topics)?;
            bag.write_cdr(&it.topic, it.type_name, it.time_ns, &it.data)
        },
        |_, _| Ok(()),
    )
    .expect("offline run");
    bag.finish().expect("finishing the bag");
}
