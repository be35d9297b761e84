//! The part of each pressing support's Jacobian that the curved hole's
//! iteration matrix leaves out, and its product with a Newton correction,
//! so that the step's linear solve can carry it (see `solver`).
//!
//! The matrix (`curved_matrix`) gives an engaged support its push's
//! stiffness k and damping c across the body's axis, the same in every
//! direction, and leaves out friction. The contact's true slopes, at the
//! support point p (arm a from the centre of gravity) with outward normal
//! n, the direction t = round the hole across n, and the wall point q
//! (arm b) where friction acts:
//!
//! - the push -n N, N = k (r - gap) + c n.u: stiffness k along n, the
//!   geometric N / r along t (the normal turns as the point moves round),
//!   damping c along n only. Left over against the matrix:
//!   (N/r - k) t t^T in stiffness, -c t t^T in damping.
//! - friction F = -g(v) s at q, s the sliding velocity (v = |s|) and
//!   g = mu(v) N / sqrt(v^2 + v_r^2): -dF/ds = g (I - n n^T) + v g'(v) s^ s^T
//!   in the wall's plane (a viscous slope mu_s N / v_r where it sticks),
//!   and -dF/dN dN = -(F/N) (k n.dp + c n.du) through the push.
//!
//! Each is a function of the evaluated configuration; the product is
//! taken with the step's scales, S's own (damping h/2, stiffness h^2/4).

use nalgebra::Vector3;
use wide::f64x4;

use super::iteration_matrix::Scales;
use super::lanes::{cross, dot, gather, lane, load3, store3, LANES, V3};
use super::soa::Vec3s;

/// One pressing support's slopes (inertial components).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSlope {
    pub body: usize,
    /// The support point's and the wall point's arms from the body's
    /// centre of gravity (m).
    pub arm: Vector3<f64>,
    pub wall_arm: Vector3<f64>,
    /// The outward normal, and the direction round the hole across it.
    pub normal: Vector3<f64>,
    pub round: Vector3<f64>,
    /// The push's stiffness and damping along the normal (N/m, N s/m) and
    /// its geometric stiffness round the hole, N / r (N/m).
    pub stiffness: f64,
    pub damping: f64,
    pub geometric: f64,
    /// -dF/ds of the friction at the wall point, g (I - n n^T) +
    /// v g' s^ s^T (N s/m): g, v g' and s^.
    pub friction_g: f64,
    pub friction_vdg: f64,
    pub slide_direction: Vector3<f64>,
    /// The friction per newton of push, F / N.
    pub friction_per_push: Vector3<f64>,
}

impl ContactSlope {
    /// Adds this support's left-out slopes times the correction
    /// (`dv`, `dw`: its body's velocity and inertial angular velocity
    /// corrections) to the body's force and torque rows `fv`, `fw`.
    #[inline]
    pub fn add_product(
        &self,
        s: &Scales,
        dv: &Vector3<f64>,
        dw: &Vector3<f64>,
        fv: &mut Vector3<f64>,
        fw: &mut Vector3<f64>,
    ) {
        let dp = dv + dw.cross(&self.arm);
        let dq = dv + dw.cross(&self.wall_arm);
        let round = s.stiffness * (self.geometric - self.stiffness) - s.damping * self.damping;
        let g_p = self.round * (round * self.round.dot(&dp));
        let dn = (s.stiffness * self.stiffness + s.damping * self.damping) * self.normal.dot(&dp);
        let (n, sd) = (&self.normal, &self.slide_direction);
        let slope =
            (dq - n * n.dot(&dq)) * self.friction_g + sd * (self.friction_vdg * sd.dot(&dq));
        let g_q = slope * s.damping - self.friction_per_push * dn;
        *fv += g_p + g_q;
        *fw += self.arm.cross(&g_p) + self.wall_arm.cross(&g_q);
    }
}

