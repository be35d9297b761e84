//! The top drive and its speed controllers: gains from their design rules,
//! the torque loop's lag and limit, the speed loop holding its setpoint, and
//! on the stick-slip scenario the stiff loop in full stick-slip at the
//! string's clamped-free torsional period while impedance matching,
//! switched on at run time, stops it; gains set by hand, refused with the
//! stable range named when they make the drive's sampled loop unstable (a
//! bound the full simulation confirms), and a setpoint's own ramp rate.

use crate::common;

use common::{bit_speeds_to as run_to, rel, scenario, upward_crossings};
use drillstring_sim::dynamics::solver::StepError;
use drillstring_sim::inputs::{InputLimits, Inputs};
use drillstring_sim::model::Model;
use drillstring_sim::params::{DriveController, Params};
use drillstring_sim::rig::drive_loop::DriveLoop;
use drillstring_sim::rig::kpi::{BitSample, KpiWindow};
use drillstring_sim::rig::DriveCommand;
use drillstring_sim::Simulator;
use std::f64::consts::PI;

const SETPOINT: f64 = 2.0 * PI; // 60 rpm

fn top_speed(sim: &Simulator) -> f64 {
    sim.state().bodies.omega.z[0]
}

fn switch(sim: &mut Simulator, controller: DriveController, setpoint: f64) {
    let inputs = Inputs {
        drive: DriveCommand {
            controller,
            setpoint,
            acceleration: 0.0,
        },
        ..*sim.inputs()
    };
    sim.set_inputs(inputs);
}

/// Mean bit speed of the samples from `t0` on.
fn mean_after(samples: &[(f64, f64)], t0: f64) -> f64 {
    let late: Vec<f64> = samples
        .iter()
        .filter(|(t, _)| *t >= t0)
        .map(|s| s.1)
        .collect();
    late.iter().sum::<f64>() / late.len() as f64
}

fn stick_slip_index(samples: &[(f64, f64)], t0: f64, t1: f64) -> f64 {
    let mut w = KpiWindow::new(t1 - t0, 0.108);
    for &(time, omega) in samples.iter().filter(|(t, _)| *t >= t0 && *t <= t1) {
        w.push(BitSample {
            time,
            omega,
            wob: 0.0,
            tob: 0.0,
            rop: 0.0,
            on_bottom: true,
            lateral_x: 0.0,
            lateral_y: 0.0,
        });
    }
    w.kpis().stick_slip_index
}

#[test]
fn gains_follow_the_design_rules() {
    let p = scenario("stick_slip", &[]);
    let sim = Simulator::new(&p).expect("simulator");
    let td = sim.model().top_drive.clone().expect("a top drive");
    // Inertia at the quill: the motor's through the gear, plus the quill's.
    let j = 30.0 * 9.0 * 9.0 + 70.0;
    assert!(rel(td.inertia, j) < 1e-12);
    // The pipe's torsional impedance J_p sqrt(G rho), rho from the adjusted
    // 29 kg/m over the tube's area (tool joints included), G = E / 2(1 + nu).
    let (od, id): (f64, f64) = (0.127, 0.1086);
    let area = PI / 4.0 * (od * od - id * id);
    let jp = PI / 32.0 * (od.powi(4) - id.powi(4));
    let g = 210.0e9 / (2.0 * 1.3);
    let zeta = jp * (g * 29.0 / area).sqrt();
    assert!(rel(td.impedance, zeta) < 1e-9, "{} vs {zeta}", td.impedance);
    // stiff_pi: P = J w_b, I = J w_b^2 / 4 at w_b = 10 rad/s.
    assert!(rel(td.stiff.p, j * 10.0) < 1e-12 && rel(td.stiff.i, j * 25.0) < 1e-12);
    // soft_speed: P = zeta, I = J w_s^2: the drive absorbs the wave at w_s
    // (reflection 0) where the stiff one reflects nearly all of it.
    let ws = td.stick_slip_frequency;
    assert!(rel(td.soft.p, zeta) < 1e-9);
    assert!(rel(td.soft.i, j * ws * ws) < 1e-12);
    assert!(td.reflection(td.soft, ws) < 1e-12);
    assert!(td.reflection(td.stiff, ws) > 0.99);
    // z_torque's mean torque follows over one stick-slip period.
    assert!(rel(td.z_torque_time_constant, 2.0 * PI / ws) < 1e-12);
}

