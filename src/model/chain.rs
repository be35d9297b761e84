//! The chain: rigid bodies joined hinge to hinge by parasitic spring-dampers
//! (thesis 3.6-3.7), each body and hinge with properties of its own, the
//! anchors that realise the end conditions, the supports (stabilizers) with
//! their stiffness, and the fixed loads: the immutable model, built once
//! from validated parameters.

use nalgebra::{UnitQuaternion, Vector3};

use super::hole_axis::HoleAxis;

use super::section::{Section, Segment};
use crate::params::{
    BitAxial, BitLateral, BitTorsional, HingeDamping, Params, TopAxial, TopLateral, TopTorsional,
};

/// Stiffness and damping of one parasitic element (or an anchor to the
/// ground) in its local frame: translational diag(k_t, k_t, k_a), rotational
/// diag(k_b, k_b, k_tor), and the matching dampers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Joint {
    pub k_transverse: f64,
    pub k_axial: f64,
    pub k_bending: f64,
    pub k_torsional: f64,
    pub c_transverse: f64,
    pub c_axial: f64,
    pub c_bending: f64,
    pub c_torsional: f64,
}

impl Joint {
    /// True when the joint has no stiffness and no damping at all.
    pub fn is_empty(&self) -> bool {
        *self == Joint::default()
    }

    /// The joint with only the restrained directions kept (an anchor).
    pub fn restrained(&self, r: Restraint) -> Joint {
        let keep = |on: bool, x: f64| if on { x } else { 0.0 };
        Joint {
            k_transverse: keep(r.transverse, self.k_transverse),
            c_transverse: keep(r.transverse, self.c_transverse),
            k_axial: keep(r.axial, self.k_axial),
            c_axial: keep(r.axial, self.c_axial),
            k_bending: keep(r.bending, self.k_bending),
            c_bending: keep(r.bending, self.c_bending),
            k_torsional: keep(r.torsional, self.k_torsional),
            c_torsional: keep(r.torsional, self.c_torsional),
        }
    }
}

/// Which directions an end of the string is held in: lateral offset
/// (transverse), axial, tilt (bending) and rotation about the axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Restraint {
    pub transverse: bool,
    pub axial: bool,
    pub bending: bool,
    pub torsional: bool,
}

impl Restraint {
    /// The top's end conditions.
    pub fn top(p: &Params) -> Restraint {
        Restraint {
            transverse: p.top.lateral != TopLateral::Free,
            bending: p.top.lateral == TopLateral::Clamped,
            axial: p.top.axial == TopAxial::Held,
            torsional: p.top.torsional == TopTorsional::Held,
        }
    }

    /// The bit's end conditions (a pinned bit is free to tilt).
    pub fn bit(p: &Params) -> Restraint {
        Restraint {
            transverse: p.bit.lateral == BitLateral::Pinned,
            bending: false,
            axial: p.bit.axial == BitAxial::Held,
            torsional: p.bit.torsional == BitTorsional::Held,
        }
    }
}

/// One rigid body of the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Cross-section and material of the tube it is cut from.
    pub section: Section,
    /// Length, mass and inertias.
    pub segment: Segment,
    /// Depths below the top of the string of its top hinge and of its
    /// geometric centre (m).
    pub top_depth: f64,
    pub centre_depth: f64,
    /// Centre-of-gravity offset from the geometric centre, body frame (m).
    pub cg_offset: Vector3<f64>,
    /// External drag: lateral and axial (N s/m), torsional (N m s/rad).
    pub drag_lateral: f64,
    pub drag_axial: f64,
    pub drag_torsional: f64,
    /// Mud pressure on the lateral surface: rho_mud g A l
    /// (e_z - (n.e_z) n), the buoyancy of the body less the pressure its two
    /// cut faces would carry (N per unit of that vector). Zero for a straight
    /// vertical string; for a bent one it makes lateral stability follow the
    /// effective tension, as hydrostatic pressure does on a real pipe.
    pub lateral_pressure: f64,
}

impl Body {
    /// Offsets of the top and bottom hinge from the centre of gravity, in
    /// the body frame.
    pub fn hinge_arms(&self) -> (Vector3<f64>, Vector3<f64>) {
        let h = self.half_length();
        let e = self.cg_offset;
        (
            Vector3::new(0.0, 0.0, h) - e,
            Vector3::new(0.0, 0.0, -h) - e,
        )
    }

    /// Half the body's length (m): the arm of each hinge from its centre.
    pub fn half_length(&self) -> f64 {
        self.segment.length / 2.0
    }
}

