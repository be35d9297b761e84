//! The step's linear solve with the contacts' slopes: two steps of GMRES on
//! (I + P) x = b, P = S^-1 F (S the iteration matrix, F the slopes it
//! leaves out, see `contact_slopes`), b = -S^-1 r the plain solve.
//!
//! The splitting's sweep x_1 = b - P b leaves |P|^2 of S's miss and needs
//! |P| < 1 (the solver drops a sweep that moves x by more than x). At a
//! 6 ms step on the reference well rotating off bottom, the drill pipe's
//! wall contacts put |P| near a half: 1.73 Newton iterations per step with
//! the sweep, where the contacts' exact slopes inside S (a probe that
//! refactorized S every iteration) took 1.29. GMRES takes the x in
//! span{b, P b} that leaves the least residual |b - (I + P) x|; the span
//! holds both the plain solve (x = b) and the sweep's x_1, so it never does
//! worse than either in that norm, and it is exact when P has two
//! eigenvalues on b. It costs one block solve more than the sweep (three
//! in all), which is why the solver takes it only while the iteration
//! contracts slowly (`solver::KRYLOV_RATE`). Measured on that well
//! (docs/performance.md): 1.30 iterations per step. A probe with GMRES at
//! every iteration over the first 10 s took 1.48 iterations per step with
//! two steps, 1.33 with three (one more block solve each; not timed in
//! this form), and 3.54 with one (x = y b), worse than S alone's 2.52.
//!
//! The inner product is Euclidean over the six unknowns of every body
//! (velocities in m/s, angular velocities in rad/s in inertial
//! components); a mass-weighted one was not tried.

use nalgebra::Vector3;

/// -P: overwrites (`out_v`, `out_w`) with -P [v; w] (the block solve of
/// F v puts -S^-1 F v there). Any closure of that shape is one.
pub trait MinusP {
    fn apply(
        &mut self,
        v: &[Vector3<f64>],
        w: &[Vector3<f64>],
        out_v: &mut [Vector3<f64>],
        out_w: &mut [Vector3<f64>],
    );
}

impl<F> MinusP for F
where
    F: FnMut(&[Vector3<f64>], &[Vector3<f64>], &mut [Vector3<f64>], &mut [Vector3<f64>]),
{
    fn apply(
        &mut self,
        v: &[Vector3<f64>],
        w: &[Vector3<f64>],
        out_v: &mut [Vector3<f64>],
        out_w: &mut [Vector3<f64>],
    ) {
        self(v, w, out_v, out_w)
    }
}

/// The Krylov basis of the two steps (per body: velocity and angular
/// velocity parts).
#[derive(Debug, Clone)]
pub struct Krylov {
    v1: Vec<Vector3<f64>>,
    w1: Vec<Vector3<f64>>,
    v2: Vec<Vector3<f64>>,
    w2: Vec<Vector3<f64>>,
}

/// The dot product of two vectors held as their two halves.
fn dot(av: &[Vector3<f64>], aw: &[Vector3<f64>], bv: &[Vector3<f64>], bw: &[Vector3<f64>]) -> f64 {
    dot_half(av, bv) + dot_half(aw, bw)
}

/// a . b over bodies, in six running sums (two bodies' three components)
/// added at the end: one sum over every body would be a chain of 3 N
/// dependent additions (at 330 bodies about a microsecond, several times
/// per Newton iteration), six overlap. A different rounding from one
/// sum, the same from run to run.
fn dot_half(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    let mut s = [0.0; 6];
    let (pa, pb) = (a.chunks_exact(2), b.chunks_exact(2));
    let (ra, rb) = (pa.remainder(), pb.remainder());
    for (x, y) in pa.zip(pb) {
        s[0] += x[0].x * y[0].x;
        s[1] += x[0].y * y[0].y;
        s[2] += x[0].z * y[0].z;
        s[3] += x[1].x * y[1].x;
        s[4] += x[1].y * y[1].y;
        s[5] += x[1].z * y[1].z;
    }
    for (x, y) in ra.iter().zip(rb) {
        s[0] += x.x * y.x;
        s[1] += x.y * y.y;
        s[2] += x.z * y.z;
    }
    ((s[0] + s[3]) + (s[1] + s[4])) + (s[2] + s[5])
}

/// d <- s / den on both halves, as s times 1 / den: a basis vector's
/// scale is free, and one division instead of 3 N.
fn divided(
    dv: &mut [Vector3<f64>],
    dw: &mut [Vector3<f64>],
    sv: &[Vector3<f64>],
    sw: &[Vector3<f64>],
    den: f64,
) {
    let r = 1.0 / den;
    for (d, s) in dv.iter_mut().zip(sv).chain(dw.iter_mut().zip(sw)) {
        *d = s * r;
    }
}

