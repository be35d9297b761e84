//! The friction law of wall contact: Coulomb friction with a Stribeck decay
//! from the static to the dynamic coefficient, regularised at small sliding
//! speed so that the implicit step sees a smooth force.
//!
//! F = -mu(v) N v / sqrt(v^2 + v_r^2), mu(v) = mu_d + (mu_s - mu_d) exp(-(v/v_s)^2),
//! with v the sliding velocity of the contact point (a vector in the wall's
//! tangent plane), N >= 0 the normal force, v_r the regularisation speed.
//! Below v_r sticking is a stiff viscous law (slope mu_s N / v_r); above it
//! the force is Coulomb's to within (v_r/v)^2 / 2. A set-valued (exact)
//! stick would need a complementarity solve in every Newton iteration; the
//! regularised law keeps the quasi-Newton iteration of `dynamics::solver`
//! smooth, and at the default v_r = 0.02 m/s its slope stays well inside
//! what a 1 ms step resolves (docs/model.md, "Wall contact").

use nalgebra::Vector3;

/// Coefficients of the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionLaw {
    /// Sliding (dynamic) and static coefficients (static >= dynamic).
    pub dynamic: f64,
    pub static_: f64,
    /// Speed over which mu falls from static to dynamic (m/s).
    pub stribeck_velocity: f64,
    /// Regularisation speed v_r (m/s).
    pub regularisation: f64,
}

impl FrictionLaw {
    /// The coefficient at sliding speed `v` (m/s, >= 0).
    pub fn coefficient(&self, v: f64) -> f64 {
        self.dynamic + self.decay(v)
    }

    /// The Stribeck part of the coefficient, (mu_s - mu_d) exp(-(v/v_s)^2).
    pub(crate) fn decay(&self, v: f64) -> f64 {
        if self.static_ == self.dynamic {
            // No Stribeck part (the wells' wall friction): (mu_s - mu_d) is
            // +0 and so is the product for any finite exponential, which
            // is then not worth its time in every support's evaluation.
            return 0.0;
        }
        let r = v / self.stribeck_velocity;
        (self.static_ - self.dynamic) * (-r * r).exp()
    }

    /// g = mu(v) N / w (F = -g slide), with the decay it used, 1 / w and
    /// 1 / w^2, w^2 = v^2 + v_r^2 (one division: every wall contact
    /// evaluates this at every Newton iteration).
    fn weight(&self, normal: f64, v: f64) -> (f64, f64, f64, f64) {
        let decay = self.decay(v);
        let vr = self.regularisation;
        let inv_w = 1.0 / (v * v + vr * vr).sqrt();
        (
            (self.dynamic + decay) * normal * inv_w,
            decay,
            inv_w,
            inv_w * inv_w,
        )
    }

    /// The friction force for normal force `normal` (N, >= 0) and sliding
    /// velocity `slide` (m/s).
    pub fn force(&self, normal: f64, slide: &Vector3<f64>) -> Vector3<f64> {
        let v = slide.norm();
        if normal <= 0.0 || v == 0.0 {
            return Vector3::zeros();
        }
        -slide * self.weight(normal, v).0
    }

