//! The string's deflected shape and its wall contacts as a
//! `visualization_msgs/MarkerArray` for RViz and Foxglove, in the hole
//! frame (Z up along the hole axis, the top of the string at Z = 0).
//!
//! Lateral displacements are millimetres on a string tens of metres long,
//! so they are drawn magnified by `lateral_scale` (a parameter); depths
//! (and axial motion) are drawn to scale. Four markers, each replaced in
//! place at every publication (fixed namespace and id, action ADD):
//! - `string` (LINE_STRIP): the body centres, top to bit, as wide as the
//!   widest section;
//! - `stabilizers` (SPHERE_LIST): each stabilizer where the string is at its
//!   depth, red while in contact with the wall, green while free;
//! - `contact_forces` (LINE_LIST): from each stabilizer in contact, its
//!   reaction on the string, `force_scale` metres per newton (none when no
//!   stabilizer touches the wall);
//! - `hole_wall` (LINE_LIST): at each stabilizer with a clearance, the circle
//!   its centre touches the wall on (radius = clearance, magnified as the
//!   displacements are), so contact shows as a sphere on its ring;
//! - with `well.wall_contact`, a fifth, `wall_contacts` (SPHERE_LIST): each
//!   body pressed on the wall, red at its centre; its lateral force (normal
//!   and tangential friction) joins `contact_forces`.

use super::convert::stamp;
use super::std_msgs::Header;
use super::visualization::{ColorRgba, Marker, MarkerArray, Point, Pose, Quaternion, Vector3};
use crate::model::Chain;
use crate::output::Sample;

/// Metres drawn per newton of stabilizer reaction: 1 m per 10 kN.
pub const FORCE_SCALE: f64 = 1.0e-4;

/// Segments of each wall circle.
const WALL_SEGMENTS: usize = 24;

const STEEL: ColorRgba = ColorRgba::new(0.55, 0.6, 0.7, 1.0);
const IN_CONTACT: ColorRgba = ColorRgba::new(0.9, 0.15, 0.1, 1.0);
const FREE: ColorRgba = ColorRgba::new(0.2, 0.75, 0.25, 1.0);
const FORCE: ColorRgba = ColorRgba::new(1.0, 0.6, 0.0, 1.0);
const WALL: ColorRgba = ColorRgba::new(0.6, 0.6, 0.6, 0.6);

/// One stabilizer as drawn: its depth and clearance.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Support {
    depth: f64,
    clearance: f64,
}

/// Builds the markers of one simulator's samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeMarkers {
    frame_id: String,
    lateral_scale: f64,
    body_depths: Vec<f64>,
    supports: Vec<Support>,
    /// Width of the drawn string and diameter of the stabilizer spheres (m).
    width: f64,
    /// Whether the bodies have wall contact (the fifth marker).
    wall_contact: bool,
}

impl ShapeMarkers {
    pub fn new(chain: &Chain, frame_id: &str, lateral_scale: f64) -> ShapeMarkers {
        let width = 2.0
            * chain
                .bodies
                .iter()
                .map(|b| b.section.outer_radius)
                .fold(0.0, f64::max);
        ShapeMarkers {
            frame_id: frame_id.to_string(),
            lateral_scale,
            body_depths: chain.bodies.iter().map(|b| b.centre_depth).collect(),
            supports: chain
                .stabilizers
                .iter()
                .map(|s| Support {
                    depth: s.depth,
                    clearance: s.clearance,
                })
                .collect(),
            width,
            wall_contact: !chain.wall_contacts.is_empty(),
        }
    }

    /// The drawn position of a body centre: lateral magnified, depth below
    /// the top plus the axial displacement.
    fn body_point(&self, s: &Sample, i: usize) -> Point {
        let b = s.bodies[i];
        Point {
            x: b.x * self.lateral_scale,
            y: b.y * self.lateral_scale,
            z: -self.body_depths[i] + b.z,
        }
    }

