//! The thesis's chapter 4 results (and its Table 2), reproduced by the
//! simulator. Each test names the physical fact it checks; tolerances are
//! justified where they are set.

use crate::common;

use common::*;
use drillstring_sim::analysis::fit::{linear_fit, rms};
use drillstring_sim::analysis::spectrum::amplitude_spectrum;
use drillstring_sim::model::{Chain, Section, Segment};
use drillstring_sim::Simulator;
use std::f64::consts::PI;

#[test]
fn table2_values_follow_from_geometry_and_material() {
    let p = scenario("default", &[]);
    let seg = Segment::new(&Section::new(&p.string), 2.0);
    // Thesis Table 2 prints 8 significant digits; mass, axial and bending
    // follow from E, rho and the geometry to within that rounding (1e-5).
    assert!(rel(seg.mass, 414.84) < 1e-5, "mass {}", seg.mass);
    assert!(rel(seg.axial_stiffness, 2_770_891_200.0) < 1e-5);
    assert!(rel(seg.bending_stiffness, 8_035_584.3) < 1e-5);
    // Transverse and torsional depend on G: from E and nu, G = 80.77 GPa and
    // both read 0.285 % below the table, which used G = 81 GPa (rounded).
    assert!((seg.torsional_stiffness / 6_198_879.5 - 80.769_230_77 / 81.0).abs() < 1e-5);
    assert!((seg.transverse_stiffness / 758_925_743.5 - 80.769_230_77 / 81.0).abs() < 1e-5);
    // With G = 81 GPa given explicitly, the table is met to its rounding.
    let p81 = scenario("default", &["string.shear_modulus=81.0e9"]);
    let s81 = Segment::new(&Section::new(&p81.string), 2.0);
    assert!(rel(s81.torsional_stiffness, 6_198_879.5) < 1e-5);
    assert!(rel(s81.transverse_stiffness, 758_925_743.5) < 1e-5);
    // The collar's polar moment of inertia, 72.18 kg m^2 (thesis 4.2.1).
    assert!(rel(30.0 * seg.polar_inertia, 72.18) < 1e-4);
}

#[test]
fn spin_up_under_5000_nm_is_69_27_rad_per_s2_at_top_and_bottom() {
    let p = scenario("thesis_spin_up", &[]);
    let samples = run(&p, 2.0, 10);
    let w = window(&samples, 0.5, 2.0);
    let t = series(&w, |s| s.time);
    let top = series(&w, |s| s.bodies[0].omega);
    let bit = series(&w, |s| s.bodies[29].omega);
    let (a_top, _) = linear_fit(&t, &top);
    let (a_bit, _) = linear_fit(&t, &bit);
    eprintln!("spin-up: top {a_top:.5} rad/s^2, bit {a_bit:.5} rad/s^2");
    // The torsional start-up transient (first mode 13 Hz, 10 % damping)
    // has decayed by e^-4 at 0.5 s; what is left biases a 1.5 s fit by far
    // less than 0.05 %.
    assert!(rel(a_top, 69.27) < 5e-4, "top {a_top}");
    assert!(rel(a_bit, 69.27) < 5e-4, "bit {a_bit}");
    assert!(rel(a_top, a_bit) < 1e-4);
}

#[test]
fn hydraulic_forces_put_the_collar_in_compression_growing_with_depth() {
    let p = scenario("thesis_hydraulics", &["initial.static_equilibrium=true"]);
    let sim = Simulator::new(&p).unwrap();
    let chain = sim.chain();
    // The thesis's end forces, to its rounding (it rounds g and A).
    assert!(
        rel(chain.hydraulic_top, 223_284.0) < 5e-4,
        "{}",
        chain.hydraulic_top
    );
    assert!(
        rel(chain.hydraulic_bottom, 295_224.0) < 5e-4,
        "{}",
        chain.hydraulic_bottom
    );
    // The exact static profile: the compression at depth s is the bottom
    // force less the weight below s, N(s) = F_bottom - w (L - s).
    let f = &sim.last_forces().hinge_compression;
    let w = chain.bodies[0].section.mass_per_length() * p.gravity;
    for (j, nj) in f.iter().enumerate() {
        let s = chain.hinge_depth(j);
        let exact = chain.hydraulic_bottom - w * (chain.length() - s);
        // The static solver converges to 1e-13 of the length; forces then
        // agree to round-off of k_a * 1e-13 L, far inside 1e-6.
        assert!(rel(*nj, exact) < 1e-6, "hinge {j}: {nj} vs {exact}");
        if j > 0 {
            assert!(*nj > f[j - 1], "compression must grow with depth");
        }
    }
    assert!(
        f.iter().all(|x| *x > 0.0),
        "the whole collar is in compression"
    );
}

