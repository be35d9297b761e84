//! Wall contact and friction on every body: a collar pressed on the wall
//! by its own whirl rolls backwards at Omega r / (R - r) when friction
//! grips, and does not without friction; the friction law's coefficients
//! that cannot be right are refused naming the key.

use crate::common;

use common::{rel, run, scenario, window};
use drillstring_sim::output::Sample;
use drillstring_sim::Params;

/// `params/backward_whirl.yaml`: the thesis collar (0.2 m OD) pinned at
/// both ends, no gravity, spinning freely at 10 rad/s in the default 0.3 m
/// hole (clearance 0.05 m), kicked sideways at mid-span onto the wall.
fn rolling_collar(friction: &str) -> Params {
    scenario("backward_whirl", &[friction])
}

/// Whirl rate of body `i`'s centre about the hole axis (rad/s, positive
/// with the spin) by least squares on its unwrapped angle, and its mean
/// spin over the same samples.
fn whirl(samples: &[Sample], i: usize) -> (f64, f64) {
    use std::f64::consts::TAU;
    let mut angle: Vec<f64> = Vec::with_capacity(samples.len());
    let mut prev = 0.0_f64;
    for s in samples {
        let a = s.bodies[i].y.atan2(s.bodies[i].x);
        let next = match angle.last() {
            // The step between samples is well under half a turn.
            Some(last) => last + (a - prev) - TAU * ((a - prev) / TAU).round(),
            None => a,
        };
        angle.push(next);
        prev = a;
    }
    let n = samples.len() as f64;
    let t: Vec<f64> = samples.iter().map(|s| s.time).collect();
    let (mt, ma) = (t.iter().sum::<f64>() / n, angle.iter().sum::<f64>() / n);
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in t.iter().zip(&angle) {
        num += (x - mt) * (y - ma);
        den += (x - mt) * (x - mt);
    }
    let spin = samples.iter().map(|s| s.bodies[i].omega).sum::<f64>() / n;
    (num / den, spin)
}

#[test]
fn a_collar_rolling_on_the_wall_whirls_backwards_at_omega_r_over_the_clearance() {
    let samples = run(&rolling_collar("well.friction=0.4"), 10.0, 2);
    let late = window(&samples, 6.0, 10.0);
    // Rolling without slip: the contact point is at rest, so the centre's
    // orbit (radius c = R - r) turns at -Omega r / c = -2 Omega. The
    // contact's own compliance (N / k, about 0.1 mm here against c = 50 mm)
    // and the regularised friction's creep shift it by well under 1 %.
    let expected = -0.1 / 0.05;
    for i in [10, 15, 20] {
        let (w, spin) = whirl(&late, i);
        eprintln!(
            "body {i}: whirl {w:.4} rad/s, spin {spin:.4} rad/s, ratio {:.4}",
            w / spin
        );
        assert!(
            rel(w / spin, expected) < 0.05,
            "body {i}: whirl/spin {}",
            w / spin
        );
        assert!(
            late.iter()
                .all(|s| s.wall[i].in_contact && s.wall[i].normal > 0.0),
            "body {i} leaves the wall while rolling"
        );
    }
    // The wall's friction is what turns the spin into whirl: the spin fell
    // from 10 rad/s as the whirl took its energy.
    assert!(late[0].bodies[15].omega < 9.0);
}

#[test]
fn without_friction_the_collar_does_not_whirl_backwards() {
    let samples = run(&rolling_collar("well.friction=0.0"), 10.0, 2);
    let late = window(&samples, 6.0, 10.0);
    let (w, spin) = whirl(&late, 15);
    eprintln!("frictionless: whirl {w:.4} rad/s, spin {spin:.4} rad/s");
    // Bouncing on a frictionless wall leaves the spin untouched and the
    // orbit drifting forward (internal damping), never at -2 Omega.
    assert!(w / spin > -0.1, "whirl/spin {}", w / spin);
    assert!(rel(spin, 10.0) < 0.01, "spin {spin}");
    assert!(late
        .iter()
        .all(|s| s.wall.iter().all(|c| c.axial_friction == 0.0)));
}

#[test]
fn wall_contact_adds_its_columns_and_without_it_the_thesis_columns_stay() {
    let on = run(&rolling_collar("well.friction=0.4"), 0.1, 10);
    let header = drillstring_sim::output::csv_header(30, 0, 30);
    assert_eq!(
        header.split(',').count(),
        on[1].csv_row().split(',').count()
    );
    assert!(header.ends_with("wall_29_friction_torque"));
    let off = run(&scenario("thesis_spin_up", &[]), 0.01, 10);
    assert!(off[1].wall.is_empty());
}

