//! The Newton predictor: each body's velocity change over the next step,
//! extrapolated from its last three.
//!
//! Two models, chosen per body and per kind (translation, rotation) by
//! which would have predicted the last step better:
//! - a linear trend, d_next = 2 d_1 - d_2 (for a smooth motion at w it
//!   misses by the second difference of d, (w h)^2 times d's amplitude,
//!   i.e. (w h)^3 times the velocity's);
//! - a linear trend plus a step-to-step alternation,
//!   d_next = d_1 + d_2 - d_3, exact for a + b k + c (-1)^k. The implicit
//!   midpoint rule is not L-stable: a stiff component (w h >> 1, e.g. the
//!   torsion of the top two 0.2 m bodies of a 300-body chain, w h ~ 30)
//!   is carried as a slowly decaying oscillation at the step rate, which the
//!   linear trend mispredicts by four times its amplitude.
//!
//! The predictor only sets the Newton iteration's starting point: the step's
//! result is the converged solution either way, to the tolerance.

use nalgebra::Vector3;

/// The last three velocity changes of one body's translation or rotation,
/// and which model predicts it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DeltaHistory {
    last: Vector3<f64>,
    prev: Vector3<f64>,
    prev2: Vector3<f64>,
    alternating: bool,
}

impl DeltaHistory {
    fn linear(&self) -> Vector3<f64> {
        self.last * 2.0 - self.prev
    }

    fn alternating(&self) -> Vector3<f64> {
        self.last + self.prev - self.prev2
    }

    /// The predicted velocity change of the next step, for a step of the
    /// same length as the last.
    #[inline]
    pub fn predict(&self) -> Vector3<f64> {
        if self.alternating {
            self.alternating()
        } else {
            self.linear()
        }
    }

    /// The velocity change of the last step.
    pub fn last(&self) -> Vector3<f64> {
        self.last
    }

    /// Records the step just taken and picks the model for the next.
    #[inline]
    pub fn push(&mut self, actual: Vector3<f64>) {
        let miss_linear = amax(&(actual - self.linear()));
        let miss_alternating = amax(&(actual - self.alternating()));
        self.alternating = miss_alternating < miss_linear;
        self.prev2 = self.prev;
        self.prev = self.last;
        self.last = actual;
    }
}

/// The largest absolute component, as nalgebra's `amax` folds it (the
/// same comparisons in the same order, so the same result, NaN included),
/// written out: nalgebra's generic fold stays a loop with a branch per
/// component in the commit's per-body loop.
#[inline(always)]
pub fn amax(v: &Vector3<f64>) -> f64 {
    let larger = |a: f64, b: f64| if a >= b { a } else { b };
    larger(larger(v.x.abs(), v.y.abs()), v.z.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `amax` is nalgebra's, on signed values, ties, zeros and NaN in
    /// every position.
    #[test]
    fn amax_is_nalgebras() {
        let values = [0.0, -0.0, 1.0, -1.0, 2.5, -3.0, f64::NAN, f64::INFINITY];
        for &x in &values {
            for &y in &values {
                for &z in &values {
                    let v = Vector3::new(x, y, z);
                    assert_eq!(amax(&v).to_bits(), v.amax().to_bits(), "{v:?}");
                }
            }
        }
    }

    /// Feeds the sequence for `steps` steps; returns the history and the
    /// largest miss of its predictions once it has three values.
    fn feed(seq: impl Fn(f64) -> f64, steps: usize) -> (DeltaHistory, f64) {
        let mut h = DeltaHistory::default();
        let mut miss = 0.0_f64;
        for k in 0..steps {
            let actual = Vector3::new(seq(k as f64), 0.0, 0.0);
            if k >= 4 {
                miss = miss.max((h.predict() - actual).amax());
            }
            h.push(actual);
        }
        (h, miss)
    }

    /// A linear trend plus an alternation is predicted exactly (to
    /// rounding of numbers of order 10), which the linear model misses by
    /// four times the alternation's amplitude.
    #[test]
    fn trend_plus_step_rate_alternation_is_predicted_exactly() {
        let seq = |k: f64| 1.0 + 0.1 * k + 0.5 * if k % 2.0 == 0.0 { 1.0 } else { -1.0 };
        let (h, miss) = feed(seq, 40);
        assert!(h.alternating);
        assert!(miss < 1e-12, "missed by {miss}");
    }

    /// A smooth sampled sine keeps the linear model, whose miss is the
    /// second difference, at most (w h)^2 for unit amplitude (the
    /// alternating model's would be twice that); 1 % over for the
    /// higher-order terms, (w h)^4 / 12.
    #[test]
    fn smooth_motion_keeps_the_linear_trend() {
        let wh = 0.1;
        let (h, miss) = feed(|k| (wh * k).sin(), 200);
        assert!(!h.alternating);
        assert!(miss < 1.01 * wh * wh, "missed by {miss}");
    }
}
