//! The wall contacts of a string in a curved hole, four at a time: each
//! contact's push, friction, wall force and slopes computed in SIMD lanes
//! without a branch, for `forces` to add to its bodies in order.
//!
//! One contact at a time, the evaluation waits on a square root and a
//! division and then branches on whether the body touches the wall and
//! whether it pushes (a pipe body in the vertical section or the build
//! comes and goes); the mispredicted branches flush the work of the
//! contacts around it, and on the reference well the wall contacts were a
//! fifth of a step. Here every lane computes everything and masks decide
//! what counts. Each lane does `Forces::support`'s IEEE operations in its
//! order (`lanes`' helpers are nalgebra's), so the forces are the scalar
//! code's bit for bit; the test in `forces` checks it on the reference
//! well.

use nalgebra::{Matrix3, Vector3};
use wide::{f64x4, CmpEq, CmpGt};

use super::contact_slopes::Slopes;
use super::forces::{Config, WallForce};
use super::lanes::{cross, dot, lane, load3, neg, store, store3, LANES, V3};
use super::soa::Vec3s;
use crate::model::hole_axis::AxisFrame;
use crate::model::{Chain, FrictionLaw};

/// The wall contacts' fixed data (padded to whole lanes with contacts
/// that never touch: infinite clearance) and what an evaluation found.
#[derive(Debug, Clone)]
pub struct WallLanes {
    count: usize,
    body: Vec<usize>,
    /// The contact point's arm from its body's centre of gravity in the
    /// body's frame.
    local: Vec3s,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    clearance: Vec<f64>,
    radius: Vec<f64>,
    /// 1 where the contact has friction, 0 where not; each law (a
    /// frictionless one where none).
    frictional: Vec<f64>,
    laws: Vec<FrictionLaw>,
    // Gathered per evaluation (for the wall forces).
    axis: Vec3s,
    tangent: Vec3s,
    // Found per evaluation.
    arm: Vec3s,
    normal: Vec3s,
    push: Vec<f64>,
    /// 1 where the contact pushes.
    pushing: Vec<f64>,
    wall_arm: Vec3s,
    slide: Vec3s,
    speed: Vec<f64>,
    friction: Vec3s,
}

/// A frictionless law for the padding and for contacts without friction
/// (its results are masked off).
const NO_FRICTION: FrictionLaw = FrictionLaw {
    dynamic: 0.0,
    static_: 0.0,
    stribeck_velocity: 1.0,
    regularisation: 1.0,
};

impl WallLanes {
    /// For `chain`'s wall contacts; None where the lanes do not apply (a
    /// contact with zero clearance, which `Forces::support` treats as a
    /// spring to the axis: the scalar code then does them all).
    pub fn new(chain: &Chain) -> Option<WallLanes> {
        let walls = &chain.wall_contacts;
        if walls.is_empty() || walls.iter().any(|s| s.clearance == 0.0) {
            return None;
        }
        let count = walls.len();
        let n = count.div_ceil(LANES) * LANES;
        let pad = |f: &dyn Fn(usize) -> f64, fill: f64| -> Vec<f64> {
            (0..n)
                .map(|k| if k < count { f(k) } else { fill })
                .collect()
        };
        let local = |k: usize| {
            let s = &walls[k];
            Vector3::new(0.0, 0.0, s.axial_offset) - chain.bodies[s.body].cg_offset
        };
        let last = walls[count - 1].body;
        Some(WallLanes {
            count,
            body: (0..n)
                .map(|k| if k < count { walls[k].body } else { last })
                .collect(),
            local: Vec3s {
                x: pad(&|k| local(k).x, 0.0),
                y: pad(&|k| local(k).y, 0.0),
                z: pad(&|k| local(k).z, 0.0),
            },
            stiffness: pad(&|k| walls[k].stiffness, 0.0),
            damping: pad(&|k| walls[k].damping, 0.0),
            clearance: pad(&|k| walls[k].clearance, f64::INFINITY),
            radius: pad(&|k| walls[k].radius, 0.0),
            frictional: pad(&|k| f64::from(u8::from(walls[k].friction.is_some())), 0.0),
            laws: (0..n)
                .map(|k| walls.get(k).and_then(|s| s.friction).unwrap_or(NO_FRICTION))
                .collect(),
            axis: Vec3s::filled(n, Vector3::zeros()),
            tangent: Vec3s::filled(n, Vector3::zeros()),
            arm: Vec3s::filled(n, Vector3::zeros()),
            normal: Vec3s::filled(n, Vector3::zeros()),
            push: vec![0.0; n],
            pushing: vec![0.0; n],
            wall_arm: Vec3s::filled(n, Vector3::zeros()),
            slide: Vec3s::filled(n, Vector3::zeros()),
            speed: vec![0.0; n],
            friction: Vec3s::filled(n, Vector3::zeros()),
        })
    }

