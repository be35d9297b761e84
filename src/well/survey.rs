//! A directional survey turned into the hole's axis by the minimum-curvature
//! method: between two stations the axis is the circular arc that leaves
//! the first with its direction and reaches the second with its own (the
//! industry's standard, API Bulletin D20; Sawaryn and Thorogood, SPE 84246,
//! 2005). Position, tangent, inclination and azimuth at any measured depth.
//!
//! Frame: x north, y east, z up (so true vertical depth is -z); the top of
//! the hole is the origin. Inclination is from vertical-down, azimuth from
//! north towards east.

use nalgebra::Vector3;
use thiserror::Error;

/// One survey station: measured depth (m) along the hole, inclination and
/// azimuth (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    pub md: f64,
    pub inclination: f64,
    pub azimuth: f64,
}

/// A survey that cannot describe a hole.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SurveyError {
    #[error("station {index}: measured depth {md} m is not below the previous station's {previous} m; stations must be in order of strictly increasing depth")]
    OutOfOrder {
        index: usize,
        md: f64,
        previous: f64,
    },
    #[error(
        "the first station is at measured depth {md} m; the survey must start at the surface (0 m)"
    )]
    NotAtSurface { md: f64 },
    #[error("station {index} (md {md} m): a dogleg severity of {severity:.2} deg/30 m, above the {limit} deg/30 m a drillstring can pass")]
    Dogleg {
        index: usize,
        md: f64,
        severity: f64,
        limit: f64,
    },
    #[error("the survey has no stations")]
    Empty,
}

/// The hole's axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    stations: Vec<Station>,
    /// Position of each station.
    points: Vec<Vector3<f64>>,
    /// Tangent at each station, and each interval's dogleg with its sine
    /// and cosine: what [`frame`](Survey::frame) needs besides one sine
    /// and cosine of its own.
    directions: Vec<Vector3<f64>>,
    arcs: Vec<(f64, f64, f64)>,
    /// Each interval's arc as the foot of a perpendicular wants it.
    feet: Vec<Option<ArcFoot>>,
}

/// An interval's arc in the form [`Survey::foot`] solves on: the unit
/// normal towards its centre and its radius.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ArcFoot {
    normal: Vector3<f64>,
    radius: f64,
}

impl ArcFoot {
    /// The arc of an interval, or None where it is straight (to its
    /// dogleg's O(beta^2), as `frame` takes it).
    fn new(
        t1: &Vector3<f64>,
        t2: &Vector3<f64>,
        (beta, sb, cb): (f64, f64, f64),
        length: f64,
    ) -> Option<ArcFoot> {
        (beta >= 1e-9).then(|| ArcFoot {
            normal: ((t2 - t1 * cb) / sb).normalize(),
            radius: length / beta,
        })
    }
}

/// The unit tangent (pointing down the hole) of an inclination and azimuth.
pub fn tangent(inclination: f64, azimuth: f64) -> Vector3<f64> {
    let (si, ci) = inclination.sin_cos();
    let (sa, ca) = azimuth.sin_cos();
    Vector3::new(si * ca, si * sa, -ci)
}

/// The dogleg angle between two directions (rad).
fn dogleg(t1: &Vector3<f64>, t2: &Vector3<f64>) -> f64 {
    // atan2 of the cross and dot products: accurate at small and large
    // angles alike (acos of the dot loses half the digits near zero).
    t1.cross(t2).norm().atan2(t1.dot(t2))
}

/// Position along the minimum-curvature arc from `t1` to `t2` (dogleg
/// `beta`) after the fraction `f` of its length `length`, relative to its
/// start.
fn along_arc(t1: &Vector3<f64>, t2: &Vector3<f64>, beta: f64, length: f64, f: f64) -> Vector3<f64> {
    if beta < 1e-9 {
        // Straight (to O(beta^2) of the arc's sagitta).
        return (t1 * (1.0 - f) + t2 * f).normalize() * (length * f);
    }
    let (sb, cb) = beta.sin_cos();
    // Integral of the slerp of the tangents, t(s) = [sin((1-s) b) t1 +
    // sin(s b) t2] / sin b, from 0 to f.
    let a = ((1.0 - f) * beta).cos() - cb;
    let b = 1.0 - (f * beta).cos();
    (t1 * a + t2 * b) * (length / (beta * sb))
}

