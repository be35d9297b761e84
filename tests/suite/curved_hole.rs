//! The string in a curved hole: laid along the survey's axis, it rests on
//! the wall with the forces the closed forms and the soft-string model
//! give. A straight inclined hole without friction: the wall carries
//! w sin(I) per metre and the hook the rest of the weight. The
//! build-and-hold well (`params/wells/build_and_hold.yaml`): the hung
//! string's hook load and total wall force equal the soft string's at
//! mu = 0; tripping out and in at 0.2 m/s and rotating off bottom at
//! 6 rad/s with mu = 0.25, the hook loads and the surface torque are
//! within 3 % of Johancsik's (docs/validation.md says where the rest
//! goes). Pipe on the low side of a horizontal hole, compressed: a
//! sideways push's deflection decays as a beam's on the foundation that
//! gravity makes of the wall, and its decay vanishes at the Dawson-Paslay
//! buckling load.

use crate::common;

use common::{rel, run, window, LONG_STEP};
use drillstring_sim::output::Sample;
use drillstring_sim::well::drag::study;
use drillstring_sim::well::soft_string::BitLoad;
use drillstring_sim::{Params, Simulator};

const WELL: &str = "params/wells/build_and_hold.yaml";

fn well(sets: &[&str]) -> Params {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Params::load(WELL, &sets).unwrap().0
}

/// The soft string's surface results at mu.
fn soft(p: &Params, mu: f64) -> drillstring_sim::well::drag::Surface {
    study(p, &[mu], BitLoad::default(), 2).surface[0]
}

fn mean(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    samples.iter().map(f).sum::<f64>() / samples.len() as f64
}

fn total_normal(s: &Sample) -> f64 {
    s.wall.iter().map(|w| w.normal).sum()
}

#[test]
fn on_a_frictionless_incline_the_wall_carries_w_sin_i_per_metre() {
    // The thesis collar (60 m, 30 bodies) pinned at the top of a hole
    // inclined at 30 deg from the surface.
    let p = common::scenario(
        "default",
        &[
            "well.survey.md=[0.0, 100.0]",
            "well.survey.inclination=[30.0, 30.0]",
            "well.survey.azimuth=[0.0, 0.0]",
            "well.wall_contact=true",
            "well.friction=0.0",
            "stabilizers.depths=[]",
            "bit.cg_offset=0.0",
            "initial.static_equilibrium=true",
        ],
    );
    let sim = Simulator::new(&p).unwrap();
    let s = Sample::capture(&sim);
    let n = s.bodies.len();
    // The buoyed weight per metre: steel less the mud it displaces.
    let body = &sim.chain().bodies[n / 2];
    let g = p.gravity;
    let w = body.segment.mass / body.segment.length * g
        - p.mud.density * g * body.section.displaced_area;
    let per_metre = w * 0.5;
    // Away from the ends (the pinned top holds the string off the wall
    // over its first third; the free bit's end shifts the last bodies')
    // each 2 m body carries its own length's share.
    for i in n / 2..n - 3 {
        let got = s.wall[i].normal / 2.0;
        assert!(
            rel(got, per_metre) < 1e-3,
            "body {i}: {got} N/m against w sin I = {per_metre}"
        );
        // On the low side: the hole frame's x is the high side.
        assert!(s.bodies[i].x < 0.0, "body {i} at x = {}", s.bodies[i].x);
    }
    // Across the hole, the wall and the pinned top's lateral reaction
    // share the whole string's lateral load w L sin I: the top, held on
    // the axis 50 mm off the wall, carries the first bodies' (11 %).
    let across = total_normal(&s);
    let whole = per_metre * p.string.length;
    assert!(
        across < whole && across > 0.8 * whole,
        "sum N {across} of {whole}"
    );
}

#[test]
fn the_hung_string_in_a_build_and_hold_well_rests_on_the_wall_as_the_soft_string_says() {
    let p = well(&[
        "top.axial=held",
        "drawworks.enabled=false",
        "initial.static_equilibrium=true",
    ]);
    let sim = Simulator::new(&p).unwrap();
    let s = Sample::capture(&sim);
    let ss = soft(&p, 0.0);
    // mu = 0: the hook carries the buoyed weight's axial part. The model's
    // string is stiff (bending moments at the kick-off and the end of the
    // build) and its bodies are chords; both shift the load by far less
    // than 1e-3.
    assert!(
        rel(s.hook_load, ss.rotating) < 1e-3,
        "hook {} against {}",
        s.hook_load,
        ss.rotating
    );
    // The wall's total push equals the soft string's sum of N over the
    // string (its rotating torque over mu r, at mu = 0.25).
    let soft_n = soft(&p, 0.25).torque_off_bottom / (0.25 * 0.084);
    assert!(
        rel(total_normal(&s), soft_n) < 5e-3,
        "sum N {} against {soft_n}",
        total_normal(&s)
    );
}

