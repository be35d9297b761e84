//! What the simulator reports at a sample time: per-body lateral position,
//! axial displacement, rotation and spin, hinge forces, bit and surface
//! quantities, stabilizer reactions and wall contact, plus the CSV contract of
//! `drillstring_sim simulate` (column names and order are stable).

use std::fmt::Write as _;

use nalgebra::Vector3;

use crate::dynamics::forces::StabilizerForce;
use crate::dynamics::Simulator;
use crate::model::chain::{Chain, Support};
use crate::rig::sensors::SurfaceTruth;

/// One body at a sample time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodySample {
    /// Lateral position of the geometric centre relative to the hole axis (m).
    pub x: f64,
    pub y: f64,
    /// Axial displacement of the geometric centre from its position at t = 0 (m, up positive).
    pub z: f64,
    /// Rotation about the string axis, unwrapped (rad).
    pub phi: f64,
    /// Angular velocity about the string axis (rad/s).
    pub omega: f64,
}

/// One stabilizer at a sample time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StabilizerSample {
    pub depth: f64,
    /// Reaction force of the stabilizer on the string (N).
    pub fx: f64,
    pub fy: f64,
    pub in_contact: bool,
}

/// One body's wall contact at a sample time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WallSample {
    /// Depth of the body's centre below the top of the string (m).
    pub depth: f64,
    /// Normal force of the wall on the string (N, >= 0).
    pub normal: f64,
    /// Friction force along the axis (N, up positive) and round it (N,
    /// along Z x n for the outward contact normal n).
    pub axial_friction: f64,
    pub tangential_friction: f64,
    /// Friction torque about the body's axis (N m).
    pub friction_torque: f64,
    pub in_contact: bool,
}

impl WallSample {
    /// Names of the reported quantities, in the order of
    /// [`values`](Self::values): the CSV's `wall_<i>_<name>` columns and the
    /// bindings' `wall_<name>` arrays.
    pub const QUANTITIES: [&'static str; 4] = [
        "normal",
        "axial_friction",
        "tangential_friction",
        "friction_torque",
    ];

    /// The reported quantities, in the order of [`QUANTITIES`](Self::QUANTITIES).
    pub fn values(&self) -> [f64; 4] {
        [
            self.normal,
            self.axial_friction,
            self.tangential_friction,
            self.friction_torque,
        ]
    }
}

/// Everything reported at one sample time (SI units, inertial frame, Z up,
/// bodies from 0 at the top).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sample {
    pub time: f64,
    pub bodies: Vec<BodySample>,
    /// Axial force in hinge j between bodies j and j+1 (N, compression positive).
    pub hinge_axial_force: Vec<f64>,
    /// Torque transmitted by hinge j (N m).
    pub hinge_torque: Vec<f64>,
    /// Weight on bit: upward force of the rock (or the bit boundary) (N).
    pub wob: f64,
    /// Torque on bit, resisting positive rotation (N m).
    pub tob: f64,
    /// Rate of penetration (m/s).
    pub rop: f64,
    /// Torque applied at the top (N m).
    pub surface_torque: f64,
    /// Upward force holding the string at the top (N).
    pub hook_load: f64,
    pub stabilizers: Vec<StabilizerSample>,
    /// Wall contact of every body, from the top (empty without
    /// `well.wall_contact`).
    pub wall: Vec<WallSample>,
    /// Height of the bit face (m, inertial Z) and its velocity (m/s).
    pub bit_height: f64,
    pub bit_velocity: f64,
    /// Depth of the hole bottom below the top's reference (m).
    pub hole_depth: f64,
    /// Height of the top hinge (m) and its axial velocity (m/s).
    pub top_height: f64,
    pub top_velocity: f64,
}

impl SurfaceTruth {
    /// What the surface sensors would read without lag or noise: the
    /// torque applied at the top (or a held top's anchor torque), the
    /// quill speed, the hook load and the height of the top hinge.
    pub fn capture(sim: &Simulator) -> SurfaceTruth {
        let eval = sim.last_forces();
        let top = sim.state().bodies.get(0);
        SurfaceTruth {
            torque: if sim.setup().top_driven {
                eval.surface_torque
            } else {
                eval.top_anchor_torque
            },
            speed: top.omega.z,
            hook_load: eval.top_axial_force,
            block_position: sim.state().top_hinge_height(sim.chain()),
        }
    }
}