    /// The drawn position of the string at `depth`: linear between the
    /// centres of the bodies around it (the end body's beyond them).
    fn point_at(&self, s: &Sample, depth: f64) -> Point {
        let n = self.body_depths.len().min(s.bodies.len());
        if n == 0 {
            return Point::default();
        }
        let below = self.body_depths[..n].partition_point(|d| *d < depth);
        let (i, j) = match below {
            0 => (0, 0),
            k if k >= n => (n - 1, n - 1),
            k => (k - 1, k),
        };
        let (a, b) = (self.body_point(s, i), self.body_point(s, j));
        let span = self.body_depths[j] - self.body_depths[i];
        let w = if span > 0.0 {
            (depth - self.body_depths[i]) / span
        } else {
            0.0
        };
        Point {
            x: a.x + w * (b.x - a.x),
            y: a.y + w * (b.y - a.y),
            z: a.z + w * (b.z - a.z),
        }
    }

    fn marker(&self, s: &Sample, ns: &str, id: i32, kind: i32, scale: f64) -> Marker {
        Marker {
            header: Header {
                stamp: stamp(s.time),
                frame_id: self.frame_id.clone(),
            },
            ns: ns.to_string(),
            id,
            kind,
            action: Marker::ADD,
            pose: Pose {
                orientation: Quaternion::IDENTITY,
                ..Pose::default()
            },
            scale: Vector3 {
                x: scale,
                y: scale,
                z: scale,
            },
            ..Marker::default()
        }
    }

    /// The markers of one sample.
    pub fn markers(&self, s: &Sample) -> MarkerArray {
        let n = self.body_depths.len().min(s.bodies.len());
        let mut string = self.marker(s, "string", 0, Marker::LINE_STRIP, self.width);
        string.color = STEEL;
        string.points = (0..n).map(|i| self.body_point(s, i)).collect();

        let mut stabilizers =
            self.marker(s, "stabilizers", 1, Marker::SPHERE_LIST, self.width * 1.5);
        let mut forces = self.marker(s, "contact_forces", 2, Marker::LINE_LIST, self.width * 0.5);
        forces.color = FORCE;
        let mut wall = self.marker(s, "hole_wall", 3, Marker::LINE_LIST, self.width * 0.25);
        wall.color = WALL;
        for (support, reaction) in self.supports.iter().zip(&s.stabilizers) {
            let p = self.point_at(s, support.depth);
            stabilizers.points.push(p);
            stabilizers.colors.push(if reaction.in_contact {
                IN_CONTACT
            } else {
                FREE
            });
            if reaction.in_contact {
                forces.points.push(p);
                forces.points.push(Point {
                    x: p.x + reaction.fx * FORCE_SCALE,
                    y: p.y + reaction.fy * FORCE_SCALE,
                    z: p.z,
                });
            }
            if support.clearance > 0.0 {
                let r = support.clearance * self.lateral_scale;
                let z = -support.depth;
                let at = |k: usize| {
                    let a = std::f64::consts::TAU * k as f64 / WALL_SEGMENTS as f64;
                    Point {
                        x: r * a.cos(),
                        y: r * a.sin(),
                        z,
                    }
                };
                for k in 0..WALL_SEGMENTS {
                    wall.points.push(at(k));
                    wall.points.push(at(k + 1));
                }
            }
        }
        let mut markers = vec![string, stabilizers, forces, wall];
        if self.wall_contact {
            let mut bodies = self.marker(s, "wall_contacts", 4, Marker::SPHERE_LIST, self.width);
            bodies.color = IN_CONTACT;
            for (i, c) in s.wall.iter().enumerate().take(n) {
                if !c.in_contact {
                    continue;
                }
                let p = self.body_point(s, i);
                bodies.points.push(p);
                let (x, y) = (s.bodies[i].x, s.bodies[i].y);
                let r = x.hypot(y);
                if r > 0.0 {
                    let (nx, ny) = (x / r, y / r);
                    let fx = -c.normal * nx - c.tangential_friction * ny;
                    let fy = -c.normal * ny + c.tangential_friction * nx;
                    markers[2].points.push(p);
                    markers[2].points.push(Point {
                        x: p.x + fx * FORCE_SCALE,
                        y: p.y + fy * FORCE_SCALE,
                        z: p.z,
                    });
                }
            }
            markers.push(bodies);
        }
        MarkerArray { markers }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ParamSet, Params};
    use crate::Simulator;

