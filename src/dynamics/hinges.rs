//! The hinges between consecutive bodies, all at once: the element of
//! `forces::joint` (the gap's spring-damper split along the mean axis,
//! bending and torsion from the relative rotation, their dampers) for every
//! hinge of a chain, four hinges at a time in the lanes of a SIMD vector
//! (`wide::f64x4`: two SSE2 registers, or one AVX register where the
//! build enables it). Each lane does `joint`'s arithmetic, operation for
//! operation (IEEE addition, multiplication and sign flips are exact per
//! lane), so the results are the same bit for bit; the arrays are padded
//! to whole lanes with a still, unloaded body.

use wide::{f64x4, CmpLt};

use super::lanes::{self, cross, dot, mul, neg, Window3, Window3Mut, LANES};
use super::soa::{Quats, Vec3s};
use crate::model::Joint;

/// `m` rounded up to whole lanes.
fn padded(m: usize) -> usize {
    m.div_ceil(LANES) * LANES
}

/// How many entries the body arrays of a chain of `n` bodies have: the
/// hinges' lanes reach one body past their last hinge.
fn padded_bodies(n: usize) -> usize {
    padded(n.saturating_sub(1)) + 1
}

/// The hinges' stiffnesses and dampers, one array per coefficient.
#[derive(Debug, Clone)]
pub struct HingeTable {
    /// Hinges in the chain (the arrays hold whole lanes).
    hinges: usize,
    k_axial: Vec<f64>,
    k_transverse: Vec<f64>,
    c_axial: Vec<f64>,
    c_transverse: Vec<f64>,
    k_bending: Vec<f64>,
    k_torsional: Vec<f64>,
    c_bending: Vec<f64>,
    c_torsional: Vec<f64>,
}

impl HingeTable {
    /// The table of `hinges`, or None when a hinge has no rotational
    /// stiffness or no rotational damping (`joint` skips those terms, and
    /// such a chain keeps the per-joint path).
    pub fn new(hinges: &[Joint]) -> Option<HingeTable> {
        let full = hinges.iter().all(|j| {
            (j.k_bending != 0.0 || j.k_torsional != 0.0)
                && (j.c_bending != 0.0 || j.c_torsional != 0.0)
        });
        if !full || hinges.is_empty() {
            return None;
        }
        let m = padded(hinges.len());
        let col = |f: fn(&Joint) -> f64| {
            let mut c: Vec<f64> = hinges.iter().map(f).collect();
            c.resize(m, 0.0);
            c
        };
        Some(HingeTable {
            hinges: hinges.len(),
            k_axial: col(|j| j.k_axial),
            k_transverse: col(|j| j.k_transverse),
            c_axial: col(|j| j.c_axial),
            c_transverse: col(|j| j.c_transverse),
            k_bending: col(|j| j.k_bending),
            k_torsional: col(|j| j.k_torsional),
            c_bending: col(|j| j.c_bending),
            c_torsional: col(|j| j.c_torsional),
        })
    }
}

/// Each body's two hinge points (position and velocity), axis, angular
/// velocity (inertial) and orientation: what the hinges above and below it
/// see of it.
#[derive(Debug, Clone)]
pub struct Sides {
    /// Arms from the centre of gravity to the top and bottom hinge points.
    pub arm_top: Vec3s,
    pub arm_bottom: Vec3s,
    pub top_p: Vec3s,
    pub top_u: Vec3s,
    pub bottom_p: Vec3s,
    pub bottom_u: Vec3s,
    pub axis: Vec3s,
    pub omega: Vec3s,
    pub q: Quats,
}

impl Sides {
    /// For `n` bodies (the arrays padded as `padded_bodies` says).
    pub fn new(n: usize) -> Sides {
        let n = padded_bodies(n);
        let zero = Vec3s::filled(n, nalgebra::Vector3::zeros());
        Sides {
            arm_top: zero.clone(),
            arm_bottom: zero.clone(),
            top_p: zero.clone(),
            top_u: zero.clone(),
            bottom_p: zero.clone(),
            bottom_u: zero.clone(),
            axis: Vec3s::filled(n, nalgebra::Vector3::z()),
            omega: zero,
            q: Quats::identity(n),
        }
    }
}

