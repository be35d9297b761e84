//! The bit-rock law against the closed form of Detournay & Defourny (1992):
//! W_f = min(W, sigma a l), d = (W - W_f) / (zeta eps a),
//! T = (eps a^2 d / 2 + mu gamma a W_f / 2) tanh(Omega / w0),
//! ROP = d Omega / (2 pi), in the frictional (W <= sigma a l: no cutting,
//! no penetration) and the cutting regime; and the drilling scenario on
//! bottom against the figures docs/model.md quotes for it.

use crate::common;

use std::f64::consts::PI;

use common::{run, scenario};
use drillstring_sim::loads::rock::BitRock;

/// The closed form: (TOB, ROP, depth of cut) at weight on bit `w` and speed
/// `omega`, written from the law, not from the code.
fn closed_form(law: &BitRock, w: f64, omega: f64) -> (f64, f64, f64) {
    let a = law.radius;
    let w_f = w.min(law.sigma * a * law.wearflat);
    let d = (w - w_f) / (law.zeta * law.epsilon * a);
    let torque = (law.epsilon * a * a * d / 2.0 + law.mu * law.gamma * a * w_f / 2.0)
        * (omega / law.regularization_speed).tanh();
    (torque, d * omega / (2.0 * PI), d)
}

fn close(got: f64, want: f64, rel: f64) -> bool {
    (got - want).abs() <= rel * want.abs().max(1e-300)
}

#[test]
fn the_law_in_steady_state_is_the_closed_form_in_both_regimes() {
    let p = scenario("drilling", &[]);
    let law = BitRock::new(&p.rock, p.bit.radius);
    let h = p.simulation.time_step;
    let capacity = law.friction_capacity();
    assert!(close(
        capacity,
        law.sigma * law.radius * law.wearflat,
        1e-15
    ));
    // Frictional (half the wear flats' capacity), just past it, and cutting.
    for (w, omega) in [
        (0.5 * capacity, 3.6),
        (1.01 * capacity, 3.6),
        (50.0e3, 3.6),
        (120.0e3, 10.0),
        (50.0e3, 0.05),
    ] {
        let (torque, rop, d) = closed_form(&law, w, omega);
        // Steady drilling: the bit moves down with the hole bottom (v = -ROP),
        // pressed into it so that the contact carries w at the midpoint.
        let hole_bottom = 0.0;
        let z_bit = hole_bottom - h / 2.0 * rop - w / law.contact_stiffness;
        let s = law.evaluate(z_bit, -rop, omega, hole_bottom, h);
        // The contact force is k x penetration, the penetration ~1e-4 m
        // against a hole bottom at 0: a few ulps of relative error.
        let rel = 1e-9;
        assert!(s.in_contact, "W {w}");
        assert!(close(s.wob, w, rel), "W {w}: WOB {}", s.wob);
        assert!(
            close(s.tob, torque, rel),
            "W {w}, Omega {omega}: TOB {} vs {torque}",
            s.tob
        );
        assert!(close(s.depth_of_cut, d, rel) || d == 0.0 && s.depth_of_cut == 0.0);
        if w <= capacity {
            assert_eq!(s.rop, 0.0, "frictional regime must not penetrate");
        } else {
            assert!(
                close(s.rop, rop, rel),
                "W {w}, Omega {omega}: ROP {} vs {rop}",
                s.rop
            );
        }
    }
    // Off bottom there is no force and no penetration.
    let off = law.evaluate(0.01, 0.0, 3.6, 0.0, h);
    assert!(!off.in_contact && off.wob == 0.0 && off.tob == 0.0 && off.rop == 0.0);
}

#[test]
fn drilling_on_bottom_settles_where_statics_and_the_law_put_it() {
    let p = scenario("drilling", &[]);
    let law = BitRock::new(&p.rock, p.bit.radius);
    // Steady within ~3 s (the torsional time constant J / (c L) is < 1 s).
    let end = run(&p, 8.0, 1000).pop().expect("samples");
    let s = p.string.top(); // the one section of the collar
    let area = PI / 4.0 * (s.outer_diameter.powi(2) - s.inner_diameter.powi(2));
    let weight = s.density * area * s.length * p.gravity;
    let omega = end.bodies.last().expect("bodies").omega;
    // Axial balance at constant ROP (no acceleration, no axial drag here):
    // the rock carries what the hook does not. The collar's own axial
    // oscillation has decayed; 1e-6 of the weight is far above roundoff.
    assert!(
        close(end.wob, weight - end.hook_load, 1e-6),
        "WOB {} vs {}",
        end.wob,
        weight - end.hook_load
    );
    // Torsional balance: surface torque = TOB + mud drag c L Omega.
    let drag = p.mud.torsional_drag * s.length * omega;
    assert!(
        close(end.surface_torque, end.tob + drag, 1e-6),
        "{} vs {} + {drag}",
        end.surface_torque,
        end.tob
    );
    // The law at the simulated WOB and speed.
    let (torque, rop, _) = closed_form(&law, end.wob, omega);
    assert!(close(end.tob, torque, 1e-6), "TOB {} vs {torque}", end.tob);
    assert!(close(end.rop, rop, 1e-6), "ROP {} vs {rop}", end.rop);
    // The figures docs/model.md quotes, to the digits it quotes.
    let doc = std::fs::read_to_string("docs/model.md").expect("docs/model.md");
    let quoted = format!(
        "WOB = {:.2} kN, TOB = {:.2} kN m, {:.1} rad/s and\n  ROP = {:.1} mm/s ({:.0} m/h)",
        end.wob / 1e3,
        end.tob / 1e3,
        omega,
        end.rop * 1e3,
        end.rop * 3600.0
    );
    assert!(
        doc.contains(&quoted),
        "docs/model.md does not quote the run: {quoted}"
    );
}