/// The pressing supports' slopes of one evaluation, in the order they were
/// recorded, and their product with a correction four supports at a
/// time. The supports recorded one at a time (the stabilizers, and every
/// support where the wall contacts are not in lanes) come first; then, in
/// a curved hole, the wall contacts as `wall_lanes` left them, each lane
/// a contact, with a mask of those that push (the others' slopes do not
/// count). Each lane does [`ContactSlope::add_product`]'s operations in
/// its order and the bodies get the products in the supports' order, so
/// the result is that function's, called support by support, bit for bit
/// (tested). GMRES applies it twice per Newton iteration to every wall
/// contact (330 on the reference well).
#[derive(Clone, Default)]
pub struct Slopes {
    len: usize,
    supports: Table,
    /// The wall contacts' slopes (written by `wall_lanes`), whether this
    /// evaluation recorded them, how many contacts there are and which
    /// push (1) or not (0).
    pub(crate) walls: Table,
    walls_recorded: bool,
    wall_count: usize,
    pub(crate) wall_pushing: Vec<f64>,
    walls_pushing: usize,
}

/// Slopes, one array per component (padded to whole lanes), and the
/// product's working memory: each support's share of its body's force
/// and torque rows.
#[derive(Clone, Default)]
pub(crate) struct Table {
    pub(crate) body: Vec<usize>,
    pub(crate) arm: Vec3s,
    pub(crate) wall_arm: Vec3s,
    pub(crate) normal: Vec3s,
    pub(crate) round: Vec3s,
    pub(crate) stiffness: Vec<f64>,
    pub(crate) damping: Vec<f64>,
    pub(crate) geometric: Vec<f64>,
    pub(crate) friction_g: Vec<f64>,
    pub(crate) friction_vdg: Vec<f64>,
    pub(crate) slide_direction: Vec3s,
    pub(crate) friction_per_push: Vec3s,
    gv: Vec3s,
    gw: Vec3s,
}

fn put3(a: &mut Vec3s, k: usize, v: &Vector3<f64>) {
    (a.x[k], a.y[k], a.z[k]) = (v.x, v.y, v.z);
}

fn resize3(a: &mut Vec3s, n: usize) {
    a.x.resize(n, 0.0);
    a.y.resize(n, 0.0);
    a.z.resize(n, 0.0);
}

