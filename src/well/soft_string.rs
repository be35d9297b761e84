//! Soft-string torque and drag (Johancsik, Friesen and Dawson, "Torque and
//! Drag in Directional Wells: Prediction and Measurement", SPE/IADC 11380,
//! 1984, in the vector form of Aadnoy et al.): the string is a cable that
//! follows the hole's axis, carries the effective tension T (buoyed weight,
//! so that pressure drops out), and presses on the wall with
//! N = |T dt/ds + w_perp| per metre; friction mu N acts against the motion:
//! along the axis when tripping, round it (as torque mu N r) when rotating.
//!
//! With s the measured depth (down) and t the unit tangent pointing down,
//! equilibrium of an element gives dT/ds = -w cos(I) -+ mu N (minus for
//! pulling out: friction then acts down on the pipe) and dM/ds = -mu N r
//! rotating. Integrated from the bit (T = -WOB, M = TOB) to the surface in
//! elements of at most `step` metres, split at section changes and survey
//! stations, each by the midpoint rule. Bending stiffness and buckling are
//! not in it (what a stiff-string model adds); compression is allowed.

use super::survey::Survey;

/// How the string moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Operation {
    /// Pulled out of the hole (hook load above the free weight).
    TripOut,
    /// Run into the hole (below).
    TripIn,
    /// Rotating: all the friction goes to torque.
    Rotating,
}

/// What the bit carries: weight on bit (N, a pull is negative) and torque
/// on bit (N m); both 0 off bottom.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BitLoad {
    pub wob: f64,
    pub tob: f64,
}

/// One stretch of string for the soft-string model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Length (m).
    pub length: f64,
    /// Buoyed weight per metre (N/m).
    pub weight: f64,
    /// Radius at which it touches the wall (m): tool joints, stabilizers.
    pub contact_radius: f64,
}

/// Tension, torque and wall force at a depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub md: f64,
    /// Effective tension (N, positive in tension).
    pub tension: f64,
    /// Torque in the string (N m).
    pub torque: f64,
    /// Wall force per metre just below this depth (N/m).
    pub normal: f64,
}