/// `well` with a step's settings added.
fn well_at(step: &[&str], sets: &[&str]) -> Params {
    let all: Vec<&str> = sets.iter().chain(step).copied().collect();
    well(&all)
}

#[test]
fn tripping_out_and_in_the_hook_load_is_the_soft_strings_within_3_percent() {
    tripping(&[]);
}

#[test]
fn at_the_long_step_the_tripping_hook_loads_are_still_the_soft_strings() {
    tripping(&LONG_STEP);
}

#[test]
fn at_the_long_step_the_rotating_torque_is_still_the_soft_strings() {
    rotating(&LONG_STEP);
}

fn tripping(step: &[&str]) {
    let cases = [
        (well_at(step, &[]), true),
        (
            well_at(
                step,
                &["drawworks.block_velocity=-0.2", "top.hook_load=280000.0"],
            ),
            false,
        ),
    ];
    for (p, out) in cases {
        let ss = soft(&p, 0.25);
        let samples = run(&p, 10.0, 10);
        // After the first seconds' axial waves (the string starts to slide
        // from its hung rest), the mean over the last four.
        let hook = mean(&window(&samples, 6.0, 10.0), |s| s.hook_load);
        let want = if out { ss.trip_out } else { ss.trip_in };
        eprintln!(
            "tripping {}, {step:?}: hook {hook:.0} N, soft string {want:.0} N",
            if out { "out" } else { "in" }
        );
        assert!(rel(hook, want) < 0.03, "hook {hook} against {want}");
        // Friction is what separates them from the rotating hook load.
        assert!(rel(hook, ss.rotating) > 0.1);
    }
}

#[test]
fn rotating_off_bottom_the_surface_torque_is_the_soft_strings_within_3_percent() {
    rotating(&[]);
}

fn rotating(step: &[&str]) {
    let p = well_at(
        step,
        &[
            "top.axial=held",
            "top.torsional=driven",
            "drawworks.enabled=false",
            "top_drive.enabled=true",
            "top_drive.controller=stiff_pi",
            "top_drive.speed_setpoint=6.0",
            "initial.angular_velocity=6.0",
            "initial.static_equilibrium=true",
        ],
    );
    let ss = soft(&p, 0.25);
    let samples = run(&p, 15.0, 10);
    let torque = mean(&window(&samples, 10.0, 15.0), |s| s.surface_torque);
    eprintln!(
        "rotating, {step:?}: surface torque {torque:.0} N m, soft string {:.0} N m",
        ss.torque_off_bottom
    );
    // The model sits below by about 1 - 1/sqrt(1 + mu^2) = 3 %: friction
    // rolls the pipe up the wall until wall force and friction together
    // balance the load, which the soft string leaves out.
    assert!(
        rel(torque, ss.torque_off_bottom) < 0.03,
        "torque {torque} against {}",
        ss.torque_off_bottom
    );
}

#[test]
fn every_well_scenario_starts_and_steps() {
    // What `launch_scripts/run_node.sh params/wells/FILE` builds first:
    // the model, its static equilibrium where asked, and the first steps.
    let mut files: Vec<_> = std::fs::read_dir("params/wells")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "{files:?}");
    for f in files {
        let path = f.to_str().unwrap();
        let (p, _) = Params::load(path, &[]).unwrap();
        if !p.well.survey.is_vertical() && p.well.wall.is_none() {
            continue; // the soft-string file of `drag`
        }
        let mut sim = Simulator::new(&p).unwrap_or_else(|e| panic!("{path}: {e}"));
        sim.run_until(0.1).unwrap_or_else(|e| panic!("{path}: {e}"));
        let s = Sample::capture(&sim);
        assert!(s.is_finite(), "{path}");
        assert_eq!(sim.stats().unconverged_steps, 0, "{path}");
    }
}