#[test]
fn the_torque_loop_is_a_first_order_lag_and_the_rated_torque_is_never_exceeded() {
    let tau = 0.05;
    let p = scenario(
        "default",
        &[
            "top_drive.enabled=true",
            "top_drive.controller=torque",
            &format!("top_drive.torque_time_constant={tau}"),
            "top.surface_torque=10000.0",
        ],
    );
    let mut sim = Simulator::new(&p).expect("simulator");
    let h = sim.time_step();
    for k in 1..=200u32 {
        sim.step().expect("step");
        // The lag discretised exactly for a command held over each step.
        let want = 10000.0 * (1.0 - (-(k as f64) * h / tau).exp());
        let got = sim.last_forces().surface_torque;
        assert!(rel(got, want) < 1e-9, "step {k}: {got} vs {want}");
    }
    // A speed loop asked for far more than the rated torque gives (no drag:
    // 5000 N m on about 2580 kg m^2 reach 20 rad/s in about 10 s): held at
    // the limit, and the integral does not wind up, so the speed settles
    // without overshooting far once the limit lets go.
    let p = scenario(
        "default",
        &[
            "top_drive.enabled=true",
            "top_drive.controller=stiff_pi",
            "top_drive.speed_setpoint=20.0",
            "top_drive.max_acceleration=100.0",
            "top.max_surface_torque=5000.0",
            "mud.torsional_drag=0.0",
        ],
    );
    let mut sim = Simulator::new(&p).expect("simulator");
    let mut saturated_steps = 0;
    let mut peak: f64 = 0.0;
    for _ in 0..20_000 {
        sim.step().expect("step");
        let t = sim.last_forces().surface_torque;
        assert!(t.abs() <= 5000.0 * (1.0 + 1e-12), "{t}");
        saturated_steps += u32::from(sim.state().drive.saturated);
        peak = peak.max(top_speed(&sim));
    }
    assert!(saturated_steps > 1000, "{saturated_steps}");
    assert!(peak < 20.0 * 1.02, "overshoot to {peak}");
    assert!(rel(top_speed(&sim), 20.0) < 1e-3, "{}", top_speed(&sim));
}

#[test]
fn the_speed_loop_holds_its_setpoint_in_steady_rotation() {
    // The thesis collar with 50 N m s/rad per metre of torsional drag: the
    // drive must give c L w at the setpoint.
    let p = scenario(
        "default",
        &[
            "top_drive.enabled=true",
            &format!("top_drive.speed_setpoint={SETPOINT}"),
            "mud.torsional_drag=50.0",
        ],
    );
    let mut sim = Simulator::new(&p).expect("simulator");
    run_to(&mut sim, 15.0);
    let mut worst: f64 = 0.0;
    while sim.state().time < 20.0 {
        sim.step().expect("step");
        worst = worst.max(rel(top_speed(&sim), SETPOINT));
    }
    assert!(worst < 0.01, "top speed off its setpoint by {worst}");
    let drag = 50.0 * 60.0 * SETPOINT;
    let torque = sim.last_forces().surface_torque;
    assert!(rel(torque, drag) < 0.01, "{torque} vs {drag}");
}