/// a <- a - s b on both halves.
fn sub_scaled(
    av: &mut [Vector3<f64>],
    aw: &mut [Vector3<f64>],
    s: f64,
    bv: &[Vector3<f64>],
    bw: &[Vector3<f64>],
) {
    for (a, b) in av.iter_mut().zip(bv).chain(aw.iter_mut().zip(bw)) {
        *a -= b * s;
    }
}

impl Krylov {
    pub fn new(n: usize) -> Krylov {
        let z = vec![Vector3::zeros(); n];
        Krylov {
            v1: z.clone(),
            w1: z.clone(),
            v2: z.clone(),
            w2: z,
        }
    }

    /// (I + P) v into (`tv`, `tw`).
    fn apply(
        v: &[Vector3<f64>],
        w: &[Vector3<f64>],
        tv: &mut [Vector3<f64>],
        tw: &mut [Vector3<f64>],
        minus_p: &mut impl MinusP,
    ) {
        minus_p.apply(v, w, tv, tw);
        for (t, x) in tv.iter_mut().zip(v).chain(tw.iter_mut().zip(w)) {
            *t = x - *t;
        }
    }

    /// Replaces b (in `xv`, `xw`) by the x of span{b, P b} that minimises
    /// |b - (I + P) x|; `tv`, `tw` are working memory of the same length.
    /// Where that x is not finite (a non-finite P, or I + P singular on
    /// b), b is left as it is: the plain solve, as the sweep falls back to.
    pub fn solve(
        &mut self,
        xv: &mut [Vector3<f64>],
        xw: &mut [Vector3<f64>],
        tv: &mut [Vector3<f64>],
        tw: &mut [Vector3<f64>],
        mut minus_p: impl MinusP,
    ) {
        let beta = dot(xv, xw, xv, xw).sqrt();
        if beta == 0.0 || !beta.is_finite() {
            return;
        }
        // Arnoldi with modified Gram-Schmidt: v1 = b / beta,
        // (I + P) v1 = h11 v1 + h21 v2, (I + P) v2 = h12 v1 + h22 v2 + h32 v3.
        let (v1, w1, v2, w2) = (&mut self.v1, &mut self.w1, &mut self.v2, &mut self.w2);
        divided(v1, w1, xv, xw, beta);
        Self::apply(v1, w1, tv, tw, &mut minus_p);
        let h11 = dot(tv, tw, v1, w1);
        sub_scaled(tv, tw, h11, v1, w1);
        let h21 = dot(tv, tw, tv, tw).sqrt();
        // One step: the y minimising |beta e1 - [h11; h21] y|.
        let one = |h11: f64, h21: f64| beta * h11 / (h11 * h11 + h21 * h21);
        if h21 <= 1e-14 * h11.abs() {
            // (I + P) b is along b: x = b / h11 is exact.
            let y = beta / h11;
            if !y.is_finite() {
                return;
            }
            for (x, v) in xv
                .iter_mut()
                .zip(v1.iter())
                .chain(xw.iter_mut().zip(w1.iter()))
            {
                *x = v * y;
            }
            return;
        }
        divided(v2, w2, tv, tw, h21);
        Self::apply(v2, w2, tv, tw, &mut minus_p);
        let h12 = dot(tv, tw, v1, w1);
        sub_scaled(tv, tw, h12, v1, w1);
        let h22 = dot(tv, tw, v2, w2);
        sub_scaled(tv, tw, h22, v2, w2);
        let h32 = dot(tv, tw, tv, tw).sqrt();
        // Least squares min |beta e1 - H y|, H = [h11 h12; h21 h22; 0 h32],
        // by two Givens rotations.
        let r1 = h11.hypot(h21);
        let (c1, s1) = (h11 / r1, h21 / r1);
        let r12 = c1 * h12 + s1 * h22;
        let t22 = c1 * h22 - s1 * h12;
        let r2 = t22.hypot(h32);
        let (g1, g2) = (c1 * beta, -s1 * beta);
        let (y1, y2) = if r2 > 0.0 {
            let y2 = t22 / r2 * g2 / r2;
            ((g1 - r12 * y2) / r1, y2)
        } else {
            (one(h11, h21), 0.0)
        };
        if !(y1.is_finite() && y2.is_finite()) {
            return;
        }
        for ((x, a), b) in xv
            .iter_mut()
            .zip(v1.iter())
            .zip(v2.iter())
            .chain(xw.iter_mut().zip(w1.iter()).zip(w2.iter()))
        {
            *x = a * y1 + b * y2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// -P for a dense P over the flattened halves (v then w).
    struct Dense<'a>(&'a DMatrix<f64>);

    impl MinusP for Dense<'_> {
        fn apply(
            &mut self,
            v: &[Vector3<f64>],
            w: &[Vector3<f64>],
            ov: &mut [Vector3<f64>],
            ow: &mut [Vector3<f64>],
        ) {
            let y = -(self.0 * flat(v, w));
            let n = v.len();
            for i in 0..n {
                ov[i] = Vector3::new(y[3 * i], y[3 * i + 1], y[3 * i + 2]);
                ow[i] = Vector3::new(y[3 * n + 3 * i], y[3 * n + 3 * i + 1], y[3 * n + 3 * i + 2]);
            }
        }
    }

