//! Maps from rotation vectors to unit quaternions used by the integrator
//! and the static solver: the exact exponential map and the Cayley map.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Cayley map: the unit quaternion (1, th/2) normalised, a rotation by
/// 2 atan(|th|/2) about th (second-order accurate, no trigonometry).
#[inline]
pub fn cayley(th: Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(1.0, 0.5 * th.x, 0.5 * th.y, 0.5 * th.z))
}

/// Exponential map: the unit quaternion (cos x, sin x th/|th|), x = |th|/2,
/// of rotation vector `th` (a rotation by exactly |th|). While x is small
/// (x^2 < 1e-3, i.e. up to 60 rad/s at a 1 ms step) cos x and sin(x)/x come
/// from their Taylor series in x^2: the first omitted terms, x^10/10! and
/// x^10/11!, are below 3e-22, far under an ulp, and the quaternion is then
/// unit to rounding with no square root or division (this map runs for
/// every body at every Newton iteration). Up to x^2 < 1e-2 (|th| < 0.2:
/// 150 rpm is 0.094 rad per 6 ms step, which a well's commit turns every
/// body by) the series with one more term each ([`series_long`]: the
/// omitted x^12/12! and x^12/13! below 2.1e-21); beyond, `sin_cos`
/// itself. The short series stays as it was below 1e-3, so every result
/// there is what it was bit for bit. A free spin advances by exactly
/// omega * h per step.
#[inline]
pub fn expmap(th: Vector3<f64>) -> UnitQuaternion<f64> {
    let x2 = 0.25 * th.norm_squared();
    let (c, sinc) = if x2 < SHORT_RANGE {
        (
            1.0 - x2 * (1.0 / 2.0 - x2 * (1.0 / 24.0 - x2 * (1.0 / 720.0 - x2 * (1.0 / 40320.0)))),
            1.0 - x2
                * (1.0 / 6.0 - x2 * (1.0 / 120.0 - x2 * (1.0 / 5040.0 - x2 * (1.0 / 362880.0)))),
        )
    } else if x2 < LONG_RANGE {
        series_long(x2)
    } else {
        cos_sinc(x2)
    };
    let v = th * (0.5 * sinc);
    UnitQuaternion::new_unchecked(Quaternion::new(c, v.x, v.y, v.z))
}

/// Where [`expmap`]'s short series holds (x^2 below it).
pub const SHORT_RANGE: f64 = 1e-3;
/// Where its long series holds.
pub const LONG_RANGE: f64 = 1e-2;

/// cos x and sin(x)/x from x^2 by their series to x^10 (the terms from
/// x^12 on are below 2.1e-21 for x^2 < [`LONG_RANGE`]).
#[inline(always)]
pub fn series_long(x2: f64) -> (f64, f64) {
    (
        1.0 - x2
            * (1.0 / 2.0
                - x2 * (1.0 / 24.0
                    - x2 * (1.0 / 720.0 - x2 * (1.0 / 40320.0 - x2 * (1.0 / 3628800.0))))),
        1.0 - x2
            * (1.0 / 6.0
                - x2 * (1.0 / 120.0
                    - x2 * (1.0 / 5040.0 - x2 * (1.0 / 362880.0 - x2 * (1.0 / 39916800.0))))),
    )
}

/// cos x and sin(x)/x from x^2, out of line: inlined, LLVM treats the
/// `sin_cos` intrinsic as free of side effects and hoists it above the
/// branch of [`expmap`], so every call paid for it (seen: 6 % of a step).
#[cold]
#[inline(never)]
fn cos_sinc(x2: f64) -> (f64, f64) {
    let x = x2.sqrt();
    let (s, c) = x.sin_cos();
    (c, s / x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series branches of `expmap` and its `sin_cos` branch agree with
    /// nalgebra's axis-angle quaternion to a few ulps on both sides of the
    /// switches (|th| = 0.063 and 0.2) and far beyond them, and are unit to rounding.
    /// 4e-16 is two ulps of 1: each component is a few rounded operations.
    #[test]
    fn expmap_is_the_exact_rotation_on_both_sides_of_the_series_switch() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        for mag in [
            0.0, 1e-9, 1e-4, 0.01, 0.0632, 0.0633, 0.064, 0.1, 0.199, 0.2, 0.201, 0.5, 3.0,
        ] {
            let th = axis * mag;
            let q = expmap(th);
            let exact = UnitQuaternion::from_scaled_axis(th);
            let diff = (q.into_inner() - exact.into_inner()).coords.amax();
            assert!(diff < 4e-16, "|th| = {mag}: differs by {diff:e}");
            let unit = (q.into_inner().norm() - 1.0).abs();
            assert!(unit < 4e-16, "|th| = {mag}: norm off by {unit:e}");
        }
    }
}