#[test]
fn the_stiff_loop_sticks_and_slips_and_impedance_matching_stops_it() {
    let p = scenario("stick_slip", &[]);
    let mut sim = Simulator::new(&p).expect("simulator");
    let ws = sim
        .model()
        .top_drive
        .as_ref()
        .map_or(0.0, |t| t.stick_slip_frequency);
    let mut start = run_to(&mut sim, 20.0);
    let branch = |controller: Option<DriveController>, until: f64| {
        let mut s = sim.clone();
        if let Some(c) = controller {
            let before = s.state().drive.command;
            switch(&mut s, c, SETPOINT);
            s.step().expect("step");
            // Bumpless: the new controller takes over the command.
            let jump = (s.state().drive.command - before).abs();
            assert!(
                jump < 0.02 * before.abs(),
                "{c:?}: jump {jump} from {before}"
            );
        }
        run_to(&mut s, until)
    };
    let (stiff, z, soft) = std::thread::scope(|scope| {
        let stiff = scope.spawn(|| branch(None, 40.0));
        let z = scope.spawn(|| branch(Some(DriveController::ZTorque), 60.0));
        let soft = branch(Some(DriveController::SoftSpeed), 60.0);
        (stiff.join().expect("stiff"), z.join().expect("z"), soft)
    });
    start.extend(stiff);
    // Full stick-slip under the stiff drive: the bit nearly stops and
    // spins to twice the setpoint, index above 1 over three periods.
    let stiff_index = stick_slip_index(&start, 20.0, 40.0);
    assert!(stiff_index > 1.0, "stiff: {stiff_index}");
    // At the clamped-free mode's period (the bit's sticks are short, its
    // creep at the regularisation speed keeps it turning): within 3 %.
    let (t, w): (Vec<f64>, Vec<f64>) = start
        .iter()
        .filter(|(t, _)| *t >= 20.0)
        .map(|&(t, w)| (t, w - SETPOINT))
        .unzip();
    let c = upward_crossings(&t, &w);
    let period = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
    assert!(
        rel(period, 2.0 * PI / ws) < 0.03,
        "period {period} vs {}",
        2.0 * PI / ws
    );
    // Switched to z_torque at 20 s: steady within 20 s, at the setpoint.
    let z_index = stick_slip_index(&z, 40.0, 60.0);
    assert!(z_index < 0.3, "z_torque: {z_index}");
    let z_mean = mean_after(&z, 40.0);
    assert!(
        rel(z_mean, SETPOINT) < 0.02,
        "z_torque mean bit speed {z_mean}"
    );
    // soft_speed at its published tuning (P = zeta) does not stop this
    // stick-slip once it is established (docs/rig.md); reported, and it
    // must at least stay a working speed loop: the mean bit speed at the
    // setpoint.
    let soft_index = stick_slip_index(&soft, 40.0, 60.0);
    let soft_mean = mean_after(&soft, 40.0);
    eprintln!("stick-slip index 20-40 s stiff {stiff_index:.3}; 40-60 s after the switch at 20 s: z_torque {z_index:.3}, soft_speed {soft_index:.3}; period {period:.3} s vs mode {:.3} s", 2.0 * PI / ws);
    assert!(
        rel(soft_mean, SETPOINT) < 0.1,
        "soft_speed mean bit speed {soft_mean}"
    );
}