/// What each hinge does: the force on the body below at its hinge point
/// (the body above gets the opposite), the torques on the bodies above and
/// below about their centres of gravity (the force's moment included), the
/// axial force (compression positive) and the torque transmitted about the
/// mean axis.
#[derive(Debug, Clone)]
pub struct HingeOut {
    pub f_b: Vec3s,
    pub on_a: Vec3s,
    pub on_b: Vec3s,
    pub compression: Vec<f64>,
    pub torque: Vec<f64>,
}

impl HingeOut {
    /// For `m` hinges (the arrays are padded to whole lanes).
    pub fn new(m: usize) -> HingeOut {
        let m = padded(m);
        let zero = Vec3s::filled(m, nalgebra::Vector3::zeros());
        HingeOut {
            f_b: zero.clone(),
            on_a: zero.clone(),
            on_b: zero,
            compression: vec![0.0; m],
            torque: vec![0.0; m],
        }
    }
}

/// Every hinge j, between body j (its bottom side) and body j + 1 (its top
/// side), as `forces::joint` computes it, four at a time.
pub fn evaluate(t: &HingeTable, s: &Sides, out: &mut HingeOut) {
    let half = f64x4::splat(0.5);
    let two = f64x4::splat(2.0);
    let minus_half = f64x4::splat(-0.5);
    let zero = f64x4::splat(0.0);
    // Every array as windows of whole lanes, cut to the lane count first:
    // the hinges' a sides from body 0, their b sides from body 1 (see
    // `lanes::window`: no bounds check per load or store in the loop).
    let count = t.hinges.div_ceil(LANES);
    let a3 = |v| Window3::new(v, 0, count);
    let b3 = |v| Window3::new(v, 1, count);
    let (a_p, a_u, a_n, a_w, a_arm) = (
        a3(&s.bottom_p),
        a3(&s.bottom_u),
        a3(&s.axis),
        a3(&s.omega),
        a3(&s.arm_bottom),
    );
    let (b_p, b_u, b_n, b_w, b_arm) = (
        b3(&s.top_p),
        b3(&s.top_u),
        b3(&s.axis),
        b3(&s.omega),
        b3(&s.arm_top),
    );
    let (a_qw, a_qi, a_qj, a_qk) = (
        lanes::window(&s.q.w, 0, count),
        lanes::window(&s.q.i, 0, count),
        lanes::window(&s.q.j, 0, count),
        lanes::window(&s.q.k, 0, count),
    );
    let (b_qw, b_qi, b_qj, b_qk) = (
        lanes::window(&s.q.w, 1, count),
        lanes::window(&s.q.i, 1, count),
        lanes::window(&s.q.j, 1, count),
        lanes::window(&s.q.k, 1, count),
    );
    let (t_ka, t_kt, t_ca, t_ct) = (
        lanes::window(&t.k_axial, 0, count),
        lanes::window(&t.k_transverse, 0, count),
        lanes::window(&t.c_axial, 0, count),
        lanes::window(&t.c_transverse, 0, count),
    );
    let (t_kb, t_ktor, t_cb, t_ctor) = (
        lanes::window(&t.k_bending, 0, count),
        lanes::window(&t.k_torsional, 0, count),
        lanes::window(&t.c_bending, 0, count),
        lanes::window(&t.c_torsional, 0, count),
    );
    let mut o_f = Window3Mut::new(&mut out.f_b, 0, count);
    let mut o_a = Window3Mut::new(&mut out.on_a, 0, count);
    let mut o_b = Window3Mut::new(&mut out.on_b, 0, count);
    let o_compression = lanes::window_mut(&mut out.compression, 0, count);
    let o_torque = lanes::window_mut(&mut out.torque, 0, count);
    for j in 0..count {
        let at = |c: &[[f64; LANES]]| f64x4::new(c[j]);
        let (ap, au) = (a_p.get(j), a_u.get(j));
        let (bp, bu) = (b_p.get(j), b_u.get(j));
        let (an, bn) = (a_n.get(j), b_n.get(j));
        let (aw, bw) = (a_w.get(j), b_w.get(j));
        let n = [
            (an[0] + bn[0]) * half,
            (an[1] + bn[1]) * half,
            (an[2] + bn[2]) * half,
        ];
        let d = [bp[0] - ap[0], bp[1] - ap[1], bp[2] - ap[2]];
        let wmean = [
            (aw[0] + bw[0]) * half,
            (aw[1] + bw[1]) * half,
            (aw[2] + bw[2]) * half,
        ];
        let turn = cross(wmean, d);
        let u = [
            bu[0] - au[0] - turn[0],
            bu[1] - au[1] - turn[1],
            bu[2] - au[2] - turn[2],
        ];
        let nd = dot(n, d);
        let nu = dot(n, u);
        let (ka, kt) = (at(t_ka), at(t_kt));
        let (ca, ct) = (at(t_ca), at(t_ct));
        let dk = ka - kt;
        let dc = ca - ct;
        let mut f_b = [zero; 3];
        for c in 0..3 {
            let spring = d[c] * kt + n[c] * (dk * nd);
            let damper = u[c] * ct + n[c] * (dc * nu);
            f_b[c] = neg(spring + damper);
        }
        let arm = minus_half * dk * nd;
        let ca_d = cross(an, d);
        let cb_d = cross(bn, d);
        // The relative rotation b a^-1 (see `forces::joint`): nalgebra's
        // quaternion product with the conjugate of a.
        let qa = [at(a_qw), neg(at(a_qi)), neg(at(a_qj)), neg(at(a_qk))];
        let qb = [at(b_qw), at(b_qi), at(b_qj), at(b_qk)];
        let [qw, qi, qj, qk] = mul(qb, qa);
        let flip = qw.cmp_lt(zero);
        let qw = flip.blend(neg(qw), qw);
        let sv = [
            flip.blend(neg(qi), qi),
            flip.blend(neg(qj), qj),
            flip.blend(neg(qk), qk),
        ];
        let th = [sv[0] * two, sv[1] * two, sv[2] * two];
        let th_axial = dot(th, an);
        let (kb, ktor) = (at(t_kb), at(t_ktor));
        let dkr = ktor - kb;
        let mut ga = [zero; 3];
        let mut gb = [zero; 3];
        for c in 0..3 {
            ga[c] = th[c] * kb + an[c] * (dkr * th_axial);
            gb[c] = th[c] * kb + bn[c] * (dkr * th_axial);
        }
        let ga_s = cross(ga, sv);
        let gb_s = cross(gb, sv);
        let mut tb_world = [zero; 3];
        let mut t_a = [zero; 3];
        for c in 0..3 {
            t_a[c] = ca_d[c] * arm + (ga[c] * qw - ga_s[c]);
            tb_world[c] = neg(gb[c] * qw + gb_s[c]);
        }
        let mut axial_torque = zero + dot(tb_world, n);
        // The dampers on the relative angular velocity.
        let wr = [bw[0] - aw[0], bw[1] - aw[1], bw[2] - aw[2]];
        let (cb, ctor) = (at(t_cb), at(t_ctor));
        let nwr = (ctor - cb) * dot(n, wr);
        let mut tb = [zero; 3];
        for c in 0..3 {
            tb[c] = neg(wr[c] * cb + n[c] * nwr);
        }
        axial_torque += dot(tb, n);
        let mut t_b = [zero; 3];
        for c in 0..3 {
            t_b[c] = cb_d[c] * arm + tb_world[c] + tb[c];
            t_a[c] -= tb[c];
        }
        // The torques on the two bodies, as `Forces::apply_joint` sums them.
        let arm_a = cross(a_arm.get(j), [neg(f_b[0]), neg(f_b[1]), neg(f_b[2])]);
        let arm_b = cross(b_arm.get(j), f_b);
        o_f.set(j, f_b);
        o_a.set(j, [arm_a[0] + t_a[0], arm_a[1] + t_a[1], arm_a[2] + t_a[2]]);
        o_b.set(j, [arm_b[0] + t_b[0], arm_b[1] + t_b[1], arm_b[2] + t_b[2]]);
        o_compression[j] = (ka * nd + ca * nu).to_array();
        o_torque[j] = axial_torque.to_array();
    }
}

