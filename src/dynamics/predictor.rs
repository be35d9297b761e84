//! The Newton predictor: each body's velocity change over the next step,
//! extrapolated from its last four.
//!
//! Three models, each exact for its class of sequences d_k:
//! - a quadratic trend, d_next = 3 d_1 - 3 d_2 + d_3 (for a smooth motion
//!   at w it misses by the third difference of d, (w h)^3 times d's
//!   amplitude);
//! - a linear or a quadratic trend plus a step-to-step alternation,
//!   d_next = d_1 + d_2 - d_3 (exact for a + b k + c (-1)^k) and
//!   d_next = 2 d_1 - 2 d_3 + d_4 (for a + b k + c k^2 + e (-1)^k). The
//!   implicit midpoint rule is not L-stable: a stiff component (w h >> 1,
//!   e.g. the torsion of the top two 0.2 m bodies of a 300-body chain,
//!   w h ~ 30, or a pipe body's tilt against its hinges' shear) is carried
//!   as a slowly decaying oscillation at the step rate, which a trend
//!   alone mispredicts by four times its amplitude.
//!
//! (A linear trend, 2 d_1 - d_2, the predictor's first model, was a fourth:
//! with or without it every measured run's iterations per step were the
//! same to 0.01.)
//!
//! Each of a body's six components (three of its velocity, three of its
//! angular velocity) takes the model with the least recent misses for
//! that component: the sum of its absolute misses over the past steps,
//! each step's weighed [`MISS_DECAY`] times the one after it. One body's
//! components need not share a model: a pipe body lying on the wall spins
//! smoothly while its tilt rings at the step rate against its hinges.
//!
//! The predictor only sets the Newton iteration's starting point: the step's
//! result is the converged solution either way, to the tolerance.
//! Measured (docs/performance.md, "2026-12-22 (second sitting)"): against
//! a linear trend with or without alternation chosen per body by the last
//! step's miss, the reference well's iterations per step at 6 ms fall
//! 1.67 -> 1.19 (whirl), 1.56 -> 1.14 (drilling), 1.20 -> 1.02 (rotating
//! off bottom), 1.33 -> 1.07 (stick-slip); the 30- and 300-body default
//! chains' 1.07 -> 1.04 and 1.18 -> 1.06.

use nalgebra::Vector3;
use wide::{f64x4, CmpLt};

use super::lanes::{window, window_mut, LANES};

/// How many models a component chooses among (see the module's doc).
const MODELS: usize = 3;

/// The weight of a step's miss against the next step's in a model's
/// score: a memory of about 1 / (1 - 0.85) ~ 7 steps, so one step's
/// accident (a contact made, the friction's direction turning) does not
/// flip a component's model, and a change of regime does within a few
/// steps. 0.75 to 0.9 gave the same iterations on the reference wells;
/// 0.3 and 0.5 more, and the last step's miss alone (0) the most.
pub const MISS_DECAY: f64 = 0.85;

/// The least score: a model that predicts a component exactly (a body
/// at rest, a component that stays zero) would otherwise decay its score
/// into the subnormal range within ~4400 steps, where each multiplication
/// costs a hundred cycles and more; scores this small are all equal (the
/// first model takes the component).
const SCORE_FLOOR: f64 = 1e-300;

/// One component of every body, padded to whole lanes.
type Column = Vec<f64>;

/// Every body's last four velocity changes of one kind (translation, or
/// rotation in the body frame), each model's score and the prediction for
/// the next step, by component, four bodies to a SIMD lane: the choice is
/// data-dependent per component, and in lanes it is a blend, not a
/// branch, with all four lanes of each vector in use.
#[derive(Debug, Clone, PartialEq)]
pub struct Predictor {
    /// The four last changes as a ring: slot `(head + j) % 4` holds
    /// d_(j+1).
    d: [[Column; 3]; 4],
    head: usize,
    /// Each model's decayed sum of misses (in the order of `models`).
    score: [[Column; 3]; MODELS],
    /// The predicted change of the next step.
    next: [Column; 3],
    /// The step just taken, written by [`set`](Self::set) (or through
    /// [`actual_mut`](Self::actual_mut)) before
    /// [`push`](Self::push) records it.
    actual: [Column; 3],
}