/// The decay rate and wavenumber (alpha, beta) of y(d) = e^(-alpha d)
/// (a cos(beta d) + b sin(beta d)) that fit `ys` at distances `ds` best
/// (least squares: a grid in alpha and beta, a and b solved for), and the
/// fit's residual relative to the signal.
fn decaying_wave(ds: &[f64], ys: &[f64]) -> (f64, f64, f64) {
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for ia in 0..=390 {
        let alpha = 0.01 + 0.001 * ia as f64;
        for ib in 0..=550 {
            let beta = 0.05 + 0.001 * ib as f64;
            let (mut cc, mut cs, mut ss, mut cy, mut sy) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (d, y) in ds.iter().zip(ys) {
                let e = (-alpha * d).exp();
                let (c, s) = (e * (beta * d).cos(), e * (beta * d).sin());
                cc += c * c;
                cs += c * s;
                ss += s * s;
                cy += c * y;
                sy += s * y;
            }
            let det = cc * ss - cs * cs;
            let (a, b) = ((cy * ss - sy * cs) / det, (sy * cc - cy * cs) / det);
            let err: f64 = ds
                .iter()
                .zip(ys)
                .map(|(d, y)| {
                    let e = (-alpha * d).exp();
                    (e * (a * (beta * d).cos() + b * (beta * d).sin()) - y).powi(2)
                })
                .sum();
            if err < best.0 {
                best = (err, alpha, beta);
            }
        }
    }
    let signal: f64 = ys.iter().map(|y| y * y).sum();
    (best.1, best.2, best.0 / signal)
}

#[test]
fn the_compression_at_which_the_string_on_the_low_side_buckles_is_dawson_and_paslays() {
    // params/wells/dawson_paslay.yaml: pipe on the low side of a horizontal
    // hole, compressed by F at the bit, pushed sideways at 60 m.
    let base = Params::load("params/wells/dawson_paslay.yaml", &[])
        .unwrap()
        .0;
    let body = Simulator::new(&base).unwrap().chain().bodies[0];
    let ei = body.section.youngs_modulus * body.section.second_moment;
    let w = body.segment.mass / body.segment.length * base.gravity;
    let rc = 0.2159 / 2.0 - 0.127 / 2.0;
    let fc = 2.0 * (ei * w / rc).sqrt();
    let mut points = Vec::new();
    for share in [0.0, 0.3, 0.5, 0.7] {
        let f = share * fc;
        let p = Params::load(
            "params/wells/dawson_paslay.yaml",
            &[format!("bit.axial_load={f}")],
        )
        .unwrap()
        .0;
        // 4 s: the push's response has settled (lateral drag, the
        // pendulum of the pipe on the wall at 2 Hz).
        let samples = run(&p, 4.0, 4000);
        let last = samples.last().unwrap();
        // From the push up the string (away from the free bit's end).
        let (ds, ys): (Vec<f64>, Vec<f64>) = (20..60)
            .map(|i| (60.0 - (i as f64 + 0.5), last.bodies[i].y))
            .unzip();
        let (alpha, beta, misfit) = decaying_wave(&ds, &ys);
        // A beam on an elastic foundation k = w / r_c, compressed by F:
        // alpha^2 = (F_c - F) / (4 EI), beta^2 = (F_c + F) / (4 EI).
        let alpha_theory = ((fc - f) / (4.0 * ei)).sqrt();
        let beta_theory = ((fc + f) / (4.0 * ei)).sqrt();
        eprintln!("F = {f:.0} N: alpha {alpha:.4} ({alpha_theory:.4}), beta {beta:.4} ({beta_theory:.4}), misfit {misfit:.1e}");
        assert!(
            misfit < 1e-3,
            "F = {f}: the deflection is no decaying wave ({misfit})"
        );
        assert!(rel(alpha, alpha_theory) < 0.03 && rel(beta, beta_theory) < 0.03);
        points.push((f, alpha * alpha));
    }
    // alpha^2 is linear in F; where it reaches zero the straight string
    // buckles: F_c by least squares over the four loads.
    let n = points.len() as f64;
    let (mf, ma) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = points.iter().map(|p| (p.0 - mf) * (p.1 - ma)).sum::<f64>()
        / points.iter().map(|p| (p.0 - mf).powi(2)).sum::<f64>();
    let critical = mf - ma / slope;
    eprintln!("critical compression {critical:.0} N, Dawson-Paslay {fc:.0} N");
    assert!(rel(critical, fc) < 0.10, "{critical} against {fc}");
    assert!(rel(slope, -1.0 / (4.0 * ei)) < 0.05);
}

#[test]
fn modal_analysis_refuses_a_curved_hole_naming_the_survey() {
    let p = Params::load("params/wells/dawson_paslay.yaml", &[])
        .unwrap()
        .0;
    let e = drillstring_sim::modal::linear::OperatingPoint::new(&p, 0.0)
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("well.survey") && e.contains("vertical"), "{e}");
}
