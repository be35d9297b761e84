//! O(N) direct solvers for the chain's iteration matrix: a scalar
//! tridiagonal system (axial, torsional) and a 2x2-block tridiagonal system
//! (each lateral plane: displacement and tilt of every body).
//!
//! nalgebra has dense and sparse-free factorizations only; a serial chain in
//! maximal coordinates has a (block-)tridiagonal symmetric positive definite
//! matrix, for which block Thomas elimination (no pivoting needed) is O(N)
//! and exact. It is written here for that reason.

use nalgebra::{Matrix2, Vector2};

/// Symmetric tridiagonal matrix: `diag[i]`, and `off[i]` coupling i and i+1.
#[derive(Debug, Clone, PartialEq)]
pub struct Tridiagonal {
    pub diag: Vec<f64>,
    pub off: Vec<f64>,
}

impl Tridiagonal {
    pub fn zeros(n: usize) -> Self {
        Tridiagonal {
            diag: vec![0.0; n],
            off: vec![0.0; n.saturating_sub(1)],
        }
    }

    /// Adds `s * [1 -1; -1 1]` between i and i+1.
    pub fn add_link(&mut self, i: usize, s: f64) {
        self.diag[i] += s;
        self.diag[i + 1] += s;
        self.off[i] -= s;
    }

    /// Factorizes (top to bottom).
    pub fn factor(&self) -> Option<TridiagonalLu> {
        let n = self.diag.len();
        let mut pivot = vec![0.0; n];
        let mut lower = vec![0.0; n];
        pivot[0] = self.diag[0];
        for i in 1..n {
            if pivot[i - 1].abs() <= f64::MIN_POSITIVE {
                return None;
            }
            lower[i] = self.off[i - 1] / pivot[i - 1];
            pivot[i] = self.diag[i] - lower[i] * self.off[i - 1];
        }
        if pivot
            .iter()
            .any(|p| !(p.is_finite() && p.abs() > f64::MIN_POSITIVE))
        {
            return None;
        }
        Some(TridiagonalLu {
            inv_pivot: pivot.iter().map(|p| 1.0 / p).collect(),
            lower,
            off: self.off.clone(),
        })
    }
}

/// LDU factors of a [`Tridiagonal`].
#[derive(Debug, Clone, PartialEq)]
pub struct TridiagonalLu {
    inv_pivot: Vec<f64>,
    lower: Vec<f64>,
    off: Vec<f64>,
}

impl TridiagonalLu {
    /// Inverse of the last pivot: the last diagonal entry of the inverse.
    pub fn last_inverse_pivot(&self) -> f64 {
        self.inv_pivot[self.inv_pivot.len() - 1]
    }
}

/// Symmetric block tridiagonal matrix with 2x2 blocks: `diag[i]`, and
/// `off[i]` the block in row i, column i+1 (row i+1, column i is its transpose).
#[derive(Debug, Clone, PartialEq)]
pub struct BlockTridiagonal {
    pub diag: Vec<Matrix2<f64>>,
    pub off: Vec<Matrix2<f64>>,
}

impl BlockTridiagonal {
    pub fn zeros(n: usize) -> Self {
        BlockTridiagonal {
            diag: vec![Matrix2::zeros(); n],
            off: vec![Matrix2::zeros(); n.saturating_sub(1)],
        }
    }

    /// Adds `s * g g^T` for a coupling vector g = (ga on body i, gb on body i+1).
    pub fn add_link(&mut self, i: usize, ga: Vector2<f64>, gb: Vector2<f64>, s: f64) {
        self.diag[i] += s * ga * ga.transpose();
        self.diag[i + 1] += s * gb * gb.transpose();
        self.off[i] += s * ga * gb.transpose();
    }

    /// Adds `s * g g^T` on one body.
    pub fn add_local(&mut self, i: usize, g: Vector2<f64>, s: f64) {
        self.diag[i] += s * g * g.transpose();
    }

    /// Block Thomas factorization.
    pub fn factor(&self) -> Option<BlockTridiagonalLu> {
        let n = self.diag.len();
        let mut inv = Vec::with_capacity(n);
        let mut lower = vec![Matrix2::zeros(); n];
        let mut pivot = self.diag[0];
        inv.push(pivot.try_inverse()?);
        for i in 1..n {
            lower[i] = self.off[i - 1].transpose() * inv[i - 1];
            pivot = self.diag[i] - lower[i] * self.off[i - 1];
            inv.push(pivot.try_inverse()?);
        }
        if inv.iter().any(|m| m.iter().any(|x| !x.is_finite())) {
            return None;
        }
        Some(BlockTridiagonalLu {
            inv,
            lower,
            off: self.off.clone(),
        })
    }
}

/// Factors of a [`BlockTridiagonal`].
#[derive(Debug, Clone, PartialEq)]
pub struct BlockTridiagonalLu {
    inv: Vec<Matrix2<f64>>,
    lower: Vec<Matrix2<f64>>,
    off: Vec<Matrix2<f64>>,
}

