//! Four bodies at a time: the `wide::f64x4` arithmetic the structure-of-
//! arrays loops share (loads and stores of whole lanes, negation, cross and
//! dot products), and the step's quaternion update of every body, q exp(s w),
//! in lanes.
//!
//! Each lane does the scalar code's operations in the scalar code's order
//! (IEEE addition, multiplication and sign flips are exact per lane), so
//! the results are those of nalgebra and `rotation::expmap` bit for bit;
//! the tests check it. What the lanes buy is not fewer operations but
//! independent ones: the exponential map's series is a chain of dependent
//! multiply-adds, which one body at a time waits on and four bodies side by
//! side overlap.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use wide::{f64x4, CmpLt};

use super::rotation::{expmap, LONG_RANGE, SHORT_RANGE};
use super::soa::{Quats, Vec3s};

/// Bodies (or hinges) per SIMD vector.
pub const LANES: usize = 4;

/// Three components of four bodies.
pub type V3 = [f64x4; 3];

/// The four entries of `a` from `j` (the arrays hold whole lanes).
#[inline(always)]
pub fn lane(a: &[f64], j: usize) -> f64x4 {
    let four: [f64; 4] = match a[j..j + LANES].try_into() {
        Ok(x) => x,
        Err(_) => unreachable!("a slice of LANES entries"),
    };
    f64x4::new(four)
}

#[inline(always)]
pub fn store(a: &mut [f64], j: usize, x: f64x4) {
    a[j..j + LANES].copy_from_slice(&x.to_array());
}

/// -x, as Rust's negation: the sign bit flipped (wide's `Neg` is 0 - x,
/// which gives +0 for +0).
#[inline(always)]
pub fn neg(x: f64x4) -> f64x4 {
    x ^ f64x4::splat(-0.0)
}

/// a x b, as nalgebra's `cross`.
#[inline(always)]
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// a . b, as nalgebra's `dot` for three components.
#[inline(always)]
pub fn dot(a: V3, b: V3) -> f64x4 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Entries j..j+4 of per-component arrays as lanes.
#[inline(always)]
pub fn load3(v: &Vec3s, j: usize) -> V3 {
    [lane(&v.x, j), lane(&v.y, j), lane(&v.z, j)]
}

#[inline(always)]
pub fn store3(v: &mut Vec3s, j: usize, x: V3) {
    store(&mut v.x, j, x[0]);
    store(&mut v.y, j, x[1]);
    store(&mut v.z, j, x[2]);
}

/// `count` whole lanes of `a` from entry `from` (any entry: the loads
/// need no alignment). A loop over `0..count` then indexes them without
/// a bounds check per load, where [`lane`]'s range is checked each time
/// (and, with many arrays, each length reloaded from the stack).
#[inline(always)]
pub fn window(a: &[f64], from: usize, count: usize) -> &[[f64; LANES]] {
    &a[from..].as_chunks::<LANES>().0[..count]
}

/// [`window`], to write.
#[inline(always)]
pub fn window_mut(a: &mut [f64], from: usize, count: usize) -> &mut [[f64; LANES]] {
    &mut a[from..].as_chunks_mut::<LANES>().0[..count]
}

/// Entries `from..n` of `a` (at most four) as one lane, the lanes beyond
/// `n` set to `fill`. Entry by entry: a copy of a run-time length would be
/// a call to memcpy.
#[inline(always)]
pub fn padded(a: &[f64], from: usize, n: usize, fill: f64) -> f64x4 {
    let mut four = [fill; LANES];
    for (k, x) in a[from..n].iter().take(LANES).enumerate() {
        four[k] = *x;
    }
    f64x4::new(four)
}

/// For every entry i < n: `outs[..][i] = f(ins[..][i], outs[..][i])`,
/// four entries at a time, the last partial four through a copy padded
/// with zeros (its padding lanes are computed and dropped). Each lane
/// rounds as the scalar code does, so this is the scalar loop bit for
/// bit; what it buys is the vector lanes for any n (the compiler's own
/// vectorisation of such loops does 16 entries a turn and leaves up to 15
/// to a scalar tail, most of a 30-body chain). `f` may ignore the old
/// outputs (their loads are then dropped).
#[inline(always)]
pub fn map_lanes<const A: usize, const B: usize>(
    n: usize,
    ins: [&[f64]; A],
    mut outs: [&mut [f64]; B],
    f: impl Fn([f64x4; A], [f64x4; B]) -> [f64x4; B],
) {
    let n = ins
        .iter()
        .map(|a| a.len())
        .chain(outs.iter().map(|a| a.len()))
        .fold(n, usize::min);
    let count = n / LANES;
    {
        let ins = ins.map(|a| window(a, 0, count));
        let mut outs = outs.each_mut().map(|a| window_mut(a, 0, count));
        for l in 0..count {
            let r = f(
                ins.map(|a| f64x4::new(a[l])),
                std::array::from_fn(|k| f64x4::new(outs[k][l])),
            );
            for (o, r) in outs.iter_mut().zip(r) {
                o[l] = r.to_array();
            }
        }
    }
    let from = count * LANES;
    if from < n {
        let pad = |a: &[f64]| padded(a, from, n, 0.0);
        let r = f(ins.map(pad), std::array::from_fn(|k| pad(outs[k])));
        for (o, r) in outs.iter_mut().zip(r) {
            for (k, x) in r.to_array().into_iter().enumerate() {
                if from + k < n {
                    o[from + k] = x;
                }
            }
        }
    }
}

