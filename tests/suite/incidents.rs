//! Incidents on the drilling scenario (the 60 m collar on bottom, turned
//! by a constant surface torque, WOB held by a constant hook load): each
//! kind does what it says against the bit-rock law or mechanics, scripted
//! ones happen at their time, and a run with injected incidents replayed
//! from its bag is the same bit for bit.

use crate::common;

use std::f64::consts::PI;
use std::path::Path;

use common::{rel, run_to_bag, scenario, tmp};
use drillstring_sim::bag::recorder::Topics;
use drillstring_sim::bag::{read_messages, BagWriter};
use drillstring_sim::msgs;
use drillstring_sim::offline::Schedule;
use drillstring_sim::output::Sample;
use drillstring_sim::rig::Incident;
use drillstring_sim::runner::{Output, Publication, Runner};
use drillstring_sim::{Params, Simulator};

/// The drilling scenario, already turning.
fn drilling(sets: &[&str]) -> Params {
    let mut all = vec!["initial.angular_velocity=15.0"];
    all.extend_from_slice(sets);
    scenario("drilling", &all)
}

/// Steps to `t` and returns the means of (bit speed, WOB, TOB, ROP) over
/// the last `span` seconds.
fn means_to(sim: &mut Simulator, t: f64, span: f64) -> [f64; 4] {
    let h = sim.time_step();
    let (mut sum, mut n) = ([0.0; 4], 0.0);
    while sim.state().time < t - h / 2.0 {
        sim.step().unwrap();
        if sim.state().time > t - span {
            let s = Sample::capture(sim);
            let bit = s.bodies.last().unwrap().omega;
            for (a, x) in sum.iter_mut().zip([bit, s.wob, s.tob, s.rop]) {
                *a += x;
            }
            n += 1.0;
        }
    }
    sum.map(|a| a / n)
}

/// Detournay's ROP and TOB for a bit turning at `omega` under `wob` on
/// rock of strength factor `s` and wear-flat friction factor `f`.
fn detournay(p: &Params, omega: f64, wob: f64, s: f64, f: f64) -> (f64, f64) {
    let (r, a) = (&p.rock, p.bit.radius);
    let wf = s * r.contact_strength * a * r.wearflat_length;
    let eps = s * r.intrinsic_specific_energy;
    let cut = (wob - wf).max(0.0);
    let rop = omega * cut / (2.0 * PI * r.cutting_force_ratio * eps * a);
    let sign = (omega / r.regularization_speed).tanh();
    let tob = (a * cut / (2.0 * r.cutting_force_ratio)
        + f * r.friction_coefficient * r.bit_geometry * a * wf.min(wob) / 2.0)
        * sign;
    (rop, tob)
}

#[test]
fn a_formation_change_and_a_friction_change_scale_the_bit_rock_law() {
    let p = drilling(&[]);
    assert!(p.rock.velocity_weakening.is_none());
    let mut sim = Simulator::new(&p).unwrap();
    let check = |m: [f64; 4], s: f64, f: f64, what: &str| {
        let (rop, tob) = detournay(&p, m[0], m[1], s, f);
        println!(
            "{what}: omega {:.3} wob {:.0} rop {:.5} ({rop:.5}) tob {:.1} ({tob:.1})",
            m[0], m[1], m[3], m[2]
        );
        // Means over 0.5 s of steady drilling (the bit's torsional and
        // axial vibration averages out to well under 1 %).
        assert!(rel(m[3], rop) < 0.01, "{what}: ROP {} vs {rop}", m[3]);
        assert!(rel(m[2], tob) < 0.01, "{what}: TOB {} vs {tob}", m[2]);
    };
    let before = means_to(&mut sim, 3.0, 0.5);
    check(before, 1.0, 1.0, "before");
    sim.inject(&Incident::FormationChange { factor: 2.0 });
    let harder = means_to(&mut sim, 6.0, 0.5);
    check(harder, 2.0, 1.0, "harder rock");
    // Less cut per turn (the surface torque turns the bit faster meanwhile).
    assert!(
        harder[3] / harder[0] < 0.5 * before[3] / before[0],
        "it cuts less per turn"
    );
    sim.inject(&Incident::FrictionChange { factor: 1.5 });
    let stickier = means_to(&mut sim, 9.0, 0.5);
    check(stickier, 2.0, 1.5, "more friction");
}