/// Each hinge's net mud force from the cut faces at a bend (see
/// `Forces::mud_pressure`), (n_a - n_b) times half its pressure area, on
/// both bodies at their hinge points, with the torques it puts on them
/// about their centres of gravity: four hinges at a time, as the scalar
/// `point_force` computes them.
#[derive(Debug, Clone)]
pub struct Kinks {
    /// Half of each hinge's pressure area (padded with zeros).
    half_area: Vec<f64>,
    pub force: Vec3s,
    pub on_a: Vec3s,
    pub on_b: Vec3s,
}

impl Kinks {
    /// For hinges of pressure areas `areas`.
    pub fn new(areas: &[f64]) -> Kinks {
        let m = padded(areas.len());
        let mut half_area: Vec<f64> = areas.iter().map(|a| 0.5 * a).collect();
        half_area.resize(m, 0.0);
        let zero = Vec3s::filled(m, nalgebra::Vector3::zeros());
        Kinks {
            half_area,
            force: zero.clone(),
            on_a: zero.clone(),
            on_b: zero,
        }
    }

    /// The forces and torques for the bodies' axes and arms in `s`.
    pub fn evaluate(&mut self, s: &Sides) {
        // Whole lanes cut to their count first (see `lanes::window`).
        let count = self.half_area.len() / LANES;
        let (a_n, b_n) = (
            Window3::new(&s.axis, 0, count),
            Window3::new(&s.axis, 1, count),
        );
        let a_arm = Window3::new(&s.arm_bottom, 0, count);
        let b_arm = Window3::new(&s.arm_top, 1, count);
        let half_area = lanes::window(&self.half_area, 0, count);
        let mut force = Window3Mut::new(&mut self.force, 0, count);
        let mut on_a = Window3Mut::new(&mut self.on_a, 0, count);
        let mut on_b = Window3Mut::new(&mut self.on_b, 0, count);
        for (j, pa) in half_area.iter().enumerate() {
            let (an, bn) = (a_n.get(j), b_n.get(j));
            let pa = f64x4::new(*pa);
            let f = [
                (an[0] - bn[0]) * pa,
                (an[1] - bn[1]) * pa,
                (an[2] - bn[2]) * pa,
            ];
            force.set(j, f);
            on_a.set(j, cross(a_arm.get(j), f));
            on_b.set(j, cross(b_arm.get(j), f));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// The bends' mud forces four at a time are the scalar arithmetic's
    /// ((n_a - n_b) (a / 2), then each arm crossed with it, as nalgebra
    /// does them) bit for bit, over 31 hinges (a last lane of three).
    #[test]
    fn the_kinks_in_lanes_are_the_scalar_point_forces() {
        let n = 32;
        let mut sides = Sides::new(n);
        let wobble = |i: usize, k: usize| ((i * 7 + k * 13) as f64 * 0.37).sin();
        for i in 0..n {
            let axis = Vector3::new(0.1 * wobble(i, 0), 0.1 * wobble(i, 1), 1.0).normalize();
            (sides.axis.x[i], sides.axis.y[i], sides.axis.z[i]) = (axis.x, axis.y, axis.z);
            (sides.arm_top.x[i], sides.arm_top.y[i], sides.arm_top.z[i]) =
                (wobble(i, 2), wobble(i, 3), 5.0 * wobble(i, 4));
            (
                sides.arm_bottom.x[i],
                sides.arm_bottom.y[i],
                sides.arm_bottom.z[i],
            ) = (wobble(i, 5), wobble(i, 6), -5.0 * wobble(i, 7));
        }
        let areas: Vec<f64> = (0..n - 1).map(|j| 0.01 * (1.0 + wobble(j, 8))).collect();
        let mut kinks = Kinks::new(&areas);
        kinks.evaluate(&sides);
        let bits = |v: Vector3<f64>| v.map(f64::to_bits);
        for (j, pa) in areas.iter().enumerate() {
            let kink = (sides.axis.get(j) - sides.axis.get(j + 1)) * (0.5 * pa);
            assert_eq!(bits(kinks.force.get(j)), bits(kink), "hinge {j}");
            let on_a = sides.arm_bottom.get(j).cross(&kink);
            let on_b = sides.arm_top.get(j + 1).cross(&kink);
            assert_eq!(bits(kinks.on_a.get(j)), bits(on_a), "hinge {j}");
            assert_eq!(bits(kinks.on_b.get(j)), bits(on_b), "hinge {j}");
            assert!(kink.norm() > 0.0);
        }
    }
}