#[test]
fn a_stalled_drive_trips_after_its_stall_time_and_a_new_setpoint_rearms_it() {
    // The drilling collar under a stiff drive rated 8 kN m; the bit gets
    // stuck: the drive winds the string up to its rated torque and the
    // quill swings about a standstill on it. Held at the limit for
    // top_drive.stall_time with a mean quill speed below stall_speed over
    // that time (measured here from the quill's own angle), it trips.
    let p = scenario(
        "drilling",
        &[
            "top_drive.enabled=true",
            "top.max_surface_torque=8000.0",
            "top_drive.speed_setpoint=10.0",
            "initial.angular_velocity=10.0",
        ],
    );
    let mut sim = Simulator::new(&p).unwrap();
    run_to(&mut sim, 2.0);
    sim.inject(&drillstring_sim::rig::Incident::StuckBit {
        holding_torque: 0.0,
    });
    let h = sim.time_step();
    let (mut limit_from, mut due, mut tripped_at) = (None, None, None);
    while sim.state().time < 30.0 && tripped_at.is_none() {
        let (t, angle) = (sim.state().time, sim.state().spin_angle(sim.chain(), 0));
        sim.step().unwrap();
        let d = sim.state().drive;
        if d.tripped.is_some() {
            tripped_at = Some(sim.state().time);
            break;
        }
        if d.command.abs() >= 8000.0 {
            let (t0, a0) = *limit_from.get_or_insert((t, angle));
            let (dt, da) = (
                sim.state().time - t0,
                sim.state().spin_angle(sim.chain(), 0) - a0,
            );
            if due.is_none()
                && dt >= p.top_drive.stall_time
                && da.abs() < p.top_drive.stall_speed * dt
            {
                due = Some(sim.state().time);
            }
        } else {
            (limit_from, due) = (None, None);
        }
    }
    let at = tripped_at.expect("it trips");
    println!("at the limit from {limit_from:?}, stall due {due:?}, tripped at {at:.3} s");
    // Within a few steps of when the definition says (the drive sums its
    // speed over the steps, the angle here is the exact one).
    let due = due.unwrap_or(at);
    assert!((at - due).abs() <= 5.0 * h, "{due} {at}");
    assert!(at - limit_from.unwrap().0 >= p.top_drive.stall_time - h);
    // Off: the motor's torque decays through its lag to nothing.
    run_to(&mut sim, at + 0.2);
    assert!(sim.state().drive.torque.abs() < 1e-3 * 8000.0);
    // Freed, the string unwinds and coasts to rest; then a new setpoint
    // re-arms the drive, which accelerates the string (at its limit for a
    // while, turning on average well above the stall speed) to it.
    sim.inject(&drillstring_sim::rig::Incident::FreeBit);
    run_to(&mut sim, at + 5.0);
    switch(&mut sim, DriveController::StiffPi, 5.0);
    run_to(&mut sim, at + 15.0);
    assert!(sim.state().drive.tripped.is_none());
    assert!(rel(top_speed(&sim), 5.0) < 0.02, "{}", top_speed(&sim));
}

/// The drive's own loop of a scenario, as `Model::new` checks it.
fn drive_loop(p: &Params) -> DriveLoop {
    let model = Model::new(p).expect("model");
    let td = model.top_drive.expect("a top drive");
    DriveLoop {
        // Model::new has added the drive's inertia to the top body's.
        inertia: model.chain.bodies[0].segment.polar_inertia,
        torque_time_constant: td.torque_time_constant,
        time_step: p.simulation.time_step,
    }
}