    /// [`force`](Self::force) with the parts of its slope in the wall's
    /// plane: F = -g(v) slide with g = mu(v) N / w, w = sqrt(v^2 + v_r^2),
    /// so that -dF/d(slide) = g (I - n n^T) + v g'(v) s^ s^T within the
    /// plane of normal n (s^ the slide's direction; g' = N mu' / w -
    /// g v / w^2). Returns (F, g, v g', s^).
    pub fn force_and_slope(
        &self,
        normal: f64,
        slide: &Vector3<f64>,
    ) -> (Vector3<f64>, f64, f64, Vector3<f64>) {
        if normal <= 0.0 {
            return (Vector3::zeros(), 0.0, 0.0, Vector3::zeros());
        }
        let v = slide.norm();
        let (g, decay, inv_w, inv_w2) = self.weight(normal, v);
        if v == 0.0 {
            return (Vector3::zeros(), g, 0.0, Vector3::zeros());
        }
        let vs = self.stribeck_velocity;
        let dmu = decay * (-2.0 * (v / vs) / vs);
        let dg = normal * dmu * inv_w - g * v * inv_w2;
        (-slide * g, g, v * dg, slide * (1.0 / v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn law() -> FrictionLaw {
        FrictionLaw {
            dynamic: 0.2,
            static_: 0.3,
            stribeck_velocity: 0.1,
            regularisation: 0.01,
        }
    }

    #[test]
    fn the_slope_is_the_forces_derivative_in_the_wall_plane() {
        // Finite differences of the force against the slope, in the plane
        // of normal n, where it sticks, in the Stribeck range and sliding
        // fast: central differences of step 1e-7 m/s are good to about
        // 1e-6 of the slope.
        let n = Vector3::new(0.6, 0.8, 0.0);
        let (e1, e2) = (Vector3::new(-0.8, 0.6, 0.0), Vector3::z());
        for slide in [
            Vector3::zeros(),
            e1 * 0.004 + e2 * 0.003,
            e1 * 0.05 - e2 * 0.12,
            e1 * 1.5 + e2 * 0.2,
        ] {
            let (_, g, vdg, dir) = law().force_and_slope(1000.0, &slide);
            let k = (Matrix3::identity() - n * n.transpose()) * g + dir * dir.transpose() * vdg;
            for d in [e1, e2] {
                let h = 1e-7;
                let fd = -(law().force(1000.0, &(slide + d * h))
                    - law().force(1000.0, &(slide - d * h)))
                    / (2.0 * h);
                let got = k * d;
                let scale = 0.3 * 1000.0 / 0.01;
                assert!(
                    (got - fd).amax() < 1e-6 * scale,
                    "{slide:?}, {d:?}: {got:?} vs {fd:?}"
                );
            }
            // Nothing along the normal.
            assert!((k * n).amax() < 1e-9 * k.amax(), "{k:?}");
        }
    }

    #[test]
    fn fast_sliding_is_coulomb_with_the_dynamic_coefficient_against_the_motion() {
        let f = law().force(1000.0, &Vector3::new(2.0, 0.0, 0.0));
        // (v_r/v)^2/2 = 1.25e-5 of regularisation, exp(-400) of Stribeck.
        assert!((f.x + 200.0).abs() < 200.0 * 2e-5, "{f:?}");
        assert_eq!((f.y, f.z), (0.0, 0.0));
    }

    #[test]
    fn near_zero_speed_it_is_a_viscous_law_of_the_static_slope_and_never_pushes_without_contact() {
        let v = 1e-6;
        let f = law().force(1000.0, &Vector3::new(0.0, v, 0.0));
        let slope = 0.3 * 1000.0 / 0.01;
        assert!((f.y + slope * v).abs() < 1e-6 * slope * v, "{f:?}");
        assert_eq!(
            law().force(0.0, &Vector3::new(1.0, 0.0, 0.0)),
            Vector3::zeros()
        );
        assert_eq!(
            law().force(-5.0, &Vector3::new(1.0, 0.0, 0.0)),
            Vector3::zeros()
        );
    }

    /// Without a Stribeck part (static = dynamic) the force and its
    /// slope are the full law's bit for bit: the skipped term is
    /// (mu_s - mu_d) exp(-(v/v_s)^2) = +0 exactly.
    #[test]
    fn coulomb_without_stribeck_is_the_full_law() {
        let flat = FrictionLaw {
            static_: 0.2,
            ..law()
        };
        let full = |v: f64, slide: &Vector3<f64>| {
            let r = v / flat.stribeck_velocity;
            let decay = (flat.static_ - flat.dynamic) * (-r * r).exp();
            let inv_w = 1.0 / (v * v + flat.regularisation * flat.regularisation).sqrt();
            let g = (flat.dynamic + decay) * 1000.0 * inv_w;
            let dmu = decay * (-2.0 * (v / flat.stribeck_velocity) / flat.stribeck_velocity);
            let dg = 1000.0 * dmu * inv_w - g * v * (inv_w * inv_w);
            (-slide * g, g, v * dg, slide * (1.0 / v))
        };
        let bits = |v: &Vector3<f64>| v.map(f64::to_bits);
        for slide in [
            Vector3::new(1e-6, 0.0, 0.0),
            Vector3::new(0.004, -0.003, 0.0),
            Vector3::new(0.05, 0.0, -0.12),
            Vector3::new(-1.5, 0.2, 0.0),
        ] {
            let (f, g, vdg, dir) = flat.force_and_slope(1000.0, &slide);
            let (wf, wg, wvdg, wdir) = full(slide.norm(), &slide);
            assert_eq!(bits(&f), bits(&wf), "{slide:?}");
            assert_eq!(bits(&dir), bits(&wdir), "{slide:?}");
            assert_eq!((g.to_bits(), vdg.to_bits()), (wg.to_bits(), wvdg.to_bits()));
            assert_eq!(bits(&flat.force(1000.0, &slide)), bits(&wf), "{slide:?}");
        }
    }

    #[test]
    fn the_coefficient_falls_from_static_to_dynamic() {
        let l = law();
        assert_eq!(l.coefficient(0.0), 0.3);
        assert!((l.coefficient(0.1) - (0.2 + 0.1 * (-1.0f64).exp())).abs() < 1e-15);
        assert!(l.coefficient(0.05) > l.coefficient(0.1));
    }
}
