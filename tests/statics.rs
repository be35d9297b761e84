//! The static equilibrium the simulator starts from
//! (`initial.static_equilibrium`).

mod common;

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
        let weight = chain.bodies as f64 * chain.segment.mass * p.gravity;
        let expected = weight + chain.hydraulic_top - chain.hydraulic_bottom;
        let top = sim.last_forces().top_axial_force;
        assert!(
            rel(top, expected) < 1e-4,
            "{n} segments: top anchor {top} N, expected {expected} N"
        );
    }
}