#[test]
fn a_stuck_bit_stops_turning_and_breaks_free_above_its_holding_torque() {
    let p = drilling(&[]);
    let mut sim = Simulator::new(&p).unwrap();
    means_to(&mut sim, 2.0, 0.1);
    sim.inject(&Incident::StuckBit {
        holding_torque: 0.0,
    });
    let stuck = means_to(&mut sim, 4.0, 0.5);
    let top = sim.state().bodies.omega.z[0];
    // The hold's torque resists the turning: negative about +Z.
    let held = -sim.last_forces().stuck_torque;
    println!(
        "stuck: bit {:.4} rad/s, top {top:.4} rad/s, held {held:.0} N m",
        stuck[0]
    );
    // Held by a spring as stiff as a hinge: the bit stops where it stuck,
    // and the surface torque winds the string up until the hold carries
    // all of it (the top stops too).
    assert!(stuck[0].abs() < 0.05, "{}", stuck[0]);
    assert!(
        top.abs() < 0.05 && rel(held, p.top.surface_torque) < 0.02,
        "{top} {held}"
    );
    // Given a holding torque above what it carries, it holds; with more
    // surface torque the string winds on until the hold gives way, at
    // the step its torque first exceeds the holding torque.
    let holding = 1.2 * p.top.surface_torque;
    sim.inject(&Incident::StuckBit {
        holding_torque: holding,
    });
    means_to(&mut sim, 4.5, 0.1);
    assert!(sim.state().incidents.stuck.is_some(), "it holds");
    let mut inputs = *sim.inputs();
    inputs.surface_torque = 1.5 * p.top.surface_torque;
    sim.set_inputs(inputs);
    let h = sim.time_step();
    let (mut freed_at, mut before) = (None, 0.0);
    for _ in 0..(3.0 / h) as usize {
        let last = sim.last_forces().stuck_torque.abs();
        sim.step().unwrap();
        if sim.state().incidents.stuck.is_none() {
            freed_at = Some(sim.state().time);
            before = last;
            break;
        }
    }
    let at = sim.last_forces().stuck_torque.abs();
    println!("holding {holding:.0}: freed at {freed_at:?}, torque {before:.0} -> {at:.0}");
    assert!(freed_at.is_some_and(|t| t > 4.51), "{freed_at:?}");
    assert!(before <= holding && at > holding, "{before} {at}");
    let free = means_to(&mut sim, 6.5, 0.5);
    assert!(free[0] > 1.0, "turning again: {}", free[0]);
    // Stuck once more, then freed by hand.
    sim.inject(&Incident::StuckBit {
        holding_torque: 0.0,
    });
    means_to(&mut sim, 7.5, 0.1);
    sim.inject(&Incident::FreeBit);
    assert!(means_to(&mut sim, 9.0, 0.5)[0] > 1.0);
}

#[test]
fn a_lateral_impulse_changes_the_strings_momentum_by_the_impulse() {
    // Nothing outside holds the string laterally (no stabilizers, top and
    // bit free), so within the step only the impulse (and mud drag) moves
    // its lateral momentum.
    let p = drilling(&[
        "stabilizers.depths=[]",
        "top.lateral=free",
        "bit.lateral=free",
    ]);
    let mut sim = Simulator::new(&p).unwrap();
    means_to(&mut sim, 1.0, 0.1);
    let momentum = |sim: &Simulator| {
        sim.state()
            .bodies
            .iter()
            .zip(&sim.chain().bodies)
            .map(|(b, body)| body.segment.mass * b.velocity)
            .fold(nalgebra::Vector3::zeros(), |a, x| a + x)
    };
    // The step's other lateral forces (stabilizers, drag) change the
    // momentum too: measured over a quiet step and subtracted.
    let p0 = momentum(&sim);
    sim.step().unwrap();
    let quiet = momentum(&sim) - p0;
    let (impulse, direction) = (50.0, 0.25 * PI);
    sim.inject(&Incident::LateralImpulse {
        depth: 25.0,
        impulse,
        direction,
    });
    let p1 = momentum(&sim);
    sim.step().unwrap();
    let d = momentum(&sim) - p1 - quiet;
    println!("momentum change {d:?}, quiet step {quiet:?}");
    let want = nalgebra::Vector3::new(direction.cos(), direction.sin(), 0.0) * impulse;
    assert!((d - want).norm() < 1e-3 * impulse, "{d:?} vs {want:?}");
    // Delivered once: the next step is quiet again.
    assert!(sim.state().incidents.impulse.is_none());
}

/// Runs `p` offline for `duration` s with `schedule`, into a bag at `dir`.
fn record(p: &Params, duration: f64, schedule: &Schedule, dir: &Path) {
    let steps = (duration / p.simulation.time_step).round() as u64;
    run_to_bag(p, steps, schedule, Publication::of(p), dir);
}

fn incident(kind: &str, value: f64, sensor: &str, failure: &str) -> msgs::Incident {
    msgs::Incident {
        kind: kind.into(),
        value,
        depth: 40.0,
        direction: 1.0,
        sensor: sensor.into(),
        failure: failure.into(),
        ..Default::default()
    }
}

