//! The downhole sensor sub: its accelerometer reads +g along the string at
//! rest and the centripetal and tangential terms are absent in steady
//! rotation on the axis, the axial force at the sub is the weight of the
//! string below it, rpm is the body's, and telemetry delivers one sample
//! per interval a latency after it was taken.

use crate::common;

use common::scenario;
use drillstring_sim::msgs::DownholeSample;
use drillstring_sim::runner::{Output, Publication, Runner};
use drillstring_sim::Simulator;

/// Runs `p` for `steps` steps; returns (high-rate, telemetry with arrival times).
fn run(
    p: &drillstring_sim::Params,
    steps: u64,
) -> (Vec<DownholeSample>, Vec<(f64, DownholeSample)>) {
    let sim = Simulator::new(p).expect("simulator");
    let mut runner = Runner::new(sim, "hole", Publication::of(p));
    let (mut high, mut tele) = (Vec::new(), Vec::new());
    let mut emit = |o: Output| {
        if let Output::Downhole {
            telemetry,
            time,
            sample,
        } = o
        {
            if telemetry {
                tele.push((time, sample));
            } else {
                high.push(sample);
            }
        }
    };
    runner.publish_now(&mut emit).expect("start");
    for _ in 0..steps {
        runner.step(&mut emit).expect("step");
    }
    (high, tele)
}

fn t(s: &DownholeSample) -> f64 {
    s.header.stamp.sec as f64 + s.header.stamp.nanosec as f64 * 1e-9
}

#[test]
fn at_rest_the_sub_reads_gravity_and_the_weight_below_it() {
    // The thesis collar hung in air (no mud end forces) from its static
    // equilibrium; the sub 5 m above the bit, in the body 54-56 m: the
    // loads of the hinge below it, at 56 m.
    let p = scenario(
        "default",
        &[
            "initial.static_equilibrium=true",
            "mud.hydraulic_forces=false",
            "top.surface_torque=0.0",
            "bit.cg_offset=0.0",
        ],
    );
    let (high, _) = run(&p, 100);
    let last = high.last().expect("samples");
    assert!(
        (last.acceleration_z / 9.81 - 1.0).abs() < 1e-6,
        "{}",
        last.acceleration_z
    );
    assert!(last.acceleration_x.abs() < 1e-6 && last.acceleration_y.abs() < 1e-6);
    // Tension at that hinge: the weight of the two bodies below it.
    let sim = Simulator::new(&p).expect("simulator");
    let j = sim.chain().body_at(55.0);
    assert_eq!(j, 27);
    let m_below: f64 = sim.chain().bodies[j + 1..]
        .iter()
        .map(|b| b.segment.mass)
        .sum();
    let tension = -last.wob;
    assert!(
        (tension / (m_below * 9.81) - 1.0).abs() < 1e-6,
        "{tension} vs {}",
        m_below * 9.81
    );
    assert_eq!(last.depth, 55.0);
    // 500 Hz on the 1 ms step grid: every 2nd step.
    let dt = t(&high[1]) - t(&high[0]);
    assert!((dt - 0.002).abs() < 1e-9, "{dt}");
}

#[test]
fn in_steady_rotation_the_sub_turns_with_the_string_and_telemetry_is_late() {
    let p = scenario(
        "default",
        &[
            "initial.angular_velocity=10.0",
            "top.surface_torque=0.0",
            "mud.torsional_drag=0.0",
            "bit.cg_offset=0.0",
            "gravity.enabled=false",
            "downhole.telemetry_interval=0.5",
            "downhole.telemetry_latency=0.2",
        ],
    );
    let (high, tele) = run(&p, 2000);
    let last = high.last().expect("samples");
    let rpm = 10.0 * 60.0 / (2.0 * std::f64::consts::PI);
    assert!((last.rpm / rpm - 1.0).abs() < 1e-9, "{}", last.rpm);
    // On the axis, turning steadily without gravity: no specific force.
    let a = last
        .acceleration_x
        .hypot(last.acceleration_y)
        .hypot(last.acceleration_z);
    assert!(a < 1e-6, "{a}");
    // Telemetry: samples taken at 0, 0.5, 1.0, 1.5 s, each arriving 0.2 s
    // later (those of 0 to 1.5 s within the 2 s run), equal to the
    // high-rate sample of the same instant where one was taken then.
    let taken: Vec<f64> = tele.iter().map(|(_, s)| t(s)).collect();
    assert_eq!(taken.len(), 4, "{taken:?}");
    for (k, (arrived, s)) in tele.iter().enumerate() {
        assert!((t(s) - 0.5 * k as f64).abs() < 1e-9);
        assert!((arrived - t(s) - 0.2).abs() < 1e-9);
        if let Some(h) = high.iter().find(|h| h.header.stamp == s.header.stamp) {
            assert_eq!(h, s);
        }
    }
}

#[test]
fn downhole_noise_has_its_standard_deviations_and_telemetry_loses_its_share() {
    // The noise never touches the physics: a noisy run minus the same run
    // without noise is the noise alone. Over n samples the sample standard
    // deviation is within 5/sqrt(2n) of the true one (5 sigma), and the
    // lost telemetry frames within 5 sigma of the binomial share.
    let sets = [
        "downhole.acceleration_noise=0.5",
        "downhole.speed_noise=0.02",
        "downhole.bending_noise=30.0",
        "downhole.wob_noise=400.0",
        "downhole.tob_noise=25.0",
        "downhole.telemetry_dropout=0.3",
        "downhole.telemetry_interval=0.01",
        "downhole.telemetry_latency=0.0",
    ];
    let steps = 4000;
    let (noisy, tele) = run(&scenario("drilling", &sets), steps);
    let (clean, all) = run(&scenario("drilling", &sets[6..]), steps);
    assert_eq!(noisy.len(), clean.len());
    let n = noisy.len() as f64;
    let std = |f: &dyn Fn(&DownholeSample) -> f64| {
        let d: Vec<f64> = noisy.iter().zip(&clean).map(|(a, b)| f(a) - f(b)).collect();
        let m = d.iter().sum::<f64>() / n;
        (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    };
    let rpm = 60.0 / (2.0 * std::f64::consts::PI);
    for (what, got, want) in [
        ("acceleration_x", std(&|s| s.acceleration_x), 0.5),
        ("acceleration_z", std(&|s| s.acceleration_z), 0.5),
        ("rpm", std(&|s| s.rpm), 0.02 * rpm),
        ("bending", std(&|s| s.bending_moment), 30.0),
        ("wob", std(&|s| s.wob), 400.0),
        ("tob", std(&|s| s.tob), 25.0),
    ] {
        assert!(
            (got / want - 1.0).abs() < 5.0 / (2.0 * n).sqrt(),
            "{what}: {got} vs {want}"
        );
    }
    let (kept, sent) = (tele.len() as f64, all.len() as f64);
    let p = 0.3;
    let sigma = (p * (1.0 - p) / sent).sqrt();
    assert!(
        ((1.0 - kept / sent) - p).abs() < 5.0 * sigma,
        "{kept} of {sent}"
    );
    // The same seed gives the same noise: a second run is bit for bit.
    assert_eq!(run(&scenario("drilling", &sets), steps).0, noisy);
}