#[test]
fn hydraulic_compression_is_reached_dynamically_from_the_unloaded_string() {
    // The thesis starts from the unloaded string: the axial modes ring down
    // (10 % damping) to the static profile.
    let p = scenario("thesis_hydraulics", &[]);
    let samples = run(&p, 3.0, 20);
    let late = window(&samples, 2.0, 3.0);
    let chain = Chain::new(&p);
    let w = chain.bodies[0].section.mass_per_length() * p.gravity;
    for j in [0usize, 9, 19, 28] {
        let mean = series(&late, |s| s.hinge_axial_force[j])
            .iter()
            .sum::<f64>()
            / late.len() as f64;
        let s = chain.hinge_depth(j);
        let exact = chain.hydraulic_bottom - w * (chain.length() - s);
        // After 2 s the first axial mode (21 Hz, 10 %) has decayed by
        // e^-26: what remains is far below 0.1 %.
        assert!(rel(mean, exact) < 1e-3, "hinge {j}: {mean} vs {exact}");
    }
}

/// Amplitude and phase of the component of `x` at frequency `f` (Hz).
fn phasor(t: &[f64], x: &[f64], f: f64) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for (ti, xi) in t.iter().zip(x) {
        re += xi * (2.0 * PI * f * ti).cos();
        im -= xi * (2.0 * PI * f * ti).sin();
    }
    let n = x.len() as f64;
    ((re * re + im * im).sqrt() * 2.0 / n, im.atan2(re))
}

#[test]
fn unbalanced_bit_moves_in_x_and_y_at_the_rotation_frequency_a_quarter_period_apart() {
    let amplitude = |offset: &str| {
        let p = scenario("thesis_unbalance", &[offset]);
        let samples = run(&p, 20.0, 20);
        // From 10 s the start transient (lowest lateral modes damped by mud
        // at 15-30 %) is gone; 10 s holds 15.9 whole turns at 10 rad/s.
        let w = window(&samples, 10.0, 20.0);
        let t = series(&w, |s| s.time);
        let x = series(&w, |s| s.bodies[29].x);
        let y = series(&w, |s| s.bodies[29].y);
        (t, x, y)
    };
    let f_rot = 10.0 / (2.0 * PI);
    let (t, x, y) = amplitude("bit.cg_offset=0.005");
    let dt = t[1] - t[0];
    let sx = amplitude_spectrum(&x, dt);
    let sy = amplitude_spectrum(&y, dt);
    eprintln!(
        "unbalance: peaks x {} y {} Hz (rotation {f_rot})",
        sx.peak_frequency(0.2),
        sy.peak_frequency(0.2)
    );
    // The peak is the rotation frequency within a tenth of a bin (0.1 Hz).
    assert!((sx.peak_frequency(0.2) - f_rot).abs() < 0.1 * sx.resolution);
    assert!((sy.peak_frequency(0.2) - f_rot).abs() < 0.1 * sy.resolution);
    // Same shape, a quarter period apart: equal amplitudes, y lagging x by
    // 90 degrees for counter-clockwise rotation. The whirl orbit of an
    // axisymmetric string is a circle; 1 % and 1 degree allow for the
    // remaining transient.
    let (ax, px) = phasor(&t, &x, f_rot);
    let (ay, py) = phasor(&t, &y, f_rot);
    let lag = (px - py).rem_euclid(2.0 * PI);
    eprintln!(
        "unbalance: |x| {ax:.3e} m, |y| {ay:.3e} m, y lags x by {:.2} deg",
        lag.to_degrees()
    );
    assert!(rel(ay, ax) < 0.01);
    assert!((lag - PI / 2.0).abs() < 1f64.to_radians());
    // The response is linear in the unbalance: twice the offset, twice the
    // amplitude (1 %: the CG offset also shifts the bit's centre slightly).
    let (t2, x2, _) = amplitude("bit.cg_offset=0.01");
    let (ax2, _) = phasor(&t2, &x2, f_rot);
    assert!(rel(ax2 / ax, 2.0) < 0.01, "ratio {}", ax2 / ax);
}