/// The unit tangent along the arc after the fraction `f`.
fn tangent_on_arc(t1: &Vector3<f64>, t2: &Vector3<f64>, beta: f64, f: f64) -> Vector3<f64> {
    if beta < 1e-9 {
        return (t1 * (1.0 - f) + t2 * f).normalize();
    }
    ((t1 * ((1.0 - f) * beta).sin() + t2 * (f * beta).sin()) / beta.sin()).normalize()
}

impl Survey {
    /// A vertical hole.
    pub fn vertical() -> Survey {
        Survey {
            stations: vec![Station {
                md: 0.0,
                inclination: 0.0,
                azimuth: 0.0,
            }],
            points: vec![Vector3::zeros()],
            directions: vec![-Vector3::z()],
            arcs: Vec::new(),
            feet: Vec::new(),
        }
    }

    /// The hole's axis through `stations` (from the surface, in order), with
    /// no dogleg severity above `max_dls` (deg per 30 m).
    pub fn new(stations: Vec<Station>, max_dls: f64) -> Result<Survey, SurveyError> {
        let first = stations.first().ok_or(SurveyError::Empty)?;
        if first.md != 0.0 {
            return Err(SurveyError::NotAtSurface { md: first.md });
        }
        let mut points = vec![Vector3::zeros()];
        for i in 1..stations.len() {
            let (a, b) = (stations[i - 1], stations[i]);
            if b.md <= a.md {
                return Err(SurveyError::OutOfOrder {
                    index: i,
                    md: b.md,
                    previous: a.md,
                });
            }
            let (t1, t2) = (
                tangent(a.inclination, a.azimuth),
                tangent(b.inclination, b.azimuth),
            );
            let beta = dogleg(&t1, &t2);
            let length = b.md - a.md;
            let severity = beta.to_degrees() * 30.0 / length;
            if severity > max_dls {
                return Err(SurveyError::Dogleg {
                    index: i,
                    md: b.md,
                    severity,
                    limit: max_dls,
                });
            }
            points.push(points[i - 1] + along_arc(&t1, &t2, beta, length, 1.0));
        }
        let directions: Vec<_> = stations
            .iter()
            .map(|s| tangent(s.inclination, s.azimuth))
            .collect();
        let arcs: Vec<_> = directions
            .windows(2)
            .map(|w| {
                let beta = dogleg(&w[0], &w[1]);
                let (sb, cb) = beta.sin_cos();
                (beta, sb, cb)
            })
            .collect();
        let feet = arcs
            .iter()
            .enumerate()
            .map(|(i, &arc)| {
                let length = stations[i + 1].md - stations[i].md;
                ArcFoot::new(&directions[i], &directions[i + 1], arc, length)
            })
            .collect();
        Ok(Survey {
            stations,
            points,
            directions,
            arcs,
            feet,
        })
    }

    /// Whether the hole is vertical all the way.
    pub fn is_vertical(&self) -> bool {
        self.stations.iter().all(|s| s.inclination == 0.0)
    }

    /// The stations.
    pub fn stations(&self) -> &[Station] {
        &self.stations
    }

    /// The interval (its top station's index) that holds `md`.
    pub fn interval(&self, md: f64) -> usize {
        self.locate(md).0
    }

    /// The interval holding `md`: the index of its upper station and the
    /// fraction of the way to the next (beyond the last station the hole
    /// goes straight on in the last direction).
    fn locate(&self, md: f64) -> (usize, f64) {
        let i = self
            .stations
            .partition_point(|s| s.md <= md)
            .saturating_sub(1);
        match self.stations.get(i + 1) {
            Some(next) => {
                let a = self.stations[i];
                (i, ((md - a.md) / (next.md - a.md)).clamp(0.0, 1.0))
            }
            None => (i, 0.0),
        }
    }

