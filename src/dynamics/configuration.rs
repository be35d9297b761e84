//! The bodies' positions, velocities, orientations and angular velocities,
//! one array per component: the state's bodies, a step's midpoint, any
//! configuration the forces are evaluated at. Per component so that the
//! loops over the bodies (the step's predictor, midpoint and commit, the
//! forces' frames) run four bodies to a vector register.

use nalgebra::{UnitQuaternion, Vector3};

use super::soa::{Quats, Vec3s};
use super::state::BodyState;

/// A configuration with velocities: where the forces are evaluated (a
/// view of a [`Configuration`]).
#[derive(Debug, Clone, Copy)]
pub struct Config<'a> {
    pub position: &'a Vec3s,
    pub velocity: &'a Vec3s,
    pub orientation: &'a Quats,
    /// Angular velocity in the body frame.
    pub omega: &'a Vec3s,
}

/// Every body's centre-of-gravity position and velocity (inertial frame),
/// orientation (body to inertial) and angular velocity (body frame), each
/// one array per component.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Configuration {
    pub position: Vec3s,
    pub velocity: Vec3s,
    pub orientation: Quats,
    pub omega: Vec3s,
}

impl Configuration {
    /// `n` bodies at the origin, at rest, unrotated.
    pub fn new(n: usize) -> Configuration {
        let zero = Vec3s::filled(n, Vector3::zeros());
        Configuration {
            position: zero.clone(),
            velocity: zero.clone(),
            orientation: Quats::identity(n),
            omega: zero,
        }
    }

    /// The configuration of bodies given by their positions, velocities,
    /// orientations and angular velocities (body frame).
    pub fn from_slices(
        position: &[Vector3<f64>],
        velocity: &[Vector3<f64>],
        orientation: &[UnitQuaternion<f64>],
        omega: &[Vector3<f64>],
    ) -> Configuration {
        let n = position.len();
        Configuration {
            position: Vec3s::from_fn(n, |i| position[i]),
            velocity: Vec3s::from_fn(n, |i| velocity[i]),
            orientation: Quats::from_fn(n, |i| orientation[i]),
            omega: Vec3s::from_fn(n, |i| omega[i]),
        }
    }

    pub fn view(&self) -> Config<'_> {
        Config {
            position: &self.position,
            velocity: &self.velocity,
            orientation: &self.orientation,
            omega: &self.omega,
        }
    }

    /// The number of bodies.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Body `i`'s state (panics beyond the last body, as indexing does).
    #[inline]
    pub fn get(&self, i: usize) -> BodyState {
        BodyState {
            position: self.position.get(i),
            velocity: self.velocity.get(i),
            orientation: self.orientation.get(i),
            omega: self.omega.get(i),
        }
    }

    /// Overwrites body `i`'s state.
    #[inline]
    pub fn set(&mut self, i: usize, b: &BodyState) {
        self.position.set(i, b.position);
        self.velocity.set(i, b.velocity);
        self.orientation.set(i, &b.orientation);
        self.omega.set(i, b.omega);
    }

    /// The last body's state (None without bodies).
    pub fn last(&self) -> Option<BodyState> {
        self.len().checked_sub(1).map(|i| self.get(i))
    }

    /// Every body's state, the top body first.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = BodyState> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }

    /// True when every component of every body is finite.
    pub fn is_finite(&self) -> bool {
        self.position.is_finite()
            & self.velocity.is_finite()
            & self.omega.is_finite()
            & self.orientation.is_finite()
    }
}

impl FromIterator<BodyState> for Configuration {
    fn from_iter<I: IntoIterator<Item = BodyState>>(bodies: I) -> Configuration {
        let mut c = Configuration::default();
        for b in bodies {
            c.position.push(b.position);
            c.velocity.push(b.velocity);
            c.orientation.push(&b.orientation);
            c.omega.push(b.omega);
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body written with `set` reads back with `get` unchanged, in
    /// place among the others, and `collect` and `iter` are inverses.
    #[test]
    fn bodies_read_back_as_written() {
        let body = |i: usize| {
            let x = i as f64;
            BodyState {
                position: Vector3::new(x, -x, 0.5 * x),
                velocity: Vector3::new(1.0 + x, 2.0, -3.0 * x),
                orientation: UnitQuaternion::from_scaled_axis(Vector3::new(0.1 * x, 0.2, -x)),
                omega: Vector3::new(-x, 0.25, 7.0 + x),
            }
        };
        let mut c: Configuration = (0..5).map(body).collect();
        assert_eq!(c.len(), 5);
        assert_eq!(
            c.iter().collect::<Vec<_>>(),
            (0..5).map(body).collect::<Vec<_>>()
        );
        c.set(2, &body(9));
        assert_eq!(c.get(2), body(9));
        assert_eq!((c.get(1), c.get(3)), (body(1), body(3)));
        assert_eq!(c.last(), Some(body(4)));
        assert!(Configuration::default().last().is_none());
        assert!(c.is_finite());
        c.orientation.k[4] = f64::NAN;
        assert!(!c.is_finite());
    }
}
