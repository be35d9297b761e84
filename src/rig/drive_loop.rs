//! The top drive's own sampled speed loop (the quill's inertia, the motor's
//! torque lag and a PI sampled once per step, exactly as
//! `TopDrive::update` and the step apply them): its spectral radius, and
//! the gains it is stable for, which the parameters are checked against.
//!
//! With x = (quill speed, motor torque, integral) at the start of a step,
//! a = 1 - exp(-h / tau) and e = -Omega (a zero setpoint), one step is
//!   I' = I + i h e,   T' = T + a (p e + I' - T),   Omega' = Omega + h T' / J,
//! a linear map x' = A x; the loop is stable when every eigenvalue of A
//! lies in the unit disc. The string is left out: next to the drive's
//! thousands of kg m^2 the top pipe segment is a few kg m^2 on a soft
//! spring, so at the frequencies where too high a gain goes unstable (near
//! the step's Nyquist frequency) the quill turns alone. The string's slow
//! torsional modes are the design rules' business (docs/rig.md).

use nalgebra::Matrix3;

use super::top_drive::PiGains;

/// The loop's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveLoop {
    /// Inertia the drive turns (kg m^2): its own and the top body's.
    pub inertia: f64,
    /// Torque lag (s, 0: none) and the step (s).
    pub torque_time_constant: f64,
    pub time_step: f64,
}

impl DriveLoop {
    fn lag(&self) -> f64 {
        if self.torque_time_constant > 0.0 {
            1.0 - (-self.time_step / self.torque_time_constant).exp()
        } else {
            1.0
        }
    }

    /// The step's map A of (quill speed, motor torque, integral).
    pub fn matrix(&self, g: PiGains) -> Matrix3<f64> {
        let (h, a) = (self.time_step, self.lag());
        let b = h / self.inertia;
        // Each gain acts on e = -Omega; the integral is updated first.
        let k = a * (g.p + g.i * h);
        Matrix3::new(
            1.0 - b * k,
            b * (1.0 - a),
            b * a,
            -k,
            1.0 - a,
            a,
            -g.i * h,
            0.0,
            1.0,
        )
    }