#[test]
fn vard_line_dominates_the_bit_axial_motion_and_is_smaller_at_mid_collar() {
    let p = scenario("thesis_vard", &[]);
    let samples = run(&p, 2.5, 2);
    // The switch-on transient (axial modes, 10 % damping) has gone by 0.5 s.
    let w = window(&samples, 0.5, 2.5);
    let dt = w[1].time - w[0].time;
    let bit = amplitude_spectrum(&series(&w, |s| s.bodies[29].z), dt);
    let mid = amplitude_spectrum(&series(&w, |s| s.bodies[15].z), dt);
    let f = bit.peak_frequency(1.0);
    let k = bit.peak_index(1.0);
    let others = bit
        .freq
        .iter()
        .zip(&bit.amplitude)
        .filter(|(fr, _)| (**fr - 100.0).abs() > 3.0 && **fr > 1.0)
        .map(|(_, a)| *a)
        .fold(0.0, f64::max);
    let a_bit = bit.amplitude[k];
    let a_mid = mid.amplitude[mid.peak_index(1.0)];
    eprintln!("VARD: peak {f:.3} Hz, bit {a_bit:.3e} m, mid-collar {a_mid:.3e} m, next line {others:.3e} m");
    assert!((f - 100.0).abs() < 0.1 * bit.resolution, "peak at {f} Hz");
    assert!(a_bit > 10.0 * others, "100 Hz must dominate");
    assert!(a_mid < a_bit, "mid-collar {a_mid} vs bit {a_bit}");
}

/// Lateral natural frequencies (Hz) of the simply supported collar, n = 1..7
/// (thesis 4.2.5), under axial force P (tension positive).
pub fn simply_supported(n: u32, p: f64) -> f64 {
    let (l, ei, rho_a) = (
        60.0,
        210.0e9 * PI * (0.1f64.powi(4) - 0.04f64.powi(4)) / 4.0,
        7860.0 * PI * (0.01 - 0.0016),
    );
    let n = n as f64;
    let w = (PI * PI / (l * l))
        * (ei / rho_a).sqrt()
        * (n.powi(4) + n * n * p * l * l / (PI * PI * ei)).sqrt();
    w / (2.0 * PI)
}

#[test]
fn simply_supported_lateral_frequencies_from_the_impulse_response_match_the_closed_form() {
    for (name, p_axial) in [
        ("thesis_table3_compression", -10_000.0),
        ("thesis_table3_tension", 10_000.0),
    ] {
        // The impulse is moved off mid-span (23 m is a node of no mode
        // n <= 7) so that the even modes ring too.
        let p = scenario(name, &["loads.kick.depth=23.0"]);
        let samples = run(&p, 120.0, 4);
        let chain = Chain::new(&p);
        let t = series(&samples, |s| s.time);
        for n in 1..=7u32 {
            // Modal coordinate: projection on sin(n pi s / L).
            let q: Vec<f64> = samples
                .iter()
                .map(|s| {
                    (0..chain.body_count())
                        .map(|i| {
                            s.bodies[i].x
                                * (n as f64 * PI * chain.body_depth(i) / chain.length()).sin()
                        })
                        .sum()
                })
                .collect();
            let f = crossing_frequency(&t[1..], &q[1..]);
            let exact = simply_supported(n, p_axial);
            let err = f / exact - 1.0;
            eprintln!(
                "{name} n={n}: {f:.6} Hz vs {exact:.6} Hz ({:+.3} %)",
                100.0 * err
            );
            // 0.2 %: the chain's lumping error (below 0.1 % at N = 30) plus
            // the rotary inertia and shear the Euler-Bernoulli formula
            // leaves out (slightly low at high n); the thesis's own model
            // was 0.4-3 % off.
            assert!(err.abs() < 2e-3, "{name} n={n}: {err}");
        }
    }
}