    fn flat(v: &[Vector3<f64>], w: &[Vector3<f64>]) -> DVector<f64> {
        DVector::from_iterator(6 * v.len(), v.iter().chain(w).flat_map(|x| [x.x, x.y, x.z]))
    }

    /// A deterministic pseudo-random sequence in [-1, 1).
    fn noise(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    fn vectors(n: usize, r: &mut impl FnMut() -> f64) -> Vec<Vector3<f64>> {
        (0..n).map(|_| Vector3::new(r(), r(), r())).collect()
    }

    /// With P of two eigenvalues (a multiple of the identity plus a
    /// rank-one term: (I + P) - (1 + a) I has rank one), the minimal
    /// polynomial has degree two and two steps solve (I + P) x = b
    /// exactly, to rounding.
    #[test]
    fn two_steps_are_exact_for_two_eigenvalues() {
        let n = 7;
        let mut r = noise(3);
        let u = DVector::from_fn(6 * n, |_, _| r());
        let z = DVector::from_fn(6 * n, |_, _| r());
        let p = DMatrix::identity(6 * n, 6 * n) * 0.3 + &u * z.transpose() * 0.2;
        let (mut xv, mut xw) = (vectors(n, &mut r), vectors(n, &mut r));
        let b = flat(&xv, &xw);
        let (mut tv, mut tw) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
        Krylov::new(n).solve(&mut xv, &mut xw, &mut tv, &mut tw, Dense(&p));
        let x = flat(&xv, &xw);
        let a = DMatrix::identity(6 * n, 6 * n) + &p;
        let miss = (&a * &x - &b).norm() / b.norm();
        assert!(miss < 1e-12, "relative residual {miss:e}");
    }

    /// A P that gives NaN (or b in the null space of I + P) leaves the
    /// plain solve b as it was, bit for bit.
    #[test]
    fn a_non_finite_step_leaves_the_plain_solve() {
        let n = 4;
        let mut r = noise(5);
        let (xv0, xw0) = (vectors(n, &mut r), vectors(n, &mut r));
        let nan = DMatrix::from_element(6 * n, 6 * n, f64::NAN);
        let minus_one = -DMatrix::identity(6 * n, 6 * n);
        for p in [nan, minus_one] {
            let (mut xv, mut xw) = (xv0.clone(), xw0.clone());
            let (mut tv, mut tw) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
            Krylov::new(n).solve(&mut xv, &mut xw, &mut tv, &mut tw, Dense(&p));
            assert_eq!((xv, xw), (xv0.clone(), xw0.clone()));
        }
    }

    /// For a general P the result is the least-squares solution over
    /// span{b, P b}, the same as a dense least-squares fit of those two
    /// columns (to rounding), and no worse than the plain solve (x = b)
    /// or the splitting's sweep (x = b - P b).
    #[test]
    fn two_steps_minimise_the_residual_over_the_span() {
        let n = 9;
        let mut r = noise(11);
        let p = DMatrix::from_fn(6 * n, 6 * n, |_, _| r() * 0.15);
        let a = DMatrix::identity(6 * n, 6 * n) + &p;
        let (mut xv, mut xw) = (vectors(n, &mut r), vectors(n, &mut r));
        let b = flat(&xv, &xw);
        let (mut tv, mut tw) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
        Krylov::new(n).solve(&mut xv, &mut xw, &mut tv, &mut tw, Dense(&p));
        let got = (&a * flat(&xv, &xw) - &b).norm();
        let pb = &p * &b;
        let basis = DMatrix::from_columns(&[b.clone(), pb.clone()]);
        let y = (&a * &basis)
            .svd(true, true)
            .solve(&b, 1e-15)
            .expect("the SVD solves");
        let best = (&a * (&basis * y) - &b).norm();
        assert!(
            (got - best).abs() <= 1e-10 * b.norm(),
            "GMRES {got:e}, least squares {best:e}"
        );
        let plain = (&a * &b - &b).norm();
        let sweep = (&a * (&b - &pb) - &b).norm();
        assert!(
            got <= plain && got <= sweep,
            "{got:e} vs {plain:e}, {sweep:e}"
        );
    }
}
