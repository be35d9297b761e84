//! Strings of several sections (drill pipe, heavy-weight, collars): the
//! hung string's axial force in mud is exact for any section list, the
//! torsional modes are those of shafts in series, and section lists that
//! cannot be right are refused naming the key, the value and what is
//! allowed.

use crate::common;

use common::rel;
use drillstring_sim::modal::{natural_modes, Direction};
use drillstring_sim::{Params, Simulator};
use std::f64::consts::PI;

/// One section: name, kind, length, segment length, OD, ID, extra fields.
struct Sec(&'static str, &'static str, f64, f64, f64, f64, &'static str);

/// A params file: `sections` from the top down, then `rest` (YAML lines
/// under ros__parameters, indented 4).
fn params_text(sections: &[Sec], rest: &str) -> String {
    params_with(sections, "", rest)
}

/// As [`params_text`], with `string` lines (indented 6) beside the sections.
fn params_with(sections: &[Sec], string: &str, rest: &str) -> String {
    let names: Vec<&str> = sections.iter().map(|s| s.0).collect();
    let mut t = format!("/**:\n  ros__parameters:\n    string:\n{string}      sections:\n");
    t += &format!("        names: [{}]\n", names.join(", "));
    for Sec(name, kind, length, seg, od, id, extra) in sections {
        t += &format!(
            "        {name}: {{kind: {kind}, length: {length:?}, segment_length: {seg:?}, outer_diameter: {od:?}, inner_diameter: {id:?}{extra}}}\n"
        );
    }
    t + rest
}

fn load(text: &str) -> Result<Params, String> {
    let path = std::env::temp_dir().join(format!(
        "ds_sections_{}_{:x}.yaml",
        std::process::id(),
        text.len() ^ (text.as_ptr() as usize)
    ));
    std::fs::write(&path, text).map_err(|e| e.to_string())?;
    let r = Params::load(path.to_str().unwrap_or_default(), &[]).map(|(p, _)| p);
    let _ = std::fs::remove_file(&path);
    r.map_err(|e| e.to_string())
}

/// 5 in drill pipe (with tool joints and its adjusted weight), heavy-weight
/// pipe and 8 in collars.
fn pipe_hw_collars(pipe_length: f64) -> Vec<Sec> {
    vec![
        Sec(
            "pipe",
            "drill_pipe",
            pipe_length,
            20.0,
            0.127,
            0.1086,
            ", tool_joint_diameter: 0.168, mass_per_length: 29.0",
        ),
        Sec("hwdp", "heavy_weight", 90.0, 9.0, 0.127, 0.0762, ""),
        Sec("collars", "collar", 60.0, 3.0, 0.2032, 0.0714, ""),
    ]
}

const HUNG_IN_MUD: &str = "    gravity: {enabled: true, acceleration: 9.81}
    mud: {hydraulic_forces: true, density: 1400.0, pipe_length: 0.0, pipe_area: 0.0, lateral_drag: 100.0, torsional_drag: 1.0}
    top: {axial: held, lateral: pinned, torsional: held}
    bit: {axial: free, lateral: free, torsional: free, cg_offset: 0.0}
    stabilizers: {depths: []}
    vard: {depth: 700.0}
    initial: {static_equilibrium: true}
";

/// Effective tension principle: with the pressure acting on every surface
/// (lateral, the bit face, the annular steps at the section changes), the
/// true tension at a depth s is the buoyed weight below s less p(s) A(s)
/// (A the section's displaced area below s). The model's statics must give
/// that at every hinge, to the static solve's tolerance (corrections below
/// 1e-13 L, times the axial stiffness: far below 1e-6 of the top load).
#[test]
fn the_hung_string_in_mud_carries_its_buoyed_weight_below_at_every_hinge() {
    let p = load(&params_text(&pipe_hw_collars(550.0), HUNG_IN_MUD)).unwrap();
    assert_eq!(p.string.length, 700.0);
    let sim = Simulator::new(&p).unwrap();
    let chain = sim.chain();
    let forces = sim.last_forces();
    let (rho_m, g) = (1400.0, 9.81);
    let n = chain.body_count();
    let top_load = chain.mass() * g;
    let mut worst: f64 = 0.0;
    for (j, c) in forces.hinge_compression.iter().enumerate() {
        // Buoyed weight of the bodies below hinge j.
        let buoyed: f64 = chain.bodies[j + 1..]
            .iter()
            .map(|b| (b.segment.mass - rho_m * b.section.displaced_area * b.segment.length) * g)
            .sum();
        let s = chain.hinge_depth(j);
        let below = &chain.bodies[j + 1].section;
        let expected_tension = buoyed - rho_m * g * s * below.displaced_area;
        worst = worst.max((-c - expected_tension).abs() / top_load);
    }
    eprintln!("{n} bodies: worst hinge force error {worst:.2e} of the weight");
    assert!(worst < 1e-6, "worst error {worst:e} of the weight in air");
    // The top carries the buoyed weight of all (no pressure at the surface).
    let buoyed_all: f64 = chain
        .bodies
        .iter()
        .map(|b| (b.segment.mass - rho_m * b.section.displaced_area * b.segment.length) * g)
        .sum();
    assert!(rel(forces.top_axial_force, buoyed_all) < 1e-6);
    // The sections' bodies are their own: 28 + 10 + 20 bodies.
    assert_eq!(n, 28 + 10 + 20);
    assert_eq!(chain.stretches.len(), 3);
    assert_eq!(chain.hydraulic_steps.len(), 2);
}

/// Torsion alone: no gravity or mud, the top held, the bit free.
const TORSION: &str = "    gravity: {enabled: false}
    mud: {hydraulic_forces: false}
    top: {axial: held, lateral: pinned, torsional: held}
    bit: {axial: free, lateral: free, torsional: free, cg_offset: 0.0}
    stabilizers: {depths: []}
";

/// The root of `f` in [lo, hi] (f(lo) < 0 < f(hi)) by bisection.
fn root(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    assert!(f(lo) < 0.0 && f(hi) > 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    0.5 * (lo + hi)
}

/// The lowest torsional natural frequency from `modes` (Hz).
fn first_torsional(p: &Params) -> f64 {
    natural_modes(p)
        .unwrap()
        .iter()
        .find(|m| m.direction == Direction::Torsional && !m.rigid)
        .map(|m| m.frequency_hz)
        .unwrap()
}

/// Two shafts in series, fixed at the top, free at the bottom: the
/// frequency equation tan(w L1 / c1) tan(w L2 / c2) = Z1 / Z2 with the
/// torsional impedances Z = rho J c. Its first root against `modes`.
#[test]
fn a_two_section_string_has_the_torsional_modes_of_two_shafts_in_series() {
    let sections = vec![
        Sec("pipe", "drill_pipe", 900.0, 6.0, 0.127, 0.1086, ""),
        Sec("collars", "collar", 100.0, 1.0, 0.2032, 0.0714, ""),
    ];
    let p = load(&params_text(&sections, TORSION)).unwrap();
    let (e, nu, rho): (f64, f64, f64) = (210.0e9, 0.3, 7860.0);
    let c = (e / (2.0 * (1.0 + nu)) / rho).sqrt();
    let polar = |od: f64, id: f64| PI * (od.powi(4) - id.powi(4)) / 32.0;
    let (j1, j2) = (polar(0.127, 0.1086), polar(0.2032, 0.0714));
    let ratio = j1 / j2; // Z1 / Z2, same steel
    let f = |w: f64| (w * 900.0 / c).tan() * (w * 100.0 / c).tan() - ratio;
    // First root: below the pipe's own quarter wave (tan of its argument
    // positive and finite), found by bisection.
    let exact = root(f, 1e-6, 0.5 * PI * c / 900.0 - 1e-9) / (2.0 * PI);
    let first = first_torsional(&p);
    eprintln!(
        "first torsional mode {first:.5} Hz, continuum {exact:.5} Hz ({:+.3} %)",
        100.0 * (first / exact - 1.0)
    );
    assert!(rel(first, exact) < 0.01);
}

/// A long pipe with a short, heavy BHA at its end is a torsional pendulum:
/// the first frequency w = beta c / L with beta tan(beta) = rho Jp L / I_BHA.
#[test]
fn pipe_with_a_short_bha_is_the_torsional_pendulum() {
    let sections = vec![
        Sec("pipe", "drill_pipe", 1500.0, 10.0, 0.127, 0.1086, ""),
        Sec("bha", "collar", 15.0, 1.5, 0.2032, 0.0714, ""),
    ];
    let p = load(&params_text(&sections, TORSION)).unwrap();
    let (e, nu, rho): (f64, f64, f64) = (210.0e9, 0.3, 7860.0);
    let c = (e / (2.0 * (1.0 + nu)) / rho).sqrt();
    let polar = |od: f64, id: f64| PI * (od.powi(4) - id.powi(4)) / 32.0;
    let (jp, jb) = (polar(0.127, 0.1086), polar(0.2032, 0.0714));
    let inertia_ratio = rho * jp * 1500.0 / (rho * jb * 15.0);
    let g = |b: f64| b * b.tan() - inertia_ratio;
    let beta = root(g, 1e-9, 0.5 * PI - 1e-12);
    let exact = beta * c / 1500.0 / (2.0 * PI);
    let first = first_torsional(&p);
    eprintln!(
        "pendulum: {first:.5} Hz, beta tan beta: {exact:.5} Hz ({:+.3} %), period {:.2} s",
        100.0 * (first / exact - 1.0),
        1.0 / first
    );
    assert!(rel(first, exact) < 0.01);
}

/// Each section list that cannot be right is refused at load, naming the
/// key, the value and what is allowed.
#[test]
fn section_lists_that_cannot_be_right_are_refused_naming_the_key() {
    let base = pipe_hw_collars(550.0);
    let cases: Vec<(String, &[&str])> = vec![
        (
            params_with(&base, "      length: 600.0\n", HUNG_IN_MUD),
            &["string.length", "600", "add up to 700"],
        ),
        (
            params_text(&[Sec("a", "collar", 10.0, 2.0, 0.2, 0.2, "")], ""),
            &["string.sections.a.inner_diameter", "smaller than"],
        ),
        (
            params_text(&[Sec("a", "collar", 10.0, 12.0, 0.2, 0.1, "")], ""),
            &[
                "string.sections.a.segment_length",
                "12",
                "longer than its section",
            ],
        ),
        (
            params_text(
                &[Sec(
                    "a",
                    "drill_pipe",
                    10.0,
                    2.0,
                    0.127,
                    0.1,
                    ", tool_joint_diameter: 0.1",
                )],
                "",
            ),
            &["string.sections.a.tool_joint_diameter", "at least"],
        ),
        (
            params_text(
                &[Sec(
                    "a",
                    "drill_pipe",
                    10.0,
                    2.0,
                    0.127,
                    0.1,
                    ", mass_per_length: 1.0",
                )],
                "",
            ),
            &["string.sections.a.mass_per_length", "tube's own"],
        ),
        (
            params_text(&[Sec("a", "pipe", 10.0, 2.0, 0.127, 0.1, "")], ""),
            &["string.sections.a.kind", "drill_pipe"],
        ),
        (
            params_with(&base, "      outer_diameter: 0.2\n", ""),
            &["string.outer_diameter", "one-section shorthand"],
        ),
        (
            format!("{}        extra: {{length: 5.0}}\n", params_text(&base, "")),
            &[
                "string.sections.extra.length",
                "not listed in string.sections.names",
            ],
        ),
        (
            params_text(&[Sec("a", "collar", 10000.0, 1.0, 0.2, 0.1, "")], ""),
            &["string.sections.names", "10000 bodies", "5000"],
        ),
    ];
    for (text, needles) in cases {
        let e = match load(&text) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e,
        };
        for needle in needles {
            assert!(
                e.contains(needle),
                "error {e:?} lacks {needle:?} for:\n{text}"
            );
        }
    }
}