/// A support: a lateral spring-damper from a point of the string to the
/// hole axis, active beyond a radial clearance (a stabilizer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Depth below the top of the string (m).
    pub depth: f64,
    /// Body it acts on.
    pub body: usize,
    /// Offset of the contact point from the body's geometric centre along
    /// the body axis (m, positive up).
    pub axial_offset: f64,
    /// Radial stiffness (N/m) and damping (N s/m) once in contact.
    pub stiffness: f64,
    pub damping: f64,
    /// Radial clearance to the hole wall (m); 0: always in contact.
    pub clearance: f64,
    /// Distance from the string's axis to the surface that touches the wall
    /// (m): the arm of the friction force round the axis.
    pub radius: f64,
    /// Friction on the wall while in contact; `None`: frictionless (the
    /// thesis's stabilizers).
    pub friction: Option<super::FrictionLaw>,
}

/// A run of equal bodies cut from one stretch of tube: where it starts and
/// how long its bodies are. Depths inside it are computed from its own top,
/// so a one-stretch string gives the same numbers as a uniform chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    pub top_depth: f64,
    pub first_body: usize,
    pub bodies: usize,
    pub body_length: f64,
}

/// Mud pressure times displaced area along one stretch.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PressureArea {
    pub top: f64,
    pub gradient: f64,
}

/// The mud's force on the annular step at a section change: along the axis
/// of the body above the change, at its bottom hinge, positive up (a
/// smaller section below: the step faces down, the mud pushes it up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    pub body: usize,
    pub force: f64,
}

/// The immutable description of the multibody chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// The bodies from the top (0) down to the bit (N-1).
    pub bodies: Vec<Body>,
    /// The parasitic element between bodies j and j+1 (N-1 of them).
    pub hinges: Vec<Joint>,
    /// How the bodies are laid out along the string.
    pub stretches: Vec<Stretch>,
    /// Anchor from the ground point (0, 0, 0) to the top hinge of body 0.
    pub top_anchor: Joint,
    /// Anchor from the ground point (0, 0, -L) to the bottom hinge of body N-1.
    pub bottom_anchor: Joint,
    pub stabilizers: Vec<Support>,
    /// Wall contact of every body, at its geometric centre, from the top
    /// down (empty unless `well.wall_contact`).
    pub wall_contacts: Vec<Support>,
    /// Length of the string L (m).
    pub length: f64,
    /// Hydraulic end forces (N): down at the top, up at the bit, each normal
    /// to the exposed end face (along the end body's axis).
    pub hydraulic_top: f64,
    pub hydraulic_bottom: f64,
    /// Forces of the mud on the annular steps where the section changes.
    pub hydraulic_steps: Vec<Step>,
    /// Per stretch, mud pressure times steel area at its top (N) and its
    /// growth per metre (N/m): p(s) A = top + gradient (s - stretch top).
    pub pressure_area: Vec<PressureArea>,
    /// Body carrying the VARD tool.
    pub vard_body: usize,
    /// The hole's axis where it is not vertical all the way (`None`: the
    /// vertical hole along the inertial z axis, the thesis's).
    pub hole: Option<HoleAxis>,
    /// Mud above the string's top (m of column) and rho_mud g (N/m^3):
    /// with a curved hole, pressure follows true vertical depth.
    mud_head: f64,
    rho_g: f64,
    /// With a curved hole, each body's geometric centre and orientation
    /// laid along the axis (see `HoleAxis::lay_out`); empty when vertical.
    pub reference: Vec<(Vector3<f64>, UnitQuaternion<f64>)>,
    /// With a curved hole and mud, each hinge's mud pressure times the
    /// steel area below it at its reference depth (N): the cut faces the
    /// hinge joins carry p A along each body's axis, which cancel along the
    /// string and leave p A (n_above - n_below) across it at a bend (what
    /// makes the wall's reaction follow the effective tension); empty
    /// otherwise.
    pub hinge_pressure_area: Vec<f64>,
}

