//! Rock-bit interaction at the bit: the thesis's resistant torque with a
//! harmonic of the bit angle (4.2.8), and a unilateral bit-rock contact with
//! the Detournay & Defourny (1992) cutting/friction law as used by Richard,
//! Germay & Detournay (2007):
//!
//! W = W_c + W_f,  T = T_c + T_f,
//! W_c = zeta eps a d,  T_c = eps a^2 d / 2      (cutting, d = depth of cut per revolution)
//! W_f <= sigma a l,    T_f = mu gamma a W_f / 2  (friction at the wear flats)
//!
//! The wear flats carry the weight on bit up to sigma a l; the rest cuts, at
//! depth of cut d = W_c / (zeta eps a), and the hole bottom advances at
//! ROP = d Omega / (2 pi). The weight on bit is the force of a stiff,
//! damped, unilateral contact between the bit face and the hole bottom.

use crate::params::{Rock, ThesisTorque};

/// Bit-rock law parameters, in the units of [`Rock`].
#[derive(Debug, Clone, PartialEq)]
pub struct BitRock {
    pub radius: f64,
    pub epsilon: f64,
    pub zeta: f64,
    pub sigma: f64,
    pub wearflat: f64,
    pub mu: f64,
    /// Velocity weakening: dynamic coefficient and weakening speed (rad/s).
    pub weakening: Option<(f64, f64)>,
    pub gamma: f64,
    pub contact_stiffness: f64,
    pub contact_damping: f64,
    pub regularization_speed: f64,
}

/// What the bit-rock law gives for one step (evaluated at the step's midpoint).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BitRockState {
    /// Weight on bit (N, upward force of the rock on the bit, >= 0).
    pub wob: f64,
    /// Torque on bit (N m, resisting positive rotation when positive).
    pub tob: f64,
    /// Rate of penetration (m/s, hole bottom moving down when positive).
    pub rop: f64,
    /// Depth of cut per revolution the weight on bit sustains (m).
    pub depth_of_cut: f64,
    pub in_contact: bool,
    /// The law's slopes, for the iteration matrix: -d WOB / d(bit
    /// height) and -d WOB / d(bit velocity), with the hole bottom's
    /// advance over the step solved with them (N/m and N s/m, >= 0; while
    /// cutting the contact in series with the cutting, k / (1 + alpha K)).
    pub contact_stiffness: f64,
    pub contact_damping: f64,
    /// d TOB / d Omega at the bit's height and velocity (N m s/rad).
    pub tob_slope: f64,
    /// d TOB / d WOB at the bit's speed (m): what the bit's axial motion
    /// does to its torque, through the weight.
    pub tob_per_wob: f64,
    /// d WOB / d Omega at the bit's height and velocity (N s/rad): a
    /// faster bit cuts the same advance thinner.
    pub wob_slope: f64,
}

impl BitRock {
    pub fn new(rock: &Rock, radius: f64) -> BitRock {
        BitRock {
            radius,
            epsilon: rock.intrinsic_specific_energy,
            zeta: rock.cutting_force_ratio,
            sigma: rock.contact_strength,
            wearflat: rock.wearflat_length,
            mu: rock.friction_coefficient,
            weakening: rock.velocity_weakening,
            gamma: rock.bit_geometry,
            contact_stiffness: rock.contact_stiffness,
            contact_damping: rock.contact_damping,
            regularization_speed: rock.regularization_speed,
        }
    }

    /// The law with the rock's strength (intrinsic specific energy and
    /// contact strength) and the wear flats' friction coefficients scaled
    /// by the given factors (a formation change, a friction change).
    pub fn scaled(&self, strength: f64, friction: f64) -> BitRock {
        BitRock {
            epsilon: self.epsilon * strength,
            sigma: self.sigma * strength,
            mu: self.mu * friction,
            weakening: self.weakening.map(|(mu_d, w)| (mu_d * friction, w)),
            ..self.clone()
        }
    }

    /// d ROP / d WOB while cutting at bit speed `omega` (Detournay:
    /// Omega / (2 pi zeta eps a); (m/s) / N).
    pub fn drillability(&self, omega: f64) -> f64 {
        omega.abs() / (2.0 * std::f64::consts::PI * self.zeta * self.epsilon * self.radius)
    }

    /// Largest force the wear flats carry, sigma a l (N).
    pub fn friction_capacity(&self) -> f64 {
        self.sigma * self.radius * self.wearflat
    }

