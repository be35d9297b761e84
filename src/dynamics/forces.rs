//! Forces and torques on every body for a given configuration and velocity:
//! the parasitic spring-dampers between bodies and to the anchors, gravity,
//! mud drag and hydraulic end forces, stabilizers, rig inputs, VARD, scripted
//! loads and the bit-rock interaction. Also the stored energy, which uses the
//! same joint geometry.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wide::f64x4;

pub use super::configuration::{Config, Configuration};
use super::contact_slopes::{ContactSlope, Slopes};
use super::hinges::{self, HingeOut, HingeTable, Kinks, Sides};
use super::lanes::{self, Window3, Window3Mut, LANES};
use super::soa::{cross, mat_vec, matrix, rotation, Num, Vec3s};
use super::wall_lanes::WallLanes;
use crate::inputs::Inputs;
use crate::loads::rock::{thesis_torque, BitRockState};
use crate::model::{AxisFrame, Chain, Joint, LoadSetup, Support};
use crate::params::BitAxial;
use crate::rig::IncidentState;

/// Time-dependent context of one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct StepContext {
    /// Start of the step and its length (s).
    pub t0: f64,
    pub h: f64,
    /// VARD phase at the evaluation time (rad).
    pub vard_phase: f64,
    /// Hole bottom at the start of the step (m).
    pub hole_bottom: f64,
    /// Unwrapped rotation angle of the bit (rad) at the evaluation time
    /// (0 where no load reads it: only the thesis's resistant torque does).
    pub bit_angle: f64,
    /// With a drawworks: the height of the drill line's drum end at the
    /// evaluation time (m) and its velocity (m/s).
    pub drum: Option<(f64, f64)>,
    /// What incidents left in force (see `rig::incidents`).
    pub incidents: IncidentState,
}

impl StepContext {
    /// The context of a static solve or a linearisation: time 0, no
    /// drawworks motion (the hook load is the input's), no incidents.
    pub fn quiet(h: f64, hole_bottom: f64) -> StepContext {
        StepContext {
            t0: 0.0,
            h,
            vard_phase: 0.0,
            hole_bottom,
            bit_angle: 0.0,
            drum: None,
            incidents: IncidentState::default(),
        }
    }
}

/// Reaction of one stabilizer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StabilizerForce {
    /// Force of the stabilizer on the string (N, inertial x, y and z; z
    /// is zero in the vertical hole).
    pub fx: f64,
    pub fy: f64,
    pub fz: f64,
    pub in_contact: bool,
}

/// Wall contact of one body (or a stabilizer's friction).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WallForce {
    /// Normal force of the wall on the string (N, >= 0, towards the axis).
    pub normal: f64,
    /// Friction force: along the string axis (inertial Z, N, up positive)
    /// and round it (along Z x n for the outward normal n, N).
    pub axial_friction: f64,
    pub tangential_friction: f64,
    /// Torque of the friction about the body's axis (N m).
    pub friction_torque: f64,
    pub in_contact: bool,
}

/// Forces of one evaluation, and the by-products the outputs report.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceEval {
    /// Net force on each body's centre of gravity (N, inertial).
    pub force: Vec3s,
    /// Net torque on each body about its centre of gravity (N m, inertial).
    pub torque: Vec3s,
    /// Rotation matrix of each body (body to inertial).
    pub rotation: Vec<Matrix3<f64>>,
    /// Axial force in each hinge (N, compression positive).
    pub hinge_compression: Vec<f64>,
    /// Torque transmitted by each hinge to the body below (N m).
    pub hinge_torque: Vec<f64>,
    pub stabilizers: Vec<StabilizerForce>,
    /// Wall contact of each body (empty without wall contact).
    pub wall: Vec<WallForce>,
    pub bit: BitRockState,
    /// Torque on bit from the thesis's resistant torque (N m) and its slope.
    pub thesis_tob: f64,
    pub thesis_tob_slope: f64,
    /// Upward force on the string at the top: anchor reaction or hook (N).
    pub top_axial_force: f64,
    /// Upward force of a held bit's anchor on the string (N).
    pub bottom_axial_force: f64,
    /// Torque of a held top's anchor on the string about the axis (N m).
    pub top_anchor_torque: f64,
    /// Axial force in the top and bottom anchors (N, compression positive).
    pub top_anchor_compression: f64,
    pub bottom_anchor_compression: f64,
    /// Torque applied at the top (N m).
    pub surface_torque: f64,
    /// Elastic torque of a stuck bit's hold on the bit about its axis (N m).
    pub stuck_torque: f64,
    /// In a curved hole, each pressing support's slopes that the iteration
    /// matrix leaves out (see `contact_slopes`).
    pub slopes: Slopes,
}

impl ForceEval {
    pub fn new(chain: &Chain) -> ForceEval {
        let n = chain.body_count();
        ForceEval {
            force: Vec3s::filled(n, Vector3::zeros()),
            torque: Vec3s::filled(n, Vector3::zeros()),
            rotation: vec![Matrix3::identity(); n],
            hinge_compression: vec![0.0; n - 1],
            hinge_torque: vec![0.0; n - 1],
            stabilizers: vec![StabilizerForce::default(); chain.stabilizers.len()],
            wall: vec![WallForce::default(); chain.wall_contacts.len()],
            bit: BitRockState::default(),
            thesis_tob: 0.0,
            thesis_tob_slope: 0.0,
            top_axial_force: 0.0,
            bottom_axial_force: 0.0,
            top_anchor_torque: 0.0,
            top_anchor_compression: 0.0,
            bottom_anchor_compression: 0.0,
            surface_torque: 0.0,
            stuck_torque: 0.0,
            slopes: Slopes::default(),
        }
    }

    /// Whether each support pushes: the stabilizers, then the bodies' wall
    /// contacts (the order of the iteration matrix's links).
    pub fn contacts(&self) -> impl Iterator<Item = bool> + '_ {
        self.stabilizers
            .iter()
            .map(|s| s.in_contact)
            .chain(self.wall.iter().map(|w| w.in_contact))
    }

    /// Total torque on bit (N m).
    pub fn tob(&self) -> f64 {
        self.bit.tob + self.thesis_tob
    }

    /// The axial load the bit carries from below (N, pushing up): the
    /// rock's WOB, a dead load, or a held bit's anchor force.
    pub fn bit_axial_load(&self, setup: &LoadSetup) -> f64 {
        match setup.bit_axial {
            BitAxial::Rock => self.bit.wob,
            BitAxial::Load => setup.bit_load,
            BitAxial::Held => self.bottom_axial_force,
            BitAxial::Free => 0.0,
        }
    }
}

/// One side of a joint: the hinge point, its velocity, the body's axis,
/// rotation and angular velocity (all inertial).
struct Side {
    p: Vector3<f64>,
    u: Vector3<f64>,
    n: Vector3<f64>,
    q: UnitQuaternion<f64>,
    w: Vector3<f64>,
}

impl Side {
    /// A ground point holding the string in the orientation `q`.
    fn held(p: Vector3<f64>, q: UnitQuaternion<f64>) -> Side {
        Side {
            p,
            u: Vector3::zeros(),
            n: q * Vector3::z(),
            q,
            w: Vector3::zeros(),
        }
    }

    fn ground(p: Vector3<f64>) -> Side {
        Side {
            p,
            u: Vector3::zeros(),
            n: Vector3::z(),
            q: UnitQuaternion::identity(),
            w: Vector3::zeros(),
        }
    }
}

/// What a joint does to its two sides.
struct JointOut {
    /// Force on side b at its hinge point (side a gets the opposite).
    f_b: Vector3<f64>,
    /// Torques on each side besides the moment of the hinge force.
    t_a: Vector3<f64>,
    t_b: Vector3<f64>,
    compression: f64,
    torque: f64,
}

