//! The chain: rigid bodies joined hinge to hinge by parasitic spring-dampers
//! (thesis 3.6-3.7), each body and hinge with properties of its own, the
//! anchors that realise the end conditions, the supports (stabilizers) with
//! their stiffness, and the fixed loads: the immutable model, built once
//! from validated parameters.

use nalgebra::Vector3;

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
    /// Length of the string L (m).
    pub length: f64,
    /// Hydraulic end forces (N): down at the top, up at the bit, each normal
    /// to the exposed end face (along the end body's axis).
    pub hydraulic_top: f64,
    pub hydraulic_bottom: f64,
    /// Mud pressure times steel area at the top of the string (N) and its
    /// growth per metre of depth (N/m): p(s) A = top + gradient s.
    pub pressure_area_top: f64,
    pub pressure_area_gradient: f64,
    /// Body carrying the VARD tool.
    pub vard_body: usize,
}

impl Chain {
    pub fn new(p: &Params) -> Chain {
        let section = Section::new(&p.string);
        let n = p.string.segments;
        let l = p.string.length / n as f64;
        let segment = Segment::new(&section, l);
        let hinge = hinge_joint(p, &section, &segment);
        let stretch = Stretch {
            top_depth: 0.0,
            first_body: 0,
            bodies: n,
            body_length: l,
        };
        let g = p.gravity;
        let mud = p.mud.hydraulic_forces;
        let lateral_pressure = if mud {
            p.mud.density * g * section.area * l
        } else {
            0.0
        };
        let mut bodies: Vec<Body> = (0..n)
            .map(|j| Body {
                section,
                segment,
                top_depth: stretch.top_depth + j as f64 * l,
                centre_depth: stretch.top_depth + (j as f64 + 0.5) * l,
                cg_offset: Vector3::zeros(),
                drag_lateral: p.mud.lateral_drag * l,
                drag_axial: p.mud.axial_drag * l,
                drag_torsional: p.mud.torsional_drag * l,
                lateral_pressure,
            })
            .collect();
        bodies[n - 1].cg_offset = Vector3::new(p.bit.cg_offset, 0.0, 0.0);
        let stretches = vec![stretch];
        let top = &bodies[0];
        let bit = &bodies[n - 1];
        let (hydraulic_top, hydraulic_bottom) = if mud {
            (
                p.mud.density * g * p.mud.pipe_length * (top.section.area - p.mud.pipe_area),
                p.mud.density * g * (p.mud.pipe_length + p.string.length) * bit.section.area,
            )
        } else {
            (0.0, 0.0)
        };
        let (pressure_area_top, pressure_area_gradient) = if mud {
            (
                p.mud.density * g * p.mud.pipe_length * top.section.area,
                p.mud.density * g * top.section.area,
            )
        } else {
            (0.0, 0.0)
        };
        let mut chain = Chain {
            hinges: vec![hinge; n - 1],
            top_anchor: hinge.restrained(Restraint::top(p)),
            bottom_anchor: hinge.restrained(Restraint::bit(p)),
            length: l * n as f64,
            stretches,
            bodies,
            stabilizers: Vec::new(),
            hydraulic_top,
            hydraulic_bottom,
            pressure_area_top,
            pressure_area_gradient,
            vard_body: 0,
        };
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
                }
            })
            .collect();
        chain
    }

    /// Number of bodies N.
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    /// Mud pressure at a depth times the steel area (N): what the true axial
    /// force exceeds the effective force by (effective tension principle).
    pub fn pressure_area(&self, depth: f64) -> f64 {
        self.pressure_area_top + self.pressure_area_gradient * depth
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
        let s = self
            .stretches
            .iter()
            .rev()
            .find(|s| s.top_depth <= depth)
            .unwrap_or(&self.stretches[0]);
        let i = ((depth - s.top_depth) / s.body_length).floor();
        let within = if i < 0.0 {
            0
        } else {
            (i as usize).min(s.bodies - 1)
        };
        s.first_body + within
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

/// The hinge element: Table 2 stiffnesses, dampers from the damping setting.
fn hinge_joint(p: &Params, section: &Section, segment: &Segment) -> Joint {
    let big_l = p.string.length;
    let (c_axial, c_transverse, c_bending, c_torsional) = match p.hinge_damping {
        HingeDamping::Ratio {
            axial,
            torsional,
            lateral,
            lateral_reference,
        } => {
            // Axial and torsional: the ratio holds at the first fixed-free
            // mode of the continuum, (pi / 2L) c (the thesis's tuning).
            // Lateral: at the stated reference frequency.
            let w_axial = std::f64::consts::PI * section.axial_wave_speed() / (2.0 * big_l);
            let w_torsion = std::f64::consts::PI * section.torsional_wave_speed() / (2.0 * big_l);
            let w_lateral = 2.0 * std::f64::consts::PI * lateral_reference;
            let b_a = retardation(axial, w_axial);
            let b_t = retardation(torsional, w_torsion);
            let b_l = retardation(lateral, w_lateral);
            (
                b_a * segment.axial_stiffness,
                b_l * segment.transverse_stiffness,
                b_l * segment.bending_stiffness,
                b_t * segment.torsional_stiffness,
            )
        }
        HingeDamping::Coefficients {
            axial,
            transverse,
            bending,
            torsional,
        } => (axial, transverse, bending, torsional),
    };
    Joint {
        k_transverse: segment.transverse_stiffness,
        k_axial: segment.axial_stiffness,
        k_bending: segment.bending_stiffness,
        k_torsional: segment.torsional_stiffness,
        c_transverse,
        c_axial,
        c_bending,
        c_torsional,
    }
}