    /// Gathers each contact's body and frame (`frames`: the wall
    /// contacts' frames, in order) and finds every contact's push and
    /// friction.
    pub fn evaluate(
        &mut self,
        rotation: &[Matrix3<f64>],
        cfg: &Config,
        omega: &Vec3s,
        axis: &Vec3s,
        frames: &[AxisFrame],
        mut slopes: Option<&mut Slopes>,
    ) {
        let k = f64x4::splat;
        let zero = k(0.0);
        let last = self.count - 1;
        for j in (0..self.body.len()).step_by(LANES) {
            let bodies = [
                self.body[j],
                self.body[j + 1],
                self.body[j + 2],
                self.body[j + 3],
            ];
            let rm = [
                &rotation[bodies[0]],
                &rotation[bodies[1]],
                &rotation[bodies[2]],
                &rotation[bodies[3]],
            ];
            let e = |row: usize, col: usize| {
                f64x4::new([
                    rm[0][(row, col)],
                    rm[1][(row, col)],
                    rm[2][(row, col)],
                    rm[3][(row, col)],
                ])
            };
            let r = [
                [e(0, 0), e(0, 1), e(0, 2)],
                [e(1, 0), e(1, 1), e(1, 2)],
                [e(2, 0), e(2, 1), e(2, 2)],
            ];
            let l = load3(&self.local, j);
            // arm = R local, row by row as nalgebra's product.
            let arm = [
                r[0][0] * l[0] + r[0][1] * l[1] + r[0][2] * l[2],
                r[1][0] * l[0] + r[1][1] * l[1] + r[1][2] * l[2],
                r[2][0] * l[0] + r[2][1] * l[1] + r[2][2] * l[2],
            ];
            let [b0, b1, b2, b3] = bodies;
            let soa = |a: &Vec3s| {
                let c = |c: &[f64]| f64x4::new([c[b0], c[b1], c[b2], c[b3]]);
                [c(&a.x), c(&a.y), c(&a.z)]
            };
            let (x, v, w) = (soa(cfg.position), soa(cfg.velocity), soa(omega));
            store3(&mut self.axis, j, soa(axis));
            // The padding's frame is the last contact's (its clearance
            // keeps it off the wall).
            let fr = |l: usize| &frames[(j + l).min(last)];
            let (f0, f1, f2, f3) = (fr(0), fr(1), fr(2), fr(3));
            let point = [
                f64x4::new([f0.point.x, f1.point.x, f2.point.x, f3.point.x]),
                f64x4::new([f0.point.y, f1.point.y, f2.point.y, f3.point.y]),
                f64x4::new([f0.point.z, f1.point.z, f2.point.z, f3.point.z]),
            ];
            let t = [
                f64x4::new([f0.tangent.x, f1.tangent.x, f2.tangent.x, f3.tangent.x]),
                f64x4::new([f0.tangent.y, f1.tangent.y, f2.tangent.y, f3.tangent.y]),
                f64x4::new([f0.tangent.z, f1.tangent.z, f2.tangent.z, f3.tangent.z]),
            ];
            store3(&mut self.tangent, j, t);
            let p = [x[0] + arm[0], x[1] + arm[1], x[2] + arm[2]];
            let wa = cross(w, arm);
            let u = [v[0] + wa[0], v[1] + wa[1], v[2] + wa[2]];
            let d = [p[0] - point[0], p[1] - point[1], p[2] - point[2]];
            let td = dot(t, d);
            let e = [d[0] - t[0] * td, d[1] - t[1] * td, d[2] - t[2] * td];
            let r = dot(e, e).sqrt();
            let gap = lane(&self.clearance, j);
            let touching = r.cmp_gt(gap);
            let inv_r = k(1.0) / r;
            let n = [e[0] * inv_r, e[1] * inv_r, e[2] * inv_r];
            let (stiff, damp) = (lane(&self.stiffness, j), lane(&self.damping, j));
            let push = (stiff * (r - gap) + damp * dot(n, u)).max(zero);
            let pushing = touching & push.cmp_gt(zero);
            // Friction at the wall point q = arm + n radius.
            let rad = lane(&self.radius, j);
            let q = [
                arm[0] + n[0] * rad,
                arm[1] + n[1] * rad,
                arm[2] + n[2] * rad,
            ];
            let wq = cross(w, q);
            let vq = [v[0] + wq[0], v[1] + wq[1], v[2] + wq[2]];
            let nv = dot(n, vq);
            let slide = [vq[0] - n[0] * nv, vq[1] - n[1] * nv, vq[2] - n[2] * nv];
            let speed = dot(slide, slide).sqrt();
            store3(&mut self.arm, j, arm);
            store3(&mut self.normal, j, n);
            store(&mut self.push, j, push);
            store(&mut self.pushing, j, pushing.blend(k(1.0), zero));
            store3(&mut self.wall_arm, j, q);
            store3(&mut self.slide, j, slide);
            store(&mut self.speed, j, speed);
            if let Some(sl) = slopes.as_deref_mut() {
                // As `Forces::curved_support` records them (a contact
                // without friction: the push's arm for the wall's).
                let w = &mut sl.walls;
                let frictional = lane(&self.frictional, j).cmp_eq(k(1.0));
                store3(&mut w.arm, j, arm);
                store3(
                    &mut w.wall_arm,
                    j,
                    [
                        frictional.blend(q[0], arm[0]),
                        frictional.blend(q[1], arm[1]),
                        frictional.blend(q[2], arm[2]),
                    ],
                );
                store3(&mut w.normal, j, n);
                store3(&mut w.round, j, cross(t, n));
                store(&mut w.geometric, j, push * inv_r);
                store(&mut sl.wall_pushing, j, pushing.blend(k(1.0), zero));
            }
        }
        self.friction_laws(slopes);
    }