    /// Contact, cutting and friction over one step of length `h`.
    ///
    /// `z_bit`, `v_bit`: height and vertical velocity of the bit face at the
    /// midpoint; `omega`: bit rotation speed; `hole_bottom`: hole bottom at
    /// the start of the step. The hole bottom's advance over the step is
    /// solved implicitly with the contact (the cutting process is a stiff
    /// dashpot in series with the contact spring at high speed).
    pub fn evaluate(
        &self,
        z_bit: f64,
        v_bit: f64,
        omega: f64,
        hole_bottom: f64,
        h: f64,
    ) -> BitRockState {
        let (k, c) = (self.contact_stiffness, self.contact_damping);
        let wf_max = self.friction_capacity();
        let cut_coeff = self.zeta * self.epsilon * self.radius;
        // ROP = alpha (W - W_f,max) while cutting, alpha = Omega / (2 pi zeta eps a).
        let alpha = if omega > 0.0 {
            omega / (2.0 * std::f64::consts::PI * cut_coeff)
        } else {
            0.0
        };
        // The contact's stiffness over the step, K = k h / 2 + c: the hole
        // bottom advances against it.
        let stiff = k * h / 2.0 + c;
        let rop = if alpha > 0.0 {
            let drive = alpha * (k * (hole_bottom - z_bit) - c * v_bit - wf_max);
            (drive / (1.0 + alpha * stiff)).max(0.0)
        } else {
            0.0
        };
        let hole_mid = hole_bottom - h / 2.0 * rop;
        let penetration = hole_mid - z_bit;
        let penetration_rate = -rop - v_bit;
        let raw = k * penetration + c * penetration_rate;
        let in_contact = penetration > 0.0 && raw > 0.0;
        let wob = if in_contact { raw } else { 0.0 };
        let rop = if in_contact { rop } else { 0.0 };
        let w_friction = wob.min(wf_max);
        let w_cut = wob - w_friction;
        // The depth of cut the weight on bit sustains; the torque both
        // cutting and friction resist rotation with is set by the weight on
        // bit, not by speed (the E-S diagram), so both fade through zero
        // speed with the same smooth sign. The rock only advances while the
        // bit turns forward (ROP above).
        let depth_of_cut = w_cut / cut_coeff;
        let (sign, dsign) = smooth_sign(omega, self.regularization_speed);
        let t_cut = self.epsilon * self.radius * self.radius * depth_of_cut / 2.0;
        let (mu, dmu) = self.friction(omega);
        let t_friction = mu * self.gamma * self.radius * w_friction / 2.0;
        let dt_friction = dmu * self.gamma * self.radius * w_friction / 2.0;
        // The slopes. While cutting, W = W_f,max + E / (1 + alpha K) (E the
        // contact's excess over the wear flats' capacity): the contact is
        // in series with the cutting, and alpha grows with Omega,
        // d W / d Omega = -K ROP / ((1 + alpha K) Omega). The extra
        // weight cuts (T_c = a W_c / (2 zeta)); below the wear flats'
        // capacity it rubs (T_f = mu gamma a W_f / 2).
        let (series, wob_slope, tob_per_wob) = if !in_contact {
            (0.0, 0.0, 0.0)
        } else if rop > 0.0 {
            let s = 1.0 / (1.0 + alpha * stiff);
            (s, -stiff * rop * s / omega, self.radius / (2.0 * self.zeta))
        } else if wob < wf_max {
            (1.0, 0.0, mu * self.gamma * self.radius / 2.0)
        } else {
            (1.0, 0.0, self.radius / (2.0 * self.zeta))
        };
        BitRockState {
            wob,
            tob: (t_cut + t_friction) * sign,
            rop,
            depth_of_cut,
            in_contact,
            contact_stiffness: k * series,
            contact_damping: c * series,
            tob_slope: (t_cut + t_friction) * dsign
                + dt_friction * sign
                + tob_per_wob * sign * wob_slope,
            tob_per_wob: tob_per_wob * sign,
            wob_slope,
        }
    }

    /// The wear flats' friction coefficient at bit speed `omega` and its
    /// derivative: constant, or velocity weakening mu_d + (mu_s - mu_d)
    /// exp(-|omega| / w_v) (static > dynamic makes the torque fall with
    /// speed: negative damping, the stick-slip driver).
    pub fn friction(&self, omega: f64) -> (f64, f64) {
        match self.weakening {
            None => (self.mu, 0.0),
            Some((mu_d, w_v)) => {
                let e = (-omega.abs() / w_v).exp();
                (
                    mu_d + (self.mu - mu_d) * e,
                    -(self.mu - mu_d) * e / w_v * omega.signum(),
                )
            }
        }
    }
}

/// tanh(omega / w0) and its derivative: a friction sign that is smooth
/// through zero speed.
pub fn smooth_sign(omega: f64, w0: f64) -> (f64, f64) {
    let s = (omega / w0).tanh();
    (s, (1.0 - s * s) / w0)
}

