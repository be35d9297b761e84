//! Modal analysis: natural frequencies of the linearised model against
//! closed forms (thesis Table 3, fixed-free rods, Euler buckling), against
//! the time-domain simulator, and the Campbell diagram.

use crate::common;

use common::*;
use drillstring_sim::analysis::spectrum::amplitude_spectrum;
use drillstring_sim::modal::{
    campbell, critical_speeds, natural_modes, Direction, ModalError, Mode,
};
use drillstring_sim::Params;
use std::f64::consts::PI;

fn lateral(modes: &[Mode]) -> Vec<f64> {
    modes
        .iter()
        .filter(|m| m.direction == Direction::Lateral && !m.rigid)
        .map(|m| m.frequency_hz)
        .collect()
}

fn of(modes: &[Mode], dir: Direction) -> Vec<f64> {
    modes
        .iter()
        .filter(|m| m.direction == dir && !m.rigid)
        .map(|m| m.frequency_hz)
        .collect()
}

/// Closed form of thesis 4.2.5 (Hz), P tension positive.
fn simply_supported(n: u32, p: f64, segments_l: f64) -> f64 {
    let ei = 210.0e9 * PI * (0.1f64.powi(4) - 0.04f64.powi(4)) / 4.0;
    let rho_a = 7860.0 * PI * (0.01 - 0.0016);
    let l = segments_l;
    let n = n as f64;
    (PI * PI / (l * l))
        * (ei / rho_a).sqrt()
        * (n.powi(4) + n * n * p * l * l / (PI * PI * ei)).sqrt()
        / (2.0 * PI)
}

#[test]
fn table3_lateral_frequencies_are_within_0_2_percent_of_the_closed_form() {
    // Thesis Table 3 (rad/s): theory and the thesis's 20-Sim model.
    let thesis_sim_c = [0.6911, 2.9823, 6.8019, 12.1612, 19.1325, 27.4139, 37.3581];
    let thesis_sim_t = [0.8624, 3.1544, 6.9874, 12.3419, 19.2043, 27.6026, 37.5106];
    for (name, p, thesis) in [
        ("thesis_table3_compression", -10_000.0, thesis_sim_c),
        ("thesis_table3_tension", 10_000.0, thesis_sim_t),
    ] {
        let modes = natural_modes(&scenario(name, &[])).unwrap();
        let f = lateral(&modes);
        for n in 1..=7u32 {
            let exact = simply_supported(n, p, 60.0);
            let err = f[n as usize - 1] / exact - 1.0;
            let thesis_err = thesis[n as usize - 1] / (2.0 * PI * exact) - 1.0;
            eprintln!(
                "{name} n={n}: {:.5} rad/s vs {:.5} ({:+.3} %; thesis {:+.3} %)",
                2.0 * PI * f[n as usize - 1],
                2.0 * PI * exact,
                100.0 * err,
                100.0 * thesis_err
            );
            // 0.2 %: rigid-segment lumping plus the rotary inertia and shear
            // that Euler-Bernoulli leaves out (both make the chain read low).
            assert!(err.abs() < 2e-3, "{name} n={n}: {err}");
        }
    }
}

#[test]
fn table3_error_falls_with_segment_count_to_the_rotary_inertia_floor() {
    // n = 7 under compression: the lumping error falls as 1/N^2; what is left
    // is the Timoshenko (shear + rotary inertia) correction, -(n pi r/L)^2
    // (1 + E/(kappa G)) / 2 with r^2 = (a^2 + b^2)/4.
    let err = |segments: usize| {
        let p = scenario(
            "thesis_table3_compression",
            &[&format!("string.segments={segments}")],
        );
        let f = lateral(&natural_modes(&p).unwrap());
        f[6] / simply_supported(7, -10_000.0, 60.0) - 1.0
    };
    let (e30, e60, e120) = (err(30), err(60), err(120));
    let r2 = (0.01 + 0.0016) / 4.0;
    let kappa = drillstring_sim::model::section::shear_coefficient(0.1, 0.04, 0.3);
    let floor = -0.5 * (7.0 * PI / 60.0f64).powi(2) * r2 * (1.0 + 2.6 / kappa);
    eprintln!(
        "n=7 error: N=30 {:+.4} %, N=60 {:+.4} %, N=120 {:+.4} %, Timoshenko floor {:+.4} %",
        100.0 * e30,
        100.0 * e60,
        100.0 * e120,
        100.0 * floor
    );
    assert!(e30.abs() > e60.abs() && e60.abs() > e120.abs());
    // What the lumping adds (the error beyond the floor) shrinks at least
    // fourfold per doubling of N (1/N^2 or faster)...
    assert!((e30 - floor) / (e60 - floor) > 4.0 && (e60 - floor) / (e120 - floor) > 3.0);
    // ...so that at N = 120 only the physical Timoshenko correction is left
    // (its first-order formula, to 5 %).
    assert!(rel(e120, floor) < 0.05, "N=120 near the Timoshenko floor");
}