    fn tangents(&self, i: usize) -> (Vector3<f64>, Vector3<f64>, f64) {
        let a = self.stations[i];
        let t1 = tangent(a.inclination, a.azimuth);
        let t2 = self
            .stations
            .get(i + 1)
            .map_or(t1, |b| tangent(b.inclination, b.azimuth));
        (t1, t2, dogleg(&t1, &t2))
    }

    /// The point of the hole's axis at measured depth `md` (m).
    pub fn position(&self, md: f64) -> Vector3<f64> {
        let (i, f) = self.locate(md);
        let (t1, t2, beta) = self.tangents(i);
        match self.stations.get(i + 1) {
            Some(b) => self.points[i] + along_arc(&t1, &t2, beta, b.md - self.stations[i].md, f),
            None => self.points[i] + t1 * (md - self.stations[i].md),
        }
    }

    /// The point of the axis at `md` and its unit tangent (down the hole),
    /// as [`position`](Self::position) and [`tangent`](Self::tangent) give
    /// them to rounding, from one sine and cosine (the dynamic model's
    /// contact asks for it at every support and step).
    pub fn frame(&self, md: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (i, f) = self.locate(md);
        let t1 = self.directions[i];
        let (Some(b), Some(&(beta, sb, cb))) = (self.stations.get(i + 1), self.arcs.get(i)) else {
            return (self.points[i] + t1 * (md - self.stations[i].md), t1);
        };
        let t2 = self.directions[i + 1];
        let length = b.md - self.stations[i].md;
        if beta < 1e-9 {
            let t = (t1 * (1.0 - f) + t2 * f).normalize();
            return (self.points[i] + t * (length * f), t);
        }
        // sin and cos of f beta; those of (1 - f) beta by the angle
        // difference formulas.
        let (s, c) = (f * beta).sin_cos();
        let (s1, c1) = (sb * c - cb * s, cb * c + sb * s);
        let p = self.points[i] + (t1 * (c1 - cb) + t2 * (1.0 - c)) * (length / (beta * sb));
        let t = ((t1 * s1 + t2 * s) / sb).normalize();
        (p, t)
    }

    /// The foot of the perpendicular from `p` to the axis, as its measured
    /// depth, point and unit tangent: in closed form on each interval's arc
    /// (the angle about its centre), starting in the interval that holds
    /// `guess` and moving up or down the survey while the foot falls beyond
    /// the interval's ends. Above the surface the axis goes straight up
    /// along the first station's direction (negative depths), below the
    /// last station straight on. Where the intervals on either side of a
    /// station each put the foot beyond it (a point on the inside of a
    /// change of curvature, further from the axis than the radius), the
    /// station is the foot. The guess only picks where the search starts:
    /// the foot is a function of `p`.
    pub fn foot(&self, p: &Vector3<f64>, guess: f64) -> (f64, Vector3<f64>, Vector3<f64>) {
        let (md, point, tangent, _) = self.foot_from(p, self.locate(guess).0);
        (md, point, tangent)
    }

