//! The node's drilling KPIs on the scenarios that show them: the thesis's
//! unbalanced bit whirls forward in step with its rotation (whirl ratio 1).

use crate::common;

use common::scenario;
use drillstring_sim::msgs::DrillingKpis;
use drillstring_sim::runner::{Output, Publication, Runner};
use drillstring_sim::Simulator;

fn last_kpis(p: &drillstring_sim::Params, seconds: f64) -> DrillingKpis {
    let sim = Simulator::new(p).expect("simulator");
    let steps = (seconds / sim.time_step()).round() as u64;
    let mut runner = Runner::new(sim, "hole", Publication::of(p));
    let mut last = None;
    let mut emit = |o: Output| {
        if let Output::Kpis(k) = o {
            last = Some(k);
        }
    };
    for _ in 0..steps {
        runner.step(&mut emit).expect("step");
    }
    last.expect("KPIs")
}

#[test]
fn an_unbalanced_bit_whirls_forward_in_step_with_its_rotation() {
    let k = last_kpis(
        &scenario("thesis_unbalance", &["node.kpi_window=5.0"]),
        10.0,
    );
    // The unbalance's forced response turns with the bit: once the start's
    // transient has died (5 s into 10), the orbit is locked to the spin
    // (seen: 1 + 9e-7).
    assert!((k.whirl_ratio - 1.0).abs() < 1e-3, "{}", k.whirl_ratio);
    assert!(k.lateral_rms > 0.0);
}
