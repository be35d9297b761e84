//! The drawworks, its drill line and the auto-driller on the drilling
//! scenario (the 60 m collar on bottom with the Detournay law): the line
//! carries the string where the constant hook load did, the block follows
//! its velocity setpoint at the rated acceleration, lifting off bottom
//! brings the hook load to the hung weight, the auto-driller holds its
//! WOB setpoint with the mass balance of drilling (block speed = ROP) and
//! respects its ROP limit, and its gains are the design rule's.

use crate::common;

use common::{rel, run_sim, scenario};
use drillstring_sim::inputs::{InputLimits, Inputs};
use drillstring_sim::output::Sample;
use drillstring_sim::params::HoistMode;
use drillstring_sim::rig::HoistCommand;
use drillstring_sim::{Params, Simulator};

/// The drilling scenario on the drawworks, with `sets` on top.
fn drilling(sets: &[&str]) -> Params {
    let mut all = vec!["drawworks.enabled=true"];
    all.extend_from_slice(sets);
    scenario("drilling", &all)
}

fn command(sim: &mut Simulator, cmd: HoistCommand) {
    let inputs = Inputs {
        hoist: cmd,
        ..*sim.inputs()
    };
    sim.set_inputs(inputs);
}

fn mean(samples: &[Sample], t0: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    let late: Vec<f64> = samples.iter().filter(|s| s.time >= t0).map(f).collect();
    late.iter().sum::<f64>() / late.len() as f64
}

#[test]
fn with_the_block_held_the_bit_drills_off_at_the_series_stiffness() {
    // The driller's drill-off test: the brake set, the bit drills on and
    // the WOB it had falls as the string and the line spring back, at
    // d WOB / dt = -k ROP, k the series stiffness of the line, the string
    // and the bit's contact with the rock (quasi-static: the string's
    // axial modes are far faster than the drill-off).
    let p = drilling(&["initial.angular_velocity=15.0"]);
    let mut sim = Simulator::new(&p).unwrap();
    let hook = p.top.hook_load;
    assert!(rel(Sample::capture(&sim).hook_load, hook) < 1e-9);
    let dw = sim.model().drawworks.clone().unwrap();
    let k = 1.0 / (1.0 / dw.series_stiffness + 1.0 / p.rock.contact_stiffness);
    let samples = run_sim(&mut sim, 1.0, 10);
    // From when the spin-up has settled to when the wear flats carry it
    // all (cutting, and so drilling, stops there).
    let w: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.time >= 0.2 && s.time <= 0.8)
        .collect();
    for pair in w.windows(2).step_by(5) {
        let (a, b) = (pair[0], pair[1]);
        let rate = (b.wob - a.wob) / (b.time - a.time);
        let rop = 0.5 * (a.rop + b.rop);
        println!(
            "t {:.2} wob {:.0} dW/dt {rate:.0} -k ROP {:.0}",
            a.time,
            a.wob,
            -k * rop
        );
        assert!(
            rel(rate, -k * rop) < 0.05,
            "t {}: {rate} vs {}",
            a.time,
            -k * rop
        );
    }
    assert!(w.last().unwrap().wob < 0.5 * w[0].wob, "it drilled off");
}

#[test]
fn the_block_follows_its_setpoint_and_off_bottom_the_hook_carries_the_hung_weight() {
    let p = drilling(&[]);
    let mut sim = Simulator::new(&p).unwrap();
    let tare = sim.model().drawworks.as_ref().unwrap().tare;
    // The hung weight: hook load plus WOB at the start.
    let s0 = Sample::capture(&sim);
    assert!(rel(tare, s0.hook_load + s0.wob) < 1e-12);
    let up = 0.1;
    command(
        &mut sim,
        HoistCommand {
            mode: HoistMode::Velocity,
            velocity: up,
            wob: 0.0,
            rop: 0.0,
        },
    );
    let a = p.drawworks.max_block_acceleration;
    let h = sim.time_step();
    let mut v = Vec::new();
    for _ in 0..(0.4 / h) as usize {
        sim.step().unwrap();
        v.push(sim.state().hoist.velocity);
    }
    // Ramped at the rated acceleration to the setpoint (0.2 s), then held.
    let ramp_steps = (up / (a * h)).round() as usize;
    assert!(rel(v[ramp_steps / 2 - 1], a * h * (ramp_steps / 2) as f64) < 1e-9);
    assert!(v[ramp_steps..].iter().all(|x| rel(*x, up) < 1e-12));
    let samples = run_sim(&mut sim, 3.0, 10);
    let last = samples.last().unwrap();
    println!(
        "off bottom: wob {} hook {} tare {tare} top velocity {}",
        last.wob, last.hook_load, last.top_velocity
    );
    assert_eq!(last.wob, 0.0, "lifted off bottom");
    // The string hangs from the line moving up at the block speed: the
    // hook load is the hung weight (the line's and the string's axial
    // vibration after lift-off are damped to well below 1 %).
    let hook = mean(&samples, 2.0, |s| s.hook_load);
    assert!(rel(hook, tare) < 0.01, "{hook} vs {tare}");
    let top = mean(&samples, 2.0, |s| s.top_velocity);
    assert!(rel(top, up) < 0.01, "{top}");
}

