//! The bit's 6x6 Schur complement factorized: LU with partial pivoting,
//! nalgebra's `LU` step for step (the same pivots, the same operations in
//! the same order, so the same bits), written out for the fixed size.
//!
//! Why not nalgebra's `LU` itself: it is written for any shape, and for a
//! 6x6 its views, iterators, permutation sequence and bounds checks cost
//! several times the arithmetic; a spinning bit's block is refactorized
//! every few steps and solved at every evaluation (`docs/performance.md`,
//! 2026-12-24, second part). The test below holds this to nalgebra's
//! results bit for bit, pivoting, zeros and singular matrices included.

use nalgebra::{Matrix6, Vector6};

/// A factorized 6x6 matrix P A = L U: L unit lower triangular, U upper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lu6 {
    /// Columns: L's below the diagonal, U's on and above it.
    cols: [[f64; 6]; 6],
    /// The row swapped with row i at step i (i itself for none).
    swaps: [usize; 6],
}

impl Lu6 {
    /// Factorizes `m`; `None` when a column has no non-zero pivot (where
    /// nalgebra's `LU::is_invertible` is false).
    ///
    /// Step i, as nalgebra's `LU::new`: the pivot is the first entry of
    /// largest magnitude on or below the diagonal of column i (`>`, so a NaN
    /// is never chosen over a number); rows i and the pivot's are swapped
    /// in every column; the multipliers are column i below the diagonal
    /// times 1/pivot; each later column loses multiplier x its row-i entry.
    pub fn new(m: &Matrix6<f64>) -> Option<Lu6> {
        let mut lu = Lu6 {
            cols: [[0.0; 6]; 6],
            swaps: [0, 1, 2, 3, 4, 5],
        };
        for (j, col) in lu.cols.iter_mut().enumerate() {
            for (i, e) in col.iter_mut().enumerate() {
                *e = m[(i, j)];
            }
        }
        // Each step with its column a constant, so that its loops unroll.
        let ok = lu.eliminate::<0>()
            && lu.eliminate::<1>()
            && lu.eliminate::<2>()
            && lu.eliminate::<3>()
            && lu.eliminate::<4>()
            && lu.eliminate::<5>();
        ok.then_some(lu)
    }

    /// Step I of the elimination; false for a zero pivot.
    #[inline(always)]
    fn eliminate<const I: usize>(&mut self) -> bool {
        let a = &mut self.cols;
        let mut piv = I;
        let mut largest = a[I][I].abs();
        for (r, e) in a[I].iter().enumerate().skip(I + 1) {
            if e.abs() > largest {
                largest = e.abs();
                piv = r;
            }
        }
        let diag = a[I][piv];
        if diag == 0.0 {
            return false;
        }
        self.swaps[I] = piv;
        if piv != I {
            for col in a.iter_mut() {
                col.swap(I, piv);
            }
        }
        let inv = 1.0 / diag;
        let (done, later) = a.split_at_mut(I + 1);
        let multipliers = &mut done[I][I + 1..];
        for l in multipliers.iter_mut() {
            *l *= inv;
        }
        for col in later {
            let p = col[I];
            for (e, l) in col[I + 1..].iter_mut().zip(multipliers.iter()) {
                *e -= p * l;
            }
        }
        true
    }

    /// Solves A x = b (nalgebra's `LU::solve`: the swaps in order, forward
    /// with L's unit diagonal, back with U's).
    pub fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let mut x = [b[0], b[1], b[2], b[3], b[4], b[5]];
        for (i, &piv) in self.swaps.iter().enumerate() {
            x.swap(i, piv);
        }
        for (i, col) in self.cols.iter().enumerate().take(5) {
            let (done, rest) = x.split_at_mut(i + 1);
            let c = done[i];
            for (e, l) in rest.iter_mut().zip(&col[i + 1..]) {
                *e -= c * l;
            }
        }
        for (i, col) in self.cols.iter().enumerate().rev() {
            let (above, at) = x.split_at_mut(i);
            let c = at[0] / col[i];
            at[0] = c;
            for (e, u) in above.iter_mut().zip(&col[..i]) {
                *e -= c * u;
            }
        }
        Vector6::from_column_slice(&x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Matrices of every kind the bit's block can be: dense random ones of
    /// mixed scales (most need row swaps), with exact zeros and repeated
    /// magnitudes (ties between pivots), with a NaN, and singular ones.
    fn cases() -> Vec<Matrix6<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let mut out = Vec::new();
        for k in 0..4000 {
            let scale = 10f64.powi(rng.random_range(-6..7));
            let mut m = Matrix6::from_fn(|_, _| rng.random_range(-1.0..1.0) * scale);
            match k % 8 {
                1 => m
                    .iter_mut()
                    .filter(|_| rng.random_bool(0.5))
                    .for_each(|e| *e = 0.0),
                2 => m.iter_mut().for_each(|e| *e = (*e * 4.0 / scale).round()),
                3 => m += Matrix6::identity() * 10.0 * scale,
                4 => m.column_mut(rng.random_range(0..6)).fill(0.0),
                5 => m[(rng.random_range(0..6), rng.random_range(0..6))] = f64::NAN,
                6 => {
                    let c = m.column(1) * 3.0;
                    m.set_column(4, &c);
                }
                _ => {}
            }
            out.push(m);
        }
        out
    }

    fn same_bits(a: &Vector6<f64>, b: &Vector6<f64>) -> bool {
        a.iter()
            .zip(b.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
    }

    #[test]
    fn factors_and_solves_as_nalgebras_lu_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut solved, mut singular, mut swapped) = (0, 0, 0);
        for m in cases() {
            let reference = m.lu();
            let lu = Lu6::new(&m);
            assert_eq!(lu.is_some(), reference.is_invertible(), "{m}");
            let Some(lu) = lu else {
                singular += 1;
                continue;
            };
            swapped += usize::from(lu.swaps.iter().enumerate().any(|(i, &p)| p != i));
            for _ in 0..3 {
                let b = Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
                let expected = reference.solve(&b).expect("invertible");
                let got = lu.solve(&b);
                assert!(same_bits(&got, &expected), "{m}\n{b}\n{got} != {expected}");
            }
            solved += 1;
        }
        // The cases reach every path: solves, singular columns, pivoting.
        assert!(solved > 3000 && singular > 400 && swapped > 2500);
    }
}