/// Body `i`'s geometric centre `c` across the hole's axis (m) and the
/// direction "up along the hole" there. In a curved hole: at the foot of
/// the perpendicular from the centre, in the hole's high-side frame; in the
/// vertical hole: the inertial x and y (up is Z, given as `None`).
pub fn lateral_offset(
    chain: &Chain,
    c: &Vector3<f64>,
    i: usize,
) -> (f64, f64, Option<Vector3<f64>>) {
    match &chain.hole {
        Some(h) => {
            let foot = h.project(c, chain.body_depth(i));
            let [high, right, up] = h.high_side_frame(foot.md);
            let e = foot.across(&(c - foot.point));
            (e.dot(&high), e.dot(&right), Some(up))
        }
        None => (c.x, c.y, None),
    }
}

/// A stabilizer's reaction on the string across the hole (N): in the
/// hole's high-side frame at its depth in a curved hole, inertial x and y in
/// the vertical one.
pub fn stabilizer_lateral(chain: &Chain, a: &Support, f: &StabilizerForce) -> (f64, f64) {
    match &chain.hole {
        Some(h) => {
            let [high, right, _] = h.high_side_frame(a.depth);
            let v = Vector3::new(f.fx, f.fy, f.fz);
            (v.dot(&high), v.dot(&right))
        }
        None => (f.fx, f.fy),
    }
}

impl Sample {
    /// Captures the simulator's current state (forces from its last step).
    pub fn capture(sim: &Simulator) -> Sample {
        let chain = sim.chain();
        let state = sim.state();
        let initial = sim.initial_state();
        let eval = sim.last_forces();
        let n = chain.body_count();
        let bodies = (0..n)
            .map(|i| {
                let c = state.centre(chain, i);
                let (x, y, up) = lateral_offset(chain, &c, i);
                let c0 = initial.centre(chain, i);
                BodySample {
                    x,
                    y,
                    z: match up {
                        Some(up) => (c - c0).dot(&up),
                        None => c.z - c0.z,
                    },
                    phi: state.spin_angle(chain, i),
                    omega: state.bodies.omega.z[i],
                }
            })
            .collect();
        let stabilizers = chain
            .stabilizers
            .iter()
            .zip(&eval.stabilizers)
            .map(|(a, f)| {
                let (fx, fy) = stabilizer_lateral(chain, a, f);
                StabilizerSample {
                    depth: a.depth,
                    fx,
                    fy,
                    in_contact: f.in_contact,
                }
            })
            .collect();
        let wall = chain
            .wall_contacts
            .iter()
            .zip(&eval.wall)
            .map(|(c, w)| WallSample {
                depth: c.depth,
                normal: w.normal,
                axial_friction: w.axial_friction,
                tangential_friction: w.tangential_friction,
                friction_torque: w.friction_torque,
                in_contact: w.in_contact,
            })
            .collect();
        let (top_arm, _) = chain.bodies[0].hinge_arms();
        let (_, bot_arm) = chain.bodies[n - 1].hinge_arms();
        let top = state.bodies.get(0);
        let bit = state.bodies.get(n - 1);
        let top_arm_w = top.orientation * top_arm;
        let bot_arm_w = bit.orientation * bot_arm;
        let top_w = top.orientation * top.omega;
        let bit_w = bit.orientation * bit.omega;
        let wob = eval.bit_axial_load(sim.setup());
        let truth = SurfaceTruth::capture(sim);
        // The bit along the hole: its z in the vertical hole; in a curved
        // one up the tangent at the string's reference bottom, as the
        // bit-rock law measures it.
        let (bit_height, bit_velocity) = match &chain.hole {
            Some(h) => h.frame(chain.length()).along(
                &(bit.position + bot_arm_w),
                &(bit.velocity + bit_w.cross(&bot_arm_w)),
            ),
            None => (
                bit.position.z + bot_arm_w.z,
                bit.velocity.z + bit_w.cross(&bot_arm_w).z,
            ),
        };
        Sample {
            time: state.time,
            bodies,
            hinge_axial_force: eval.hinge_compression.clone(),
            hinge_torque: eval.hinge_torque.clone(),
            wob,
            tob: eval.tob(),
            rop: eval.bit.rop,
            surface_torque: truth.torque,
            hook_load: truth.hook_load,
            stabilizers,
            wall,
            bit_height,
            bit_velocity,
            hole_depth: -state.hole_bottom,
            top_height: truth.block_position,
            top_velocity: top.velocity.z + top_w.cross(&top_arm_w).z,
        }
    }