#[inline(always)]
fn scaled(a: V3, s: f64x4) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline(always)]
fn plus(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
fn minus(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

impl Table {
    /// Room for `n` slopes (whole lanes; new entries zero).
    pub(crate) fn resize(&mut self, n: usize) {
        let n = n.div_ceil(LANES) * LANES;
        self.body.resize(n, 0);
        for a in [
            &mut self.arm,
            &mut self.wall_arm,
            &mut self.normal,
            &mut self.round,
            &mut self.slide_direction,
            &mut self.friction_per_push,
            &mut self.gv,
            &mut self.gw,
        ] {
            resize3(a, n);
        }
        for a in [
            &mut self.stiffness,
            &mut self.damping,
            &mut self.geometric,
            &mut self.friction_g,
            &mut self.friction_vdg,
        ] {
            a.resize(n, 0.0);
        }
    }

    fn set(&mut self, k: usize, s: &ContactSlope) {
        self.body[k] = s.body;
        put3(&mut self.arm, k, &s.arm);
        put3(&mut self.wall_arm, k, &s.wall_arm);
        put3(&mut self.normal, k, &s.normal);
        put3(&mut self.round, k, &s.round);
        self.stiffness[k] = s.stiffness;
        self.damping[k] = s.damping;
        self.geometric[k] = s.geometric;
        self.friction_g[k] = s.friction_g;
        self.friction_vdg[k] = s.friction_vdg;
        put3(&mut self.slide_direction, k, &s.slide_direction);
        put3(&mut self.friction_per_push, k, &s.friction_per_push);
    }

    fn get(&self, k: usize) -> ContactSlope {
        ContactSlope {
            body: self.body[k],
            arm: self.arm.get(k),
            wall_arm: self.wall_arm.get(k),
            normal: self.normal.get(k),
            round: self.round.get(k),
            stiffness: self.stiffness[k],
            damping: self.damping[k],
            geometric: self.geometric[k],
            friction_g: self.friction_g[k],
            friction_vdg: self.friction_vdg[k],
            slide_direction: self.slide_direction.get(k),
            friction_per_push: self.friction_per_push.get(k),
        }
    }

    /// Each of the first `len` slopes' shares (`gv`, `gw`) of
    /// `add_product` for the corrections of their bodies, four at a time.
    fn products(&mut self, len: usize, s: &Scales, dv: &[Vector3<f64>], dw: &[Vector3<f64>]) {
        let k = f64x4::splat;
        let (ss, sd) = (k(s.stiffness), k(s.damping));
        for j in (0..len).step_by(LANES) {
            // A slot past the slopes multiplies whatever it holds by body
            // 0's correction; its share is not added.
            let at = |l: usize| if j + l < len { self.body[j + l] } else { 0 };
            let bodies = [at(0), at(1), at(2), at(3)];
            let (v, w) = (gather(dv, bodies), gather(dw, bodies));
            let (arm, wall_arm) = (load3(&self.arm, j), load3(&self.wall_arm, j));
            let dp = plus(v, cross(w, arm));
            let dq = plus(v, cross(w, wall_arm));
            let (stiff, damp) = (lane(&self.stiffness, j), lane(&self.damping, j));
            let round = ss * (lane(&self.geometric, j) - stiff) - sd * damp;
            let t = load3(&self.round, j);
            let g_p = scaled(t, round * dot(t, dp));
            let n = load3(&self.normal, j);
            let dn = (ss * stiff + sd * damp) * dot(n, dp);
            let sdir = load3(&self.slide_direction, j);
            let slope = plus(
                scaled(minus(dq, scaled(n, dot(n, dq))), lane(&self.friction_g, j)),
                scaled(sdir, lane(&self.friction_vdg, j) * dot(sdir, dq)),
            );
            let g_q = minus(
                scaled(slope, sd),
                scaled(load3(&self.friction_per_push, j), dn),
            );
            store3(&mut self.gv, j, plus(g_p, g_q));
            store3(&mut self.gw, j, plus(cross(arm, g_p), cross(wall_arm, g_q)));
        }
    }
}

impl Slopes {
    /// How many supports' slopes were recorded.
    pub fn len(&self) -> usize {
        self.len + self.walls_pushing
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Forgets the slopes (keeps the memory).
    pub fn clear(&mut self) {
        self.len = 0;
        self.walls_recorded = false;
        self.walls_pushing = 0;
    }

    /// Appends a support's slopes (after any recorded before, before the
    /// wall contacts').
    pub fn push(&mut self, s: ContactSlope) {
        let k = self.len;
        if k == self.supports.body.len() {
            self.supports.resize(k + 1);
        }
        self.supports.set(k, &s);
        self.len = k + 1;
    }

    /// Makes room for `count` wall contacts (padded to whole lanes in
    /// `body`, `stiffness`, `damping`: their bodies and their pushes'
    /// stiffness and damping, fixed per contact), for `wall_lanes` to
    /// write their slopes into.
    pub(crate) fn prepare_walls(
        &mut self,
        count: usize,
        body: &[usize],
        stiffness: &[f64],
        damping: &[f64],
    ) {
        let n = body.len();
        self.walls.resize(n);
        self.walls.body[..n].copy_from_slice(body);
        self.walls.stiffness[..n].copy_from_slice(stiffness);
        self.walls.damping[..n].copy_from_slice(damping);
        self.wall_pushing.resize(self.walls.body.len(), 0.0);
        self.wall_count = count;
    }

    /// The wall contacts' slopes of this evaluation are written, `pushing`
    /// of them push.
    pub(crate) fn walls_recorded(&mut self, pushing: usize) {
        self.walls_recorded = true;
        self.walls_pushing = pushing;
    }

    /// Each support's slopes, in order.
    pub fn iter(&self) -> impl Iterator<Item = ContactSlope> + '_ {
        let walls = (0..self.wall_count)
            .filter(|&k| self.walls_recorded && self.wall_pushing[k] == 1.0)
            .map(|k| self.walls.get(k));
        (0..self.len).map(|k| self.supports.get(k)).chain(walls)
    }

    /// Adds every support's left-out slopes times the correction
    /// (`dv`, `dw`: each body's velocity and inertial angular velocity
    /// corrections) to its body's force and torque rows `fv`, `fw`, as
    /// [`ContactSlope::add_product`] support by support.
    pub fn add_products(
        &mut self,
        s: &Scales,
        dv: &[Vector3<f64>],
        dw: &[Vector3<f64>],
        fv: &mut [Vector3<f64>],
        fw: &mut [Vector3<f64>],
    ) {
        let t = &mut self.supports;
        t.products(self.len, s, dv, dw);
        for (k, &i) in t.body[..self.len].iter().enumerate() {
            fv[i] += t.gv.get(k);
            fw[i] += t.gw.get(k);
        }
        if self.walls_pushing == 0 {
            return;
        }
        let t = &mut self.walls;
        t.products(self.wall_count, s, dv, dw);
        for (k, &i) in t.body[..self.wall_count].iter().enumerate() {
            if self.wall_pushing[k] == 1.0 {
                fv[i] += t.gv.get(k);
                fw[i] += t.gw.get(k);
            }
        }
    }
}

/// Each support's slopes in order (a `Vec<ContactSlope>`'s text).
impl std::fmt::Debug for Slopes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

/// The same slopes in the same order (what lies past them does not count).
impl PartialEq for Slopes {
    fn eq(&self, other: &Slopes) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic sequence of numbers in (-1, 1) with varied
    /// exponents, so that each operation's rounding is exercised.
    fn noise(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            u * 2f64.powi(((s >> 5) % 12) as i32 - 6)
        }
    }

    /// The product in lanes is `add_product` called support by support,
    /// bit for bit: 23 supports (a last lane of three) on 9 bodies, so
    /// that bodies carry several supports each, then, after a clear, 5
    /// (the lanes past them hold the old slopes, which must not count).
    #[test]
    fn the_products_in_lanes_are_the_products_one_by_one() {
        let mut r = noise(17);
        let mut v3 = || Vector3::new(r(), r(), r());
        let bodies = 9;
        let dv: Vec<_> = (0..bodies).map(|_| v3()).collect();
        let dw: Vec<_> = (0..bodies).map(|_| v3()).collect();
        let base_v: Vec<_> = (0..bodies).map(|_| v3()).collect();
        let base_w: Vec<_> = (0..bodies).map(|_| v3()).collect();
        let mut r = noise(29);
        let mut slope = |k: usize| {
            let mut v = [Vector3::zeros(); 6];
            for x in v.iter_mut() {
                *x = Vector3::new(r(), r(), r());
            }
            ContactSlope {
                body: (k * 5) % bodies,
                arm: v[0],
                wall_arm: v[1],
                normal: v[2],
                round: v[3],
                stiffness: 1e8 * r().abs(),
                damping: 1e4 * r().abs(),
                geometric: 1e5 * r().abs(),
                friction_g: 1e3 * r(),
                friction_vdg: 1e2 * r(),
                slide_direction: v[4],
                friction_per_push: v[5],
            }
        };
        let s = Scales::midpoint(0.006);
        let mut set = Slopes::default();
        for count in [23, 5] {
            set.clear();
            let list: Vec<_> = (0..count).map(&mut slope).collect();
            for sl in &list {
                set.push(*sl);
            }
            assert_eq!(set.len(), count);
            let (mut fv, mut fw) = (base_v.clone(), base_w.clone());
            set.add_products(&s, &dv, &dw, &mut fv, &mut fw);
            let (mut wv, mut ww) = (base_v.clone(), base_w.clone());
            for sl in &list {
                let i = sl.body;
                sl.add_product(&s, &dv[i], &dw[i], &mut wv[i], &mut ww[i]);
            }
            let bits = |a: &[Vector3<f64>]| -> Vec<u64> {
                a.iter()
                    .flat_map(|v| v.iter().map(|x| x.to_bits()))
                    .collect()
            };
            assert_eq!(bits(&fv), bits(&wv), "{count} supports: forces");
            assert_eq!(bits(&fw), bits(&ww), "{count} supports: torques");
            assert_ne!(bits(&fv), bits(&base_v));
            assert!(set.iter().eq(list.iter().copied()));
        }
    }
}