    /// [`foot`](Self::foot) with the search starting in interval `start`
    /// (clamped to the survey), and the interval the foot was found in:
    /// a caller that projects nearby points step after step passes the
    /// last one back and skips the search for the guess's interval.
    pub fn foot_from(
        &self,
        p: &Vector3<f64>,
        start: usize,
    ) -> (f64, Vector3<f64>, Vector3<f64>, usize) {
        let last = self.stations.len() - 1;
        let mut i = start.min(last);
        let with = |(md, q, t): (f64, Vector3<f64>, Vector3<f64>), i| (md, q, t, i);
        // Which way the search last moved (true: down the hole).
        let mut moved_down: Option<bool> = None;
        loop {
            let (md0, p0, t1) = (self.stations[i].md, self.points[i], self.directions[i]);
            let d = p - p0;
            // Past the last station there is no interval and no arc.
            let arc = self.feet.get(i).copied().flatten();
            let length = self
                .stations
                .get(i + 1)
                .map_or(f64::INFINITY, |b| b.md - md0);
            let s = match arc {
                Some(arc) => arc.radius * d.dot(&t1).atan2(arc.radius - d.dot(&arc.normal)),
                None => d.dot(&t1),
            };
            if s < 0.0 && i > 0 {
                if moved_down == Some(true) {
                    return with(self.station_frame(i), i);
                }
                i -= 1;
                moved_down = Some(false);
                continue;
            }
            if s > length && i < last {
                if moved_down == Some(false) {
                    return with(self.station_frame(i + 1), i + 1);
                }
                i += 1;
                moved_down = Some(true);
                continue;
            }
            let Some(arc) = arc.filter(|_| s >= 0.0) else {
                // Above the surface, beyond the last station, or a
                // straight interval: a line through the station.
                return (md0 + s, p0 + t1 * s, t1, i);
            };
            let (sa, ca) = (s / arc.radius).sin_cos();
            // R (1 - cos a) as R sin^2 a / (1 + cos a): no cancellation at
            // small angles.
            let point =
                p0 + t1 * (arc.radius * sa) + arc.normal * (arc.radius * sa * sa / (1.0 + ca));
            return (md0 + s, point, t1 * ca + arc.normal * sa, i);
        }
    }

    /// Station `i`'s measured depth, point and tangent.
    fn station_frame(&self, i: usize) -> (f64, Vector3<f64>, Vector3<f64>) {
        (self.stations[i].md, self.points[i], self.directions[i])
    }

    /// The unit tangent of the axis at `md`, pointing down the hole.
    pub fn tangent(&self, md: f64) -> Vector3<f64> {
        let (i, f) = self.locate(md);
        let (t1, t2, beta) = self.tangents(i);
        tangent_on_arc(&t1, &t2, beta, f)
    }

    /// Inclination and azimuth (rad) of the axis at `md`.
    pub fn direction(&self, md: f64) -> (f64, f64) {
        let t = self.tangent(md);
        let inclination = t.x.hypot(t.y).atan2(-t.z);
        let azimuth = if t.x.hypot(t.y) < 1e-15 {
            0.0
        } else {
            t.y.atan2(t.x).rem_euclid(std::f64::consts::TAU)
        };
        (inclination, azimuth)
    }

    /// The intervals of constant curvature that overlap [top, bottom], each
    /// as (from, to, curvature in rad/m), clipped to [top, bottom].
    pub fn bends(&self, top: f64, bottom: f64) -> Vec<(f64, f64, f64)> {
        let (first, _) = self.locate(top);
        let (last, _) = self.locate(bottom);
        (first..=last)
            .map(|i| {
                let from = self.stations[i].md.max(top);
                let to = self
                    .stations
                    .get(i + 1)
                    .map_or(bottom, |b| b.md.min(bottom));
                (from, to, self.interval_curvature(i))
            })
            .filter(|(from, to, _)| to > from)
            .collect()
    }

    /// Curvature of the axis at `md` (rad/m): the interval's dogleg over its
    /// length.
    pub fn curvature(&self, md: f64) -> f64 {
        self.interval_curvature(self.locate(md).0)
    }