    /// The thesis collar with a 10 mm clearance at each stabilizer, its
    /// bodies displaced along x in proportion to depth (1 mm per metre),
    /// the first stabilizer in contact with a 2 kN reaction.
    fn displaced() -> (Simulator, Sample) {
        let mut set = ParamSet::new();
        set.apply_override("stabilizers.clearance:=0.01").unwrap();
        let sim = Simulator::new(&Params::from_set(&set).unwrap()).unwrap();
        let mut s = Sample::capture(&sim);
        for (b, body) in s.bodies.iter_mut().zip(&sim.chain().bodies) {
            b.x = 1e-3 * body.centre_depth;
            b.y = 0.0;
        }
        s.stabilizers[0].in_contact = true;
        s.stabilizers[0].fx = -2000.0;
        s.stabilizers[0].fy = 0.0;
        for st in &mut s.stabilizers[1..] {
            st.in_contact = false;
        }
        (sim, s)
    }

    #[test]
    fn the_string_is_drawn_through_the_body_centres_with_lateral_magnified() {
        let (sim, s) = displaced();
        let scale = 50.0;
        let m = ShapeMarkers::new(sim.chain(), "hole", scale).markers(&s);
        let string = &m.markers[0];
        assert_eq!(
            (string.ns.as_str(), string.kind),
            ("string", Marker::LINE_STRIP)
        );
        assert_eq!(string.points.len(), sim.chain().body_count());
        for ((p, b), body) in string.points.iter().zip(&s.bodies).zip(&sim.chain().bodies) {
            assert_eq!(p.x, b.x * scale);
            assert_eq!(p.z, -body.centre_depth + b.z);
        }
        assert_eq!(string.header.frame_id, "hole");
        assert_eq!(string.header.stamp, stamp(s.time));
        // One marker per namespace, replaced in place.
        let ids: Vec<i32> = m.markers.iter().map(|k| k.id).collect();
        assert_eq!(ids, [0, 1, 2, 3]);
    }

    #[test]
    fn stabilizers_sit_on_the_string_and_show_their_contacts_and_forces() {
        let (sim, s) = displaced();
        let scale = 50.0;
        let m = ShapeMarkers::new(sim.chain(), "hole", scale).markers(&s);
        let (stab, forces, wall) = (&m.markers[1], &m.markers[2], &m.markers[3]);
        let supports = &sim.chain().stabilizers;
        assert_eq!(stab.points.len(), supports.len());
        assert_eq!(stab.colors.len(), supports.len());
        for (p, support) in stab.points.iter().zip(supports) {
            // x is linear in depth, so interpolating between body centres
            // is exact (to rounding) wherever the stabilizer is.
            let first = sim.chain().bodies[0].centre_depth;
            let last = sim.chain().bodies.last().unwrap().centre_depth;
            let d = support.depth.clamp(first, last);
            assert!((p.x - 1e-3 * d * scale).abs() < 1e-9, "{} vs {}", p.x, d);
        }
        assert_eq!(stab.colors[0], IN_CONTACT);
        assert!(stab.colors[1..].iter().all(|c| *c == FREE));
        // One line, from the contact along the reaction.
        assert_eq!(forces.points.len(), 2);
        assert!((forces.points[1].x - forces.points[0].x + 2000.0 * FORCE_SCALE).abs() < 1e-12);
        assert_eq!(forces.points[1].y, forces.points[0].y);
        // A ring per stabilizer at its clearance, magnified.
        assert_eq!(wall.points.len(), 2 * WALL_SEGMENTS * supports.len());
        for p in &wall.points {
            assert!((p.x.hypot(p.y) - 0.01 * scale).abs() < 1e-12);
        }
    }
}
