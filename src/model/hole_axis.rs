//! The hole's axis as the dynamic model uses it in a curved hole: the
//! survey's point and tangent at any measured depth (straight on above the
//! surface and below the last station), true vertical depth, the
//! projection of a point onto the axis, the hole's own frame (high side),
//! and the string's reference configuration laid along it.

use nalgebra::{UnitQuaternion, Vector3};

use crate::well::Survey;

/// A point of the hole's axis with its tangent (pointing down the hole).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisFrame {
    pub md: f64,
    pub point: Vector3<f64>,
    pub tangent: Vector3<f64>,
}

impl AxisFrame {
    /// A point's coordinate along the hole (m, up positive, -md at this
    /// frame's point: the vertical hole's z) measured up the tangent here,
    /// and the rate of a velocity `u` along it.
    #[inline]
    pub fn along(&self, p: &Vector3<f64>, u: &Vector3<f64>) -> (f64, f64) {
        let up = -self.tangent;
        (-self.md + up.dot(&(p - self.point)), up.dot(u))
    }

    /// The part of `d` across the axis.
    #[inline]
    pub fn across(&self, d: &Vector3<f64>) -> Vector3<f64> {
        d - self.tangent * self.tangent.dot(d)
    }
}

/// The axis of a hole that is not vertical all the way.
#[derive(Debug, Clone, PartialEq)]
pub struct HoleAxis {
    survey: Survey,
}

impl HoleAxis {
    pub fn new(survey: Survey) -> HoleAxis {
        HoleAxis { survey }
    }

    /// The axis's point at measured depth `md` (above the surface, on
    /// straight up along the first station's direction).
    pub fn point(&self, md: f64) -> Vector3<f64> {
        if md < 0.0 {
            self.survey.tangent(0.0) * md
        } else {
            self.survey.position(md)
        }
    }

    /// The unit tangent at `md`, pointing down the hole.
    pub fn tangent(&self, md: f64) -> Vector3<f64> {
        self.survey.tangent(md.max(0.0))
    }

    pub fn frame(&self, md: f64) -> AxisFrame {
        if md < 0.0 {
            return AxisFrame {
                md,
                point: self.point(md),
                tangent: self.tangent(md),
            };
        }
        let (point, tangent) = self.survey.frame(md);
        AxisFrame { md, point, tangent }
    }

    /// True vertical depth below the top of the hole at `md` (m).
    pub fn tvd(&self, md: f64) -> f64 {
        -self.point(md).z
    }

    /// The frame at the foot of the perpendicular from `p` to the axis (in
    /// closed form on the survey's arcs, see [`Survey::foot`]); `guess`, a
    /// measured depth near the foot, is where the search for its interval
    /// starts.
    pub fn project(&self, p: &Vector3<f64>, guess: f64) -> AxisFrame {
        let (md, point, tangent) = self.survey.foot(p, guess);
        AxisFrame { md, point, tangent }
    }

    /// [`project`](Self::project) with the search starting in the survey's
    /// interval `start`, and the interval the foot is in (see
    /// [`Survey::foot_from`]): the same frame for any start.
    pub fn project_from(&self, p: &Vector3<f64>, start: usize) -> (AxisFrame, usize) {
        let (md, point, tangent, i) = self.survey.foot_from(p, start);
        (AxisFrame { md, point, tangent }, i)
    }

    /// The survey interval that holds measured depth `md`.
    pub fn interval(&self, md: f64) -> usize {
        self.survey.interval(md)
    }

    /// The hole's frame at `md`: x the high side (the direction across the
    /// axis that points most nearly up; north where the hole is vertical),
    /// y = x cross the tangent (east where vertical), z up the hole.
    pub fn high_side_frame(&self, md: f64) -> [Vector3<f64>; 3] {
        let t = self.tangent(md);
        let up = Vector3::z() - t * t.z;
        let x = if up.norm() < 1e-9 {
            Vector3::x()
        } else {
            up.normalize()
        };
        [x, x.cross(&t), -t]
    }