/// The thesis's resistant torque (N m) and its slope d T / d Omega at sim
/// time `t`, bit angle `phi` and speed `omega`.
pub fn thesis_torque(tt: &ThesisTorque, w0: f64, t: f64, phi: f64, omega: f64) -> (f64, f64) {
    if t < tt.start_time {
        return (0.0, 0.0);
    }
    let magnitude = tt.mean + tt.amplitude * (tt.harmonic as f64 * phi).sin();
    let (sign, dsign) = smooth_sign(omega, w0);
    (magnitude * sign, magnitude.abs() * dsign)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(weakening: Option<(f64, f64)>) -> BitRock {
        let p = crate::params::Params::default();
        let mut rock = p.rock.clone();
        rock.velocity_weakening = weakening;
        BitRock::new(&rock, 0.1)
    }

    /// The bit pressed on the rock with its wear flats loaded to half their
    /// capacity (all friction, no cutting), turning at `omega`.
    fn torque(b: &BitRock, omega: f64) -> BitRockState {
        let wob = 0.5 * b.friction_capacity();
        let z = -wob / b.contact_stiffness;
        b.evaluate(z, 0.0, omega, 0.0, 1e-3)
    }

    /// The slopes the law reports are its derivatives, by central
    /// differences, while cutting (the contact in series with the
    /// cutting: the weight's stiffness k / (1 + alpha K), a third of k
    /// here) and while only rubbing (below the wear flats' capacity):
    /// -dW/dz, -dW/dv, dW/dOmega, dT/dOmega, and dT/dz = (dT/dW) dW/dz,
    /// dT/dv = (dT/dW) dW/dv. Differences of 1e-7 relative step are good
    /// to about 1e-6 of each slope on these smooth branches.
    #[test]
    fn the_slopes_are_the_laws_derivatives() {
        let b = law(Some((0.4, 5.0)));
        let h = 6e-3;
        let wf = b.friction_capacity();
        let cutting = -(3.0 * wf) / b.contact_stiffness;
        let rubbing = -(0.5 * wf) / b.contact_stiffness;
        for (z, v, omega, what) in [
            (cutting, -0.01, 12.0, "cutting"),
            (rubbing, 0.001, 3.0, "rubbing"),
        ] {
            let at = |z: f64, v: f64, w: f64| b.evaluate(z, v, w, 0.0, h);
            let s = at(z, v, omega);
            assert!(s.in_contact, "{what}");
            assert_eq!(s.rop > 0.0, what == "cutting", "{what}: rop {}", s.rop);
            let d = |f: &dyn Fn(f64) -> f64, x: f64, step: f64| {
                (f(x + step) - f(x - step)) / (2.0 * step)
            };
            let (dz, dv, dw) = (1e-7 * z.abs(), 1e-7, 1e-7 * omega);
            let checks = [
                (
                    "-dW/dz",
                    -d(&|z| at(z, v, omega).wob, z, dz),
                    s.contact_stiffness,
                ),
                (
                    "-dW/dv",
                    -d(&|v| at(z, v, omega).wob, v, dv),
                    s.contact_damping,
                ),
                ("dW/dOmega", d(&|w| at(z, v, w).wob, omega, dw), s.wob_slope),
                ("dT/dOmega", d(&|w| at(z, v, w).tob, omega, dw), s.tob_slope),
                (
                    "dT/dz",
                    d(&|z| at(z, v, omega).tob, z, dz),
                    -s.tob_per_wob * s.contact_stiffness,
                ),
                (
                    "dT/dv",
                    d(&|v| at(z, v, omega).tob, v, dv),
                    -s.tob_per_wob * s.contact_damping,
                ),
            ];
            for (name, fd, got) in checks {
                let scale = fd.abs().max(1e-9 * s.contact_stiffness.abs());
                assert!(
                    (got - fd).abs() <= 1e-5 * scale,
                    "{what}: {name} {got} vs {fd}"
                );
            }
            if what == "cutting" {
                let k = b.contact_stiffness;
                assert!(
                    s.contact_stiffness < 0.5 * k,
                    "in series: {} of {k}",
                    s.contact_stiffness
                );
                assert!(s.wob_slope < 0.0, "a faster bit cuts thinner");
            }
        }
    }

    #[test]
    fn velocity_weakening_falls_from_static_to_dynamic_and_is_off_by_default() {
        let constant = law(None);
        let weak = law(Some((0.4, 1.0)));
        let wf = 0.5 * constant.friction_capacity();
        let t = |mu: f64| mu * constant.gamma * constant.radius * wf / 2.0;
        // Well above the regularisation speed (0.2 rad/s): the sign is 1.
        let slow = torque(&weak, 2.0);
        let fast = torque(&weak, 50.0);
        let mu_at = |w: f64| 0.4 + (0.6 - 0.4) * (-w).exp();
        assert!(
            (slow.tob / t(mu_at(2.0)) - 1.0).abs() < 1e-3,
            "{}",
            slow.tob
        );
        assert!((fast.tob / t(0.4) - 1.0).abs() < 1e-3);
        assert!(
            slow.tob > fast.tob,
            "static above dynamic: the torque falls with speed"
        );
        // Negative slope between (the destabilising part), matching a
        // finite difference.
        let (a, b) = (torque(&weak, 3.0), torque(&weak, 3.0 + 1e-6));
        let fd = (b.tob - a.tob) / 1e-6;
        assert!(
            a.tob_slope < 0.0 && (a.tob_slope / fd - 1.0).abs() < 1e-4,
            "{} vs {fd}",
            a.tob_slope
        );
        // Off, the coefficient is the one given at every speed.
        for w in [2.0, 50.0] {
            assert!((torque(&constant, w).tob / t(0.6) - 1.0).abs() < 1e-3);
        }
    }
}
