//! The dynamic state of the chain: per body the centre-of-gravity position
//! and velocity (inertial frame), the orientation as a unit quaternion and
//! the angular velocity in the body frame, plus the few scalar states of the
//! loads (hole bottom, VARD phase) and the counters that unwrap rotation.

use nalgebra::{UnitQuaternion, Vector3};

use super::configuration::Configuration;
use super::predictor::Predictor;
use crate::model::Chain;
use crate::params::{DriveController, HoistMode};
use crate::rig::{DriveState, HoistState, IncidentState};

/// One rigid body's state (the state holds them per component: see
/// [`Configuration`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Centre of gravity, inertial frame (m).
    pub position: Vector3<f64>,
    /// Velocity of the centre of gravity, inertial frame (m/s).
    pub velocity: Vector3<f64>,
    /// Body-to-inertial rotation.
    pub orientation: UnitQuaternion<f64>,
    /// Angular velocity in the body frame (rad/s).
    pub omega: Vector3<f64>,
}

/// Full simulator state. Everything the next step depends on is here, so a
/// copy of it is a snapshot that replays bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Sim time (s) = steps * time_step, computed, never accumulated.
    pub time: f64,
    pub steps: u64,
    /// Every body's position, velocity, orientation and angular velocity.
    pub bodies: Configuration,
    /// Per body, the number of times the quaternion's half-angle
    /// atan2(q_z, q_w) has wrapped past +-pi: rotation about the axis is
    /// 2 atan2(q_z, q_w) + 4 pi * wraps, exact however many turns.
    pub half_turn_wraps: Vec<i64>,
    /// Height of the hole bottom (m, inertial Z) for the bit-rock contact.
    pub hole_bottom: f64,
    /// Phase of the VARD oscillation (rad, kept in [0, 2 pi)).
    pub vard_phase: f64,
    /// Every body's velocity changes of the last four steps
    /// (translational, angular in the body frame): the Newton predictor.
    pub history_v: Predictor,
    pub history_w: Predictor,
    /// Length of the last (sub)step (s), to scale the predictor.
    pub last_step: f64,
    /// Contraction rate of the Newton iteration seen in recent steps, used
    /// to estimate the remaining error after the first correction.
    pub newton_rate: f64,
    /// The top drive's controller and torque loop (unused without one).
    pub drive: DriveState,
    /// The drawworks' drum and block velocity (unused without one).
    pub hoist: HoistState,
    /// What injected incidents left: rock and friction factors, a stuck
    /// bit, an impulse for the next step.
    pub incidents: IncidentState,
}

impl State {
    /// The straight, unloaded string at rest, spinning at `spin` rad/s.
    pub fn initial(chain: &Chain, spin: f64) -> State {
        let n = chain.body_count();
        let bodies = (0..n)
            .map(|i| {
                let omega = Vector3::new(0.0, 0.0, spin);
                let e = chain.bodies[i].cg_offset;
                match chain.reference.get(i) {
                    // Laid along a curved hole's axis.
                    Some(&(centre, q)) => BodyState {
                        position: centre + q * e,
                        velocity: q * omega.cross(&e),
                        orientation: q,
                        omega,
                    },
                    None => BodyState {
                        position: Vector3::new(0.0, 0.0, -chain.body_depth(i)) + e,
                        velocity: omega.cross(&e),
                        orientation: UnitQuaternion::identity(),
                        omega,
                    },
                }
            })
            .collect();
        State {
            time: 0.0,
            steps: 0,
            bodies,
            half_turn_wraps: vec![0; n],
            hole_bottom: -chain.length(),
            vard_phase: 0.0,
            history_v: Predictor::new(n),
            history_w: Predictor::new(n),
            last_step: 1.0,
            newton_rate: 1.0,
            drive: DriveState::initial(DriveController::Torque, spin, 0.0),
            hoist: HoistState::initial(HoistMode::Velocity, 0.0),
            incidents: IncidentState::default(),
        }
    }

    /// True when every number in the state is finite.
    pub fn is_finite(&self) -> bool {
        self.time.is_finite()
            && self.hole_bottom.is_finite()
            && self.vard_phase.is_finite()
            && self.bodies.is_finite()
    }

    /// Unwrapped rotation of body i about its axis (rad), from its
    /// reference orientation (`half_turn_wraps` counts the same).
    pub fn spin_angle(&self, chain: &Chain, i: usize) -> f64 {
        let spin = chain.spin_quaternion(i, &self.bodies.orientation.get(i));
        let q = spin.quaternion();
        2.0 * q.k.atan2(q.w) + 4.0 * std::f64::consts::PI * self.half_turn_wraps[i] as f64
    }

    /// Geometric centre of body i (m, inertial).
    pub fn centre(&self, chain: &Chain, i: usize) -> Vector3<f64> {
        let b = self.bodies.get(i);
        b.position - b.orientation * chain.bodies[i].cg_offset
    }

    /// Height (m) of the top hinge point, where the hook and the quill
    /// hold the string.
    pub fn top_hinge_height(&self, chain: &Chain) -> f64 {
        let (arm, _) = chain.bodies[0].hinge_arms();
        let top = self.bodies.get(0);
        top.position.z + (top.orientation * arm).z
    }
}

/// Updates the half-turn wrap counter after a step from spin quaternion
/// `old` to `new`, each given by its (w, k) (`Chain::spin_wk`): the
/// half-angle atan2(k, w) jumps by about 2 pi when it passes the negative-w
/// half plane with k changing sign.
pub fn count_wraps(old: (f64, f64), new: (f64, f64), wraps: &mut i64) {
    let ((old_w, old_k), (new_w, new_k)) = (old, new);
    if new_w < 0.0 && old_w < 0.0 {
        if old_k >= 0.0 && new_k < 0.0 {
            *wraps += 1;
        } else if old_k < 0.0 && new_k >= 0.0 {
            *wraps -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Simulator;
    use crate::params::Params;

    /// `Chain::spin_wk` is the w and k of `spin_quaternion` bit for bit, in
    /// a curved hole (each body's own reference orientation) and in the
    /// vertical one (none), for orientations turned every way.
    #[test]
    fn the_spins_w_and_k_are_the_spin_quaternions() {
        for file in ["params/wells/build_and_hold.yaml", "params/default.yaml"] {
            let (p, _) = Params::load(file, &[]).unwrap();
            let sim = Simulator::new(&p).unwrap();
            let chain = &sim.model().chain;
            for i in 0..chain.body_count() {
                for k in 0..8 {
                    let turn = Vector3::new(0.3 * k as f64, -0.1 * i as f64, 2.5 * k as f64 + 0.1);
                    let q = sim.state().bodies.orientation.get(i)
                        * UnitQuaternion::from_scaled_axis(turn);
                    let s = chain.spin_quaternion(i, &q);
                    let (w, kk) = chain.spin_wk(i, &q);
                    assert_eq!((w.to_bits(), kk.to_bits()), (s.w.to_bits(), s.k.to_bits()));
                }
            }
        }
    }
}