    /// Curvature of interval `i` (from station i to the next; 0 past the
    /// last station).
    fn interval_curvature(&self, i: usize) -> f64 {
        let (_, _, beta) = self.tangents(i);
        match self.stations.get(i + 1) {
            Some(b) => beta / (b.md - self.stations[i].md),
            None => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(md: f64, inc: f64, azi: f64) -> Station {
        Station {
            md,
            inclination: inc.to_radians(),
            azimuth: azi.to_radians(),
        }
    }

    #[test]
    fn the_fast_frame_is_position_and_tangent() {
        let s = Survey::new(
            vec![
                st(0.0, 0.0, 0.0),
                st(500.0, 10.0, 40.0),
                st(900.0, 50.0, 70.0),
                st(1500.0, 50.0, 70.0),
            ],
            10.0,
        )
        .expect("survey");
        for k in 0..=170 {
            let md = k as f64 * 10.0;
            let (p, t) = s.frame(md);
            assert!((p - s.position(md)).amax() < 1e-9, "md {md}");
            assert!((t - s.tangent(md)).amax() < 1e-12, "md {md}");
        }
    }

    #[test]
    fn the_foot_of_a_perpendicular_is_found_from_any_guess_or_start() {
        // Build, turn and hold, then a drop: arcs of several planes, a
        // straight interval, and the lines above the surface and below the
        // last station.
        let s = Survey::new(
            vec![
                st(0.0, 0.0, 0.0),
                st(300.0, 0.0, 0.0),
                st(700.0, 30.0, 40.0),
                st(1100.0, 55.0, 80.0),
                st(1600.0, 55.0, 80.0),
                st(2000.0, 35.0, 60.0),
            ],
            10.0,
        )
        .expect("survey");
        let across = |t: &Vector3<f64>, k: usize| {
            // A direction across the tangent that turns with k.
            let a = t.cross(&Vector3::new(1.0, 0.3, 0.2)).normalize();
            let b = t.cross(&a);
            let angle = k as f64 * 0.7;
            a * angle.cos() + b * angle.sin()
        };
        for k in 0..=230 {
            let md = k as f64 * 10.0 - 50.0 + 0.37;
            let (point, tangent) = if md < 0.0 {
                (s.directions[0] * md, s.directions[0])
            } else {
                s.frame(md)
            };
            // A point up to 0.3 m off the axis (a wall contact's offset is
            // centimetres): its foot is where it was put, whichever
            // interval the search starts in.
            let p = point + across(&tangent, k) * (0.3 * (k % 7) as f64 / 6.0);
            let first = s.foot(&p, md);
            for guess in [md - 400.0, md - 3.0, md + 2.0, md + 900.0, 5000.0, -20.0] {
                let (m, q, t) = s.foot(&p, guess);
                assert_eq!((m, q, t), first, "md {md}, guess {guess}");
            }
            // From every interval as a start (and one beyond the last),
            // the same frame, and the interval returned holds it.
            for start in 0..=s.stations.len() {
                let (m, q, t, i) = s.foot_from(&p, start);
                assert_eq!((m, q, t), first, "md {md}, start {start}");
                let (top, bottom) = (
                    s.stations[i].md,
                    s.stations.get(i + 1).map_or(f64::INFINITY, |b| b.md),
                );
                assert!(
                    (i == 0 || m >= top) && m <= bottom,
                    "md {md}, start {start}: interval {i} ({top}-{bottom})"
                );
            }
            let (m, q, t) = first;
            assert!((m - md).abs() < 1e-9, "md {md}: foot at {m}");
            assert!((q - point).amax() < 1e-9, "md {md}: {q:?} vs {point:?}");
            assert!(
                (t - tangent).amax() < 1e-12,
                "md {md}: {t:?} vs {tangent:?}"
            );
            // The perpendicular: p - foot is across the tangent.
            assert!(t.dot(&(p - q)).abs() < 1e-9, "md {md}");
        }
    }

    #[test]
    fn a_quarter_circle_build_lands_on_its_radius() {
        // Build from vertical to horizontal over a quarter circle of radius
        // R: the arc's end is R down and R north, its length pi R / 2.
        let r = 500.0;
        let arc = std::f64::consts::FRAC_PI_2 * r;
        let s = Survey::new(vec![st(0.0, 0.0, 0.0), st(arc, 90.0, 0.0)], 30.0).unwrap();
        let end = s.position(arc);
        assert!((end - Vector3::new(r, 0.0, -r)).norm() < 1e-9 * r, "{end}");
        // Halfway: 45 deg, at R (1 - cos 45) north and R sin 45 down.
        let mid = s.position(arc / 2.0);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((mid - Vector3::new(r * (1.0 - h), 0.0, -r * h)).norm() < 1e-9 * r);
        let (inc, _) = s.direction(arc / 2.0);
        assert!((inc.to_degrees() - 45.0).abs() < 1e-9);
        assert!((s.curvature(1.0) - 1.0 / r).abs() < 1e-12);
    }

    #[test]
    fn the_textbook_minimum_curvature_interval() {
        // Two stations (the method is unit-free): 3500 15 deg 20 deg,
        // 3600 25 deg 35 deg. The step is the closed form dMD / 2 (t1 + t2)
        // RF, RF = 2 tan(b / 2) / b, with the dogleg b of the classic
        // cos b = cos(I2 - I1) - sin I1 sin I2 (1 - cos(A2 - A1)) = 11.16 deg.
        let s = Survey::new(
            vec![
                st(0.0, 0.0, 0.0),
                st(3500.0, 15.0, 20.0),
                st(3600.0, 25.0, 35.0),
            ],
            1e9,
        )
        .unwrap();
        let (a, b) = (s.position(3500.0), s.position(3600.0));
        let t1 = tangent(15f64.to_radians(), 20f64.to_radians());
        let t2 = tangent(25f64.to_radians(), 35f64.to_radians());
        let (i1, i2, a1, a2) = (
            15f64.to_radians(),
            25f64.to_radians(),
            20f64.to_radians(),
            35f64.to_radians(),
        );
        let beta = ((i2 - i1).cos() - i1.sin() * i2.sin() * (1.0 - (a2 - a1).cos())).acos();
        let rf = 2.0 / beta * (beta / 2.0).tan();
        let expected = (t1 + t2) * (50.0 * rf);
        assert!(
            ((b - a) - expected).norm() < 1e-9,
            "{} vs {expected}",
            b - a
        );
        assert!(
            (beta.to_degrees() - 11.16).abs() < 0.01,
            "{}",
            beta.to_degrees()
        );
        // North, east and TVD of the step, as tables list them.
        eprintln!(
            "dN {:.2} dE {:.2} dTVD {:.2}",
            (b - a).x,
            (b - a).y,
            -(b - a).z
        );
    }

    #[test]
    fn bends_are_the_intervals_curvatures_clipped_to_the_range() {
        // Vertical to 800 m, 2.5 deg / 30 m to 50 deg at 1400 m, hold.
        let s = Survey::new(
            vec![
                st(0.0, 0.0, 0.0),
                st(800.0, 0.0, 0.0),
                st(1400.0, 50.0, 45.0),
                st(3000.0, 50.0, 45.0),
            ],
            30.0,
        )
        .unwrap();
        let kappa = 50f64.to_radians() / 600.0;
        let b = s.bends(500.0, 2000.0);
        assert_eq!(b.len(), 3);
        assert_eq!((b[0].0, b[0].1, b[0].2), (500.0, 800.0, 0.0));
        assert_eq!((b[1].0, b[1].1), (800.0, 1400.0));
        assert!((b[1].2 - kappa).abs() < 1e-15 * kappa.max(1.0));
        assert_eq!((b[2].0, b[2].1, b[2].2), (1400.0, 2000.0, 0.0));
        // Within one interval, and past the last station.
        assert_eq!(s.bends(900.0, 1000.0).len(), 1);
        let tail = s.bends(2900.0, 3500.0);
        assert_eq!(tail.len(), 2);
        assert_eq!((tail[1].0, tail[1].1, tail[1].2), (3000.0, 3500.0, 0.0));
    }

    #[test]
    fn bad_surveys_are_refused_naming_the_station() {
        let e = Survey::new(
            vec![st(0.0, 0.0, 0.0), st(100.0, 1.0, 0.0), st(90.0, 2.0, 0.0)],
            30.0,
        );
        assert!(matches!(e, Err(SurveyError::OutOfOrder { index: 2, .. })));
        let e = Survey::new(vec![st(0.0, 0.0, 0.0), st(10.0, 45.0, 0.0)], 30.0).unwrap_err();
        assert!(e.to_string().contains("135.00 deg/30 m"), "{e}");
        let e = Survey::new(vec![st(5.0, 0.0, 0.0)], 30.0).unwrap_err();
        assert!(matches!(e, SurveyError::NotAtSurface { .. }));
    }
}
