//! The chain: N rigid segments joined hinge to hinge by parasitic
//! spring-dampers (thesis 3.6-3.7), the anchors that realise the end
//! conditions, the stabilizer attachment points and the fixed loads, all
//! derived once from validated parameters.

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
}

/// Where a stabilizer touches the string.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilizerAttachment {
    /// Depth below the top of the string (m).
    pub depth: f64,
    /// Body it acts on.
    pub body: usize,
    /// Offset of the contact point from the body's geometric centre along
    /// the body axis (m, positive up).
    pub axial_offset: f64,
}

/// The static description of the multibody chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub section: Section,
    pub segment: Segment,
    /// Number of bodies N.
    pub bodies: usize,
    /// The parasitic element between consecutive bodies.
    pub hinge: Joint,
    /// Anchor from the ground point (0, 0, 0) to the top hinge of body 0.
    pub top_anchor: Joint,
    /// Anchor from the ground point (0, 0, -L) to the bottom hinge of body N-1.
    pub bottom_anchor: Joint,
    /// Centre-of-gravity offset of each body from its geometric centre, in
    /// the body frame (only the bit body has one).
    pub cg_offset: Vec<Vector3<f64>>,
    pub stabilizers: Vec<StabilizerAttachment>,
    /// Hydraulic end forces (N): down at the top, up at the bit, each normal
    /// to the exposed end face (along the end body's axis).
    pub hydraulic_top: f64,
    pub hydraulic_bottom: f64,
    /// Mud pressure on each body's lateral surface: rho_mud g A l
    /// (e_z - (n.e_z) n), the buoyancy of the body less the pressure its two
    /// cut faces would carry (N per unit of that vector). Zero for a straight
    /// vertical string; for a bent one it makes lateral stability follow the
    /// effective tension, as hydrostatic pressure does on a real pipe.
    pub lateral_pressure: f64,
    /// Mud pressure times steel area at the top of the string (N) and its
    /// growth per metre of depth (N/m): p(s) A = top + gradient s.
    pub pressure_area_top: f64,
    pub pressure_area_gradient: f64,
    /// External drag per body: lateral and axial (N s/m), torsional (N m s/rad).
    pub drag_lateral: f64,
    pub drag_axial: f64,
    pub drag_torsional: f64,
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
        let top_anchor = Joint {
            k_transverse: if p.top.lateral == TopLateral::Free {
                0.0
            } else {
                hinge.k_transverse
            },
            c_transverse: if p.top.lateral == TopLateral::Free {
                0.0
            } else {
                hinge.c_transverse
            },
            k_bending: if p.top.lateral == TopLateral::Clamped {
                hinge.k_bending
            } else {
                0.0
            },
            c_bending: if p.top.lateral == TopLateral::Clamped {
                hinge.c_bending
            } else {
                0.0
            },
            k_axial: if p.top.axial == TopAxial::Held {
                hinge.k_axial
            } else {
                0.0
            },
            c_axial: if p.top.axial == TopAxial::Held {
                hinge.c_axial
            } else {
                0.0
            },
            k_torsional: if p.top.torsional == TopTorsional::Held {
                hinge.k_torsional
            } else {
                0.0
            },
            c_torsional: if p.top.torsional == TopTorsional::Held {
                hinge.c_torsional
            } else {
                0.0
            },
        };
        let bottom_anchor = Joint {
            k_transverse: if p.bit.lateral == BitLateral::Pinned {
                hinge.k_transverse
            } else {
                0.0
            },
            c_transverse: if p.bit.lateral == BitLateral::Pinned {
                hinge.c_transverse
            } else {
                0.0
            },
            k_bending: 0.0,
            c_bending: 0.0,
            k_axial: if p.bit.axial == BitAxial::Held {
                hinge.k_axial
            } else {
                0.0
            },
            c_axial: if p.bit.axial == BitAxial::Held {
                hinge.c_axial
            } else {
                0.0
            },
            k_torsional: if p.bit.torsional == BitTorsional::Held {
                hinge.k_torsional
            } else {
                0.0
            },
            c_torsional: if p.bit.torsional == BitTorsional::Held {
                hinge.c_torsional
            } else {
                0.0
            },
        };
        let mut cg_offset = vec![Vector3::zeros(); n];
        cg_offset[n - 1] = Vector3::new(p.bit.cg_offset, 0.0, 0.0);
        let stabilizers = p
            .stabilizers
            .depths
            .iter()
            .map(|&depth| {
                let body = body_at_depth(depth, l, n);
                StabilizerAttachment {
                    depth,
                    body,
                    axial_offset: (body as f64 + 0.5) * l - depth,
                }
            })
            .collect();
        let g = p.gravity;
        let (hydraulic_top, hydraulic_bottom, lateral_pressure) = if p.mud.hydraulic_forces {
            (
                p.mud.density * g * p.mud.pipe_length * (section.area - p.mud.pipe_area),
                p.mud.density * g * (p.mud.pipe_length + p.string.length) * section.area,
                p.mud.density * g * section.area * l,
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        Chain {
            section,
            segment,
            bodies: n,
            hinge,
            top_anchor,
            bottom_anchor,
            cg_offset,
            stabilizers,
            hydraulic_top,
            hydraulic_bottom,
            lateral_pressure,
            pressure_area_top: if p.mud.hydraulic_forces {
                p.mud.density * g * p.mud.pipe_length * section.area
            } else {
                0.0
            },
            pressure_area_gradient: if p.mud.hydraulic_forces {
                p.mud.density * g * section.area
            } else {
                0.0
            },
            drag_lateral: p.mud.lateral_drag * l,
            drag_axial: p.mud.axial_drag * l,
            drag_torsional: p.mud.torsional_drag * l,
            vard_body: body_at_depth(p.vard.depth, l, n),
        }
    }

    /// Mud pressure at a depth times the steel area (N): what the true axial
    /// force exceeds the effective force by (effective tension principle).
    pub fn pressure_area(&self, depth: f64) -> f64 {
        self.pressure_area_top + self.pressure_area_gradient * depth
    }

    /// Length of the string (m).
    pub fn length(&self) -> f64 {
        self.segment.length * self.bodies as f64
    }

    /// Depth of body i's geometric centre below the top (m).
    pub fn body_depth(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.segment.length
    }

    /// The body that contains the given depth.
    pub fn body_at(&self, depth: f64) -> usize {
        body_at_depth(depth, self.segment.length, self.bodies)
    }

    /// Offsets of the top and bottom hinge of body i from its centre of
    /// gravity, in the body frame.
    pub fn hinge_arms(&self, i: usize) -> (Vector3<f64>, Vector3<f64>) {
        let h = self.segment.length / 2.0;
        let e = self.cg_offset[i];
        (
            Vector3::new(0.0, 0.0, h) - e,
            Vector3::new(0.0, 0.0, -h) - e,
        )
    }
}

/// The body containing a depth measured from the top (bodies are numbered
/// from 0 at the top; a depth on a hinge belongs to the body below it, the
/// bit's depth to the last body).
pub fn body_at_depth(depth: f64, segment_length: f64, bodies: usize) -> usize {
    let i = (depth / segment_length).floor();
    if i < 0.0 {
        0
    } else {
        (i as usize).min(bodies - 1)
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
