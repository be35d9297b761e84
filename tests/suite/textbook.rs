//! Textbook checks the thesis does not print: fixed-free natural
//! frequencies, static axial force profiles, energy conservation, the two
//! kinds of damping and whirl, exact rotation over many turns, determinism.

use crate::common;

use common::*;
use drillstring_sim::analysis::fit::rms;
use drillstring_sim::analysis::spectrum::amplitude_spectrum;
use drillstring_sim::inputs::Inputs;
use drillstring_sim::output::Sample;
use drillstring_sim::Simulator;
use std::f64::consts::PI;

#[test]
fn fixed_free_first_axial_and_torsional_frequencies_read_1_7_percent_low_at_30_bodies() {
    let p = fixed_free_kicked(30, 0.0);
    let samples = run(&p, 8.0, 4);
    let dt = samples[1].time - samples[0].time;
    let axial = amplitude_spectrum(&series(&samples, |s| s.bodies[29].z), dt);
    let torsion = amplitude_spectrum(&series(&samples, |s| s.bodies[29].phi), dt);
    let (c_a, c_t) = (
        (210.0e9f64 / 7860.0).sqrt(),
        (210.0e9 / 2.6 / 7860.0f64).sqrt(),
    );
    let (fa, ft) = (c_a / 240.0, c_t / 240.0);
    let (ma, mt) = (axial.peak_frequency(5.0), torsion.peak_frequency(5.0));
    eprintln!("fixed-free: axial {ma:.4} Hz vs c/4L {fa:.4}; torsional {mt:.4} Hz vs {ft:.4}");
    // A chain of N masses hung from an anchor spring has
    // w_1 = 2 sqrt(k/m) sin(pi / (2 (2N + 1))), i.e. 1/(2N+1) = 1.64 % below
    // the continuum: within 2 %, and low. (Spectral peak: 0.125 Hz bins,
    // interpolated to a few mHz.)
    // Lumped chain: f_1 = f_continuum (4N/pi) sin(pi/(4N+2)); the implicit
    // midpoint rule then reads a mode at w as (2/h) atan(w h / 2).
    let h = p.simulation.time_step;
    let expect = |f: f64| {
        let chain = f * (120.0 / PI) * (PI / 122.0).sin();
        (2.0 / h) * (PI * chain * h).atan() / (2.0 * PI)
    };
    for (m, f) in [(ma, fa), (mt, ft)] {
        assert!((m / f - 1.0) < 0.0 && (m / f - 1.0) > -0.02, "{m} vs {f}");
        // Spectral peak interpolation on 0.125 Hz bins: a few 1e-4.
        assert!(
            rel(m, expect(f)) < 3e-4,
            "{m} vs lumped-chain theory {}",
            expect(f)
        );
    }
}

#[test]
fn hung_string_tension_is_the_weight_below_each_hinge() {
    let p = scenario(
        "thesis_spin_up",
        &["initial.static_equilibrium=true", "top.surface_torque=0.0"],
    );
    let sim = Simulator::new(&p).unwrap();
    let seg = sim.chain().bodies[0].segment;
    let f = &sim.last_forces().hinge_compression;
    for (j, c) in f.iter().enumerate() {
        let exact = -((29 - j) as f64) * seg.mass * p.gravity;
        // Static solve converged to 1e-13 of the length: 1e-9 relative is
        // round-off level for the forces.
        assert!(rel(*c, exact) < 1e-9, "hinge {j}: {c} vs {exact}");
    }
    let s = Sample::capture(&sim);
    assert!(
        rel(s.hook_load, 30.0 * seg.mass * p.gravity) < 1e-9,
        "hook load {}",
        s.hook_load
    );
}

#[test]
fn string_on_hook_and_bit_shares_its_weight_between_hook_load_and_wob() {
    let p = scenario("drilling", &["top.surface_torque=0.0"]);
    let sim = Simulator::new(&p).unwrap();
    let seg = sim.chain().bodies[0].segment;
    let weight = 30.0 * seg.mass * p.gravity;
    let s = Sample::capture(&sim);
    // Static balance: WOB = weight - hook load, exactly.
    assert!(rel(s.wob, weight - 72_000.0) < 1e-9, "wob {}", s.wob);
    for (j, c) in s.hinge_axial_force.iter().enumerate() {
        // Compression below the hook: (j + 1) m g - H.
        let exact = (j + 1) as f64 * seg.mass * p.gravity - 72_000.0;
        assert!(
            (c - exact).abs() < 1e-6 * weight,
            "hinge {j}: {c} vs {exact}"
        );
    }
}