#[test]
fn stabilizers_reduce_lateral_vibration_at_bit_and_mid_collar() {
    let lateral_rms = |name: &str, sets: &[&str], body: usize, t0: f64, t1: f64| {
        let p = scenario(name, sets);
        let samples = run(&p, t1, 20);
        let w = window(&samples, t0, t1);
        let x = series(&w, |s| s.bodies[body].x.hypot(s.bodies[body].y));
        rms(&x)
    };
    for (name, t0, t1) in [
        ("thesis_stabilized_impulse", 0.1, 5.0),
        ("thesis_unbalance", 5.0, 10.0),
    ] {
        for (label, body) in [("bit", 29usize), ("mid-collar", 15)] {
            let with = lateral_rms(name, &[], body, t0, t1);
            let without = lateral_rms(name, &["stabilizers.depths=[]"], body, t0, t1);
            eprintln!("{name} {label}: RMS {with:.3e} m with stabilizers, {without:.3e} m without");
            // Stiff stabilizers next to both points: a large reduction, at
            // least a factor of 5.
            assert!(with < 0.2 * without, "{name} {label}: {with} vs {without}");
        }
        // The middle of the third span (body 22, 45 m) moves more than the
        // bit and the mid-collar (the thesis's observation).
        let span = lateral_rms(name, &[], 22, t0, t1);
        let bit = lateral_rms(name, &[], 29, t0, t1);
        let mid = lateral_rms(name, &[], 15, t0, t1);
        assert!(
            span > bit && span > mid,
            "{name}: span {span}, bit {bit}, mid {mid}"
        );
    }
}

#[test]
fn resistant_torque_makes_collar_speeds_differ_then_settle_with_tob_at_3x_rotation() {
    let p = scenario("thesis_rock_bit", &[]);
    let samples = run(&p, 12.0, 10);
    let spread = |t0: f64, t1: f64| {
        window(&samples, t0, t1)
            .iter()
            .map(|s| (s.bodies[0].omega - s.bodies[29].omega).abs())
            .fold(0.0, f64::max)
    };
    let before = spread(1.5, 2.0);
    let after_onset = spread(2.0, 2.5);
    let late = spread(10.0, 12.0);
    eprintln!("rock-bit: top-bit speed difference {before:.4} before, {after_onset:.4} after onset, {late:.4} late (rad/s)");
    // Before the torque the collar turns as one body (difference from the
    // torsional wind-up only); the onset opens a difference many times as
    // large; it then settles to the steady forced level, well below it.
    assert!(after_onset > 10.0 * before);
    assert!(late < 0.5 * after_onset);
    // The mean speed settles where surface torque = drag + mean bit torque:
    // (5000 - 2500) / 400 = 6.25 rad/s (2 %: the 3x torque's rectified part).
    let w = window(&samples, 8.0, 12.0);
    let mean = series(&w, |s| s.bodies[29].omega).iter().sum::<f64>() / w.len() as f64;
    assert!(rel(mean, 6.25) < 0.02, "mean speed {mean}");
    // The torque on bit carries three times the rotation frequency.
    let dt = w[1].time - w[0].time;
    let tob = amplitude_spectrum(&series(&w, |s| s.tob), dt);
    let f3 = 3.0 * mean / (2.0 * PI);
    let fp = tob.peak_frequency(0.5);
    eprintln!("rock-bit: TOB peak {fp:.3} Hz, 3x rotation {f3:.3} Hz");
    assert!((fp - f3).abs() < tob.resolution, "TOB peak {fp} vs {f3}");
}
