//! The static equilibrium the simulator starts from
//! (`initial.static_equilibrium`).

use crate::common;

use common::*;
use drillstring_sim::Simulator;

/// The default string (hung from the top in mud, three stabilizers, the
/// bit's CG 5 mm off axis) has a static equilibrium from 6 segments up,
/// and it is one: the top anchor carries the weight plus the mud's push
/// on the top face less its push on the bit face. That balance is exact for
/// a straight string; the CG offset tilts the bodies (up to ~1e-3 rad at
/// coarse cuts), and the mud forces follow the tilted faces and surfaces, so
/// their vertical parts change by the mud end force (3e5 N) times the
/// tilt squared: up to ~1 N, 2e-5 of the 5e4 N load; 1e-4 allows 5x that.
/// (A failed or unconverged solve errors, or misses by far more.)
/// Eight bodies is the case that crawled (0.99 per iteration) before the
/// static iteration was Anderson-mixed. Cuts this coarse are near lateral
/// buckling in mud, so their equilibria are displaced by millimetres, and
/// at 5 bodies there is none (docs/model.md, known limits).
#[test]
fn default_string_hangs_in_equilibrium_at_every_segment_count_from_6() {
    for n in [6usize, 8, 10, 12, 30, 100] {
        let p = scenario("default", &[&format!("string.segments={n}")]);
        let sim = match Simulator::new(&p) {
            Ok(s) => s,
            Err(e) => panic!("{n} segments: {e}"),
        };
        let chain = sim.chain();
        let weight = chain.mass() * p.gravity;
        let expected = weight + chain.hydraulic_top - chain.hydraulic_bottom;
        let top = sim.last_forces().top_axial_force;
        assert!(
            rel(top, expected) < 1e-4,
            "{n} segments: top anchor {top} N, expected {expected} N"
        );
    }
}

/// Every body and hinge carries its own properties through the forces, the
/// iteration matrix and the static solver: a chain whose lower half is
/// three times as heavy per metre (heavy-weight pipe below drill pipe) with
/// hinges twice as stiff hangs with each hinge carrying exactly the weight
/// below it (a straight string, no mud; the static solve stops at
/// corrections below 1e-13 L, so a hinge's force is exact to its axial
/// stiffness times that), and its dynamic
/// steps converge as fast as the uniform chain's (the matrix's mass and
/// stiffness are those of each body: a matrix built from one body's
/// values would be off by 3x in the lower half and contract at ~2/3 per
/// iteration, needing several times the iterations).
#[test]
fn a_chain_of_unequal_bodies_hangs_and_steps_with_each_body_its_own() {
    use drillstring_sim::dynamics::{statics, SolverSettings, State, StepSolver};
    use drillstring_sim::inputs::Inputs;
    use drillstring_sim::model::Model;
    let p = scenario("thesis_spin_up", &[]);
    let uniform = Model::new(&p).expect("model");
    let mut model = uniform.clone();
    let n = model.chain.body_count();
    for b in &mut model.chain.bodies[n / 2..] {
        b.segment.mass *= 3.0;
        b.segment.transverse_inertia *= 3.0;
        b.segment.polar_inertia *= 3.0;
    }
    for j in &mut model.chain.hinges[n / 2..] {
        j.k_axial *= 2.0;
        j.k_transverse *= 2.0;
        j.k_bending *= 2.0;
        j.k_torsional *= 2.0;
    }
    let h = p.simulation.time_step;
    let start = State::initial(&model.chain, 0.0);
    let hung = statics::equilibrium(&model, p.top.hook_load, h, &start).unwrap();
    let settings = SolverSettings::new(&p);
    let mut solver = StepSolver::new(&model, settings).unwrap();
    let quiet = Inputs::quiet(p.top.hook_load);
    solver.evaluate_at(&model, &quiet, &hung);
    let compression = &solver.last_forces().hinge_compression;
    for (j, c) in compression.iter().enumerate() {
        let below: f64 = model.chain.bodies[j + 1..]
            .iter()
            .map(|b| b.segment.mass)
            .sum();
        let exact = -below * p.gravity;
        let bound = model.chain.hinges[j].k_axial * 1e-13 * model.chain.length();
        assert!((c - exact).abs() < bound, "hinge {j}: {c} vs {exact}");
    }
    // Dynamics: 1 s of the spin-up (surface torque on) from the hung state.
    let iterations_per_step = |model: &Model| {
        let mut solver = StepSolver::new(model, settings).unwrap();
        let mut state = statics::equilibrium(model, p.top.hook_load, h, &start).unwrap();
        let inputs = Inputs::initial(&p);
        for _ in 0..(1.0 / h) as usize {
            solver.step(model, &inputs, &mut state).unwrap();
        }
        let s = solver.stats();
        assert_eq!(s.unconverged_steps, 0, "{s:?}");
        s.iterations as f64 / s.steps as f64
    };
    let (even, uneven) = (iterations_per_step(&uniform), iterations_per_step(&model));
    println!("Newton iterations per step: uniform {even:.2}, unequal bodies {uneven:.2}");
    assert!(uneven < 1.5 * even, "{uneven:.2} vs {even:.2}");
}