#[test]
fn static_friction_below_the_dynamic_is_refused_naming_both() {
    let sets = [
        "well.wall_contact=true".to_string(),
        "well.friction=0.3".to_string(),
        "well.static_friction=0.2".to_string(),
    ];
    let e = match Params::load("params/thesis_spin_up.yaml", &sets) {
        Ok(_) => panic!("static friction below the dynamic accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("well.static_friction") && e.contains("0.2") && e.contains("well.friction"),
        "{e}"
    );
}

#[test]
fn the_runner_publishes_the_wall_contact_of_its_samples_and_none_without_it() {
    use drillstring_sim::runner::{Output, Publication, Runner};
    let count = |p: &Params| -> (usize, usize) {
        let sim = drillstring_sim::Simulator::new(p).expect("simulator");
        let mut runner = Runner::new(sim, "hole", Publication::of(p));
        let (mut walls, mut states) = (0, 0);
        for _ in 0..200 {
            runner
                .step(&mut |o| match o {
                    Output::Wall(w) => {
                        assert_eq!(w.contacts.len(), 30);
                        let sum: f64 = w.contacts.iter().map(|c| c.friction_torque).sum();
                        assert_eq!(w.total_friction_torque, sum);
                        assert!(w
                            .contacts
                            .iter()
                            .all(|c| c.in_contact == (c.normal_force > 0.0)));
                        walls += 1;
                    }
                    Output::BitState(_) => states += 1,
                    _ => {}
                })
                .expect("step");
        }
        (walls, states)
    };
    let (walls, states) = count(&rolling_collar("well.friction=0.4"));
    assert!(
        states > 0 && walls == states,
        "{walls} wall messages, {states} states"
    );
    assert_eq!(count(&scenario("thesis_spin_up", &[])).0, 0);
}

#[test]
fn a_stabilizer_that_would_not_reach_the_wall_before_its_tube_is_refused() {
    // The 0.2 m collar in the 0.3 m hole: the tube's clearance is 0.05 m.
    let sets = |c: &str| {
        vec![
            "well.wall_contact=true".to_string(),
            "stabilizers.depths=[20.0]".to_string(),
            format!("stabilizers.clearance={c}"),
        ]
    };
    let e = match Params::load("params/thesis_spin_up.yaml", &sets("0.05")) {
        Ok(_) => panic!("a stabilizer as small as its tube accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("stabilizers.clearance") && e.contains("0.05") && e.contains("20.0"),
        "{e}"
    );
    assert!(Params::load("params/thesis_spin_up.yaml", &sets("0.01")).is_ok());
}

/// The collar turned at 5 rad/s by a speed-controlled top drive, pinned at
/// the bit, no gravity, pressed onto the wall at mid-span by a constant
/// 30 kN sideways (+x) with mu = 0.3: it slides round on the wall.
fn pressed_collar() -> Params {
    scenario(
        "thesis_spin_up",
        &[
            "gravity.enabled=false",
            "bit.lateral=pinned",
            "top_drive.enabled=true",
            "top_drive.speed_setpoint=5.0",
            "initial.angular_velocity=5.0",
            "loads.names=[press]",
            "loads.press.profile=step",
            "loads.press.magnitude=30000.0",
            "loads.press.depth=30.0",
            "well.wall_contact=true",
            "well.wall_damping=1.0e5",
            "well.friction=0.3",
        ],
    )
}

#[test]
fn a_collar_pressed_on_the_wall_slides_with_coulomb_friction_whose_torque_the_surface_carries() {
    let samples = run(&pressed_collar(), 10.0, 2);
    let late = window(&samples, 2.0, 10.0);
    let n = late.len() as f64;
    let (mut fx, mut fy, mut torque, mut surface) = (0.0, 0.0, 0.0, 0.0);
    let mut contacts = 0;
    for s in &late {
        for (b, c) in s.bodies.iter().zip(&s.wall) {
            if !c.in_contact {
                continue;
            }
            contacts += 1;
            // Sliding at about Omega r = 0.5 m/s (the centre's own slow
            // motion on the wall changes it by tenths) against v_r = 0.02
            // m/s: the regularised law is mu (1 - (v_r/v)^2 / 2), within
            // 5e-3 of mu for any v above 0.2 m/s, never above it, against
            // the rotation (the surface moves along +Z x n).
            let ratio = c.tangential_friction / c.normal;
            assert!(
                ratio >= -0.3 && rel(ratio, -0.3) < 5e-3,
                "friction/normal {ratio} at {} m",
                c.depth
            );
            let r = b.x.hypot(b.y);
            let (nx, ny) = (b.x / r, b.y / r);
            fx += -c.normal * nx - c.tangential_friction * ny;
            fy += -c.normal * ny + c.tangential_friction * nx;
        }
        torque += s.wall_totals().0;
        surface += s.surface_torque;
    }
    assert!(
        contacts > late.len(),
        "mostly off the wall: {contacts} contacts"
    );
    let (fx, fy, torque, surface) = (fx / n, fy / n, torque / n, surface / n);
    eprintln!("mean wall force ({fx:.0}, {fy:.0}) N, friction torque {torque:.1} N m, surface torque {surface:.1} N m");
    // On average the wall carries the press (the pinned ends, 30 m away on
    // a flexible collar, take a small share): within 2 % of 30 kN.
    assert!((fx + 30000.0).hypot(fy) < 0.02 * 30000.0, "({fx}, {fy})");
    // No mud drag here: what the drive puts in at the top is what the wall
    // takes out, to the change of the string's angular momentum over 8 s
    // (72 kg m^2 times a few hundredths of a rad/s: well under 1 N m).
    assert!(
        torque < 0.0 && rel(surface, -torque) < 0.01,
        "{surface} vs {torque}"
    );
}

/// The collar hung from the drawworks and lowered at 0.1 m/s, pressed onto
/// the wall at mid-span by 30 kN, turned at `speed` rad/s by the top drive
/// (0: not turning).
fn tripped_collar(speed: f64) -> Params {
    let sets = [
        "bit.lateral=pinned".to_string(),
        "bit.axial=free".to_string(),
        "top.axial=hook_load".to_string(),
        "drawworks.enabled=true".to_string(),
        "drawworks.block_velocity=-0.1".to_string(),
        "top_drive.enabled=true".to_string(),
        format!("top_drive.speed_setpoint={speed:?}"),
        format!("initial.angular_velocity={speed:?}"),
        "loads.names=[press]".to_string(),
        "loads.press.profile=step".to_string(),
        "loads.press.magnitude=30000.0".to_string(),
        "loads.press.depth=30.0".to_string(),
        "well.wall_contact=true".to_string(),
        "well.wall_damping=1.0e5".to_string(),
        "well.friction=0.3".to_string(),
    ];
    let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
    scenario("thesis_spin_up", &refs)
}

/// Means over the samples: the wall's normal force, its axial friction
/// (up positive) and the hook load (N).
fn trip_means(samples: &[Sample]) -> (f64, f64, f64) {
    let n = samples.len() as f64;
    let (mut normal, mut axial, mut hook) = (0.0, 0.0, 0.0);
    for s in samples {
        normal += s.wall.iter().map(|c| c.normal).sum::<f64>();
        axial += s.wall_totals().1;
        hook += s.hook_load;
    }
    (normal / n, axial / n, hook / n)
}

#[test]
fn tripping_in_the_wall_drags_the_string_and_rotating_it_cuts_the_drag() {
    // The collar's weight: 60 m of 207.2 kg/m steel.
    let area = std::f64::consts::PI / 4.0 * (0.2_f64.powi(2) - 0.08_f64.powi(2));
    let weight = 7850.0 * area * 60.0 * 9.81;
    for speed in [0.0_f64, 5.0] {
        // Sliding at v = 0.1 m/s down and Omega r round, the regularised
        // law puts v / sqrt(v^2 + (Omega r)^2 + v_r^2) of mu N along the
        // axis: 0.981 not turning, 0.196 at 5 rad/s (r = 0.1 m).
        let expected = 0.1 / (0.01_f64 + (speed * 0.1).powi(2) + 0.02_f64.powi(2)).sqrt();
        let samples = run(&tripped_collar(speed), 8.0, 2);
        let late = window(&samples, 2.0, 8.0);
        let (normal, axial, hook) = trip_means(&late);
        let share = axial / (0.3 * normal);
        eprintln!(
            "{speed} rad/s: normal {normal:.0} N, axial friction {axial:.0} N ({share:.3} of mu N; sliding direction gives {expected:.3}), hook load {hook:.0} N, weight {weight:.0} N"
        );
        // Lowered at a steady 0.1 m/s, no mud: the hook and the wall's drag
        // carry the weight, to the line's axial ringing (a few hundred N
        // in the mean over 6 s).
        assert!(
            rel(hook + axial, weight) < 0.01,
            "{hook} + {axial} vs {weight}"
        );
        // The friction acts along the contact point's sliding velocity, so
        // turning the string tilts it round and cuts the drag (the body's
        // own motion on the wall moves the share by under a hundredth).
        assert!((share - expected).abs() < 0.02, "{share} vs {expected}");
    }
}