impl Chain {
    pub fn new(p: &Params) -> Chain {
        let stretches = lay_out(p);
        let sections: Vec<Section> = p.string.sections.iter().map(Section::of).collect();
        let segments: Vec<Segment> = stretches
            .iter()
            .zip(&sections)
            .map(|(s, section)| Segment::new(section, s.body_length))
            .collect();
        let damping = DampingRule::new(p, &sections);
        let joints: Vec<Joint> = segments.iter().map(|s| damping.joint(s)).collect();
        let g = p.gravity;
        let mud = p.mud.hydraulic_forces;
        let mut bodies = Vec::with_capacity(p.string.segments);
        let mut hinges = Vec::with_capacity(p.string.segments.saturating_sub(1));
        for (k, stretch) in stretches.iter().enumerate() {
            let (section, segment) = (sections[k], segments[k]);
            let l = stretch.body_length;
            let lateral_pressure = if mud {
                p.mud.density * g * section.displaced_area * l
            } else {
                0.0
            };
            if k > 0 {
                // The hinge across a section change: the two half-bodies it
                // joins in series.
                hinges.push(damping.junction(&segments[k - 1], &segment));
            }
            for j in 0..stretch.bodies {
                if j > 0 {
                    hinges.push(joints[k]);
                }
                bodies.push(Body {
                    section,
                    segment,
                    top_depth: stretch.top_depth + j as f64 * l,
                    centre_depth: stretch.top_depth + (j as f64 + 0.5) * l,
                    cg_offset: Vector3::zeros(),
                    drag_lateral: p.mud.lateral_drag * l,
                    drag_axial: p.mud.axial_drag * l,
                    drag_torsional: p.mud.torsional_drag * l,
                    lateral_pressure,
                });
            }
        }
        let n = bodies.len();
        bodies[n - 1].cg_offset = Vector3::new(p.bit.cg_offset, 0.0, 0.0);
        let last = stretches[stretches.len() - 1];
        let length = last.top_depth + last.bodies as f64 * last.body_length;
        let rho_g = p.mud.density * g;
        let hole = (!p.well.survey.is_vertical()).then(|| HoleAxis::new(p.well.survey.clone()));
        // The column of mud above a depth of the string: measured depth
        // in the vertical hole (the thesis's numbers), true vertical depth
        // in a curved one.
        let head = |md: f64| {
            p.mud.pipe_length
                + match &hole {
                    Some(h) => h.tvd(md),
                    None => md,
                }
        };
        let top_area = bodies[0].section.displaced_area;
        let bit_area = bodies[n - 1].section.displaced_area;
        let (hydraulic_top, hydraulic_bottom) = if mud {
            (
                rho_g * p.mud.pipe_length * (top_area - p.mud.pipe_area),
                rho_g * head(p.string.length) * bit_area,
            )
        } else {
            (0.0, 0.0)
        };
        let pressure = stretches
            .iter()
            .zip(&sections)
            .map(|(s, section)| {
                if mud {
                    PressureArea {
                        top: rho_g * head(s.top_depth) * section.displaced_area,
                        gradient: rho_g * section.displaced_area,
                    }
                } else {
                    PressureArea::default()
                }
            })
            .collect::<Vec<_>>();
        // Each section change: the mud's pressure on the annular step,
        // p (A_above - A_below), up along the body above it.
        let steps = (1..stretches.len())
            .filter(|_| mud)
            .map(|k| Step {
                body: stretches[k].first_body - 1,
                force: rho_g
                    * head(stretches[k].top_depth)
                    * (sections[k - 1].displaced_area - sections[k].displaced_area),
            })
            .filter(|s| s.force != 0.0)
            .collect();
        let mut chain = Chain {
            hinges,
            top_anchor: joints[0].restrained(Restraint::top(p)),
            bottom_anchor: joints[joints.len() - 1].restrained(Restraint::bit(p)),
            length,
            stretches,
            bodies,
            stabilizers: Vec::new(),
            wall_contacts: Vec::new(),
            hydraulic_top,
            hydraulic_bottom,
            hydraulic_steps: steps,
            pressure_area: pressure,
            vard_body: 0,
            hole,
            mud_head: p.mud.pipe_length,
            rho_g: if mud { rho_g } else { 0.0 },
            reference: Vec::new(),
            hinge_pressure_area: Vec::new(),
        };
        if let Some(h) = &chain.hole {
            let tops: Vec<f64> = chain
                .bodies
                .iter()
                .map(|b| b.top_depth)
                .chain(std::iter::once(length))
                .collect();
            chain.reference = h.lay_out(&tops);
            if mud {
                chain.hinge_pressure_area = (0..chain.hinges.len())
                    .map(|j| chain.pressure_area(chain.hinge_depth(j)))
                    .collect();
            }
        }
        chain.vard_body = chain.body_at(p.vard.depth);
        chain.stabilizers = p
            .stabilizers
            .depths
            .iter()
            .map(|&depth| {
                let body = chain.body_at(depth);
                Support {
                    depth,
                    body,
                    axial_offset: chain.bodies[body].centre_depth - depth,
                    stiffness: p.stabilizers.stiffness,
                    damping: p.stabilizers.damping,
                    clearance: p.stabilizers.clearance,
                    // The blades reach the wall across the clearance.
                    radius: (p.well.hole.diameter(depth) / 2.0 - p.stabilizers.clearance).max(0.0),
                    friction: p
                        .well
                        .wall
                        .filter(|_| p.stabilizers.clearance > 0.0)
                        .map(|w| w.friction),
                }
            })
            .collect();
        if let Some(w) = p.well.wall {
            chain.wall_contacts = chain
                .bodies
                .iter()
                .enumerate()
                .map(|(body, b)| {
                    let radius = b.section.contact_radius;
                    Support {
                        depth: b.centre_depth,
                        body,
                        axial_offset: 0.0,
                        stiffness: w.stiffness,
                        damping: w.damping,
                        clearance: p.well.hole.diameter(b.centre_depth) / 2.0 - radius,
                        radius,
                        friction: Some(w.friction),
                    }
                })
                .collect();
        }
        chain
    }