/// The key a refused model names, and its message.
fn refusal(p: &Params) -> (String, String) {
    match Simulator::new(p) {
        Err(StepError::Params(e)) => (e.key().unwrap_or("").to_string(), e.to_string()),
        Err(e) => panic!("refused for another reason: {e}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn gains_set_by_hand_replace_the_rules_and_unstable_ones_are_refused_with_the_stable_range() {
    let set = scenario(
        "stick_slip",
        &["top_drive.stiff_p=40000", "top_drive.soft_i=900"],
    );
    let td = Model::new(&set).expect("model").top_drive.expect("drive");
    assert_eq!((td.stiff.p, td.soft.i), (40000.0, 900.0));
    // The others still follow their rules.
    let rule = Model::new(&scenario("stick_slip", &[]))
        .expect("model")
        .top_drive
        .expect("drive");
    assert_eq!((td.stiff.i, td.soft.p), (rule.stiff.i, rule.soft.p));

    let l = drive_loop(&scenario("stick_slip", &[]));
    let (lo, hi) = l.p_range(rule.stiff.i).expect("a stable band");
    assert!(lo < rule.stiff.p && rule.stiff.p < hi);
    // Too high a P: refused on its key, with the band's upper end named.
    let (key, msg) = refusal(&scenario(
        "stick_slip",
        &[&format!("top_drive.stiff_p={}", 1.1 * hi)],
    ));
    assert_eq!(key, "top_drive.stiff_p", "{msg}");
    assert!(msg.contains(&format!("{hi:.6e}")), "{msg}");
    // Too high an I for the rule's P: refused on its key with the largest.
    let imax = l.max_i(rule.stiff.p).expect("P alone is stable");
    let (key, msg) = refusal(&scenario(
        "stick_slip",
        &[&format!("top_drive.stiff_i={}", 1.1 * imax)],
    ));
    assert_eq!(key, "top_drive.stiff_i", "{msg}");
    assert!(msg.contains(&format!("{imax:.6e}")), "{msg}");
    // Just inside both: accepted.
    let inside = scenario(
        "stick_slip",
        &[
            &format!("top_drive.stiff_p={}", 0.99 * hi),
            &format!(
                "top_drive.soft_i={}",
                0.5 * l.max_i(rule.soft.p).expect("stable")
            ),
        ],
    );
    assert!(Simulator::new(&inside).is_ok());
    // A rule's gains out of the band name the rule's own parameter: here a
    // bandwidth far past what a 1 ms step samples.
    let (key, msg) = refusal(&scenario("stick_slip", &["top_drive.stiff_bandwidth=900"]));
    assert_eq!(key, "top_drive.stiff_bandwidth", "{msg}");
    assert!(
        msg.contains("largest stable top_drive.stiff_bandwidth"),
        "{msg}"
    );
    // On the thesis collar the soft rule's I = J w_s^2 at its 84 rad/s
    // mode is past what the drive's P and torque lag hold (P > tau I): the
    // run may start on stiff_pi, and a switch to soft_speed is refused...
    let collar = scenario(
        "default",
        &["top_drive.enabled=true", "top_drive.speed_setpoint=6.0"],
    );
    let model = Model::new(&collar).expect("stiff_pi is stable");
    let limits = InputLimits::new(&collar).with_drive(model.top_drive.as_ref());
    assert!(limits.speed_setpoint("s", 6.0, 0.0, "z_torque").is_ok());
    let e = limits
        .speed_setpoint("s", 6.0, 0.0, "soft_speed")
        .expect_err("refused");
    assert_eq!(e.field, "s.controller");
    assert!(e.allowed.contains("unstable"), "{}", e.allowed);
    // ...and starting on it is refused on the rule's parameter.
    let mut on_soft = collar.clone();
    on_soft.top_drive.controller = DriveController::SoftSpeed;
    assert_eq!(refusal(&on_soft).0, "top_drive.soft_speed_damping");
    // soft_speed: an I with no stable P names the I.
    let big_i = 10.0 * l.max_i(rule.soft.p).expect("stable");
    let (key, msg) = refusal(&scenario(
        "stick_slip",
        &[&format!("top_drive.soft_i={big_i}")],
    ));
    assert_eq!(key, "top_drive.soft_i", "{msg}");
}

#[test]
fn the_full_simulation_goes_unstable_where_the_drives_loop_says() {
    // The check leaves the string out; at the loop's fast edge the top pipe
    // segment (a few kg m^2 on a spring, next to 2500 kg m^2) changes the
    // loop by well under 3 %, so 3 % inside the edge the whole string's
    // run must settle and 3 % outside it must run away. The torque limit
    // is lifted so that the loop stays linear (saturation would bound it).
    let p = scenario("stick_slip", &[]);
    let l = drive_loop(&p);
    let base = Model::new(&p).expect("model");
    let i = base.top_drive.as_ref().expect("drive").stiff.i;
    let (_, hi) = l.p_range(i).expect("band");
    for (factor, stable) in [(0.97, true), (1.03, false)] {
        let mut model = base.clone();
        let td = model.top_drive.as_mut().expect("drive");
        td.stiff.p = factor * hi;
        td.max_torque = 1e12;
        let mut sim = Simulator::with_model(&p, model).expect("simulator");
        // The quill's speed second difference: the fast mode, with the
        // setpoint's ramp taken out.
        let (mut w, mut early, mut late) = ([0.0; 3], 0.0f64, 0.0f64);
        let mut runaway = false;
        while sim.state().time < 1.5 {
            if sim.step().is_err() {
                runaway = true;
                break;
            }
            w = [w[1], w[2], top_speed(&sim)];
            let d2 = (w[2] - 2.0 * w[1] + w[0]).abs();
            let t = sim.state().time;
            if (0.01..0.2).contains(&t) {
                early = early.max(d2);
            } else if t > 1.3 {
                late = late.max(d2);
            }
            runaway |= sim.state().drive.command.abs() >= 1e12;
        }
        if stable {
            assert!(
                !runaway && late < 1e-6 * early,
                "{factor}: {early} -> {late}"
            );
        } else {
            assert!(runaway, "{factor}: {early} -> {late}");
        }
    }
}

#[test]
fn the_full_simulation_goes_unstable_at_the_slow_edge_where_the_drives_loop_says() {
    // The collar's soft_speed gains: P = zeta and I from the rule, past the
    // slow edge P > tau I (about; the sampling moves it by h / tau); with
    // I at half the edge the same run settles. The string's own damping
    // shifts this edge a little, so the factors are 2 each way.
    let p = scenario(
        "default",
        &[
            "top_drive.enabled=true",
            "top_drive.speed_setpoint=6.0",
            "top_drive.controller=soft_speed",
            "top_drive.soft_i=1000",
        ],
    );
    let base = Model::new(&p).expect("model");
    let l = drive_loop(&p);
    let sp = base.top_drive.as_ref().expect("drive").soft.p;
    let edge = l.max_i(sp).expect("P alone is stable");
    for (factor, stable) in [(0.5, true), (2.0, false)] {
        let mut model = base.clone();
        let td = model.top_drive.as_mut().expect("drive");
        td.soft.i = factor * edge;
        td.max_torque = 1e12;
        let mut sim = Simulator::with_model(&p, model).expect("simulator");
        // The speed's largest error over 2-3 s and over 5-6 s.
        let (mut mid, mut late): (f64, f64) = (0.0, 0.0);
        let mut runaway = false;
        while sim.state().time < 6.0 && !runaway {
            runaway = sim.step().is_err() || sim.state().drive.command.abs() >= 1e12;
            let (t, off) = (sim.state().time, (top_speed(&sim) - 6.0).abs());
            if (2.0..3.0).contains(&t) {
                mid = mid.max(off);
            } else if t > 5.0 {
                late = late.max(off);
            }
        }
        // Decaying (seen: by 20 over 3 s) or growing (seen: by 3).
        if stable {
            assert!(!runaway && late < 0.25 * mid, "{factor}: {mid} -> {late}");
        } else {
            assert!(runaway || late > 2.0 * mid, "{factor}: {mid} -> {late}");
        }
    }
}

#[test]
fn a_setpoint_ramps_at_its_own_rate_and_one_past_the_rating_is_refused() {
    let p = scenario("stick_slip", &[]);
    let mut sim = Simulator::new(&p).expect("simulator");
    let start = sim.state().drive.setpoint;
    let mut inputs = *sim.inputs();
    inputs.drive.setpoint = start + 1.0;
    inputs.drive.acceleration = 0.5;
    sim.set_inputs(inputs);
    let h = sim.time_step();
    for k in 1..=100 {
        sim.step().expect("step");
        let ramped = sim.state().drive.setpoint - start;
        assert!((ramped - 0.5 * h * k as f64).abs() < 1e-12, "{k}: {ramped}");
    }
    // 0 ramps at the rating (2 rad/s^2).
    inputs.drive.acceleration = 0.0;
    sim.set_inputs(inputs);
    let before = sim.state().drive.setpoint;
    sim.step().expect("step");
    assert!(rel(sim.state().drive.setpoint - before, 2.0 * h) < 1e-9);
    let limits = InputLimits::new(&p);
    assert!(limits.speed_setpoint("s", 1.0, 2.0, "").is_ok());
    for bad in [2.5, -0.1, f64::NAN] {
        let e = limits
            .speed_setpoint("s", 1.0, bad, "")
            .expect_err("refused");
        assert_eq!(e.field, "s.acceleration");
        assert!(e.allowed.contains("[0.0, 2.0]"), "{}", e.allowed);
    }
}