/// Energy trace of a conservative run: worst deviation from the start and
/// drift between the first and last 2 s (J), and the spin's kinetic energy.
fn conservative_energy(tolerance: &str) -> (f64, f64, f64) {
    // Gravity, stabilizer springs, anchors, an unbalanced spinning bit:
    // everything conservative, nothing damped.
    let p = scenario(
        "default",
        &[
            "hinge_damping.axial_ratio=0.0",
            "hinge_damping.torsional_ratio=0.0",
            "hinge_damping.lateral_ratio=0.0",
            "mud.hydraulic_forces=false",
            "mud.lateral_drag=0.0",
            "mud.torsional_drag=0.0",
            "stabilizers.damping=0.0",
            "top.surface_torque=0.0",
            "initial.static_equilibrium=false",
            "initial.angular_velocity=5.0",
            tolerance,
        ],
    );
    let mut sim = Simulator::new(&p).unwrap();
    let e0 = sim.energy();
    let mut worst = 0.0_f64;
    let mut energies = Vec::new();
    for k in 0..20_000 {
        sim.step().unwrap();
        let e = sim.energy();
        worst = worst.max((e - e0).abs());
        if k % 100 == 0 {
            energies.push(e);
        }
    }
    let first = energies[..20].iter().sum::<f64>() / 20.0;
    let last = energies[energies.len() - 20..].iter().sum::<f64>() / 20.0;
    (worst, last - first, 0.5 * 72.18 * 25.0)
}

#[test]
fn energy_is_conserved_with_damping_off() {
    // The string falls under gravity from its unloaded length and rings for
    // 20 s; the spin carries 900 J. Solved exactly, the midpoint rule keeps
    // quadratic invariants and, being symmetric, bounds the error of this
    // nonlinear energy with no drift (tolerance 1e-11: the round-off floor
    // of the residual; seen: 4e-9 and 2e-11 of the kinetic energy).
    let (worst, drift, kinetic) = conservative_energy("simulation.tolerance=1e-11");
    eprintln!("energy, exact solves: worst {worst:.3e} J, drift {drift:.3e} J of {kinetic:.0} J");
    assert!(worst < 2e-8 * kinetic, "energy error {worst} J");
    assert!(drift.abs() < 1e-9 * kinetic, "energy drift {drift} J");
    // With the default Newton tolerance (1e-9 m/s estimated error per step)
    // the inexact solves leave a small drift: bounded at 1e-7 of the
    // kinetic energy over 20 s (seen: 1.1e-8).
    let (worst, drift, _) = conservative_energy("simulation.tolerance=1e-9");
    eprintln!("energy, default tolerance: worst {worst:.3e} J, drift {drift:.3e} J");
    assert!(worst < 1e-7 * kinetic && drift.abs() < 1e-7 * kinetic);
}

/// The simply supported collar spinning freely at 300 rpm with 10 %
/// internal (hinge) lateral damping at 2 Hz, kicked sideways.
fn whirl_case(extra: &[&str]) -> drillstring_sim::Params {
    let mut all = vec![
        "gravity.enabled=false",
        "top.torsional=free",
        "bit.lateral=pinned",
        "stabilizers.depths=[]",
        "initial.angular_velocity=31.41592653589793",
        "hinge_damping.lateral_ratio=0.1",
        "hinge_damping.lateral_reference_frequency=2.0",
        "loads.names=[kick]",
        "loads.kick.depth=23.0",
        "loads.kick.magnitude=100.0",
        "loads.kick.duration=0.01",
    ];
    all.extend_from_slice(extra);
    scenario("thesis_spin_up", &all)
}

/// RMS lateral displacement of all bodies over [t0, t1].
fn lateral_rms(samples: &[Sample], t0: f64, t1: f64) -> f64 {
    let w = window(samples, t0, t1);
    let all: Vec<f64> = w
        .iter()
        .flat_map(|s| s.bodies.iter().map(|b| b.x.hypot(b.y)))
        .collect();
    rms(&all)
}