#[test]
fn the_auto_driller_holds_its_wob_and_lowers_the_block_at_the_rop() {
    let set = 30_000.0;
    let wob_set = format!("drawworks.wob_setpoint={set}");
    // Designed at the speed the surface torque turns the bit at (19 rad/s).
    let p = drilling(&[
        "drawworks.mode=auto_driller",
        &wob_set,
        "drawworks.rop_limit=0.1",
        "drawworks.auto_driller_design_speed=19.0",
    ]);
    let mut sim = Simulator::new(&p).unwrap();
    let tau = p.drawworks.auto_driller_time_constant;
    let samples = run_sim(&mut sim, 8.0 * tau, 100);
    let t0 = 6.0 * tau;
    let surface = mean(&samples, t0, |s| {
        sim.model().drawworks.as_ref().unwrap().tare - s.hook_load
    });
    let wob = mean(&samples, t0, |s| s.wob);
    let rop = mean(&samples, t0, |s| s.rop);
    let block = -sim.state().hoist.velocity;
    println!("surface wob {surface} bit wob {wob} rop {rop} block {block}");
    assert!(rel(surface, set) < 0.01, "surface WOB {surface}");
    assert!(rel(wob, set) < 0.02, "bit WOB {wob}");
    assert!(rel(block, rop) < 0.02, "block {block} vs ROP {rop}");
}

#[test]
fn the_auto_driller_never_lowers_faster_than_its_rop_limit() {
    let p = drilling(&[
        "drawworks.mode=auto_driller",
        "drawworks.wob_setpoint=400000.0",
        "drawworks.rop_limit=0.002",
    ]);
    let mut sim = Simulator::new(&p).unwrap();
    let h = sim.time_step();
    let mut fastest: f64 = 0.0;
    for _ in 0..(20.0 / h) as usize {
        sim.step().unwrap();
        fastest = fastest.max(-sim.state().hoist.velocity);
    }
    let s = Sample::capture(&sim);
    println!("fastest {fastest} wob {}", s.wob);
    assert!(fastest <= 0.002 + 1e-15, "{fastest}");
    assert!(rel(fastest, 0.002) < 1e-12, "at the limit: {fastest}");
    assert!(s.wob < 400_000.0);
}

#[test]
fn the_gains_are_the_design_rule_on_the_series_stiffness_of_line_and_string() {
    let p = drilling(&[]);
    let sim = Simulator::new(&p).unwrap();
    let dw = sim.model().drawworks.clone().unwrap();
    // The string's axial compliance L / (E A) over the hinged length (the
    // half bodies at the ends are rigid): the collar's section.
    let s = p.string.top();
    let area = std::f64::consts::PI / 4.0 * (s.outer_diameter.powi(2) - s.inner_diameter.powi(2));
    let dz = s.length / s.segments as f64;
    assert_eq!(p.string.sections.len(), 1);
    let string = (s.length - dz) / (s.youngs_modulus * area);
    let ks = 1.0 / (1.0 / p.drawworks.line_stiffness + string);
    assert!(
        rel(dw.series_stiffness, ks) < 1e-6,
        "{} vs {ks}",
        dw.series_stiffness
    );
    // No rotation to design at: the line and string alone, a double pole.
    let w = 1.0 / p.drawworks.auto_driller_time_constant;
    assert_eq!(dw.drillability, 0.0);
    assert!(rel(dw.p, 2.0 * w / ks) < 1e-6);
    assert!(rel(dw.i, w * w / ks) < 1e-6);
    // At 19 rad/s the rock answers fast (k_s alpha >> omega_a): P = 0 and
    // the slow pole of s^2 + k_s alpha s + k_s I is at omega_a.
    let p = drilling(&["drawworks.auto_driller_design_speed=19.0"]);
    let dw = Simulator::new(&p)
        .unwrap()
        .model()
        .drawworks
        .clone()
        .unwrap();
    let r = &p.rock;
    let alpha = 19.0
        / (2.0
            * std::f64::consts::PI
            * r.cutting_force_ratio
            * r.intrinsic_specific_energy
            * p.bit.radius);
    assert!(rel(dw.drillability, alpha) < 1e-12);
    let (b, c) = (ks * alpha, ks * dw.i);
    assert!(b > 2.0 * w && dw.p == 0.0);
    let slow = (b - (b * b - 4.0 * c).sqrt()) / 2.0;
    assert!(rel(slow, w) < 1e-6, "{slow} vs {w}");
}

#[test]
fn commands_beyond_the_rated_limits_are_refused_with_the_field_named() {
    let p = drilling(&[]);
    let l = InputLimits::new(&p);
    assert!(l.drawworks("d", "velocity", -1.0, 0.0, 0.0).is_ok());
    let e = l.drawworks("d", "velocity", 2.0, 0.0, 0.0).unwrap_err();
    assert_eq!(e.field, "d.block_velocity");
    assert!(e.allowed.contains("1.5"), "{e}");
    assert_eq!(
        l.drawworks("d", "fast", 0.0, 0.0, 0.0).unwrap_err().field,
        "d.mode"
    );
    assert_eq!(
        l.drawworks("d", "", 0.0, 6e5, 0.0).unwrap_err().field,
        "d.wob"
    );
    assert_eq!(
        l.drawworks("d", "", 0.0, 0.0, f64::NAN).unwrap_err().field,
        "d.rop"
    );
    // With the line carrying the string, a hook load command is refused.
    assert!(l
        .hook_load("hook_load.load", 1e5)
        .unwrap_err()
        .allowed
        .contains("drawworks"));
    // Without a drawworks, a command is refused and names why.
    let none = InputLimits::new(&scenario("drilling", &[]));
    assert!(none
        .drawworks("d", "", 0.0, 0.0, 0.0)
        .unwrap_err()
        .allowed
        .contains("no drawworks"));
    // And the parameters refuse a drawworks on a held top, and an initial
    // setpoint beyond its rating.
    for (sets, key) in [
        (vec!["drawworks.enabled=true"], "drawworks.enabled"),
        (
            vec![
                "drawworks.enabled=true",
                "top.axial=hook_load",
                "drawworks.block_velocity=2.0",
            ],
            "drawworks.block_velocity",
        ),
    ] {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let e = Params::load("params/default.yaml", &sets)
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{e}");
    }
}