/// The three models' predictions from d_1..d_4: linear trend with
/// alternation, quadratic trend, quadratic trend with alternation.
#[inline(always)]
fn models(d1: f64x4, d2: f64x4, d3: f64x4, d4: f64x4) -> [f64x4; MODELS] {
    let (two, three) = (f64x4::splat(2.0), f64x4::splat(3.0));
    [
        d1 + d2 - d3,
        d1 * three - d2 * three + d3,
        d1 * two - d3 * two + d4,
    ]
}

impl Predictor {
    /// No history for `bodies` bodies: every prediction zero.
    pub fn new(bodies: usize) -> Predictor {
        let column = || vec![0.0; bodies.div_ceil(LANES) * LANES];
        let three = || [column(), column(), column()];
        Predictor {
            d: [three(), three(), three(), three()],
            head: 0,
            score: [three(), three(), three()],
            next: three(),
            actual: three(),
        }
    }

    /// The predicted velocity change of body `i`'s next step, for a step
    /// of the same length as the last.
    #[inline]
    pub fn predict(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.next[0][i], self.next[1][i], self.next[2][i])
    }

    /// The velocity change of body `i`'s last step.
    pub fn last(&self, i: usize) -> Vector3<f64> {
        let d1 = &self.d[self.head];
        Vector3::new(d1[0][i], d1[1][i], d1[2][i])
    }

    /// The predicted changes of the first `n` bodies, by component.
    #[inline]
    pub fn next(&self, n: usize) -> [&[f64]; 3] {
        let [x, y, z] = &self.next;
        [&x[..n], &y[..n], &z[..n]]
    }

    /// Where the first `n` bodies' changes of the step just taken are
    /// written, by component (as [`set`](Self::set) writes one body's).
    #[inline]
    pub fn actual_mut(&mut self, n: usize) -> [&mut [f64]; 3] {
        let [x, y, z] = &mut self.actual;
        [&mut x[..n], &mut y[..n], &mut z[..n]]
    }

    /// Writes body `i`'s velocity change over the step just taken (all
    /// bodies', then [`push`](Self::push)).
    #[inline]
    pub fn set(&mut self, i: usize, actual: Vector3<f64>) {
        for c in 0..3 {
            self.actual[c][i] = actual[c];
        }
    }

    /// Records the step just taken ([`set`](Self::set) for every body):
    /// scores each model by its miss of it, and predicts the next step
    /// with each component's least-scored model (the first of equals).
    pub fn push(&mut self) {
        let slot = |j: usize| (self.head + j) % 4;
        let (s1, s2, s3, s4) = (slot(0), slot(1), slot(2), slot(3));
        let (decay, floor) = (f64x4::splat(MISS_DECAY), f64x4::splat(SCORE_FLOOR));
        // Every column as whole lanes cut to the same count first, so the
        // loop indexes them without a bounds check per load and store
        // (`lanes::window`; with `lanes::lane`'s range checks, a third of
        // the loop's instructions, their lengths reloaded from the stack).
        let count = self.actual[0].len() / LANES;
        for c in 0..3 {
            let [d1, d2, d3, d4] = [s1, s2, s3, s4].map(|s| window(&self.d[s][c], 0, count));
            let actual = window(&self.actual[c], 0, count);
            let [sc0, sc1, sc2] = &mut self.score;
            let scores = [
                window_mut(&mut sc0[c], 0, count),
                window_mut(&mut sc1[c], 0, count),
                window_mut(&mut sc2[c], 0, count),
            ];
            let next = window_mut(&mut self.next[c], 0, count);
            for j in 0..count {
                let load = |a: &[[f64; LANES]]| f64x4::new(a[j]);
                let (a, p1, p2, p3) = (load(actual), load(d1), load(d2), load(d3));
                let m = models(p1, p2, p3, load(d4));
                let mut s = [f64x4::ZERO; MODELS];
                for k in 0..MODELS {
                    s[k] = (f64x4::new(scores[k][j]) * decay + (a - m[k]).abs()).max(floor);
                }
                let n = models(a, p1, p2, p3);
                let (mut best, mut pick) = (s[0], n[0]);
                for k in 1..MODELS {
                    let take = s[k].cmp_lt(best);
                    best = take.blend(s[k], best);
                    pick = take.blend(n[k], pick);
                }
                next[j] = pick.to_array();
                for k in 0..MODELS {
                    scores[k][j] = s[k].to_array();
                }
            }
        }
        // The oldest slot takes the new change and becomes d_1.
        std::mem::swap(&mut self.d[s4], &mut self.actual);
        self.head = s4;
    }

    /// Which model each component of body `i` takes (indices into
    /// `models`).
    #[cfg(test)]
    fn picks(&self, i: usize) -> [usize; 3] {
        let mut picks = [0; 3];
        for (c, pick) in picks.iter_mut().enumerate() {
            let score = |k: usize| self.score[k][c][i];
            *pick = (1..MODELS).fold(0, |b, k| if score(k) < score(b) { k } else { b });
        }
        picks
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

    /// Feeds the three sequences (one per component) to body 1 of three
    /// for `steps` steps (bodies 0 and 2 get their negatives, which must
    /// not disturb it); returns the predictor and body 1's largest miss
    /// by component once the models' scores have settled (after 20 steps).
    fn feed(seq: [&dyn Fn(f64) -> f64; 3], steps: usize) -> (Predictor, [f64; 3]) {
        let mut h = Predictor::new(3);
        let mut miss = [0.0_f64; 3];
        for k in 0..steps {
            let x = k as f64;
            let actual = Vector3::new(seq[0](x), seq[1](x), seq[2](x));
            if k >= 20 {
                let p = h.predict(1);
                for c in 0..3 {
                    miss[c] = miss[c].max((p[c] - actual[c]).abs());
                }
                assert_eq!(h.predict(0), -p);
            }
            h.set(0, -actual);
            h.set(1, actual);
            h.set(2, -actual);
            h.push();
            assert_eq!(h.last(1), actual);
        }
        (h, miss)
    }

    fn sign(k: f64) -> f64 {
        if k % 2.0 == 0.0 {
            1.0
        } else {
            -1.0
        }
    }

    /// Each model's class of sequences is predicted exactly (to rounding
    /// of numbers of order 10) once its score has settled: a linear trend
    /// plus an alternation, which a trend alone misses by four times the
    /// alternation's amplitude (2 here), and a quadratic trend with and
    /// without one, which the linear trend with alternation misses by
    /// twice the quadratic coefficient (0.02) at least.
    #[test]
    fn each_models_sequences_are_predicted_exactly() {
        let linear_alternating = |k: f64| 1.0 + 0.1 * k + 0.5 * sign(k);
        let quadratic = |k: f64| 1.0 + 0.1 * k + 0.01 * k * k;
        let quadratic_alternating = |k: f64| quadratic(k) + 0.5 * sign(k);
        let (h, miss) = feed(
            [&linear_alternating, &quadratic, &quadratic_alternating],
            40,
        );
        assert!(miss.iter().all(|&m| m < 1e-11), "missed by {miss:?}");
        assert_eq!(
            h.picks(1)[2],
            2,
            "only the quadratic trend with alternation fits z"
        );
    }

    /// A smooth sampled sine takes a trend without alternation: the
    /// quadratic's miss is the third difference, at most (2 sin(w h / 2))^3
    /// < (w h)^3 for unit amplitude (a linear trend's would be ten times
    /// that, (w h)^2); the alternating models' about twice the trends'.
    #[test]
    fn smooth_motion_takes_the_quadratic_trend() {
        let wh = 0.1;
        let sine = |k: f64| (wh * k).sin();
        let (h, miss) = feed([&sine, &sine, &sine], 200);
        assert_eq!(h.picks(1), [1; 3]);
        assert!(miss[0] < wh * wh * wh, "missed by {}", miss[0]);
    }

    /// One body's components choose their models apart: a smooth x, a
    /// y alternating at the step rate about a trend and a quadratic z are
    /// each predicted as well as alone. One model for the three would miss
    /// y by 2 (a trend without alternation) or x by twice its third
    /// difference and z by 0.02 (one with).
    #[test]
    fn each_component_takes_its_own_model() {
        let wh = 0.1;
        let sine = |k: f64| (wh * k).sin();
        let alternating = |k: f64| 1.0 + 0.1 * k + 0.5 * sign(k);
        let quadratic = |k: f64| 1.0 + 0.1 * k + 0.01 * k * k;
        let (_, miss) = feed([&sine, &alternating, &quadratic], 200);
        assert!(miss[0] < wh * wh * wh, "x missed by {}", miss[0]);
        assert!(miss[1] < 1e-10, "y missed by {}", miss[1]);
        assert!(miss[2] < 1e-10, "z missed by {}", miss[2]);
    }
}