#[test]
fn internal_damping_alone_whirls_unstably_above_critical_speed_and_mud_damping_stabilises() {
    // 300 rpm is far above the collar's first lateral critical speeds
    // (7, 29, 66, 116 rpm). With internal damping only, forward whirl
    // grows; the linearised model (modal::lateral_growth_rate) predicts the
    // rate, and the simulation must show the same exponential growth.
    let p = whirl_case(&[]);
    let predicted = drillstring_sim::modal::lateral_growth_rate(&p, 300.0).unwrap();
    let samples = run(&p, 3.5, 20);
    let (a, b) = (
        lateral_rms(&samples, 2.0, 2.5),
        lateral_rms(&samples, 3.0, 3.5),
    );
    let measured = (b / a).ln() / 1.0;
    eprintln!(
        "internal damping only: growth {measured:.3}/s simulated, {predicted:.3}/s linear theory"
    );
    assert!(predicted > 1.0, "linear theory: unstable, {predicted}");
    // Once the fastest mode dominates (after 2 s), the growth is that of
    // the least stable eigenvalue; 10 % allows for the others' leftovers.
    assert!(rel(measured, predicted) < 0.1, "{measured} vs {predicted}");
    // External (mud) lateral drag of 3000 N s/m per m: zeta_e/zeta_i exceeds
    // Omega/w - 1 for every mode, so all decay, in theory and simulation.
    let p = whirl_case(&["mud.lateral_drag=3000.0"]);
    let predicted = drillstring_sim::modal::lateral_growth_rate(&p, 300.0).unwrap();
    let samples = run(&p, 3.5, 20);
    let (a, b) = (
        lateral_rms(&samples, 0.5, 1.0),
        lateral_rms(&samples, 3.0, 3.5),
    );
    eprintln!("with mud drag: RMS {a:.3e} -> {b:.3e} m, linear growth rate {predicted:.3}/s");
    assert!(predicted < 0.0);
    assert!(b < a, "must not grow: {a} -> {b}");
}

#[test]
fn rotation_stays_exact_over_thousands_of_turns() {
    // A free spin at 100 rad/s for 120 s: 12000 rad, about 1910 turns.
    let p = scenario(
        "thesis_spin_up",
        &[
            "top.surface_torque=0.0",
            "gravity.enabled=false",
            "initial.angular_velocity=100.0",
            "hinge_damping.torsional_ratio=0.0",
        ],
    );
    let mut sim = Simulator::new(&p).unwrap();
    sim.run_until(120.0).unwrap();
    let s = Sample::capture(&sim);
    for (i, b) in s.bodies.iter().enumerate() {
        // The exponential map advances exactly omega h per step; 240000
        // steps of rounding leave ~1e-12 relative.
        assert!(rel(b.phi, 12_000.0) < 1e-11, "body {i}: phi {}", b.phi);
        assert!(rel(b.omega, 100.0) < 1e-12, "body {i}: omega {}", b.omega);
        assert_eq!((b.x, b.y), (0.0, 0.0), "a true spin stays on axis");
        let q = sim.state().bodies.orientation.get(i);
        assert!((q.norm() - 1.0).abs() < 1e-14);
    }
    for t in &s.hinge_torque {
        assert!(t.abs() < 1e-6, "no spurious twist: {t} N m");
    }
}

fn bits(s: &Sample) -> Vec<u64> {
    let mut v = vec![
        s.time.to_bits(),
        s.wob.to_bits(),
        s.tob.to_bits(),
        s.hook_load.to_bits(),
    ];
    for b in &s.bodies {
        v.extend([b.x, b.y, b.z, b.phi, b.omega].iter().map(|x| x.to_bits()));
    }
    v.extend(s.hinge_axial_force.iter().map(|x| x.to_bits()));
    v.extend(s.hinge_torque.iter().map(|x| x.to_bits()));
    v.extend(
        s.stabilizers
            .iter()
            .flat_map(|x| [x.fx.to_bits(), x.fy.to_bits()]),
    );
    v
}

#[test]
fn same_parameters_and_timed_inputs_give_identical_outputs() {
    let p = scenario("default", &["vard.enabled=true"]);
    let trace = || {
        let mut sim = Simulator::new(&p).unwrap();
        let mut out = Vec::new();
        for k in 0..4000u64 {
            if k == 1000 {
                let mut i: Inputs = *sim.inputs();
                i.surface_torque = 4000.0;
                i.vard.frequency = 60.0;
                sim.set_inputs(i);
            }
            sim.step().unwrap();
            if k % 50 == 0 {
                out.push(bits(&Sample::capture(&sim)));
            }
        }
        out
    };
    let (a, b) = (trace(), trace());
    assert_eq!(a, b, "two runs differ");
    // And a reset replays the same trajectory.
    let mut sim = Simulator::new(&p).unwrap();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    let first = bits(&Sample::capture(&sim));
    sim.reset().unwrap();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    assert_eq!(
        first,
        bits(&Sample::capture(&sim)),
        "reset must replay exactly"
    );
}