    /// The reference configuration of bodies cut at the measured depths
    /// `tops` (each body's top, then the string's bottom): every body a
    /// straight chord of the axis, its top hinge on the bottom hinge of the
    /// one above, its z axis up the chord; each orientation the one above
    /// turned by the least rotation between their axes (so the string is
    /// laid in untwisted). Returns each body's geometric centre and
    /// orientation.
    pub fn lay_out(&self, tops: &[f64]) -> Vec<(Vector3<f64>, UnitQuaternion<f64>)> {
        let mut out = Vec::with_capacity(tops.len().saturating_sub(1));
        let mut top = self.point(tops[0]);
        let mut q = UnitQuaternion::identity();
        let mut axis = Vector3::z();
        for w in tops.windows(2) {
            let length = w[1] - w[0];
            let chord = self.point(w[1]) - top;
            let up = -chord.normalize();
            let turn = UnitQuaternion::rotation_between(&axis, &up)
                .unwrap_or_else(UnitQuaternion::identity);
            q = turn * q;
            axis = up;
            let bottom = top - up * length;
            out.push(((top + bottom) * 0.5, q));
            top = bottom;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::well::Station;

    fn build_and_hold() -> HoleAxis {
        let st = |md: f64, inc: f64| Station {
            md,
            inclination: inc.to_radians(),
            azimuth: 30f64.to_radians(),
        };
        HoleAxis::new(
            Survey::new(
                vec![
                    st(0.0, 0.0),
                    st(300.0, 0.0),
                    st(900.0, 50.0),
                    st(2000.0, 50.0),
                ],
                10.0,
            )
            .expect("survey"),
        )
    }

    #[test]
    fn a_point_off_the_axis_projects_to_the_foot_of_its_perpendicular() {
        let axis = build_and_hold();
        for md in [100.0, 450.0, 899.0, 1500.0] {
            let f = axis.frame(md);
            let [hs, right, _] = axis.high_side_frame(md);
            let p = f.point + hs * 0.03 - right * 0.05;
            // The foot is found to rounding (1e-9 m at 2000 m) from a guess
            // a step's travel off and from one 500 m off alike.
            for guess in [md + 0.01, md + 500.0] {
                let g = axis.project(&p, guess);
                assert!((g.md - md).abs() < 1e-9, "md {md}: found {}", g.md);
            }
            let g = axis.project(&p, md);
            assert!((f.across(&(p - g.point)).norm() - 0.03f64.hypot(0.05)).abs() < 1e-9);
        }
    }

    #[test]
    fn the_laid_out_string_is_a_chain_of_chords_without_twist() {
        let axis = build_and_hold();
        let tops: Vec<f64> = (0..=120).map(|k| k as f64 * 10.0).collect();
        let bodies = axis.lay_out(&tops);
        for (k, w) in bodies.windows(2).enumerate() {
            let (c0, q0) = w[0];
            let (c1, q1) = w[1];
            // The hinges meet: bottom of one on the top of the next (to the
            // rounding of 120 quaternion products, 1e-9 rad on a 5 m arm).
            let gap =
                (c0 - q0 * Vector3::new(0.0, 0.0, 5.0)) - (c1 + q1 * Vector3::new(0.0, 0.0, 5.0));
            assert!(gap.norm() < 1e-7, "hinge {k}: gap {}", gap.norm());
            // The relative rotation has no twist about the axis.
            let rel = q0.inverse() * q1;
            assert!(rel.quaternion().k.abs() < 1e-12);
        }
        // Every body's centre lies off the axis by its chord's sagitta,
        // l^2 kappa / 8 (18 mm for 10 m in the build of 50 deg over 600 m).
        let kappa = 50f64.to_radians() / 600.0;
        for (k, (c, _)) in bodies.iter().enumerate() {
            let md = k as f64 * 10.0 + 5.0;
            let f = axis.project(c, md);
            let sagitta = if (300.0..900.0).contains(&md) {
                100.0 * kappa / 8.0
            } else {
                0.0
            };
            let off = f.across(&(c - f.point)).norm();
            assert!(
                (off - sagitta).abs() < 2e-4,
                "body {k}: {off} m off, sagitta {sagitta}"
            );
        }
    }
}
