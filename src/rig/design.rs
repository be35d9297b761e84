//! Design quantities of the string that the speed controllers are tuned
//! with: the torsional impedance of the pipe at the top and the string's
//! lowest torsional mode with the top clamped and the bit free (the
//! stick-slip frequency estimate of Kyllingstad & Nessjøen 2009).

use nalgebra::{DMatrix, SymmetricEigen};

use crate::model::Chain;

/// Torsional characteristic impedance of the top body's pipe,
/// zeta = sqrt(G J i_p) (N m s/rad): the torque a travelling torsional wave
/// carries per unit of angular speed, with i_p the polar inertia per metre
/// (the tool joints' extra mass included, as the chain's bodies carry it).
pub fn torsional_impedance(chain: &Chain) -> f64 {
    let seg = &chain.bodies[0].segment;
    let gj = seg.torsional_stiffness * seg.length;
    let ip = seg.polar_inertia / seg.length;
    (gj * ip).sqrt()
}

/// The lowest torsional natural frequency (rad/s) of the chain with its top
/// hinge clamped and the bit free: the bodies' polar inertias on the
/// hinges' torsional springs, body 0 held at its top hinge through its own
/// half segment (stiffness 2 GJ / l).
pub fn clamped_free_torsional_frequency(chain: &Chain) -> f64 {
    let n = chain.body_count();
    let mut k = DMatrix::<f64>::zeros(n, n);
    k[(0, 0)] = 2.0 * chain.bodies[0].segment.torsional_stiffness;
    for (j, hinge) in chain.hinges.iter().enumerate() {
        let kt = hinge.k_torsional;
        k[(j, j)] += kt;
        k[(j + 1, j + 1)] += kt;
        k[(j, j + 1)] -= kt;
        k[(j + 1, j)] -= kt;
    }
    // Symmetric form M^-1/2 K M^-1/2 of the generalised problem K x = w^2 M x.
    let s: Vec<f64> = chain
        .bodies
        .iter()
        .map(|b| 1.0 / b.segment.polar_inertia.sqrt())
        .collect();
    let a = DMatrix::from_fn(n, n, |i, j| s[i] * k[(i, j)] * s[j]);
    let lowest = SymmetricEigen::new(a)
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    lowest.max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    #[test]
    fn a_uniform_string_has_the_quarter_wave_mode_and_the_tube_impedance() {
        // The thesis collar: 60 m, 30 bodies. Fixed-free bar: w = pi c / (2 L).
        let p = Params::default();
        let chain = Chain::new(&p);
        let s = &chain.bodies[0].section;
        let c = s.torsional_wave_speed();
        let exact = std::f64::consts::PI * c / (2.0 * chain.length);
        let w = clamped_free_torsional_frequency(&chain);
        // A lumped chain of N bodies lowers the first mode by about
        // (pi / 4N)^2 / 6 relative; 30 bodies: 1e-4, well inside 0.1 %.
        assert!((w / exact - 1.0).abs() < 1e-3, "{w} vs {exact}");
        // zeta = J_p sqrt(G rho) for a plain tube.
        let zeta = s.polar_moment * (s.shear_modulus * s.mass_density).sqrt();
        assert!((torsional_impedance(&chain) / zeta - 1.0).abs() < 1e-12);
    }

    #[test]
    fn an_inertia_at_the_bit_lowers_the_mode_as_the_pendulum_equation_says() {
        // A fixed-free bar with a lumped inertia J_end at its free end:
        // (w L / c) tan(w L / c) = J_bar / J_end. With J_end = J_bar,
        // x tan x = 1 gives x = 0.860 333 6.
        let p = Params::default();
        let mut chain = Chain::new(&p);
        let w0 = clamped_free_torsional_frequency(&chain);
        let last = chain.bodies.len() - 1;
        let jp =
            chain.length * chain.bodies[0].segment.polar_inertia / chain.bodies[0].segment.length;
        chain.bodies[last].segment.polar_inertia += jp;
        let w1 = clamped_free_torsional_frequency(&chain);
        // An end inertia equal to the pipe's: x tan x = 1, x = 0.8603.
        let c = chain.bodies[0].section.torsional_wave_speed();
        let exact = 0.860_333_6 * c / chain.length;
        assert!(w1 < w0);
        // The lumped end inertia sits at the last body's centre, l / 2 above
        // the bar's end: the bar it loads is shorter by l / (2 L), which
        // bounds the first-order error (1.7 % here; 0.45 % is seen).
        let l = chain.bodies[last].segment.length;
        assert!(
            (w1 / exact - 1.0).abs() < l / (2.0 * chain.length),
            "{w1} vs {exact}"
        );
    }
}