    /// True when every reported number is finite.
    pub fn is_finite(&self) -> bool {
        let scalars = [
            self.time,
            self.wob,
            self.tob,
            self.rop,
            self.surface_torque,
            self.hook_load,
            self.bit_height,
            self.bit_velocity,
            self.hole_depth,
            self.top_height,
            self.top_velocity,
        ];
        scalars.iter().all(|x| x.is_finite())
            && self.bodies.iter().all(|b| {
                [b.x, b.y, b.z, b.phi, b.omega]
                    .iter()
                    .all(|x| x.is_finite())
            })
            && self.hinge_axial_force.iter().all(|x| x.is_finite())
            && self.hinge_torque.iter().all(|x| x.is_finite())
            && self
                .stabilizers
                .iter()
                .all(|s| s.fx.is_finite() && s.fy.is_finite())
            && self
                .wall
                .iter()
                .all(|w| w.values().iter().all(|x| x.is_finite()))
    }

    /// The wall's friction torque on the whole string about its axis, and
    /// its axial friction force (the drag; N m, N): what the surface torque
    /// and hook load carry for the wall.
    pub fn wall_totals(&self) -> (f64, f64) {
        self.wall.iter().fold((0.0, 0.0), |(t, f), w| {
            (t + w.friction_torque, f + w.axial_friction)
        })
    }
}

/// The CSV header for `bodies` bodies, `stabilizers` stabilizers and
/// `walls` wall contacts (0, or one per body with `well.wall_contact`: the
/// columns of a run without wall contact are the thesis's).
pub fn csv_header(bodies: usize, stabilizers: usize, walls: usize) -> String {
    let mut cols = vec!["time".to_string()];
    for i in 0..bodies {
        for q in ["x", "y", "z", "phi", "omega"] {
            cols.push(format!("{q}_{i}"));
        }
    }
    for j in 0..bodies.saturating_sub(1) {
        cols.push(format!("axial_force_{j}"));
        cols.push(format!("torque_{j}"));
    }
    for c in ["wob", "tob", "rop", "surface_torque", "hook_load"] {
        cols.push(c.to_string());
    }
    for k in 0..stabilizers {
        cols.push(format!("stab_{k}_fx"));
        cols.push(format!("stab_{k}_fy"));
    }
    for i in 0..walls {
        for q in WallSample::QUANTITIES {
            cols.push(format!("wall_{i}_{q}"));
        }
    }
    cols.join(",")
}

/// Formats a number so that it reads back to the same bits (shortest
/// round-trip digits), in plain notation where that is short.
pub fn fmt_num(out: &mut String, x: f64) {
    let a = x.abs();
    if x == 0.0 {
        out.push('0');
    } else if (1e-4..1e15).contains(&a) {
        let _ = write!(out, "{x}");
    } else {
        let _ = write!(out, "{x:e}");
    }
}

impl Sample {
    /// One CSV row matching [`csv_header`].
    pub fn csv_row(&self) -> String {
        let mut s = String::with_capacity(32 * (6 * self.bodies.len() + 8));
        fmt_num(&mut s, self.time);
        for b in &self.bodies {
            for v in [b.x, b.y, b.z, b.phi, b.omega] {
                s.push(',');
                fmt_num(&mut s, v);
            }
        }
        for (f, t) in self.hinge_axial_force.iter().zip(&self.hinge_torque) {
            s.push(',');
            fmt_num(&mut s, *f);
            s.push(',');
            fmt_num(&mut s, *t);
        }
        for v in [
            self.wob,
            self.tob,
            self.rop,
            self.surface_torque,
            self.hook_load,
        ] {
            s.push(',');
            fmt_num(&mut s, v);
        }
        for st in &self.stabilizers {
            s.push(',');
            fmt_num(&mut s, st.fx);
            s.push(',');
            fmt_num(&mut s, st.fy);
        }
        for w in &self.wall {
            for v in w.values() {
                s.push(',');
                fmt_num(&mut s, v);
            }
        }
        s
    }
}