    /// The friction of every contact from its push and slide: the decay
    /// (an exponential, zero without a Stribeck part) one contact at a
    /// time, the rest in lanes, as `FrictionLaw::force_and_slope`.
    fn friction_laws(&mut self, mut slopes: Option<&mut Slopes>) {
        let k = f64x4::splat;
        let zero = k(0.0);
        let mut decay = [0.0; LANES];
        let mut dynamic = [0.0; LANES];
        let mut stribeck = [0.0; LANES];
        let mut reg = [0.0; LANES];
        for j in (0..self.body.len()).step_by(LANES) {
            for l in 0..LANES {
                let law = &self.laws[j + l];
                decay[l] = law.decay(self.speed[j + l]);
                dynamic[l] = law.dynamic;
                stribeck[l] = law.stribeck_velocity;
                reg[l] = law.regularisation;
            }
            let (decay, dynamic, vs, vr) = (
                f64x4::new(decay),
                f64x4::new(dynamic),
                f64x4::new(stribeck),
                f64x4::new(reg),
            );
            let (v, normal, slide) = (
                lane(&self.speed, j),
                lane(&self.push, j),
                load3(&self.slide, j),
            );
            let inv_w = k(1.0) / (v * v + vr * vr).sqrt();
            let g = (dynamic + decay) * normal * inv_w;
            let inv_w2 = inv_w * inv_w;
            let dmu = decay * (k(-2.0) * (v / vs) / vs);
            let dg = normal * dmu * inv_w - g * v * inv_w2;
            let sliding = !v.cmp_eq(zero);
            let on =
                lane(&self.frictional, j).cmp_eq(k(1.0)) & lane(&self.pushing, j).cmp_eq(k(1.0));
            let force = neg_scaled(slide, g);
            let inv_v = k(1.0) / v;
            let dir = [slide[0] * inv_v, slide[1] * inv_v, slide[2] * inv_v];
            let keep = on & sliding;
            let friction = force.map(|c| keep.blend(c, zero));
            let (g, vdg) = (on.blend(g, zero), keep.blend(v * dg, zero));
            let dir = dir.map(|c| keep.blend(c, zero));
            store3(&mut self.friction, j, friction);
            if let Some(sl) = slopes.as_deref_mut() {
                let w = &mut sl.walls;
                store(&mut w.friction_g, j, g);
                store(&mut w.friction_vdg, j, vdg);
                store3(&mut w.slide_direction, j, dir);
                let per_push = k(1.0) / normal;
                store3(&mut w.friction_per_push, j, friction.map(|c| c * per_push));
            }
        }
    }