/// The parasitic element between side a (above) and side b (below).
///
/// Translational energy 1/2 [k_t |d|^2 + (k_a - k_t) (n.d)^2] with d the
/// hinge gap and n the mean axis; rotational energy
/// 1/2 [k_b |th|^2 + (k_tor - k_b) th_z^2] with th = 2 vec(q_a^-1 q_b), which
/// is the relative rotation vector to third order and has the same
/// coordinates in both bodies' frames. Forces and torques are the exact
/// gradients (so the joint conserves energy); the dampers act on the
/// objective relative velocities (gap rate in the hinge's rotating frame,
/// relative angular velocity) with the same axis split, so rigid rotation of
/// a deformed hinge dissipates nothing.
fn joint(j: &Joint, a: &Side, b: &Side) -> JointOut {
    joint_on(j, a, b, None)
}

/// [`joint`], or with the axial/transverse split along a fixed `axis`
/// instead of the two sides' mean: an anchor in a curved hole restrains
/// its body across the hole's axis at the anchor, however far the body
/// has slid along it (a hook carries a string metres below the rig floor's
/// reference; the mean axis would tip the gap into the transverse spring).
fn joint_on(j: &Joint, a: &Side, b: &Side, axis: Option<Vector3<f64>>) -> JointOut {
    let n = axis.unwrap_or_else(|| (a.n + b.n) * 0.5);
    let d = b.p - a.p;
    // Rate of the gap seen in the hinge's own rotating frame (objective):
    // a preloaded hinge that only turns with the string does not damp.
    let u = b.u - a.u - ((a.w + b.w) * 0.5).cross(&d);
    let nd = n.dot(&d);
    let nu = n.dot(&u);
    let dk = j.k_axial - j.k_transverse;
    let spring = d * j.k_transverse + n * (dk * nd);
    let damper = u * j.c_transverse + n * ((j.c_axial - j.c_transverse) * nu);
    let f_b = -(spring + damper);
    // Gradient of the axis-dependent energy with respect to each body's
    // rotation (dn = (dtheta x n_side) / 2).
    let arm = if axis.is_some() { 0.0 } else { -0.5 * dk * nd };
    let mut t_a = a.n.cross(&d) * arm;
    let mut t_b = b.n.cross(&d) * arm;
    let mut axial_torque = 0.0;
    if j.k_bending != 0.0 || j.k_torsional != 0.0 {
        // q_b q_a^-1 is q_a (q_a^-1 q_b) q_a^-1: its vector part is the
        // relative rotation's vector part s rotated into the inertial frame,
        // so the torques are computed there, without rotation matrices.
        let mut q = (b.q * a.q.inverse()).into_inner();
        if q.w < 0.0 {
            q = -q;
        }
        let s = q.imag();
        let th = s * 2.0;
        // The axial component of th is the same seen from either body.
        let th_axial = th.dot(&a.n);
        let dk = j.k_torsional - j.k_bending;
        let ga = th * j.k_bending + a.n * (dk * th_axial);
        let gb = th * j.k_bending + b.n * (dk * th_axial);
        t_a += ga * q.w - ga.cross(&s);
        let tb_world = -(gb * q.w + gb.cross(&s));
        axial_torque += tb_world.dot(&n);
        t_b += tb_world;
    }
    if j.c_bending != 0.0 || j.c_torsional != 0.0 {
        let wr = b.w - a.w;
        let tb = -(wr * j.c_bending + n * ((j.c_torsional - j.c_bending) * n.dot(&wr)));
        axial_torque += tb.dot(&n);
        t_b += tb;
        t_a -= tb;
    }
    JointOut {
        f_b,
        t_a,
        t_b,
        compression: j.k_axial * nd + j.c_axial * nu,
        torque: axial_torque,
    }
}

/// The force evaluator: owns its scratch space so a step allocates nothing.
#[derive(Debug, Clone)]
pub struct Forces {
    pub eval: ForceEval,
    /// Each body's hinge points, axis, inertial angular velocity and
    /// orientation (one array per component).
    sides: Sides,
    /// Each body's arms from its centre of gravity to its top and bottom
    /// hinge points in its own frame (fixed; `sides` has them inertial).
    local_top: Vec3s,
    local_bottom: Vec3s,
    /// The hinges as arrays, and what they did (None: a hinge without
    /// rotational stiffness or damping; each hinge then goes through
    /// [`joint`]).
    hinge_table: Option<HingeTable>,
    hinge_out: HingeOut,
    /// The mud's forces at the bends (None without hinge pressure areas).
    kinks: Option<Kinks>,
    /// In a curved hole (empty in the vertical one): each support's frame
    /// at the foot of the perpendicular from its contact point
    /// (stabilizers, then wall contacts), until the first evaluation the
    /// frame at its reference depth.
    frames: Vec<AxisFrame>,
    /// The contact point each frame was found from: a frame depends on
    /// nothing else, so the same point (an output evaluation at a state,
    /// then the step from it) reuses it.
    found_from: Vec<Vector3<f64>>,
    /// The survey interval each frame was found in, where the next search
    /// for it starts (the frame is the same from any start).
    intervals: Vec<usize>,
    /// Whether `frames` are held (a step's, from its start) or found anew
    /// from each evaluated configuration.
    frozen: bool,
    /// A curved hole's wall contacts, four at a time (None: one at a
    /// time, as in the vertical hole).
    wall_lanes: Option<WallLanes>,
    /// Whether evaluations record the supports' slopes in
    /// [`ForceEval::slopes`] (the step solver sets it per step).
    pub record_slopes: bool,
    /// The hole's frames at the top and at the bottom of the string in its
    /// reference configuration, and the anchors' reference orientations.
    ends: Option<Ends>,
}

/// One body's frame at a configuration (or four bodies', in lanes): its
/// rotation, inertial angular velocity, arms to its hinge points and
/// their positions and velocities.
struct BodyFrame<T> {
    r: [[T; 3]; 3],
    omega: [T; 3],
    arm_top: [T; 3],
    arm_bottom: [T; 3],
    top_p: [T; 3],
    top_u: [T; 3],
    bottom_p: [T; 3],
    bottom_u: [T; 3],
}