    /// The largest modulus of A's eigenvalues (< 1: stable).
    pub fn spectral_radius(&self, g: PiGains) -> f64 {
        self.matrix(g)
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// Whether every mode decays. Without an integral gain the integral's
    /// mode sits exactly at 1 (it holds, it does not grow) and the other
    /// two decide. No margin: near the stable edge at small steps the
    /// modes decay by only 1e-8 per step, so any margin would move it.
    pub fn is_stable(&self, g: PiGains) -> bool {
        if !(g.p.is_finite() && g.i.is_finite()) {
            return false;
        }
        if g.i == 0.0 {
            let m = self.matrix(g).fixed_view::<2, 2>(0, 0).into_owned();
            return m.complex_eigenvalues().iter().all(|z| z.norm() < 1.0);
        }
        self.spectral_radius(g) < 1.0
    }

    /// The proportional gains the loop is stable for with integral gain `i`:
    /// (lowest, highest) in N m s/rad, or `None` if no P is. With I > 0 the
    /// lower end is about tau I (Routh-Hurwitz on J tau s^3 + J s^2 + P s + I
    /// as h goes to 0); the upper end is set by the step and the lag
    /// (2 J / h with no lag).
    pub fn p_range(&self, i: f64) -> Option<(f64, f64)> {
        let scale = self.inertia / self.time_step;
        let stable = |p: f64| self.is_stable(PiGains { p, i });
        // A log grid from 1e-12 to 1e3 times J / h finds the stable band...
        let grid: Vec<f64> = (0..=300)
            .map(|k| scale * 10f64.powf(-12.0 + 0.05 * k as f64))
            .collect();
        let first = grid.iter().position(|&p| stable(p))?;
        let last = first + grid[first..].iter().take_while(|&&p| stable(p)).count() - 1;
        // ...and bisection its edges.
        let lo = if i == 0.0 || first == 0 {
            0.0
        } else {
            edge(grid[first - 1], grid[first], stable)
        };
        let hi = match grid.get(last + 1) {
            Some(&above) => edge(above, grid[last], stable),
            None => f64::INFINITY,
        };
        Some((lo, hi))
    }

    /// The largest integral gain stable with proportional gain `p` (N m/rad),
    /// or `None` if P is unstable even without one.
    pub fn max_i(&self, p: f64) -> Option<f64> {
        let stable = |i: f64| self.is_stable(PiGains { p, i });
        if !stable(0.0) {
            return None;
        }
        let mut above = self.inertia / (self.time_step * self.time_step);
        for _ in 0..200 {
            if !stable(above) {
                return Some(edge(above, 0.0, stable));
            }
            above *= 2.0;
        }
        Some(f64::INFINITY)
    }

    /// The largest `x` in (0, `given`] for which `gains(x)` is stable, the
    /// family being stable as x goes to 0 (a bandwidth, a damping factor).
    pub fn max_scale(&self, given: f64, gains: impl Fn(f64) -> PiGains) -> f64 {
        edge(given, 0.0, |x| self.is_stable(gains(x)))
    }
}

/// Bisects between an unstable and a stable value to the boundary (the
/// stable side of it, to 1e-12 relative).
fn edge(mut unstable: f64, mut stable_at: f64, stable: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (unstable + stable_at);
        if mid == unstable || mid == stable_at {
            break;
        }
        if stable(mid) {
            stable_at = mid;
        } else {
            unstable = mid;
        }
        if (unstable - stable_at).abs() <= 1e-12 * stable_at.abs().max(unstable.abs()) {
            break;
        }
    }
    stable_at
}

#[cfg(test)]
mod tests {
    use super::*;

    const J: f64 = 2500.0;

    #[test]
    fn with_no_lag_a_proportional_loop_is_stable_up_to_2_j_over_h() {
        // Omega' = (1 - h p / J) Omega: |1 - h p / J| < 1.
        let l = DriveLoop {
            inertia: J,
            torque_time_constant: 0.0,
            time_step: 1e-3,
        };
        let (lo, hi) = l.p_range(0.0).expect("stable band");
        assert_eq!(lo, 0.0);
        assert!((hi / (2.0 * J / 1e-3) - 1.0).abs() < 1e-9, "{hi}");
    }

    #[test]
    fn with_a_lag_the_lowest_stable_p_tends_to_tau_i_as_the_step_shrinks() {
        // Continuous loop J tau s^3 + J s^2 + P s + I: stable iff P > tau I.
        let (tau, i) = (0.01, 1.0e5);
        let l = DriveLoop {
            inertia: J,
            torque_time_constant: tau,
            time_step: 1e-6,
        };
        let (lo, hi) = l.p_range(i).expect("stable band");
        // The sampling's delay of h / 2 adds about h / tau relative.
        assert!((lo / (tau * i) - 1.0).abs() < 1e-3, "{lo}");
        assert!(hi > 1e3 * lo);
        // And the integral gain's bound with that P is the same line.
        let p = 2.0 * tau * i;
        let imax = l.max_i(p).expect("P alone is stable");
        assert!((imax / (p / tau) - 1.0).abs() < 1e-3, "{imax}");
    }

    #[test]
    fn the_design_gains_of_the_default_drive_are_well_inside_the_band() {
        let l = DriveLoop {
            inertia: J,
            torque_time_constant: 0.01,
            time_step: 1e-3,
        };
        let wb = 10.0;
        let g = PiGains {
            p: J * wb,
            i: J * wb * wb / 4.0,
        };
        assert!(l.spectral_radius(g) < 1.0);
        let (lo, hi) = l.p_range(g.i).expect("stable band");
        assert!(lo < g.p && g.p < hi);
    }
}