/// The windows (see [`window`]) of a `Vec3s`'s three components.
#[derive(Clone, Copy)]
pub struct Window3<'a>([&'a [[f64; LANES]]; 3]);

impl<'a> Window3<'a> {
    #[inline(always)]
    pub fn new(v: &'a Vec3s, from: usize, count: usize) -> Window3<'a> {
        Window3([
            window(&v.x, from, count),
            window(&v.y, from, count),
            window(&v.z, from, count),
        ])
    }

    /// Lane `k` (entries from + 4k .. from + 4k + 4).
    #[inline(always)]
    pub fn get(&self, k: usize) -> V3 {
        let [x, y, z] = self.0;
        [f64x4::new(x[k]), f64x4::new(y[k]), f64x4::new(z[k])]
    }
}

/// [`Window3`], to write.
pub struct Window3Mut<'a>([&'a mut [[f64; LANES]]; 3]);

impl<'a> Window3Mut<'a> {
    #[inline(always)]
    pub fn new(v: &'a mut Vec3s, from: usize, count: usize) -> Window3Mut<'a> {
        Window3Mut([
            window_mut(&mut v.x, from, count),
            window_mut(&mut v.y, from, count),
            window_mut(&mut v.z, from, count),
        ])
    }

    #[inline(always)]
    pub fn set(&mut self, k: usize, v: V3) {
        let [x, y, z] = &mut self.0;
        (x[k], y[k], z[k]) = (v[0].to_array(), v[1].to_array(), v[2].to_array());
    }
}

/// The vectors of four entries of `a` (by index) as lanes.
#[inline(always)]
pub fn gather(a: &[Vector3<f64>], at: [usize; LANES]) -> V3 {
    let (p, q, r, t) = (a[at[0]], a[at[1]], a[at[2]], a[at[3]]);
    [
        f64x4::new([p.x, q.x, r.x, t.x]),
        f64x4::new([p.y, q.y, r.y, t.y]),
        f64x4::new([p.z, q.z, r.z, t.z]),
    ]
}

/// A quaternion of four bodies: w, i, j, k.
pub type Q4 = [f64x4; 4];

/// a b, as nalgebra's quaternion product.
#[inline(always)]
pub fn mul(a: Q4, b: Q4) -> Q4 {
    let [aw, ai, aj, ak] = a;
    let [bw, bi, bj, bk] = b;
    [
        aw * bw - ai * bi - aj * bj - ak * bk,
        aw * bi + ai * bw + aj * bk - ak * bj,
        aw * bj - ai * bk + aj * bw + ak * bi,
        aw * bk + ai * bj - aj * bi + ak * bw,
    ]
}

/// The exponential map of `rotation::expmap`, its series branches, for
/// four rotation vectors, each lane by the branch the scalar map takes
/// for it; None when a lane is beyond the long series' range (the caller
/// then maps each body on its own).
#[inline(always)]
fn expmap_series(th: V3) -> Option<Q4> {
    let x2 = f64x4::splat(0.25) * (th[0] * th[0] + th[1] * th[1] + th[2] * th[2]);
    if !x2.is_finite().all() {
        return None;
    }
    let k = f64x4::splat;
    let short = x2.cmp_lt(k(SHORT_RANGE));
    let (c, sinc) = if short.all() {
        series_short(x2)
    } else if x2.cmp_lt(k(LONG_RANGE)).all() {
        let (cs, ss) = series_short(x2);
        let (cl, sl) = series_long(x2);
        (short.blend(cs, cl), short.blend(ss, sl))
    } else {
        return None;
    };
    let half = k(0.5) * sinc;
    Some([c, th[0] * half, th[1] * half, th[2] * half])
}

/// `rotation::expmap`'s short series, cos x and sin(x)/x from x^2.
#[inline(always)]
fn series_short(x2: f64x4) -> (f64x4, f64x4) {
    let k = f64x4::splat;
    let one = k(1.0);
    let c = one
        - x2 * (k(1.0 / 2.0)
            - x2 * (k(1.0 / 24.0) - x2 * (k(1.0 / 720.0) - x2 * k(1.0 / 40320.0))));
    let sinc = one
        - x2 * (k(1.0 / 6.0)
            - x2 * (k(1.0 / 120.0) - x2 * (k(1.0 / 5040.0) - x2 * k(1.0 / 362880.0))));
    (c, sinc)
}

/// `rotation::series_long` in lanes.
#[inline(always)]
fn series_long(x2: f64x4) -> (f64x4, f64x4) {
    let k = f64x4::splat;
    let one = k(1.0);
    let c = one
        - x2 * (k(1.0 / 2.0)
            - x2 * (k(1.0 / 24.0)
                - x2 * (k(1.0 / 720.0) - x2 * (k(1.0 / 40320.0) - x2 * k(1.0 / 3628800.0)))));
    let sinc = one
        - x2 * (k(1.0 / 6.0)
            - x2 * (k(1.0 / 120.0)
                - x2 * (k(1.0 / 5040.0) - x2 * (k(1.0 / 362880.0) - x2 * k(1.0 / 39916800.0)))));
    (c, sinc)
}

/// For every body i < n, `out[i] = q[i] exp(w[i] s)`, renormalised as the
/// step's commit does (q (3 - |q|^2) / 2) when `renormalise`; four bodies
/// at a time, the rest (and any lane whose rotation is beyond the long series'
/// range) one at a time through `rotation::expmap`.
pub fn turn_all(q: &Quats, w: &Vec3s, n: usize, s: f64, renormalise: bool, out: &mut Quats) {
    let n = n.min(w.len()).min(out.len()).min(q.len());
    let one_by_one = |i: usize| {
        let q1 = q.get(i) * expmap(w.get(i) * s);
        if renormalise {
            let q1 = q1.into_inner();
            UnitQuaternion::new_unchecked(q1 * (0.5 * (3.0 - q1.norm_squared())))
        } else {
            q1
        }
    };
    let sv = f64x4::splat(s);
    // q a exp(w s) for four bodies (None where a lane is beyond the
    // series' range: those bodies then turn one at a time).
    let turn = |w: V3, a: Q4| {
        let e = expmap_series([w[0] * sv, w[1] * sv, w[2] * sv])?;
        let mut r = mul(a, e);
        if renormalise {
            // nalgebra's |q|^2 over (i, j, k, w): (i i + k k) + (j j + w w).
            let n2 = (r[1] * r[1] + r[3] * r[3]) + (r[2] * r[2] + r[0] * r[0]);
            let f = f64x4::splat(0.5) * (f64x4::splat(3.0) - n2);
            r = [r[0] * f, r[1] * f, r[2] * f, r[3] * f];
        }
        Some(r)
    };
    // Whole lanes cut to their count first (see `window`).
    let count = n / LANES;
    let wl3 = Window3::new(w, 0, count);
    let (qw, qi, qj, qk) = (
        window(&q.w, 0, count),
        window(&q.i, 0, count),
        window(&q.j, 0, count),
        window(&q.k, 0, count),
    );
    let (ow, oi, oj, ok) = (
        window_mut(&mut out.w, 0, count),
        window_mut(&mut out.i, 0, count),
        window_mut(&mut out.j, 0, count),
        window_mut(&mut out.k, 0, count),
    );
    for l in 0..count {
        let a = [qw[l], qi[l], qj[l], qk[l]].map(f64x4::new);
        let r = match turn(wl3.get(l), a) {
            Some(r) => r.map(|x| x.to_array()),
            None => {
                let q1: [UnitQuaternion<f64>; LANES] =
                    std::array::from_fn(|k| one_by_one(l * LANES + k));
                [
                    q1.map(|q| q.w),
                    q1.map(|q| q.i),
                    q1.map(|q| q.j),
                    q1.map(|q| q.k),
                ]
            }
        };
        (ow[l], oi[l], oj[l], ok[l]) = (r[0], r[1], r[2], r[3]);
    }
    // The last partial lane, padded with still bodies (w = 0, q = 1; each
    // lane's arithmetic is its own, so the padding changes nothing in
    // the others), rather than each body through the scalar map.
    let from = count * LANES;
    if from < n {
        let pad = |a: &[f64], fill: f64| padded(a, from, n, fill);
        let wl = [pad(&w.x, 0.0), pad(&w.y, 0.0), pad(&w.z, 0.0)];
        let a = [
            pad(&q.w, 1.0),
            pad(&q.i, 0.0),
            pad(&q.j, 0.0),
            pad(&q.k, 0.0),
        ];
        match turn(wl, a) {
            Some(r) => {
                let r = r.map(|x| x.to_array());
                for (k, i) in (from..n).enumerate() {
                    let q1 = Quaternion::new(r[0][k], r[1][k], r[2][k], r[3][k]);
                    out.set(i, &UnitQuaternion::new_unchecked(q1));
                }
            }
            None => {
                for i in from..n {
                    out.set(i, &one_by_one(i));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A window from any entry holds the entries `lane` loads from there,
    /// lane by lane, and writes through `window_mut` land where `store`
    /// puts them.
    #[test]
    fn windows_are_the_lanes_from_their_first_entry() {
        let a: Vec<f64> = (0..13).map(|i| i as f64 * 1.5).collect();
        for from in 0..4 {
            let count = (a.len() - from) / LANES;
            let w = window(&a, from, count);
            assert_eq!(w.len(), count);
            for (k, four) in w.iter().enumerate() {
                assert_eq!(
                    f64x4::new(*four).to_array(),
                    lane(&a, from + 4 * k).to_array()
                );
            }
            let (mut by_window, mut by_store) = (a.clone(), a.clone());
            for k in 0..count {
                let x = f64x4::splat(-(k as f64) - 0.25);
                window_mut(&mut by_window, from, count)[k] = x.to_array();
                store(&mut by_store, from + 4 * k, x);
            }
            assert_eq!(by_window, by_store);
        }
    }

    /// `map_lanes` computes every entry as the scalar loop does, bit for
    /// bit, reads the old outputs, and writes nothing beyond n, for counts
    /// from none through several whole lanes and a partial one.
    #[test]
    fn the_lanes_map_is_the_scalar_loop() {
        for n in 0..11 {
            let a: Vec<f64> = (0..12).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
            let b: Vec<f64> = (0..12).map(|i| (i as f64 * 1.1).cos() / 7.0).collect();
            let (mut x, mut y) = (vec![-1.5; 12], vec![f64::NAN; 12]);
            let x0 = x.clone();
            map_lanes(n, [&a, &b], [&mut x, &mut y], |[a, b], [x, _]| {
                [x + (a + b) * f64x4::splat(0.5), a * b - a]
            });
            for i in 0..12 {
                let (want_x, want_y) = if i < n {
                    (x0[i] + (a[i] + b[i]) * 0.5, a[i] * b[i] - a[i])
                } else {
                    (-1.5, f64::NAN)
                };
                assert_eq!(x[i].to_bits(), want_x.to_bits(), "n {n}, entry {i}");
                assert_eq!(y[i].to_bits(), want_y.to_bits(), "n {n}, entry {i}");
            }
        }
    }

    /// `turn_all` gives the scalar update bit for bit, for spins from
    /// still to beyond the series' range (where a lane falls back), with
    /// and without the renormalisation, over a count of bodies that leaves
    /// a partial lane.
    #[test]
    fn the_turns_in_lanes_are_the_turns_one_at_a_time() {
        let n = 31;
        let wobble = |i: usize, k: usize| ((i * 7 + k * 13) as f64 * 0.37).sin();
        let q: Vec<_> = (0..n)
            .map(|i| {
                UnitQuaternion::from_scaled_axis(Vector3::new(
                    wobble(i, 0),
                    wobble(i, 1),
                    3.0 * wobble(i, 2),
                ))
            })
            .collect();
        for spin in [0.0, 1.0, 20.0, 60.0, 100.0, 200.0, 400.0, 1000.0] {
            let w: Vec<_> = (0..n)
                .map(|i| Vector3::new(wobble(i, 3), wobble(i, 4), spin * (1.0 + wobble(i, 5))))
                .collect();
            for renormalise in [false, true] {
                let s = 5e-4;
                let mut out = Quats::identity(n);
                turn_all(
                    &Quats::from_fn(n, |i| q[i]),
                    &Vec3s::from_fn(n, |i| w[i]),
                    n,
                    s,
                    renormalise,
                    &mut out,
                );
                for i in 0..n {
                    let mut want = (q[i] * expmap(w[i] * s)).into_inner();
                    if renormalise {
                        want = want * (0.5 * (3.0 - want.norm_squared()));
                    }
                    let got = out.get(i).into_inner();
                    let bits = |q: &Quaternion<f64>| q.coords.map(f64::to_bits);
                    assert_eq!(
                        bits(&got),
                        bits(&want),
                        "spin {spin}, body {i}, {renormalise}"
                    );
                }
            }
        }
    }
}