impl BlockTridiagonalLu {
    /// Inverse of the last pivot: the last diagonal block of the inverse.
    pub fn last_inverse_pivot(&self) -> Matrix2<f64> {
        self.inv[self.inv.len() - 1]
    }
}

/// One body's rows of the chain's four systems: a right-hand side going
/// in, or a solution coming out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainRow {
    pub plane_x: Vector2<f64>,
    pub plane_y: Vector2<f64>,
    pub axial: f64,
    pub torsion: f64,
}

impl ChainRow {
    pub fn new(plane_x: Vector2<f64>, plane_y: Vector2<f64>, axial: f64, torsion: f64) -> Self {
        ChainRow {
            plane_x,
            plane_y,
            axial,
            torsion,
        }
    }
}

/// The forward-eliminated right-hand sides of the chain's four systems:
/// the two lateral planes (which share one block factor), axial and
/// torsional.
pub struct ChainRhs<'a> {
    pub plane_x: &'a mut [Vector2<f64>],
    pub plane_y: &'a mut [Vector2<f64>],
    pub axial: &'a mut [f64],
    pub torsion: &'a mut [f64],
}

/// The factors of the chain's four systems, eliminated together: each
/// recurrence is a serial chain of dependent multiply-adds (latency bound),
/// so running the four side by side in one loop lets the processor overlap
/// them (the solve took half the time of four separate passes).
///
/// Each sweep carries its last row in registers: read back from the array
/// it had just been stored to, every body's step waited on the store's
/// forwarding (about 5 cycles) besides its own arithmetic. The right-hand
/// side comes in and the solution goes out through closures, so that the
/// caller's loading and unloading run inside the sweeps, in the latency's
/// shadow, instead of as passes of their own.
pub struct ChainFactors<'a> {
    pub lateral: &'a BlockTridiagonalLu,
    pub axial: &'a TridiagonalLu,
    pub torsion: &'a TridiagonalLu,
}