    /// Number of bodies N.
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    /// Mud pressure at a depth times the steel area (N): what the true axial
    /// force exceeds the effective force by (effective tension principle).
    /// At a section change, the area below it (a hinge there carries the
    /// force of the section below: the step force acts on the body above).
    pub fn pressure_area(&self, depth: f64) -> f64 {
        let k = self.stretch_at(depth);
        let pa = self.pressure_area[k];
        match &self.hole {
            Some(h) => {
                self.rho_g
                    * (self.mud_head + h.tvd(depth))
                    * self.bodies[self.stretches[k].first_body]
                        .section
                        .displaced_area
            }
            None => pa.top + pa.gradient * (depth - self.stretches[k].top_depth),
        }
    }

    /// Length of the string (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Depth of body i's geometric centre below the top (m).
    pub fn body_depth(&self, i: usize) -> f64 {
        self.bodies[i].centre_depth
    }

    /// Depth of the hinge below body i (m).
    pub fn hinge_depth(&self, j: usize) -> f64 {
        self.bodies.get(j + 1).map_or(self.length, |b| b.top_depth)
    }

    /// The body that contains the given depth (bodies are numbered from 0
    /// at the top; a depth on a hinge belongs to the body below it, the
    /// bit's depth to the last body, a depth above the top to body 0).
    pub fn body_at(&self, depth: f64) -> usize {
        let s = &self.stretches[self.stretch_at(depth)];
        let i = ((depth - s.top_depth) / s.body_length).floor();
        let within = if i < 0.0 {
            0
        } else {
            (i as usize).min(s.bodies - 1)
        };
        s.first_body + within
    }

    /// The stretch holding a depth: the last one starting at or above it
    /// (the first for a depth above the top).
    fn stretch_at(&self, depth: f64) -> usize {
        self.stretches
            .iter()
            .rposition(|s| s.top_depth <= depth)
            .unwrap_or(0)
    }

    /// Body i's orientation in the reference configuration (identity in
    /// the vertical hole).
    pub fn reference_orientation(&self, i: usize) -> UnitQuaternion<f64> {
        self.reference
            .get(i)
            .map_or_else(UnitQuaternion::identity, |r| r.1)
    }

    /// The quaternion whose rotation about z is body i's spin: its
    /// orientation relative to the reference one.
    pub fn spin_quaternion(&self, i: usize, q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        match self.reference.get(i) {
            Some(r) => r.1.inverse() * q,
            None => *q,
        }
    }

    /// The w and k components of [`spin_quaternion`](Self::spin_quaternion)
    /// (what counting its half-turns reads), computed as nalgebra's
    /// product computes them, so the same bit for bit: the commit needs
    /// them for every body at every step, and the other two components
    /// are half the product.
    #[inline]
    pub fn spin_wk(&self, i: usize, q: &UnitQuaternion<f64>) -> (f64, f64) {
        let Some(r) = self.reference.get(i) else {
            return (q.w, q.k);
        };
        let (a, b) = (r.1.inverse(), q);
        (
            a.w * b.w - a.i * b.i - a.j * b.j - a.k * b.k,
            a.w * b.k + a.i * b.j - a.j * b.i + a.k * b.w,
        )
    }

    /// Total mass of the string (kg).
    pub fn mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.segment.mass).sum()
    }
}

/// Damping retardation time beta = 2 zeta / omega_ref of stiffness-proportional
/// damping that gives ratio zeta at omega_ref.
fn retardation(zeta: f64, omega_ref: f64) -> f64 {
    2.0 * zeta / omega_ref
}