/// The profile from the surface (first) to the bit (last), for a string
/// of `pieces` (from the top down) whose bit is at the bottom of the last,
/// in elements of at most `step` m.
pub fn profile(
    survey: &Survey,
    pieces: &[Piece],
    friction: f64,
    op: Operation,
    bit: BitLoad,
    step: f64,
) -> Vec<Point> {
    let length: f64 = pieces.iter().map(|p| p.length).sum();
    let (mut tension, mut torque) = (-bit.wob, bit.tob);
    // Element boundaries: every `step`, the section changes and stations.
    let mut cuts: Vec<f64> = Vec::new();
    let mut top = 0.0;
    for p in pieces {
        let n = (p.length / step).ceil().max(1.0) as usize;
        cuts.extend((0..n).map(|k| top + p.length * k as f64 / n as f64));
        top += p.length;
    }
    cuts.extend(
        survey
            .stations()
            .iter()
            .map(|s| s.md)
            .filter(|md| *md > 0.0 && *md < length),
    );
    cuts.push(length);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let piece_at = |md: f64| {
        let mut top = 0.0;
        for p in pieces {
            if md < top + p.length {
                return *p;
            }
            top += p.length;
        }
        pieces[pieces.len() - 1]
    };
    let mut out = vec![Point {
        md: length,
        tension,
        torque,
        normal: 0.0,
    }];
    for w in cuts.windows(2).rev() {
        let (s_top, s_bot) = (w[0], w[1]);
        let ds = s_bot - s_top;
        let mid = 0.5 * (s_top + s_bot);
        let piece = piece_at(mid);
        let t = survey.tangent(mid);
        let dt = (survey.tangent(s_bot) - survey.tangent(s_top)) / ds;
        let weight = nalgebra::Vector3::new(0.0, 0.0, -piece.weight);
        let w_perp = weight - t * weight.dot(&t);
        let cos_i = -t.z;
        let axial_sign = match op {
            Operation::TripOut => 1.0,
            Operation::TripIn => -1.0,
            Operation::Rotating => 0.0,
        };
        let normal_at = |tension: f64| (dt * tension + w_perp).norm();
        // Midpoint rule: the tension halfway up the element, then the step.
        let half = tension
            + 0.5 * ds * (piece.weight * cos_i + axial_sign * friction * normal_at(tension));
        let normal = normal_at(half);
        tension += ds * (piece.weight * cos_i + axial_sign * friction * normal);
        if axial_sign == 0.0 {
            torque += ds * friction * normal * piece.contact_radius;
        }
        out.push(Point {
            md: s_top,
            tension,
            torque,
            normal,
        });
    }
    out.reverse();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::well::Station;

    fn pipe(length: f64) -> Vec<Piece> {
        vec![Piece {
            length,
            weight: 250.0,
            contact_radius: 0.08,
        }]
    }

    #[test]
    fn in_a_vertical_hole_the_hook_carries_the_buoyed_weight_whatever_the_friction() {
        let s = Survey::vertical();
        for op in [Operation::TripOut, Operation::TripIn, Operation::Rotating] {
            let p = profile(&s, &pipe(2000.0), 0.3, op, BitLoad::default(), 10.0);
            assert!(
                (p[0].tension - 250.0 * 2000.0).abs() < 1e-6,
                "{op:?}: {}",
                p[0].tension
            );
            assert!(p[0].torque.abs() < 1e-9);
        }
    }

    #[test]
    fn on_a_straight_incline_drag_is_mu_w_sin_i_per_metre() {
        // A hole inclined at 60 deg from the surface: N = w sin I, so the
        // hook load tripping out is w L (cos I + mu sin I), in w L (cos I -
        // mu sin I), and the torque rotating mu w sin I L r.
        let inc = 60f64.to_radians();
        let s = Survey::new(
            vec![
                Station {
                    md: 0.0,
                    inclination: inc,
                    azimuth: 0.0,
                },
                Station {
                    md: 3000.0,
                    inclination: inc,
                    azimuth: 0.0,
                },
            ],
            30.0,
        )
        .unwrap();
        let (w, l, mu, r) = (250.0, 2000.0, 0.25, 0.08);
        let off = BitLoad::default();
        let out = profile(&s, &pipe(l), mu, Operation::TripOut, off, 10.0)[0].tension;
        let inn = profile(&s, &pipe(l), mu, Operation::TripIn, off, 10.0)[0].tension;
        let rot = profile(&s, &pipe(l), mu, Operation::Rotating, off, 10.0)[0];
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(out, w * l * (inc.cos() + mu * inc.sin())) < 1e-9);
        assert!(rel(inn, w * l * (inc.cos() - mu * inc.sin())) < 1e-9);
        assert!(rel(rot.torque, mu * w * inc.sin() * l * r) < 1e-9);
        assert!(rel(rot.tension, w * l * inc.cos()) < 1e-9);
    }

    #[test]
    fn round_a_weightless_bend_tension_grows_as_the_capstan() {
        // A weightless cable pulled round a 90 deg bend: T_out = T_in e^(mu
        // theta) (Euler-Eytelwein), the bit end held at T0 (a negative WOB).
        let r = 300.0;
        let arc = std::f64::consts::FRAC_PI_2 * r;
        let s = Survey::new(
            vec![
                Station {
                    md: 0.0,
                    inclination: 0.0,
                    azimuth: 0.0,
                },
                Station {
                    md: arc,
                    inclination: std::f64::consts::FRAC_PI_2,
                    azimuth: 0.0,
                },
            ],
            30.0,
        )
        .unwrap();
        let weightless = vec![Piece {
            length: arc,
            weight: 0.0,
            contact_radius: 0.08,
        }];
        let (mu, t0) = (0.3, 1.0e5);
        let pull = BitLoad { wob: -t0, tob: 0.0 };
        let out = profile(&s, &weightless, mu, Operation::TripOut, pull, 1.0)[0].tension;
        let capstan = t0 * (mu * std::f64::consts::FRAC_PI_2).exp();
        assert!((out / capstan - 1.0).abs() < 1e-6, "{out} vs {capstan}");
        // Running in, the bend holds back instead: T0 e^(-mu theta).
        let inn = profile(&s, &weightless, mu, Operation::TripIn, pull, 1.0)[0].tension;
        assert!((inn / (t0 * (-mu * std::f64::consts::FRAC_PI_2).exp()) - 1.0).abs() < 1e-6);
    }
}