/// The frame of a body at orientation `q` (w, i, j, k), position `x`,
/// velocity `v`, angular velocity `w` (body frame), with arms `lt`, `lb`
/// (body frame): nalgebra's arithmetic, component by component (`soa`),
/// so that a lane is the scalar body bit for bit.
#[inline(always)]
fn body_frame<T: Num>(
    q: [T; 4],
    x: [T; 3],
    v: [T; 3],
    w: [T; 3],
    lt: [T; 3],
    lb: [T; 3],
) -> BodyFrame<T> {
    let r = rotation(q[0], q[1], q[2], q[3]);
    let omega = mat_vec(&r, w);
    let arm_top = mat_vec(&r, lt);
    let arm_bottom = mat_vec(&r, lb);
    let (ut, ub) = (cross(omega, arm_top), cross(omega, arm_bottom));
    let add = |a: [T; 3], b: [T; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    BodyFrame {
        r,
        omega,
        arm_top,
        arm_bottom,
        top_p: add(x, arm_top),
        top_u: add(v, ut),
        bottom_p: add(x, arm_bottom),
        bottom_u: add(v, ub),
    }
}

/// Where a curved hole's string is anchored and what its bit drills along.
#[derive(Debug, Clone, Copy)]
struct Ends {
    top: AxisFrame,
    bottom: AxisFrame,
    top_orientation: UnitQuaternion<f64>,
    bottom_orientation: UnitQuaternion<f64>,
}

impl Forces {
    pub fn new(chain: &Chain) -> Forces {
        let n = chain.body_count();
        let (reference_frames, ends) = match &chain.hole {
            Some(h) => (
                chain
                    .stabilizers
                    .iter()
                    .chain(&chain.wall_contacts)
                    .map(|s| h.frame(s.depth))
                    .collect(),
                Some(Ends {
                    top: h.frame(0.0),
                    bottom: h.frame(chain.length()),
                    top_orientation: chain.reference_orientation(0),
                    bottom_orientation: chain.reference_orientation(n - 1),
                }),
            ),
            None => (Vec::new(), None),
        };
        let arms: Vec<_> = chain.bodies.iter().map(|b| b.hinge_arms()).collect();
        let wall_lanes = ends.and(WallLanes::new(chain));
        let mut eval = ForceEval::new(chain);
        if let Some(wl) = &wall_lanes {
            wl.prepare(&mut eval.slopes);
        }
        let intervals = match &chain.hole {
            Some(h) => reference_frames.iter().map(|f| h.interval(f.md)).collect(),
            None => Vec::new(),
        };
        Forces {
            eval,
            sides: Sides::new(n),
            local_top: Vec3s::from_fn(n, |i| arms[i].0),
            local_bottom: Vec3s::from_fn(n, |i| arms[i].1),
            hinge_table: HingeTable::new(&chain.hinges),
            hinge_out: HingeOut::new(chain.hinges.len()),
            kinks: (!chain.hinge_pressure_area.is_empty())
                .then(|| Kinks::new(&chain.hinge_pressure_area)),
            found_from: vec![Vector3::repeat(f64::NAN); reference_frames.len()],
            intervals,
            frames: reference_frames,
            frozen: false,
            record_slopes: false,
            wall_lanes,
            ends,
        }
    }

    /// In a curved hole, finds each support's frame of the axis (the foot
    /// of the perpendicular from its contact point) for the bodies at
    /// `body(i)` (position of the centre of gravity, orientation) and
    /// holds them until [`thaw`](Self::thaw): a step's contact is measured
    /// from the axis's tangent line at the foot found at its start, which
    /// differs from the arc by the curvature times the square of the
    /// step's axial travel (1e-9 m at 1 mm). A pure function of the state.
    pub fn freeze(
        &mut self,
        chain: &Chain,
        body: impl Fn(usize) -> (Vector3<f64>, UnitQuaternion<f64>),
    ) {
        self.locate(chain, body);
        self.frozen = self.ends.is_some();
    }

    /// Lets each evaluation find its supports' frames again.
    pub fn thaw(&mut self) {
        self.frozen = false;
    }

    fn locate(
        &mut self,
        chain: &Chain,
        body: impl Fn(usize) -> (Vector3<f64>, UnitQuaternion<f64>),
    ) {
        let Some(hole) = &chain.hole else {
            return;
        };
        let supports = chain.stabilizers.iter().chain(&chain.wall_contacts);
        let frames = self.frames.iter_mut().zip(self.found_from.iter_mut());
        for ((sup, interval), (f, from)) in supports.zip(self.intervals.iter_mut()).zip(frames) {
            let (x, q) = body(sup.body);
            let local = Vector3::new(0.0, 0.0, sup.axial_offset) - chain.bodies[sup.body].cg_offset;
            let p = x + q * local;
            if p != *from {
                (*f, *interval) = hole.project_from(&p, *interval);
                *from = p;
            }
        }
    }

    /// Rotation, axis, inertial angular velocity and hinge arms of every
    /// body for a configuration, and its hinge points' positions and
    /// velocities (nalgebra's arithmetic, component by component: see
    /// `soa`).
    fn kinematics(&mut self, cfg: &Config) {
        let n = self.local_top.len();
        let full = n / LANES * LANES;
        let (lt, lb) = (&self.local_top, &self.local_bottom);
        let sd = &mut self.sides;
        let rot = &mut self.eval.rotation[..n];
        let o = cfg.orientation;
        {
            // Whole lanes cut to their count first (see `lanes::window`).
            let count = full / LANES;
            let rows = &mut rot.as_chunks_mut::<LANES>().0[..count];
            let q4 = |c| lanes::window(c, 0, count);
            let (ow, oi, oj, ok) = (q4(&o.w), q4(&o.i), q4(&o.j), q4(&o.k));
            let w3 = |v| Window3::new(v, 0, count);
            let (xs, vs, ws, lts, lbs) = (
                w3(cfg.position),
                w3(cfg.velocity),
                w3(cfg.omega),
                w3(lt),
                w3(lb),
            );
            let out = |v| Window3Mut::new(v, 0, count);
            let mut top_p = out(&mut sd.top_p);
            let mut top_u = out(&mut sd.top_u);
            let mut bottom_p = out(&mut sd.bottom_p);
            let mut bottom_u = out(&mut sd.bottom_u);
            let mut axis = out(&mut sd.axis);
            let mut omega = out(&mut sd.omega);
            let mut arm_top = out(&mut sd.arm_top);
            let mut arm_bottom = out(&mut sd.arm_bottom);
            for k in 0..count {
                let q = [
                    f64x4::new(ow[k]),
                    f64x4::new(oi[k]),
                    f64x4::new(oj[k]),
                    f64x4::new(ok[k]),
                ];
                let f = body_frame(q, xs.get(k), vs.get(k), ws.get(k), lts.get(k), lbs.get(k));
                top_p.set(k, f.top_p);
                top_u.set(k, f.top_u);
                bottom_p.set(k, f.bottom_p);
                bottom_u.set(k, f.bottom_u);
                axis.set(k, [f.r[0][2], f.r[1][2], f.r[2][2]]);
                omega.set(k, f.omega);
                arm_top.set(k, f.arm_top);
                arm_bottom.set(k, f.arm_bottom);
                let r = f.r;
                let (r0, r1, r2) = (
                    [r[0][0].to_array(), r[0][1].to_array(), r[0][2].to_array()],
                    [r[1][0].to_array(), r[1][1].to_array(), r[1][2].to_array()],
                    [r[2][0].to_array(), r[2][1].to_array(), r[2][2].to_array()],
                );
                for (l, m) in rows[k].iter_mut().enumerate() {
                    *m = Matrix3::new(
                        r0[0][l], r0[1][l], r0[2][l], r1[0][l], r1[1][l], r1[2][l], r2[0][l],
                        r2[1][l], r2[2][l],
                    );
                }
            }
        }
        let get = |a: &Vec3s, i: usize| [a.x[i], a.y[i], a.z[i]];
        for (i, rot) in rot.iter_mut().enumerate().skip(full) {
            let q = [o.w[i], o.i[i], o.j[i], o.k[i]];
            let (x, v, w) = (
                get(cfg.position, i),
                get(cfg.velocity, i),
                get(cfg.omega, i),
            );
            let f = body_frame(q, x, v, w, get(lt, i), get(lb, i));
            *rot = matrix(&f.r);
            let set = |a: &mut Vec3s, v: [f64; 3]| (a.x[i], a.y[i], a.z[i]) = (v[0], v[1], v[2]);
            set(&mut sd.top_p, f.top_p);
            set(&mut sd.top_u, f.top_u);
            set(&mut sd.bottom_p, f.bottom_p);
            set(&mut sd.bottom_u, f.bottom_u);
            set(&mut sd.axis, [f.r[0][2], f.r[1][2], f.r[2][2]]);
            set(&mut sd.omega, f.omega);
            set(&mut sd.arm_top, f.arm_top);
            set(&mut sd.arm_bottom, f.arm_bottom);
        }
        sd.q.w[..n].copy_from_slice(&o.w[..n]);
        sd.q.i[..n].copy_from_slice(&o.i[..n]);
        sd.q.j[..n].copy_from_slice(&o.j[..n]);
        sd.q.k[..n].copy_from_slice(&o.k[..n]);
    }

    #[inline]
    fn omega_world(&self, i: usize) -> Vector3<f64> {
        self.sides.omega.get(i)
    }

    #[inline]
    fn axis(&self, i: usize) -> Vector3<f64> {
        self.sides.axis.get(i)
    }

    #[inline]
    fn arm_top(&self, i: usize) -> Vector3<f64> {
        self.sides.arm_top.get(i)
    }

    #[inline]
    fn arm_bot(&self, i: usize) -> Vector3<f64> {
        self.sides.arm_bottom.get(i)
    }

    #[inline]
    fn side(&self, cfg: &Config, i: usize, top: bool) -> Side {
        let sd = &self.sides;
        let (p, u) = if top {
            (sd.top_p.get(i), sd.top_u.get(i))
        } else {
            (sd.bottom_p.get(i), sd.bottom_u.get(i))
        };
        Side {
            p,
            u,
            n: self.axis(i),
            q: cfg.orientation.get(i),
            w: self.omega_world(i),
        }
    }

    /// Evaluates every force and torque for `cfg` at the context `ctx`.
    /// The contributions are added in a fixed order (the sums, and so the
    /// results, are bit for bit the same from run to run).
    pub fn evaluate(
        &mut self,
        chain: &Chain,
        setup: &LoadSetup,
        inputs: &Inputs,
        ctx: &StepContext,
        cfg: &Config,
    ) {
        if self.ends.is_some() && !self.frozen {
            self.locate(chain, |i| (cfg.position.get(i), cfg.orientation.get(i)));
        }
        self.eval.slopes.clear();
        self.kinematics(cfg);
        self.gravity_and_drag(chain, setup, cfg);
        self.hinges(chain, cfg);
        self.anchors(chain, cfg);
        self.mud_pressure(chain);
        self.rig_inputs(setup, inputs, ctx, cfg);
        self.bit_loads(setup, ctx, cfg);
        self.vard(chain, inputs, ctx);
        self.scripted_loads(chain, setup, ctx);
        self.stabilizers(chain, cfg);
        self.wall_contacts(chain, cfg);
        self.incidents(chain, ctx, cfg);
    }

    /// Starts every body's force and torque with its weight and mud drag.
    fn gravity_and_drag(&mut self, chain: &Chain, setup: &LoadSetup, cfg: &Config) {
        if self.ends.is_some() {
            // In a curved hole the drag splits along each body's own axis.
            for (i, body) in chain.bodies.iter().enumerate() {
                let (a, v, w) = (self.axis(i), cfg.velocity.get(i), self.omega_world(i));
                let va = a.dot(&v);
                let f = -(v - a * va) * body.drag_lateral
                    - a * (body.drag_axial * va)
                    - Vector3::z() * (body.segment.mass * setup.gravity);
                self.eval.force.set(i, f);
                self.eval
                    .torque
                    .set(i, -a * (body.drag_torsional * a.dot(&w)));
            }
            return;
        }
        let n = chain.bodies.len();
        let (fx, fy, fz) = self.eval.force.first_mut(n);
        let (tx, ty, tz) = self.eval.torque.first_mut(n);
        let (vx, vy, vz) = cfg.velocity.first(n);
        let wz = &self.sides.omega.z[..n];
        for (i, body) in chain.bodies[..n].iter().enumerate() {
            fx[i] = -body.drag_lateral * vx[i];
            fy[i] = -body.drag_lateral * vy[i];
            fz[i] = -body.drag_axial * vz[i] - body.segment.mass * setup.gravity;
            (tx[i], ty[i], tz[i]) = (0.0, 0.0, -body.drag_torsional * wz[i]);
        }
    }

    /// The parasitic elements between consecutive bodies: all at once
    /// (`hinges`), or one [`joint`] at a time.
    fn hinges(&mut self, chain: &Chain, cfg: &Config) {
        if let Some(table) = &self.hinge_table {
            hinges::evaluate(table, &self.sides, &mut self.hinge_out);
            self.apply_hinges();
            return;
        }
        for (j, hinge) in chain.hinges.iter().enumerate() {
            let a = self.side(cfg, j, false);
            let b = self.side(cfg, j + 1, true);
            let out = joint(hinge, &a, &b);
            self.apply_joint(j, Some(j + 1), &out);
            self.eval.hinge_compression[j] = out.compression;
            self.eval.hinge_torque[j] = out.torque;
        }
    }

    /// The ground points the top and bottom anchors hold the string to,
    /// each with the fixed axis its split is along in a curved hole (see
    /// [`joint_on`]; `None`: the two sides' mean, the vertical hole's).
    fn grounds(&self, chain: &Chain) -> [(Side, Option<Vector3<f64>>); 2] {
        match &self.ends {
            Some(e) => [
                Side::held(e.top.point, e.top_orientation),
                Side::held(e.bottom.point, e.bottom_orientation),
            ]
            .map(|g| {
                let axis = g.n;
                (g, Some(axis))
            }),
            None => [
                (Side::ground(Vector3::zeros()), None),
                (Side::ground(Vector3::new(0.0, 0.0, -chain.length())), None),
            ],
        }
    }

    /// The anchors from the ends of the string to the ground.
    fn anchors(&mut self, chain: &Chain, cfg: &Config) {
        let n = chain.body_count();
        self.eval.top_axial_force = 0.0;
        self.eval.bottom_axial_force = 0.0;
        self.eval.top_anchor_torque = 0.0;
        let [(top_ground, top_axis), (bottom_ground, bottom_axis)] = self.grounds(chain);
        if !chain.top_anchor.is_empty() {
            let a = top_ground;
            let b = self.side(cfg, 0, true);
            let out = joint_on(&chain.top_anchor, &a, &b, top_axis);
            let arm = self.arm_top(0);
            self.eval.force.add(0, out.f_b);
            self.eval.torque.add(0, arm.cross(&out.f_b) + out.t_b);
            self.eval.top_axial_force = out.f_b.z;
            self.eval.top_anchor_torque = out.torque;
            self.eval.top_anchor_compression = out.compression;
        }
        if !chain.bottom_anchor.is_empty() {
            let a = self.side(cfg, n - 1, false);
            let b = bottom_ground;
            let out = joint_on(&chain.bottom_anchor, &a, &b, bottom_axis);
            let arm = self.arm_bot(n - 1);
            self.eval.force.sub(n - 1, out.f_b);
            self.eval
                .torque
                .add(n - 1, arm.cross(&(-out.f_b)) + out.t_a);
            self.eval.bottom_axial_force = match &self.ends {
                Some(e) => -out.f_b.dot(&-e.bottom.tangent),
                None => -out.f_b.z,
            };
            self.eval.bottom_anchor_compression = out.compression;
        }
    }

    /// Mud pressure: on the exposed end faces and the annular steps where
    /// the section changes (normal to them) and on each body's lateral
    /// surface (see `Body::lateral_pressure`).
    fn mud_pressure(&mut self, chain: &Chain) {
        let n = chain.body_count();
        if chain.hydraulic_top != 0.0 || chain.hydraulic_bottom != 0.0 {
            let n0 = self.eval.rotation[0].column(2).into_owned();
            self.point_force(0, true, n0 * -chain.hydraulic_top);
            let nb = self.eval.rotation[n - 1].column(2).into_owned();
            self.point_force(n - 1, false, nb * chain.hydraulic_bottom);
        }
        if let Some(kinks) = self.kinks.as_mut() {
            // The cut faces at a bend of a curved hole's string: their net
            // force, across the mean axis, half on each side's hinge point
            // (`point_force` at each, in lanes).
            kinks.evaluate(&self.sides);
            let ev = &mut self.eval;
            for j in 0..chain.hinge_pressure_area.len() {
                let f = kinks.force.get(j);
                ev.force.add(j, f);
                ev.torque.add(j, kinks.on_a.get(j));
                ev.force.add(j + 1, f);
                ev.torque.add(j + 1, kinks.on_b.get(j));
            }
        }
        for step in &chain.hydraulic_steps {
            let axis = self.eval.rotation[step.body].column(2).into_owned();
            self.point_force(step.body, false, axis * step.force);
        }
        let n = chain.bodies.len();
        let (nx, ny, nz) = self.sides.axis.first(n);
        let ev = &mut self.eval;
        let rot = &ev.rotation[..n];
        for (i, body) in chain.bodies[..n].iter().enumerate() {
            if body.lateral_pressure != 0.0 {
                let axis = Vector3::new(nx[i], ny[i], nz[i]);
                let f = (Vector3::z() - axis * axis.z) * body.lateral_pressure;
                ev.force.add(i, f);
                // About an offset centre of gravity (a centred body's arm
                // is zero, and so the torque).
                if body.cg_offset != Vector3::zeros() {
                    let arm = -(rot[i] * body.cg_offset);
                    ev.torque.add(i, arm.cross(&f));
                }
            }
        }
    }

    /// Rig inputs at the top: hook load (the input, or with a drawworks
    /// the drill line's tension at this configuration) and surface torque.
    fn rig_inputs(&mut self, setup: &LoadSetup, inputs: &Inputs, ctx: &StepContext, cfg: &Config) {
        if setup.top_on_hook {
            let hook = match (setup.drill_line, ctx.drum) {
                (Some((k, c)), Some((drum, drum_rate))) => {
                    let top = self.side(cfg, 0, true);
                    (k * (drum - top.p.z) + c * (drum_rate - top.u.z)).max(0.0)
                }
                _ => inputs.hook_load,
            };
            self.point_force(0, true, Vector3::new(0.0, 0.0, hook));
            self.eval.top_axial_force += hook;
        }
        self.eval.surface_torque = if setup.top_driven {
            inputs.surface_torque
        } else {
            0.0
        };
        if self.ends.is_some() {
            let t = self.axis(0) * self.eval.surface_torque;
            self.eval.torque.add(0, t);
        } else {
            self.eval.torque.z[0] += self.eval.surface_torque;
        }
    }

    /// Boundary loads at the bit: a dead load, the bit-rock law, the
    /// thesis's resistant torque.
    fn bit_loads(&mut self, setup: &LoadSetup, ctx: &StepContext, cfg: &Config) {
        let n = cfg.position.len();
        let mut bit_force = 0.0;
        if setup.bit_axial == BitAxial::Load {
            bit_force += setup.bit_load;
        }
        let bit_omega = cfg.omega.get(n - 1).z;
        self.eval.bit = match &setup.bit_rock {
            Some(law) => {
                let arm = self.arm_bot(n - 1);
                let (z_bit, v_bit) = match &self.ends {
                    Some(e) => e.bottom.along(
                        &(cfg.position.get(n - 1) + arm),
                        &(cfg.velocity.get(n - 1) + self.omega_world(n - 1).cross(&arm)),
                    ),
                    None => (
                        cfg.position.get(n - 1).z + arm.z,
                        cfg.velocity.get(n - 1).z + self.omega_world(n - 1).cross(&arm).z,
                    ),
                };
                let inc = &ctx.incidents;
                if inc.rock_strength != 1.0 || inc.bit_friction != 1.0 {
                    law.scaled(inc.rock_strength, inc.bit_friction).evaluate(
                        z_bit,
                        v_bit,
                        bit_omega,
                        ctx.hole_bottom,
                        ctx.h,
                    )
                } else {
                    law.evaluate(z_bit, v_bit, bit_omega, ctx.hole_bottom, ctx.h)
                }
            }
            None => BitRockState::default(),
        };
        bit_force += self.eval.bit.wob;
        let f = match &self.ends {
            Some(e) => -e.bottom.tangent * bit_force,
            None => Vector3::new(0.0, 0.0, bit_force),
        };
        self.point_force(n - 1, false, f);
        let (tt, tt_slope) = match &setup.thesis_torque {
            Some(tt) => thesis_torque(
                tt,
                setup.regularization_speed,
                ctx.t0 + ctx.h / 2.0,
                ctx.bit_angle,
                bit_omega,
            ),
            None => (0.0, 0.0),
        };
        self.eval.thesis_tob = tt;
        self.eval.thesis_tob_slope = tt_slope;
        if self.ends.is_some() {
            let t = self.axis(n - 1) * (self.eval.bit.tob + tt);
            self.eval.torque.sub(n - 1, t);
        } else {
            self.eval.torque.z[n - 1] -= self.eval.bit.tob + tt;
        }
    }

    /// The VARD tool: an axial force along its body's axis.
    fn vard(&mut self, chain: &Chain, inputs: &Inputs, ctx: &StepContext) {
        if inputs.vard.enabled && inputs.vard.amplitude != 0.0 {
            let k = chain.vard_body;
            let axis = self.eval.rotation[k].column(2).into_owned();
            self.eval
                .force
                .add(k, axis * (inputs.vard.amplitude * ctx.vard_phase.sin()));
        }
    }

    /// Scripted point loads and torques.
    fn scripted_loads(&mut self, chain: &Chain, setup: &LoadSetup, ctx: &StepContext) {
        for l in &setup.loads {
            let value = l.value_over_step(ctx.t0, ctx.h);
            if value != 0.0 {
                let i = l.body;
                let axis = l.load.axis.index();
                if l.is_torque() {
                    let mut t = self.eval.torque.get(i);
                    t[axis] += value;
                    self.eval.torque.set(i, t);
                } else {
                    let mut f = Vector3::zeros();
                    f[axis] = value;
                    let local = Vector3::new(0.0, 0.0, l.axial_offset) - chain.bodies[i].cg_offset;
                    let arm = self.eval.rotation[i] * local;
                    self.eval.force.add(i, f);
                    self.eval.torque.add(i, arm.cross(&f));
                }
            }
        }
    }

    /// Incidents: a stuck bit held in rotation by a torsional spring to the
    /// orientation it stuck at (the stiffness and damping of the hinge
    /// above it, as if the rock were one more segment), and a lateral
    /// impulse delivered as a force over the step at its body's centre.
    fn incidents(&mut self, chain: &Chain, ctx: &StepContext, cfg: &Config) {
        self.eval.stuck_torque = 0.0;
        let n = chain.body_count();
        if let (Some(stuck), Some(above)) = (ctx.incidents.stuck, chain.hinges.last()) {
            let hold = Joint {
                k_torsional: above.k_torsional,
                c_torsional: above.c_torsional,
                ..Joint::default()
            };
            let a = self.side(cfg, n - 1, false);
            let b = Side {
                p: a.p,
                u: Vector3::zeros(),
                n: stuck.orientation * Vector3::z(),
                q: stuck.orientation,
                w: Vector3::zeros(),
            };
            let out = joint(&hold, &a, &b);
            self.eval.torque.add(n - 1, out.t_a);
            // What breaks a stuck bit free is the twist it holds, not the
            // damper's share.
            let spring = Joint {
                c_torsional: 0.0,
                ..hold
            };
            let elastic = joint(&spring, &a, &b).t_a;
            self.eval.stuck_torque = (self.eval.rotation[n - 1].transpose() * elastic).z;
        }
        if let Some((i, f)) = ctx.incidents.impulse {
            self.eval.force.add(i, f);
        }
    }

    /// Supports: lateral spring-dampers to the hole axis beyond their
    /// clearance, with friction on the wall if they have it.
    fn stabilizers(&mut self, chain: &Chain, cfg: &Config) {
        for (s, sup) in chain.stabilizers.iter().enumerate() {
            let w = self.support(chain, sup, s, cfg);
            self.eval.stabilizers[s] = StabilizerForce {
                fx: w.0.x,
                fy: w.0.y,
                fz: w.0.z,
                in_contact: w.1.in_contact,
            };
        }
    }

    /// Every body's contact with the hole wall.
    fn wall_contacts(&mut self, chain: &Chain, cfg: &Config) {
        let first = chain.stabilizers.len();
        if let Some(wl) = self.wall_lanes.as_mut() {
            let (sd, ev) = (&self.sides, &mut self.eval);
            let slopes = self.record_slopes.then_some(&mut ev.slopes);
            let frames = &self.frames[first..];
            wl.evaluate(&ev.rotation, cfg, &sd.omega, &sd.axis, frames, slopes);
            // Added to the bodies in the contacts' order, as the scalar
            // loop below adds them.
            let mut pushing = 0;
            for k in 0..wl.count() {
                let Some(i) = wl.pushing(k) else {
                    ev.wall[k] = WallForce::default();
                    continue;
                };
                let (f, t) = wl.push_load(k);
                ev.force.add(i, f);
                ev.torque.add(i, t);
                let friction = wl.friction_load(k);
                if let Some((ff, tf)) = friction {
                    ev.force.add(i, ff);
                    ev.torque.add(i, tf);
                }
                ev.wall[k] = wl.wall_force(k, friction.map(|(_, tf)| tf));
                pushing += 1;
            }
            if self.record_slopes {
                ev.slopes.walls_recorded(pushing);
            }
            return;
        }
        for (k, sup) in chain.wall_contacts.iter().enumerate() {
            self.eval.wall[k] = self.support(chain, sup, first + k, cfg).1;
        }
    }

    /// One support's force on its body, added to the body: the radial push
    /// (lateral, inertial x and y) and the wall contact it makes. Friction
    /// acts at the point of the body's surface on the wall (radius out from
    /// the support point along the outward normal), against that point's
    /// sliding velocity (its velocity less the radial part).
    fn support(
        &mut self,
        chain: &Chain,
        sup: &Support,
        index: usize,
        cfg: &Config,
    ) -> (Vector3<f64>, WallForce) {
        let i = sup.body;
        let local = Vector3::new(0.0, 0.0, sup.axial_offset) - chain.bodies[i].cg_offset;
        let arm = self.eval.rotation[i] * local;
        let p = cfg.position.get(i) + arm;
        let u = cfg.velocity.get(i) + self.omega_world(i).cross(&arm);
        if let Some(frame) = self.frames.get(index).copied() {
            return self.curved_support(sup, &frame, i, arm, p, u, cfg);
        }
        let (k, c, gap) = (sup.stiffness, sup.damping, sup.clearance);
        if gap == 0.0 {
            let f = Vector3::new(-(k * p.x + c * u.x), -(k * p.y + c * u.y), 0.0);
            self.eval.force.add(i, f);
            self.eval.torque.add(i, arm.cross(&f));
            let wall = WallForce {
                in_contact: true,
                ..WallForce::default()
            };
            return (f, wall);
        }
        let r = p.x.hypot(p.y);
        if r <= gap {
            return (Vector3::zeros(), WallForce::default());
        }
        let n = Vector3::new(p.x / r, p.y / r, 0.0);
        let push = (k * (r - gap) + c * n.dot(&u)).max(0.0);
        if push <= 0.0 {
            return (Vector3::zeros(), WallForce::default());
        }
        let (f, wall, _) = self.press(sup, i, arm, n, push, None, cfg);
        (f, wall)
    }

    /// A support's push on its body along -n at arm `arm`, and its
    /// friction at the surface point on the wall, against that point's
    /// sliding velocity (its velocity less the radial part). `up`: the
    /// hole's axis in a curved hole (None: the vertical hole's z), which
    /// the axial and tangential parts of the friction are measured along.
    #[allow(clippy::too_many_arguments)]
    fn press(
        &mut self,
        sup: &Support,
        i: usize,
        arm: Vector3<f64>,
        n: Vector3<f64>,
        push: f64,
        up: Option<Vector3<f64>>,
        cfg: &Config,
    ) -> (Vector3<f64>, WallForce, Option<Rub>) {
        let f = -n * push;
        self.eval.force.add(i, f);
        self.eval.torque.add(i, arm.cross(&f));
        let mut wall = WallForce {
            normal: push,
            in_contact: true,
            ..WallForce::default()
        };
        let mut rub = None;
        if let Some(law) = &sup.friction {
            let q = arm + n * sup.radius;
            let v = cfg.velocity.get(i) + self.omega_world(i).cross(&q);
            let slide = v - n * n.dot(&v);
            let (ff, g, vdg, direction) = if self.record_slopes {
                law.force_and_slope(push, &slide)
            } else {
                (law.force(push, &slide), 0.0, 0.0, Vector3::zeros())
            };
            rub = Some(Rub {
                wall_arm: q,
                force: ff,
                g,
                vdg,
                direction,
            });
            self.eval.force.add(i, ff);
            let t = q.cross(&ff);
            self.eval.torque.add(i, t);
            match up {
                Some(up) => {
                    wall.axial_friction = ff.dot(&up);
                    wall.tangential_friction = up.cross(&n).dot(&ff);
                }
                None => {
                    wall.axial_friction = ff.z;
                    wall.tangential_friction = Vector3::z().cross(&n).dot(&ff);
                }
            }
            wall.friction_torque = t.dot(&self.axis(i));
        }
        (f, wall, rub)
    }

    /// [`support`](Self::support) in a curved hole: the offset, the push
    /// and the sliding velocity measured across the axis's tangent at the
    /// support's frame; axial friction is along the hole, up positive.
    #[allow(clippy::too_many_arguments)]
    fn curved_support(
        &mut self,
        sup: &Support,
        frame: &AxisFrame,
        i: usize,
        arm: Vector3<f64>,
        p: Vector3<f64>,
        u: Vector3<f64>,
        cfg: &Config,
    ) -> (Vector3<f64>, WallForce) {
        let (k, c, gap) = (sup.stiffness, sup.damping, sup.clearance);
        let e = frame.across(&(p - frame.point));
        if gap == 0.0 {
            let f = -(e * k + frame.across(&u) * c);
            self.eval.force.add(i, f);
            self.eval.torque.add(i, arm.cross(&f));
            let wall = WallForce {
                in_contact: true,
                ..WallForce::default()
            };
            return (f, wall);
        }
        let r = e.norm();
        if r <= gap {
            return (Vector3::zeros(), WallForce::default());
        }
        // One division for the normal and the geometric stiffness (every
        // wall contact, every Newton iteration).
        let inv_r = 1.0 / r;
        let n = e * inv_r;
        let push = (k * (r - gap) + c * n.dot(&u)).max(0.0);
        if push <= 0.0 {
            return (Vector3::zeros(), WallForce::default());
        }
        let (f, wall, rub) = self.press(sup, i, arm, n, push, Some(-frame.tangent), cfg);
        if !self.record_slopes {
            return (f, wall);
        }
        let rub = rub.unwrap_or(Rub {
            wall_arm: arm,
            force: Vector3::zeros(),
            g: 0.0,
            vdg: 0.0,
            direction: Vector3::zeros(),
        });
        self.eval.slopes.push(ContactSlope {
            body: i,
            arm,
            wall_arm: rub.wall_arm,
            normal: n,
            round: frame.tangent.cross(&n),
            stiffness: k,
            damping: c,
            geometric: push * inv_r,
            friction_g: rub.g,
            friction_vdg: rub.vdg,
            slide_direction: rub.direction,
            friction_per_push: rub.force * (1.0 / push),
        });
        (f, wall)
    }

    /// Adds what `hinges::evaluate` found to the bodies, in the order
    /// the per-joint loop adds it: body i gets the hinge above it (as its
    /// side b), then the hinge below (as its side a).
    fn apply_hinges(&mut self) {
        let out = &self.hinge_out;
        let m = self.eval.hinge_torque.len();
        if m > 0 {
            // Body by body in that order: the body at the top gets its
            // hinge's a side, the last its b side, each body between
            // (f + f_b above) - f_b below and (t + on_b above) + on_a
            // below, those in vector lanes.
            let ev = &mut self.eval;
            let [f_b, on_a, on_b] = [&out.f_b, &out.on_a, &out.on_b].map(|v| {
                let (x, y, z) = v.first(m);
                [x, y, z]
            });
            let (fx, fy, fz) = ev.force.first_mut(m + 1);
            let (tx, ty, tz) = ev.torque.first_mut(m + 1);
            for (c, (force, torque)) in [(fx, tx), (fy, ty), (fz, tz)].into_iter().enumerate() {
                let (f_b, on_a, on_b) = (f_b[c], on_a[c], on_b[c]);
                force[0] -= f_b[0];
                torque[0] += on_a[0];
                let (above, below) = (&f_b[..m - 1], &f_b[1..]);
                let (f, t) = (&mut force[1..m], &mut torque[1..m]);
                let ins = [above, below, &on_b[..m - 1], &on_a[1..]];
                lanes::map_lanes(m - 1, ins, [f, t], |[fa, fb, ob, oa], [f, t]| {
                    [(f + fa) - fb, (t + ob) + oa]
                });
                force[m] += f_b[m - 1];
                torque[m] += on_b[m - 1];
            }
        }
        self.eval
            .hinge_compression
            .copy_from_slice(&out.compression[..m]);
        self.eval.hinge_torque.copy_from_slice(&out.torque[..m]);
    }

    fn apply_joint(&mut self, a: usize, b: Option<usize>, out: &JointOut) {
        let arm_a = self.arm_bot(a);
        self.eval.force.sub(a, out.f_b);
        self.eval.torque.add(a, arm_a.cross(&(-out.f_b)) + out.t_a);
        if let Some(b) = b {
            let arm_b = self.arm_top(b);
            self.eval.force.add(b, out.f_b);
            self.eval.torque.add(b, arm_b.cross(&out.f_b) + out.t_b);
        }
    }

    /// A force at body i's top (or bottom) hinge point.
    fn point_force(&mut self, i: usize, top: bool, f: Vector3<f64>) {
        let arm = if top {
            self.arm_top(i)
        } else {
            self.arm_bot(i)
        };
        self.eval.force.add(i, f);
        self.eval.torque.add(i, arm.cross(&f));
    }
}

/// Where a support's friction acts and what it is: the wall point's arm
/// from the body's centre of gravity, the force, the sliding velocity.
struct Rub {
    wall_arm: Vector3<f64>,
    force: Vector3<f64>,
    /// The slope's parts (see `FrictionLaw::force_and_slope`).
    g: f64,
    vdg: f64,
    direction: Vector3<f64>,
}

/// Elastic energy stored in one joint (J), consistent with [`joint`].
fn joint_energy(j: &Joint, a: &Side, b: &Side) -> f64 {
    joint_energy_on(j, a, b, None)
}

/// [`joint_energy`] with the split along a fixed axis (see [`joint_on`]).
fn joint_energy_on(j: &Joint, a: &Side, b: &Side, axis: Option<Vector3<f64>>) -> f64 {
    let n = axis.unwrap_or_else(|| (a.n + b.n) * 0.5);
    let d = b.p - a.p;
    let nd = n.dot(&d);
    let mut e = 0.5 * (j.k_transverse * d.norm_squared() + (j.k_axial - j.k_transverse) * nd * nd);
    if j.k_bending != 0.0 || j.k_torsional != 0.0 {
        let mut q = (a.q.inverse() * b.q).into_inner();
        if q.w < 0.0 {
            q = -q;
        }
        let th = q.imag() * 2.0;
        e += 0.5 * (j.k_bending * th.norm_squared() + (j.k_torsional - j.k_bending) * th.z * th.z);
    }
    e
}

/// Energy of a state: kinetic, elastic (joints, stabilizers, bit contact),
/// gravitational and that of a constant bit load (J). Work done by inputs,
/// dampers and mud pressure is not included.
pub fn energy(chain: &Chain, setup: &LoadSetup, cfg: &Config, hole_bottom: f64) -> f64 {
    let n = chain.body_count();
    let mut f = Forces::new(chain);
    f.kinematics(cfg);
    f.locate(chain, |i| (cfg.position.get(i), cfg.orientation.get(i)));
    let [(top_ground, top_axis), (bottom_ground, bottom_axis)] = f.grounds(chain);
    let mut e = 0.0;
    for (i, body) in chain.bodies.iter().enumerate() {
        let seg = &body.segment;
        let w = cfg.omega.get(i);
        e += 0.5 * seg.mass * cfg.velocity.get(i).norm_squared()
            + 0.5
                * (seg.transverse_inertia * (w.x * w.x + w.y * w.y)
                    + seg.polar_inertia * w.z * w.z)
            + seg.mass * setup.gravity * cfg.position.get(i).z;
    }
    for (j, hinge) in chain.hinges.iter().enumerate() {
        e += joint_energy(hinge, &f.side(cfg, j, false), &f.side(cfg, j + 1, true));
    }
    if !chain.top_anchor.is_empty() {
        e += joint_energy_on(
            &chain.top_anchor,
            &top_ground,
            &f.side(cfg, 0, true),
            top_axis,
        );
    }
    if !chain.bottom_anchor.is_empty() {
        e += joint_energy_on(
            &chain.bottom_anchor,
            &f.side(cfg, n - 1, false),
            &bottom_ground,
            bottom_axis,
        );
    }
    for (k, sup) in chain
        .stabilizers
        .iter()
        .chain(&chain.wall_contacts)
        .enumerate()
    {
        let i = sup.body;
        let local = Vector3::new(0.0, 0.0, sup.axial_offset) - chain.bodies[i].cg_offset;
        let p = cfg.position.get(i) + f.eval.rotation[i] * local;
        let r = match f.frames.get(k) {
            Some(frame) => frame.across(&(p - frame.point)).norm(),
            None => p.x.hypot(p.y),
        };
        let over = (r - sup.clearance).max(0.0);
        e += 0.5 * sup.stiffness * over * over;
    }
    // The bit's coordinate along the hole (its z in the vertical hole).
    let bottom = cfg.position.get(n - 1) + f.arm_bot(n - 1);
    let z_bit = match &f.ends {
        Some(e) => e.bottom.along(&bottom, &Vector3::zeros()).0,
        None => bottom.z,
    };
    if let Some(law) = &setup.bit_rock {
        let pen = (hole_bottom - z_bit).max(0.0);
        e += 0.5 * law.contact_stiffness * pen * pen;
    }
    // A constant vertical end force has potential -F z. (Mud pressure is
    // left out: the lumped lateral-surface pressure is conservative only to
    // second order in the hinge angles.)
    if setup.bit_axial == BitAxial::Load {
        e -= setup.bit_load * z_bit;
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::rotation::expmap;
    use crate::dynamics::Simulator;
    use crate::params::Params;

    /// The hinges evaluated four at a time (`hinges`) give the per-joint
    /// loop's forces, torques and hinge loads bit for bit, on a chain bent,
    /// twisted and moving in every direction (each body displaced and
    /// turned by a different amount), at 30 bodies and at 31 (a last lane
    /// of three hinges padded with a still body).
    #[test]
    fn the_hinges_at_once_are_the_joints_one_at_a_time() {
        for segments in [30usize, 31] {
            let set = [format!("string.segments={segments}")];
            let (p, _) = Params::load("params/default.yaml", &set).unwrap();
            let sim = Simulator::new(&p).unwrap();
            let (model, state, inputs) = (sim.model(), sim.state(), sim.inputs());
            let n = model.chain.body_count();
            let wobble = |i: usize, k: usize| ((i * 7 + k * 13) as f64 * 0.37).sin();
            let b = &state.bodies;
            let position: Vec<_> = (0..n)
                .map(|i| {
                    b.position.get(i)
                        + Vector3::new(wobble(i, 0), wobble(i, 1), wobble(i, 2)) * 1e-3
                })
                .collect();
            let velocity: Vec<_> = (0..n)
                .map(|i| Vector3::new(wobble(i, 3), wobble(i, 4), wobble(i, 5)))
                .collect();
            let orientation: Vec<_> = (0..n)
                .map(|i| {
                    let turn =
                        Vector3::new(wobble(i, 6) * 1e-2, wobble(i, 7) * 1e-2, wobble(i, 8) * 3.0);
                    b.orientation.get(i) * expmap(turn)
                })
                .collect();
            let omega: Vec<_> = (0..n)
                .map(|i| Vector3::new(wobble(i, 9), wobble(i, 10), 5.0 + wobble(i, 11)))
                .collect();
            let owned = Configuration::from_slices(&position, &velocity, &orientation, &omega);
            let cfg = owned.view();
            let ctx = StepContext::quiet(p.simulation.time_step, state.hole_bottom);
            let mut at_once = Forces::new(&model.chain);
            assert!(at_once.hinge_table.is_some());
            at_once.evaluate(&model.chain, &model.setup, inputs, &ctx, &cfg);
            let mut one_by_one = Forces::new(&model.chain);
            one_by_one.hinge_table = None;
            one_by_one.evaluate(&model.chain, &model.setup, inputs, &ctx, &cfg);
            let bits = |e: &ForceEval| -> Vec<u64> {
                let (f, t) = (&e.force, &e.torque);
                [&f.x, &f.y, &f.z, &t.x, &t.y, &t.z]
                    .into_iter()
                    .flatten()
                    .copied()
                    .chain(e.hinge_compression.iter().copied())
                    .chain(e.hinge_torque.iter().copied())
                    .map(f64::to_bits)
                    .collect()
            };
            assert_eq!(
                bits(&at_once.eval),
                bits(&one_by_one.eval),
                "{segments} bodies"
            );
            assert!(at_once.eval.hinge_torque.iter().any(|t| t.abs() > 1.0));
        }
    }

    /// The bodies' frames, four at a time with the rest one by one
    /// (`kinematics`), are nalgebra's own arithmetic on each body bit for
    /// bit: the rotation matrix, the inertial angular velocity, the arms,
    /// and the hinge points' positions and velocities, at 30 and 31
    /// bodies (the last lane partial), every body turned and moving
    /// differently.
    #[test]
    fn the_frames_in_lanes_are_nalgebras_body_by_body() {
        for segments in [30usize, 31] {
            let set = [format!("string.segments={segments}")];
            let (p, _) = Params::load("params/default.yaml", &set).unwrap();
            let sim = Simulator::new(&p).unwrap();
            let chain = &sim.model().chain;
            let n = chain.body_count();
            let wobble = |i: usize, k: usize| ((i * 7 + k * 13) as f64 * 0.37).sin();
            let v3 =
                |i: usize, k: usize| Vector3::new(wobble(i, k), wobble(i, k + 1), wobble(i, k + 2));
            let position: Vec<_> = (0..n).map(|i| v3(i, 0) * 10.0).collect();
            let velocity: Vec<_> = (0..n).map(|i| v3(i, 3)).collect();
            let orientation: Vec<_> = (0..n)
                .map(|i| expmap(Vector3::new(wobble(i, 6), wobble(i, 7), 3.0 * wobble(i, 8))))
                .collect();
            let omega: Vec<_> = (0..n).map(|i| v3(i, 9) * 20.0).collect();
            let owned = Configuration::from_slices(&position, &velocity, &orientation, &omega);
            let mut f = Forces::new(chain);
            f.kinematics(&owned.view());
            let bits = |v: &Vector3<f64>| v.map(f64::to_bits);
            for i in 0..n {
                let r = orientation[i].to_rotation_matrix().into_inner();
                assert_eq!(
                    f.eval.rotation[i].map(f64::to_bits),
                    r.map(f64::to_bits),
                    "{i}"
                );
                let (lt, lb) = chain.bodies[i].hinge_arms();
                let (om, at, ab) = (r * omega[i], r * lt, r * lb);
                let cfg = owned.view();
                let side = |top| f.side(&cfg, i, top);
                assert_eq!(bits(&f.omega_world(i)), bits(&om), "{i}");
                assert_eq!(bits(&f.arm_top(i)), bits(&at), "{i}");
                assert_eq!(bits(&f.arm_bot(i)), bits(&ab), "{i}");
                assert_eq!(bits(&f.axis(i)), bits(&r.column(2).into_owned()), "{i}");
                assert_eq!(bits(&side(true).p), bits(&(position[i] + at)), "{i}");
                assert_eq!(
                    bits(&side(true).u),
                    bits(&(velocity[i] + om.cross(&at))),
                    "{i}"
                );
                assert_eq!(bits(&side(false).p), bits(&(position[i] + ab)), "{i}");
                assert_eq!(
                    bits(&side(false).u),
                    bits(&(velocity[i] + om.cross(&ab))),
                    "{i}"
                );
                assert_eq!(side(true).q, orientation[i], "{i}");
            }
        }
    }

    /// A curved hole's wall contacts four at a time (`wall_lanes`) give
    /// the one-at-a-time code's forces, torques, wall forces and slopes
    /// bit for bit, with the slopes recorded and not: on the reference
    /// well and the build-and-hold well a short way into a run, every
    /// body then moved across the hole by a different amount (some onto
    /// the wall, some off it, one still) and given its own velocity.
    #[test]
    fn the_wall_contacts_at_once_are_the_contacts_one_at_a_time() {
        for file in [
            "params/wells/reference_whirl.yaml",
            "params/wells/build_and_hold.yaml",
        ] {
            let set = ["simulation.time_step=0.006".to_string()];
            let (p, _) = Params::load(file, &set).unwrap();
            let mut sim = Simulator::new(&p).unwrap();
            sim.run_until(0.12).unwrap();
            let (model, state, inputs) = (sim.model(), sim.state(), sim.inputs());
            let n = model.chain.body_count();
            let wobble = |i: usize, k: usize| ((i * 7 + k * 13) as f64 * 0.37).sin();
            let b = &state.bodies;
            let position: Vec<_> = (0..n)
                .map(|i| {
                    b.position.get(i)
                        + Vector3::new(wobble(i, 0), wobble(i, 1), wobble(i, 2)) * 0.03
                })
                .collect();
            let velocity: Vec<_> = (0..n)
                .map(|i| match i % 9 {
                    0 => Vector3::zeros(),
                    _ => Vector3::new(wobble(i, 3), wobble(i, 4), wobble(i, 5)) * 0.2,
                })
                .collect();
            let orientation: Vec<_> = (0..n).map(|i| b.orientation.get(i)).collect();
            let omega: Vec<_> = (0..n)
                .map(|i| match i % 9 {
                    0 => Vector3::zeros(),
                    _ => Vector3::new(wobble(i, 9), wobble(i, 10), 10.0 * wobble(i, 11)),
                })
                .collect();
            let owned = Configuration::from_slices(&position, &velocity, &orientation, &omega);
            let cfg = owned.view();
            let ctx = StepContext::quiet(0.006, state.hole_bottom);
            for record in [false, true] {
                let mut at_once = Forces::new(&model.chain);
                assert!(at_once.wall_lanes.is_some(), "{file}");
                at_once.record_slopes = record;
                at_once.evaluate(&model.chain, &model.setup, inputs, &ctx, &cfg);
                let mut one_by_one = Forces::new(&model.chain);
                one_by_one.wall_lanes = None;
                one_by_one.record_slopes = record;
                one_by_one.evaluate(&model.chain, &model.setup, inputs, &ctx, &cfg);
                // Debug prints each f64 as the shortest text that reads
                // back to it, sign of zero included: equal text, equal bits.
                assert_eq!(
                    format!("{:?}", at_once.eval),
                    format!("{:?}", one_by_one.eval),
                    "{file}, slopes recorded: {record}"
                );
                let wall = &at_once.eval.wall;
                let touching = wall.iter().filter(|w| w.in_contact).count();
                let sliding = wall.iter().filter(|w| w.axial_friction != 0.0).count();
                assert!(
                    touching > 10 && touching + 10 < wall.len() && sliding > 10,
                    "{file}: {touching} of {} on the wall, {sliding} sliding",
                    wall.len()
                );
                assert_eq!(at_once.eval.slopes.is_empty(), !record);
            }
        }
    }
}