impl ChainFactors<'_> {
    fn check(&self, b: &ChainRhs) -> usize {
        let n = b.axial.len();
        assert!(
            b.plane_x.len() == n
                && b.plane_y.len() == n
                && b.torsion.len() == n
                && self.lateral.inv.len() == n
                && self.axial.inv_pivot.len() == n
                && self.torsion.inv_pivot.len() == n,
            "chain systems of different sizes"
        );
        n
    }

    /// Forward elimination of all four, body `i`'s right-hand side from
    /// `load(i)` (in order, 0 first); the eliminated rows are left in `b`
    /// for [`backward`](Self::backward).
    #[inline]
    pub fn forward(&self, b: ChainRhs, load: impl Fn(usize) -> ChainRow) {
        let n = self.check(&b);
        if n == 0 {
            return;
        }
        // Every array cut to n first (no bounds checks in the loop).
        let (px, py, pz, pt) = (
            &mut b.plane_x[..n],
            &mut b.plane_y[..n],
            &mut b.axial[..n],
            &mut b.torsion[..n],
        );
        let (lower, al, tl) = (
            &self.lateral.lower[..n],
            &self.axial.lower[..n],
            &self.torsion.lower[..n],
        );
        let r = load(0);
        let (mut x, mut y, mut z, mut t) = (r.plane_x, r.plane_y, r.axial, r.torsion);
        (px[0], py[0], pz[0], pt[0]) = (x, y, z, t);
        for i in 1..n {
            let r = load(i);
            let l = lower[i];
            x = r.plane_x - l * x;
            y = r.plane_y - l * y;
            z = r.axial - al[i] * z;
            t = r.torsion - tl[i] * t;
            (px[i], py[i], pz[i], pt[i]) = (x, y, z, t);
        }
    }

    /// Back substitution of all four after [`forward`](Self::forward):
    /// body `i`'s solution to `store(i, row)`, the last body first.
    #[inline]
    pub fn backward(&self, b: ChainRhs, mut store: impl FnMut(usize, ChainRow)) {
        let n = self.check(&b);
        if n == 0 {
            return;
        }
        let k = n - 1;
        let (px, py, pz, pt) = (
            &b.plane_x[..n],
            &b.plane_y[..n],
            &b.axial[..n],
            &b.torsion[..n],
        );
        let (inv, off) = (&self.lateral.inv[..n], &self.lateral.off[..k]);
        let (a, tr) = (self.axial, self.torsion);
        let (a_inv, a_off) = (&a.inv_pivot[..n], &a.off[..k]);
        let (t_inv, t_off) = (&tr.inv_pivot[..n], &tr.off[..k]);
        let mut x = inv[k] * px[k];
        let mut y = inv[k] * py[k];
        let mut z = pz[k] * a_inv[k];
        let mut t = pt[k] * t_inv[k];
        store(k, ChainRow::new(x, y, z, t));
        for i in (0..k).rev() {
            let (m, o) = (inv[i], off[i]);
            x = m * (px[i] - o * x);
            y = m * (py[i] - o * y);
            z = (pz[i] - a_off[i] * z) * a_inv[i];
            t = (pt[i] - t_off[i] * t) * t_inv[i];
            store(i, ChainRow::new(x, y, z, t));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Dense copy of a tridiagonal matrix.
    fn dense_scalar(t: &Tridiagonal) -> DMatrix<f64> {
        let n = t.diag.len();
        let mut d = DMatrix::zeros(n, n);
        for i in 0..n {
            d[(i, i)] = t.diag[i];
        }
        for i in 0..n - 1 {
            d[(i, i + 1)] = t.off[i];
            d[(i + 1, i)] = t.off[i];
        }
        d
    }

    /// Dense copy of a 2x2-block tridiagonal matrix.
    fn dense_block(m: &BlockTridiagonal) -> DMatrix<f64> {
        let n = m.diag.len();
        let mut d = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            d.fixed_view_mut::<2, 2>(2 * i, 2 * i).copy_from(&m.diag[i]);
        }
        for i in 0..n - 1 {
            d.fixed_view_mut::<2, 2>(2 * i, 2 * i + 2)
                .copy_from(&m.off[i]);
            d.fixed_view_mut::<2, 2>(2 * i + 2, 2 * i)
                .copy_from(&m.off[i].transpose());
        }
        d
    }

    /// The fused elimination solves each of the four systems: it agrees
    /// with nalgebra's dense LU on each. Both are backward-stable solves of
    /// well-conditioned systems (condition ~10): agreement to a few ulps
    /// times that, 1e-13.
    #[test]
    fn fused_chain_solve_matches_dense_solves() {
        let n = 9;
        let mut lat = BlockTridiagonal::zeros(n);
        let mut ax = Tridiagonal::zeros(n);
        let mut tor = Tridiagonal::zeros(n);
        for i in 0..n {
            lat.diag[i] = Matrix2::new(4.0 + i as f64, 0.3, 0.3, 2.0);
            ax.diag[i] = 3.0 + 0.2 * i as f64;
            tor.diag[i] = 2.0 + 0.1 * i as f64;
        }
        for i in 0..n - 1 {
            lat.add_link(i, Vector2::new(-1.0, 0.5), Vector2::new(1.0, 0.5), 0.8);
            ax.add_link(i, 1.1);
            tor.add_link(i, 0.6 + 0.01 * i as f64);
        }
        lat.add_local(n - 1, Vector2::new(0.4, 1.0), 2.5);
        let b2 = |k: f64| -> Vec<Vector2<f64>> {
            (0..n)
                .map(|i| Vector2::new((k * i as f64).cos(), (k + i as f64).sin()))
                .collect()
        };
        let b1 = |k: f64| -> Vec<f64> { (0..n).map(|i| (k * i as f64 + 0.3).sin()).collect() };
        let (mut px, mut py, mut z, mut t) = (b2(0.7), b2(1.3), b1(0.4), b1(0.9));
        let flat =
            |v: &[Vector2<f64>]| DVector::from_iterator(2 * n, v.iter().flat_map(|x| [x[0], x[1]]));
        let expected = [
            dense_block(&lat).lu().solve(&flat(&px)).unwrap(),
            dense_block(&lat).lu().solve(&flat(&py)).unwrap(),
            dense_scalar(&ax)
                .lu()
                .solve(&DVector::from_vec(z.clone()))
                .unwrap(),
            dense_scalar(&tor)
                .lu()
                .solve(&DVector::from_vec(t.clone()))
                .unwrap(),
        ];
        let (lat, ax, tor) = (
            lat.factor().unwrap(),
            ax.factor().unwrap(),
            tor.factor().unwrap(),
        );
        let f = ChainFactors {
            lateral: &lat,
            axial: &ax,
            torsion: &tor,
        };
        let (bx, by, bz, bt) = (px.clone(), py.clone(), z.clone(), t.clone());
        f.forward(
            ChainRhs {
                plane_x: &mut px,
                plane_y: &mut py,
                axial: &mut z,
                torsion: &mut t,
            },
            |i| ChainRow::new(bx[i], by[i], bz[i], bt[i]),
        );
        let (mut sx, mut sy, mut sz, mut st) = (px.clone(), py.clone(), z.clone(), t.clone());
        f.backward(
            ChainRhs {
                plane_x: &mut px,
                plane_y: &mut py,
                axial: &mut z,
                torsion: &mut t,
            },
            |i, r| (sx[i], sy[i], sz[i], st[i]) = (r.plane_x, r.plane_y, r.axial, r.torsion),
        );
        let (px, py, z, t) = (sx, sy, sz, st);
        let got = [
            flat(&px),
            flat(&py),
            DVector::from_vec(z),
            DVector::from_vec(t),
        ];
        for (k, (g, e)) in got.iter().zip(&expected).enumerate() {
            let diff = (g - e).amax();
            assert!(diff < 1e-13, "system {k}: differs by {diff:e}");
        }
    }
}