/// The collar held at the top, free at the bit, no gravity.
fn fixed_free(segments: usize) -> Params {
    scenario(
        "thesis_spin_up",
        &[
            &format!("string.segments={segments}"),
            "gravity.enabled=false",
            "top.torsional=held",
        ],
    )
}

#[test]
fn fixed_free_axial_and_torsional_overtones_within_2_percent_and_error_falls_as_1_over_n() {
    let c_a = (210.0e9f64 / 7860.0).sqrt();
    let c_t = (210.0e9 / 2.6 / 7860.0f64).sqrt();
    let modes = natural_modes(&fixed_free(30)).unwrap();
    let (ax, to) = (
        of(&modes, Direction::Axial),
        of(&modes, Direction::Torsional),
    );
    for k in 1..=3usize {
        let fa = (2 * k - 1) as f64 * c_a / 240.0;
        let ft = (2 * k - 1) as f64 * c_t / 240.0;
        eprintln!(
            "k={k}: axial {:.4} Hz vs {fa:.4} ({:+.2} %), torsional {:.4} vs {ft:.4} ({:+.2} %)",
            ax[k - 1],
            100.0 * (ax[k - 1] / fa - 1.0),
            to[k - 1],
            100.0 * (to[k - 1] / ft - 1.0)
        );
        // The anchor-spring chain reads low: 2 % covers k <= 3 at N = 30.
        assert!(ax[k - 1] < fa && ax[k - 1] > 0.98 * fa, "axial k={k}");
        assert!(to[k - 1] < ft && to[k - 1] > 0.98 * ft, "torsional k={k}");
    }
    // First-mode error against N: -1/(2N+1) to leading order, i.e. 1/N.
    let e = |n: usize| {
        of(&natural_modes(&fixed_free(n)).unwrap(), Direction::Axial)[0] / (c_a / 240.0) - 1.0
    };
    let (e30, e60, e120) = (e(30), e(60), e(120));
    eprintln!(
        "axial first-mode error: N=30 {:+.3} %, 60 {:+.3} %, 120 {:+.3} %",
        100.0 * e30,
        100.0 * e60,
        100.0 * e120
    );
    assert!(rel(e30 / e60, 2.0) < 0.03 && rel(e60 / e120, 2.0) < 0.03);
}

#[test]
fn lowest_lateral_frequency_vanishes_at_the_euler_load_and_modes_reports_buckling_beyond() {
    let p_cr = PI * PI * 210.0e9 * PI * (0.1f64.powi(4) - 0.04f64.powi(4)) / 4.0 / 3600.0;
    assert!(rel(p_cr, 44_060.0) < 1e-3);
    let f1 = |load: f64| {
        let p = scenario(
            "thesis_table3_compression",
            &[&format!("bit.axial_load={load}")],
        );
        natural_modes(&p).map(|m| lateral(&m)[0])
    };
    // f1^2 falls linearly with the compression, f1^2(P) = f1^2(0) (1 - P/P_c):
    // fit P_c from P = 0.5 P_cr and check the line through 0.9 and 0.99.
    let f0 = f1(0.0).unwrap();
    let f_half = f1(0.5 * p_cr).unwrap();
    let p_chain = 0.5 * p_cr / (1.0 - (f_half / f0).powi(2));
    eprintln!(
        "critical load of the 30-body chain {p_chain:.1} N, Euler {p_cr:.1} N ({:+.3} %)",
        100.0 * (p_chain / p_cr - 1.0)
    );
    // The chain buckles slightly below Euler (lumping, shear): within 0.2 %.
    assert!(p_chain < p_cr && rel(p_chain, p_cr) < 2e-3);
    for frac in [0.9, 0.99] {
        let f = f1(frac * p_cr).unwrap();
        let expect = f0 * (1.0 - frac * p_cr / p_chain).sqrt();
        eprintln!("P = {frac} P_cr: f1 = {f:.6} Hz, line {expect:.6}");
        // Linear in P to the geometric-stiffness model's second order: 1 %.
        assert!(rel(f, expect) < 0.01, "{frac}: {f} vs {expect}");
    }
    match f1(1.01 * p_cr) {
        Err(ModalError::Buckled { .. }) => {}
        other => panic!("beyond the Euler load modes must report buckling, got {other:?}"),
    }
}