    /// How many wall contacts (without the padding).
    pub fn count(&self) -> usize {
        self.count
    }

    /// Contact `k`'s body and whether it pushes.
    #[inline]
    pub fn pushing(&self, k: usize) -> Option<usize> {
        (self.pushing[k] == 1.0).then_some(self.body[k])
    }

    /// Contact `k`'s push force on its body and the torque about the
    /// body's centre, as `Forces::press` adds them.
    #[inline]
    pub fn push_load(&self, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let n = self.normal.get(k);
        let f = -n * self.push[k];
        (f, self.arm.get(k).cross(&f))
    }

    /// Contact `k`'s friction force and torque (None: no friction).
    #[inline]
    pub fn friction_load(&self, k: usize) -> Option<(Vector3<f64>, Vector3<f64>)> {
        (self.frictional[k] == 1.0).then(|| {
            let ff = self.friction.get(k);
            (ff, self.wall_arm.get(k).cross(&ff))
        })
    }

    /// Contact `k`'s wall force (its friction torque about `axis`, the
    /// body's axis), as `Forces::press` reports it.
    pub fn wall_force(&self, k: usize, friction_torque: Option<Vector3<f64>>) -> WallForce {
        if self.pushing[k] != 1.0 {
            return WallForce::default();
        }
        let mut wall = WallForce {
            normal: self.push[k],
            in_contact: true,
            ..WallForce::default()
        };
        if let Some(t) = friction_torque {
            let (ff, n) = (self.friction.get(k), self.normal.get(k));
            let up = -self.tangent.get(k);
            wall.axial_friction = ff.dot(&up);
            wall.tangential_friction = up.cross(&n).dot(&ff);
            wall.friction_torque = t.dot(&self.axis.get(k));
        }
        wall
    }

    /// Makes room in `slopes` for these contacts' slopes.
    pub fn prepare(&self, slopes: &mut Slopes) {
        slopes.prepare_walls(self.count, &self.body, &self.stiffness, &self.damping);
    }
}

/// -s g, as nalgebra's `-s * g`.
#[inline(always)]
fn neg_scaled(s: V3, g: f64x4) -> V3 {
    [neg(s[0]) * g, neg(s[1]) * g, neg(s[2]) * g]
}
