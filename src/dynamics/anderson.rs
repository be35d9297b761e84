//! Anderson acceleration (type II) of the Newton fixed-point iteration
//! x <- x + f(x), f = -S^-1 R(x): mixes the last few corrections so that
//! directions where the constant iteration matrix S is a poor model of the
//! Jacobian (strong spin-lateral or damping couplings it leaves out) still
//! converge. Deterministic: the same iterates give the same mixing.

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector, Vector3};

/// Anderson mixer over vectors of a fixed dimension, with weights defining
/// the inner product (mass-weighted, so velocities and angular velocities
/// are compared as kinetic energies).
#[derive(Debug, Clone)]
pub struct Anderson {
    depth: usize,
    weights: Vec<f64>,
    x_prev: Vec<f64>,
    f_prev: Vec<f64>,
    has_prev: bool,
    dx: VecDeque<Vec<f64>>,
    df: VecDeque<Vec<f64>>,
    /// The mix's correction sum dX gamma + dF gamma, per unknown.
    corr: Vec<f64>,
}

impl Anderson {
    pub fn new(weights: Vec<f64>, depth: usize) -> Anderson {
        let n = weights.len();
        Anderson {
            depth,
            weights,
            x_prev: vec![0.0; n],
            f_prev: vec![0.0; n],
            has_prev: false,
            dx: VecDeque::with_capacity(depth),
            df: VecDeque::with_capacity(depth),
            corr: Vec::with_capacity(n),
        }
    }

    /// Forgets the history (at the start of each step).
    pub fn reset(&mut self) {
        self.has_prev = false;
        while let Some(v) = self.dx.pop_front() {
            drop(v);
        }
        self.df.clear();
    }

    /// Replaces `x` by the next iterate given the correction `f` at `x`.
    pub fn update(&mut self, x: &mut [f64], f: &[f64]) {
        if self.has_prev {
            let (mut dx, mut df) = if self.dx.len() == self.depth {
                (
                    self.dx.pop_front().unwrap_or_default(),
                    self.df.pop_front().unwrap_or_default(),
                )
            } else {
                (Vec::with_capacity(x.len()), Vec::with_capacity(x.len()))
            };
            dx.clear();
            dx.extend(x.iter().zip(&self.x_prev).map(|(a, b)| a - b));
            df.clear();
            df.extend(f.iter().zip(&self.f_prev).map(|(a, b)| a - b));
            self.dx.push_back(dx);
            self.df.push_back(df);
        }
        self.x_prev.copy_from_slice(x);
        self.f_prev.copy_from_slice(f);
        self.has_prev = true;
        let m = self.df.len();
        if m == 0 {
            for (xi, fi) in x.iter_mut().zip(f) {
                *xi += fi;
            }
            return;
        }
        // Normal equations of min |f - dF gamma|_W (m <= depth, tiny).
        let w = &self.weights;
        let dot = |a: &[f64], b: &[f64]| -> f64 {
            a.iter().zip(b).zip(w).map(|((p, q), wi)| p * q * wi).sum()
        };
        let g = DMatrix::from_fn(m, m, |i, j| dot(&self.df[i], &self.df[j]));
        let rhs = DVector::from_fn(m, |i, _| dot(&self.df[i], f));
        let trace = g.trace();
        if !(trace > 0.0 && trace.is_finite()) {
            for (xi, fi) in x.iter_mut().zip(f) {
                *xi += fi;
            }
            return;
        }
        let g = g + DMatrix::identity(m, m) * (1e-10 * trace);
        let gamma = g.lu().solve(&rhs).unwrap_or_else(|| DVector::zeros(m));
        // Per unknown k, corr_k = sum over i (in order, from 0) of
        // gamma_i (dx_ik + df_ik); summed history by history so that each
        // pass runs down whole arrays.
        let n = x.len();
        self.corr.clear();
        self.corr.resize(n, 0.0);
        let corr = &mut self.corr;
        for ((gi, dx), df) in gamma.iter().zip(&self.dx).zip(&self.df) {
            for ((c, a), b) in corr.iter_mut().zip(&dx[..n]).zip(&df[..n]) {
                *c += gi * (a + b);
            }
        }
        for ((xi, fi), c) in x.iter_mut().zip(f).zip(corr.iter()) {
            *xi += fi - c;
        }
    }
}

/// Writes per body the two 3-vectors `f(i)` as 6 consecutive numbers of
/// `out` (the flat unknown vector the mixer works on).
pub fn pack(out: &mut [f64], f: impl Fn(usize) -> (Vector3<f64>, Vector3<f64>)) {
    for (i, chunk) in out.chunks_exact_mut(6).enumerate() {
        let (a, b) = f(i);
        chunk[..3].copy_from_slice(a.as_slice());
        chunk[3..].copy_from_slice(b.as_slice());
    }
}

/// Hands per body the two 3-vectors held in `x` to `f`.
pub fn unpack(x: &[f64], mut f: impl FnMut(usize, Vector3<f64>, Vector3<f64>)) {
    for (i, v) in x.chunks_exact(6).enumerate() {
        f(
            i,
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anderson_converges_a_linear_iteration_that_plain_iteration_does_not() {
        // x <- x + f, f = b - A x with eigenvalues of A at 0.5 and 2.5: the
        // plain iteration diverges (|1 - 2.5| > 1); Anderson converges.
        let a = [[1.5, 1.0], [1.0, 1.5]];
        let b = [1.0, 2.0];
        let mut acc = Anderson::new(vec![1.0, 1.0], 3);
        let mut x = [0.0, 0.0];
        for _ in 0..12 {
            let f = [
                b[0] - a[0][0] * x[0] - a[0][1] * x[1],
                b[1] - a[1][0] * x[0] - a[1][1] * x[1],
            ];
            acc.update(&mut x, &f);
        }
        // Exact solution (-0.4, 1.6); Anderson(3) on a 2-d linear problem
        // converges to round-off within a few iterations.
        assert!(
            (x[0] + 0.4).abs() < 1e-9 && (x[1] - 1.6).abs() < 1e-9,
            "{x:?}"
        );
    }
}