#[test]
fn modal_frequencies_agree_with_the_time_domain_simulator() {
    // Axial and torsional: the fixed-free collar kicked at the bit.
    let base = fixed_free(30);
    let modes = natural_modes(&base).unwrap();
    let (fa, ft) = (
        of(&modes, Direction::Axial)[0],
        of(&modes, Direction::Torsional)[0],
    );
    let kicked = fixed_free_kicked(30, 0.02);
    let samples = run(&kicked, 8.0, 4);
    let dt = samples[1].time - samples[0].time;
    let sa = amplitude_spectrum(&series(&samples, |s| s.bodies[29].z), dt);
    let st = amplitude_spectrum(&series(&samples, |s| s.bodies[29].phi), dt);
    let (ma, mt) = (sa.peak_frequency(5.0), st.peak_frequency(5.0));
    eprintln!("time domain {ma:.4} / {mt:.4} Hz, modal {fa:.4} / {ft:.4} Hz");
    // Same model, two methods: the implicit midpoint rule turns a mode at w
    // into (2/h) atan(w h / 2) (0.15 % low at 21 Hz with a 1 ms step); beyond
    // that, only the spectral peak interpolation (a few 1e-4).
    let h = kicked.simulation.time_step;
    let warp = |f: f64| (2.0 / h) * (PI * f * h).atan() / (2.0 * PI);
    assert!(rel(ma, warp(fa)) < 3e-4, "{ma} vs {}", warp(fa));
    assert!(rel(mt, warp(ft)) < 3e-4, "{mt} vs {}", warp(ft));
    // Lateral: the default 3-span BHA, kicked sideways; its lowest spectral
    // peaks of the lateral motion are modal frequencies.
    let p = scenario(
        "default",
        &[
            "top.surface_torque=0.0",
            "bit.cg_offset=0.0",
            "mud.lateral_drag=20.0",
            "loads.names=[kick]",
            "loads.kick.depth=44.0",
            "loads.kick.magnitude=2000.0",
            "loads.kick.duration=0.01",
        ],
    );
    let lat = lateral(&natural_modes(&p).unwrap());
    let samples = run(&p, 40.0, 20);
    let dt = samples[1].time - samples[0].time;
    let s = amplitude_spectrum(&series(&samples, |s| s.bodies[22].x), dt);
    let peak = s.peak_frequency(0.1);
    let nearest = lat
        .iter()
        .copied()
        .min_by(|a, b| (a - peak).abs().total_cmp(&(b - peak).abs()))
        .unwrap();
    eprintln!(
        "lateral: strongest peak {peak:.4} Hz, nearest mode {nearest:.4} Hz (resolution {:.4})",
        s.resolution
    );
    assert!(
        (peak - nearest).abs() < 0.5 * s.resolution,
        "{peak} vs {nearest}"
    );
}

#[test]
fn hinge_damping_ratio_is_the_stated_ratio_at_the_first_axial_and_torsional_modes() {
    let modes = natural_modes(&fixed_free(30)).unwrap();
    for dir in [Direction::Axial, Direction::Torsional] {
        let m = modes
            .iter()
            .find(|m| m.direction == dir && !m.rigid)
            .unwrap();
        let zeta = m.damping_ratio.unwrap();
        // Stiffness-proportional damping: zeta = 0.1 at the continuum's
        // first frequency, so zeta_chain = 0.1 f_chain / f_continuum.
        let c = if dir == Direction::Axial {
            (210.0e9f64 / 7860.0).sqrt()
        } else {
            (210.0e9 / 2.6 / 7860.0f64).sqrt()
        };
        let expect = 0.1 * m.frequency_hz / (c / 240.0);
        eprintln!("{dir}: zeta {zeta:.5}, expected {expect:.5}");
        assert!(rel(zeta, expect) < 1e-3);
    }
}

#[test]
fn campbell_splits_whirl_directions_and_lists_critical_speeds_at_the_1x_line() {
    let p = scenario("thesis_table3_tension", &["top.torsional=free"]);
    let rpms: Vec<f64> = (0..=10).map(|k| k as f64 * 2.0).collect();
    let pts = campbell(&p, &rpms, 3).unwrap();
    // Without rotation both directions coincide; with it, gyroscopic
    // stiffening lifts forward whirl above backward.
    assert!(rel(pts[0].forward_hz[0], pts[0].backward_hz[0]) < 1e-9);
    let last = pts.last().unwrap();
    assert!(last.forward_hz[0] >= last.backward_hz[0]);
    // The first 1x critical speed is where rpm/60 equals the first
    // forward branch: about 60 * 0.1345 = 8.07 rpm.
    let crit = critical_speeds(&pts, &[1]);
    let first = crit
        .iter()
        .find(|c| {
            c.order == 1
                && c.branch == 0
                && matches!(c.whirl, drillstring_sim::modal::Whirl::Forward)
        })
        .expect("a 1x crossing of the first forward branch");
    eprintln!(
        "first 1x critical speed {:.3} rpm ({:.4} Hz)",
        first.rpm, first.frequency_hz
    );
    let f0 = pts[0].forward_hz[0];
    // Linear interpolation over 2 rpm steps of a nearly flat branch.
    assert!(
        rel(first.rpm, 60.0 * f0) < 1e-3,
        "{} vs {}",
        first.rpm,
        60.0 * f0
    );
}