/// How a hinge's dampers follow from its stiffness: stiffness-proportional
/// with one retardation time per direction for the whole string (so the
/// damping ratio is what was asked at the reference mode, whatever the
/// sections), or fixed coefficients.
enum DampingRule {
    /// Retardation times (s): axial, lateral (transverse and bending),
    /// torsional.
    Proportional {
        axial: f64,
        lateral: f64,
        torsional: f64,
    },
    /// Fixed coefficients: axial N s/m, transverse N s/m, bending and
    /// torsional N m s/rad.
    Coefficients {
        axial: f64,
        transverse: f64,
        bending: f64,
        torsional: f64,
    },
}

impl DampingRule {
    fn new(p: &Params, sections: &[Section]) -> DampingRule {
        match p.hinge_damping {
            HingeDamping::Ratio {
                axial,
                torsional,
                lateral,
                lateral_reference,
            } => {
                // Axial and torsional: the ratio holds at the first
                // fixed-free mode of the continuum (the thesis's tuning),
                // pi / (2 T) with T the wave's travel time down the string.
                let w_axial = first_mode(p, sections, Section::axial_wave_speed);
                let w_torsion = first_mode(p, sections, Section::torsional_wave_speed);
                let w_lateral = 2.0 * std::f64::consts::PI * lateral_reference;
                DampingRule::Proportional {
                    axial: retardation(axial, w_axial),
                    lateral: retardation(lateral, w_lateral),
                    torsional: retardation(torsional, w_torsion),
                }
            }
            HingeDamping::Coefficients {
                axial,
                transverse,
                bending,
                torsional,
            } => DampingRule::Coefficients {
                axial,
                transverse,
                bending,
                torsional,
            },
        }
    }

    /// The hinge element inside a section: Table 2 stiffnesses and their
    /// dampers.
    fn joint(&self, segment: &Segment) -> Joint {
        self.with_stiffness(
            segment.transverse_stiffness,
            segment.axial_stiffness,
            segment.bending_stiffness,
            segment.torsional_stiffness,
        )
    }

    /// The hinge across a section change: each stiffness is that of the
    /// two half-bodies in series, 2 k_a k_b / (k_a + k_b) for body
    /// stiffnesses k = EA / l etc. (a half-body is twice as stiff).
    fn junction(&self, a: &Segment, b: &Segment) -> Joint {
        let series = |a: f64, b: f64| 2.0 * a * b / (a + b);
        self.with_stiffness(
            series(a.transverse_stiffness, b.transverse_stiffness),
            series(a.axial_stiffness, b.axial_stiffness),
            series(a.bending_stiffness, b.bending_stiffness),
            series(a.torsional_stiffness, b.torsional_stiffness),
        )
    }

    fn with_stiffness(&self, k_t: f64, k_a: f64, k_b: f64, k_tor: f64) -> Joint {
        let (c_axial, c_transverse, c_bending, c_torsional) = match *self {
            DampingRule::Proportional {
                axial,
                lateral,
                torsional,
            } => (axial * k_a, lateral * k_t, lateral * k_b, torsional * k_tor),
            DampingRule::Coefficients {
                axial,
                transverse,
                bending,
                torsional,
            } => (axial, transverse, bending, torsional),
        };
        Joint {
            k_transverse: k_t,
            k_axial: k_a,
            k_bending: k_b,
            k_torsional: k_tor,
            c_transverse,
            c_axial,
            c_bending,
            c_torsional,
        }
    }
}

/// The first fixed-free mode (rad/s) of a wave of speed `speed` down the
/// string: pi c / (2 L) for one section; pi / (2 sum L_i / c_i) for
/// several (the quarter wave's travel time; exact for equal impedances).
fn first_mode(p: &Params, sections: &[Section], speed: fn(&Section) -> f64) -> f64 {
    let pi = std::f64::consts::PI;
    if let [only] = sections {
        return pi * speed(only) / (2.0 * p.string.length);
    }
    let travel: f64 = p
        .string
        .sections
        .iter()
        .zip(sections)
        .map(|(s, section)| s.length / speed(section))
        .sum();
    pi / (2.0 * travel)
}

/// The stretches of bodies, one per section, from the top down.
fn lay_out(p: &Params) -> Vec<Stretch> {
    let mut top_depth = 0.0;
    let mut first_body = 0;
    p.string
        .sections
        .iter()
        .map(|s| {
            let body_length = s.length / s.segments as f64;
            let stretch = Stretch {
                top_depth,
                first_body,
                bodies: s.segments,
                body_length,
            };
            top_depth += s.segments as f64 * body_length;
            first_body += s.segments;
            stretch
        })
        .collect()
}
