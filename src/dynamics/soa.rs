//! Structure-of-arrays storage of per-body vectors and quaternions: one
//! array per component, so that the loops over the bodies and hinges
//! vectorise across bodies (an array of nalgebra vectors interleaves the
//! components and those loops run scalar).
//!
//! The helpers here (cross product, rotation matrix, matrix-vector
//! product) spell out nalgebra's own operations component by component in
//! nalgebra's order, so that each body's arithmetic is the same rounded
//! operations as before and the results are bit for bit those of the
//! nalgebra code: the tests below check each helper against nalgebra on
//! random inputs. They are generic over [`Num`], so the same code runs on
//! one body (`f64`) or four (`wide::f64x4`, each lane rounding as the
//! scalar does). (Rust contracts no multiply and add into a fused one
//! unless asked, with or without the FMA unit.)

use std::ops::{Add, Mul, Sub};

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// What the helpers below compute with: `f64`, or `wide::f64x4` for four
/// bodies at a time (each lane rounds as the scalar does).
pub trait Num:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Mul<f64, Output = Self>
{
}

impl<T> Num for T where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Output = T> + Mul<f64, Output = T>
{
}

/// Vectors of many bodies, one array per component.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Vec3s {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
}

impl Vec3s {
    /// `n` copies of `v`.
    pub fn filled(n: usize, v: Vector3<f64>) -> Vec3s {
        Vec3s {
            x: vec![v.x; n],
            y: vec![v.y; n],
            z: vec![v.z; n],
        }
    }

    /// The first `n` entries of each component.
    #[inline]
    pub fn first(&self, n: usize) -> (&[f64], &[f64], &[f64]) {
        (&self.x[..n], &self.y[..n], &self.z[..n])
    }

    /// The first `n` entries of each component, to write.
    #[inline]
    pub fn first_mut(&mut self, n: usize) -> (&mut [f64], &mut [f64], &mut [f64]) {
        (&mut self.x[..n], &mut self.y[..n], &mut self.z[..n])
    }

    #[inline]
    pub fn get(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.x[i], self.y[i], self.z[i])
    }

    #[inline]
    pub fn set(&mut self, i: usize, v: Vector3<f64>) {
        (self.x[i], self.y[i], self.z[i]) = (v.x, v.y, v.z);
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds `v` to entry `i` (as nalgebra's `+=`, component by component).
    #[inline]
    pub fn add(&mut self, i: usize, v: Vector3<f64>) {
        (self.x[i], self.y[i], self.z[i]) = (self.x[i] + v.x, self.y[i] + v.y, self.z[i] + v.z);
    }

    /// Subtracts `v` from entry `i` (as nalgebra's `-=`).
    #[inline]
    pub fn sub(&mut self, i: usize, v: Vector3<f64>) {
        (self.x[i], self.y[i], self.z[i]) = (self.x[i] - v.x, self.y[i] - v.y, self.z[i] - v.z);
    }

    /// Whether every component is finite. Folded without a branch per
    /// entry (unlike `all`, which stops at the first non-finite one and
    /// so tests and branches each time), which the compiler keeps in
    /// vector registers.
    pub fn is_finite(&self) -> bool {
        all_finite(&self.x) & all_finite(&self.y) & all_finite(&self.z)
    }

    /// Appends `v`.
    pub fn push(&mut self, v: Vector3<f64>) {
        self.x.push(v.x);
        self.y.push(v.y);
        self.z.push(v.z);
    }

    /// The vectors `v(0)..v(n-1)`.
    pub fn from_fn(n: usize, v: impl Fn(usize) -> Vector3<f64>) -> Vec3s {
        let mut out = Vec3s::filled(n, Vector3::zeros());
        for i in 0..n {
            out.set(i, v(i));
        }
        out
    }
}

/// Unit quaternions of many bodies, one array per component.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Quats {
    pub w: Vec<f64>,
    pub i: Vec<f64>,
    pub j: Vec<f64>,
    pub k: Vec<f64>,
}

impl Quats {
    pub fn identity(n: usize) -> Quats {
        Quats {
            w: vec![1.0; n],
            i: vec![0.0; n],
            j: vec![0.0; n],
            k: vec![0.0; n],
        }
    }

    #[inline]
    pub fn get(&self, at: usize) -> UnitQuaternion<f64> {
        let q = Quaternion::new(self.w[at], self.i[at], self.j[at], self.k[at]);
        UnitQuaternion::new_unchecked(q)
    }

    #[inline]
    pub fn set(&mut self, at: usize, q: &UnitQuaternion<f64>) {
        (self.w[at], self.i[at], self.j[at], self.k[at]) = (q.w, q.i, q.j, q.k);
    }

    pub fn len(&self) -> usize {
        self.w.len()
    }

