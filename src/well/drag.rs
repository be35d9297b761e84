//! The `drag` study: static torque and drag of a params file's string in
//! its well by the soft-string model, for several friction factors: hook
//! loads tripping out and in and rotating, surface torque rotating off and
//! on bottom, the tension and torque along the string, and the broomstick
//! (hook load against bit depth as the string is run in and pulled out).

use super::soft_string::{profile, BitLoad, Operation, Piece, Point};
use crate::model::section::Section;
use crate::params::Params;

/// Element length of the integration (m).
const STEP: f64 = 1.0;

/// The string's pieces from the top down, with their buoyed weight.
pub fn pieces(p: &Params) -> Vec<Piece> {
    let mud = if p.mud.hydraulic_forces {
        p.mud.density
    } else {
        0.0
    };
    let g = if p.gravity > 0.0 { p.gravity } else { 9.81 };
    p.string
        .sections
        .iter()
        .map(|s| {
            let section = Section::of(s);
            Piece {
                length: s.length,
                weight: (section.linear_density - mud * section.displaced_area) * g,
                contact_radius: section.contact_radius,
            }
        })
        .collect()
}

/// The string with its bit at `depth` (m): the same BHA, the top pieces
/// shortened (or dropped) by what is not yet in the hole.
pub fn run_to(pieces: &[Piece], depth: f64) -> Vec<Piece> {
    let total: f64 = pieces.iter().map(|p| p.length).sum();
    let mut cut = (total - depth).max(0.0);
    let mut out = Vec::new();
    for p in pieces {
        if cut >= p.length {
            cut -= p.length;
            continue;
        }
        out.push(Piece {
            length: p.length - cut,
            ..*p
        });
        cut = 0.0;
    }
    out
}

/// What one friction factor gives at the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    pub friction: f64,
    pub trip_out: f64,
    pub trip_in: f64,
    pub rotating: f64,
    pub torque_off_bottom: f64,
    pub torque_on_bottom: f64,
    pub hook_on_bottom: f64,
}

/// The study's results.
#[derive(Debug, Clone, PartialEq)]
pub struct Drag {
    pub surface: Vec<Surface>,
    /// Per friction factor: the profiles along the string (trip out, trip
    /// in, rotating off bottom, rotating on bottom).
    pub profiles: Vec<[Vec<Point>; 4]>,
    /// Bit depths of the broomstick, and per friction factor the hook loads
    /// tripping out and in at each.
    pub depths: Vec<f64>,
    pub broomstick: Vec<(Vec<f64>, Vec<f64>)>,
}

/// Runs the study for `frictions`, with `bit` on bottom.
pub fn study(p: &Params, frictions: &[f64], bit: BitLoad, broomstick_points: usize) -> Drag {
    let survey = &p.well.survey;
    let all = pieces(p);
    let off = BitLoad::default();
    let mut surface = Vec::new();
    let mut profiles = Vec::new();
    let mut broomstick = Vec::new();
    let n = broomstick_points.max(2);
    let depths: Vec<f64> = (1..=n)
        .map(|k| p.string.length * k as f64 / n as f64)
        .collect();
    for &mu in frictions {
        let run = |op, load| profile(survey, &all, mu, op, load, STEP);
        let set = [
            run(Operation::TripOut, off),
            run(Operation::TripIn, off),
            run(Operation::Rotating, off),
            run(Operation::Rotating, bit),
        ];
        surface.push(Surface {
            friction: mu,
            trip_out: set[0][0].tension,
            trip_in: set[1][0].tension,
            rotating: set[2][0].tension,
            torque_off_bottom: set[2][0].torque,
            torque_on_bottom: set[3][0].torque,
            hook_on_bottom: set[3][0].tension,
        });
        profiles.push(set);
        let hook = |op| -> Vec<f64> {
            depths
                .iter()
                .map(|&d| profile(survey, &run_to(&all, d), mu, op, off, STEP)[0].tension)
                .collect()
        };
        broomstick.push((hook(Operation::TripOut), hook(Operation::TripIn)));
    }
    Drag {
        surface,
        profiles,
        depths,
        broomstick,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_to_a_depth_keeps_the_bha_and_shortens_the_pipe() {
        let p = |length| Piece {
            length,
            weight: 1.0,
            contact_radius: 0.1,
        };
        let r = run_to(&[p(1000.0), p(100.0), p(50.0)], 120.0);
        assert_eq!(
            r.iter().map(|x| x.length).collect::<Vec<_>>(),
            vec![70.0, 50.0]
        );
        assert_eq!(run_to(&[p(1000.0), p(100.0)], 1100.0).len(), 2);
    }
}