#[test]
fn a_run_with_injected_and_scripted_incidents_replays_bit_for_bit_from_its_bag() {
    // Scripted: a harder formation at 0.5 s and the speed sensor frozen at
    // 0.6 s; injected (as the service would, written to a bag of inputs):
    // an impulse, a stuck bit and its release, a drifting torque sensor.
    let p = drilling(&[
        "incidents.names=[rock,frozen]",
        "incidents.rock.time=0.5",
        "incidents.rock.kind=formation_change",
        "incidents.rock.value=1.5",
        "incidents.frozen.time=0.6",
        "incidents.frozen.kind=sensor_failure",
        "incidents.frozen.sensor=speed",
        "incidents.frozen.failure=frozen",
    ]);
    let inputs = tmp("inputs");
    let topics = Topics::new("/drillstring", |n| n.to_string());
    let mut bag = BagWriter::create(&inputs).unwrap();
    for (t, m) in [
        (0.3, incident("lateral_impulse", 20.0, "", "")),
        (0.7, incident("stuck_bit", 0.0, "", "")),
        (0.9, incident("free_bit", 0.0, "", "")),
        (1.0, incident("sensor_failure", 100.0, "torque", "drift")),
    ] {
        let data = drillstring_sim::bag::writer::to_cdr(&m).unwrap();
        let ns = (t * 1e9_f64).round() as u64;
        bag.write_cdr(&topics.incidents, msgs::Incident::TYPE_NAME, ns, &data)
            .unwrap();
    }
    bag.finish().unwrap();
    let schedule = Schedule::from_bag(&inputs).unwrap();
    assert_eq!(schedule.len(), 4);
    let first = tmp("first");
    record(&p, 1.5, &schedule, &first);
    // The recorded bag holds both kinds on the incidents topic; replayed,
    // only the injected ones are inputs (the scripted come from the params).
    let recorded: Vec<msgs::Incident> = read_messages(&first)
        .unwrap()
        .iter()
        .filter(|m| m.topic == topics.incidents)
        .map(|m| m.decode().unwrap())
        .collect();
    assert_eq!(recorded.len(), 6, "{recorded:?}");
    assert_eq!(recorded.iter().filter(|m| m.scripted).count(), 2);
    let replayed_schedule = Schedule::from_bag(&first).unwrap();
    assert_eq!(replayed_schedule.len(), 4);
    let second = tmp("second");
    record(&p, 1.5, &replayed_schedule, &second);
    let (a, b) = (
        read_messages(&first).unwrap(),
        read_messages(&second).unwrap(),
    );
    assert_eq!(a.len(), b.len());
    assert!(a == b, "the replay differs");
    // And the incidents did something: without them the run differs.
    let none = tmp("none");
    record(&drilling(&[]), 1.5, &Schedule::default(), &none);
    assert!(read_messages(&none).unwrap() != a);
    // The frozen speed sensor repeats one value from 0.6 s on.
    let speeds: Vec<(u64, f64)> = a
        .iter()
        .filter(|m| m.topic == topics.sensors[1])
        .map(|m| (m.time_ns, m.decode::<msgs::SensorReading>().unwrap().value))
        .collect();
    let late: Vec<f64> = speeds
        .iter()
        .filter(|(t, _)| *t > 600_000_000)
        .map(|s| s.1)
        .collect();
    assert!(
        late.len() > 50 && late.iter().all(|v| *v == late[0]),
        "{late:?}"
    );
    for d in [inputs, first, second, none] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn scripted_incidents_are_refused_with_the_key_named() {
    for (sets, key) in [
        (
            vec!["incidents.names=[a]", "incidents.a.kind=earthquake"],
            "incidents.a.kind",
        ),
        (
            vec![
                "incidents.names=[a]",
                "incidents.a.kind=lateral_impulse",
                "incidents.a.depth=70.0",
            ],
            "incidents.a.depth",
        ),
        (
            vec![
                "incidents.names=[a]",
                "incidents.a.kind=formation_change",
                "incidents.a.value=0.0",
            ],
            "incidents.a.value",
        ),
        (vec!["incidents.b.kind=free_bit"], "incidents.b.kind"),
    ] {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let e = Params::load("params/default.yaml", &sets)
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{e}");
    }
    // The runner applies a scripted one at its step.
    let p = drilling(&[
        "incidents.names=[a]",
        "incidents.a.time=0.25",
        "incidents.a.kind=stuck_bit",
        "incidents.a.value=0.0",
    ]);
    let mut runner = Runner::new(Simulator::new(&p).unwrap(), "hole", Publication::NEVER);
    let mut announced = Vec::new();
    for _ in 0..300 {
        runner
            .step(&mut |o| {
                if let Output::Incident(m) = o {
                    announced.push(m);
                }
            })
            .unwrap();
    }
    assert_eq!(announced.len(), 1);
    assert_eq!(announced[0].header.stamp.nanos(), 250_000_000);
    assert!(runner.sim().state().incidents.stuck.is_some());
}