    /// The first `n` entries of each component (`QuatsView::get` then
    /// indexes them without a bounds check per component).
    #[inline]
    pub fn first(&self, n: usize) -> QuatsView<'_> {
        QuatsView {
            w: &self.w[..n],
            i: &self.i[..n],
            j: &self.j[..n],
            k: &self.k[..n],
        }
    }

    pub fn is_empty(&self) -> bool {
        self.w.is_empty()
    }

    /// Whether every component is finite (as [`Vec3s::is_finite`]).
    pub fn is_finite(&self) -> bool {
        all_finite(&self.w) & all_finite(&self.i) & all_finite(&self.j) & all_finite(&self.k)
    }

    /// Appends `q`.
    pub fn push(&mut self, q: &UnitQuaternion<f64>) {
        self.w.push(q.w);
        self.i.push(q.i);
        self.j.push(q.j);
        self.k.push(q.k);
    }

    /// The quaternions `q(0)..q(n-1)`.
    pub fn from_fn(n: usize, q: impl Fn(usize) -> UnitQuaternion<f64>) -> Quats {
        let mut out = Quats::identity(n);
        for i in 0..n {
            out.set(i, &q(i));
        }
        out
    }
}

/// Whether every entry is finite, folded without a branch per entry.
fn all_finite(a: &[f64]) -> bool {
    a.iter().fold(true, |ok, x| ok & x.is_finite())
}

/// The first entries of a [`Quats`], each component cut to the same count.
#[derive(Debug, Clone, Copy)]
pub struct QuatsView<'a> {
    w: &'a [f64],
    i: &'a [f64],
    j: &'a [f64],
    k: &'a [f64],
}

impl QuatsView<'_> {
    #[inline]
    pub fn get(&self, at: usize) -> UnitQuaternion<f64> {
        let q = Quaternion::new(self.w[at], self.i[at], self.j[at], self.k[at]);
        UnitQuaternion::new_unchecked(q)
    }
}

/// a x b, as nalgebra's `cross`.
#[inline(always)]
pub fn cross<T: Num>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The rotation matrix of the unit quaternion (w, i, j, k), rows first,
/// as nalgebra's `to_rotation_matrix`.
#[inline(always)]
pub fn rotation<T: Num>(w: T, i: T, j: T, k: T) -> [[T; 3]; 3] {
    let ww = w * w;
    let ii = i * i;
    let jj = j * j;
    let kk = k * k;
    let ij = i * j * 2.0;
    let wk = w * k * 2.0;
    let wj = w * j * 2.0;
    let ik = i * k * 2.0;
    let jk = j * k * 2.0;
    let wi = w * i * 2.0;
    [
        [ww + ii - jj - kk, ij - wk, wj + ik],
        [wk + ij, ww - ii + jj - kk, jk - wi],
        [ik - wj, wi + jk, ww - ii - jj + kk],
    ]
}

/// r v, as nalgebra's matrix-vector product (column by column).
#[inline(always)]
pub fn mat_vec<T: Num>(r: &[[T; 3]; 3], v: [T; 3]) -> [T; 3] {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

/// The matrix as nalgebra's type.
#[inline(always)]
pub fn matrix(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator of numbers in (-2, 2) with varied
    /// exponents, so that the rounding of each operation is exercised.
    struct Numbers(u64);

    impl Numbers {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (self.0 >> 11) as f64 / (1u64 << 53) as f64;
            let scale = [1.0, 1e-3, 3.7, 1e-7][(self.0 >> 3) as usize % 4];
            (4.0 * u - 2.0) * scale
        }

        fn vector(&mut self) -> Vector3<f64> {
            Vector3::new(self.next(), self.next(), self.next())
        }

        fn unit_quaternion(&mut self) -> UnitQuaternion<f64> {
            let q = Quaternion::new(self.next(), self.next(), self.next(), self.next());
            UnitQuaternion::new_normalize(q)
        }
    }

    fn arr(v: &Vector3<f64>) -> [f64; 3] {
        [v.x, v.y, v.z]
    }

    /// Each helper gives nalgebra's result bit for bit on 10 000 random
    /// inputs: the structure-of-arrays kernels rely on it to keep the
    /// simulator's outputs unchanged.
    #[test]
    fn the_helpers_round_as_nalgebra_does() {
        let mut g = Numbers(7);
        for _ in 0..10_000 {
            let (a, b) = (g.vector(), g.vector());
            assert_eq!(cross(arr(&a), arr(&b)), arr(&a.cross(&b)));
            let qa = g.unit_quaternion();
            let r = qa.to_rotation_matrix().into_inner();
            let mine = rotation(qa.w, qa.i, qa.j, qa.k);
            assert_eq!(matrix(&mine), r);
            assert_eq!(mat_vec(&mine, arr(&a)), arr(&(r * a)));
        }
    }
}
