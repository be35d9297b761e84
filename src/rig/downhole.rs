//! The downhole sensor sub: at a body of the string a given distance above
//! the bit, it samples the specific force (acceleration less gravity) in
//! its own rotating frame, its rpm, and the bending moment, axial
//! compression and torque of the string at that depth; and a mud-pulse
//! telemetry link that sends one sample every interval and delivers it a
//! latency later, as a rig sees a downhole tool. Each sample taken gets
//! seeded Gaussian noise (the same draws whatever the noise levels, so a
//! replay is bit for bit), and a telemetry frame may be lost.

use std::collections::VecDeque;

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::dynamics::Simulator;
use crate::params::Downhole as DownholeParams;

/// One downhole sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DownholeSample {
    /// Sim time it was taken (s).
    pub time: f64,
    /// Depth of the sub below the top of the string (m).
    pub depth: f64,
    /// Specific force in the sub's frame (m/s^2): R^T (a - g).
    pub acceleration: Vector3<f64>,
    /// Rotation speed (rad/s).
    pub omega: f64,
    /// Bending moment magnitude (N m), axial compression (N) and torque
    /// (N m) of the string at the sub.
    pub bending_moment: f64,
    pub compression: f64,
    pub torque: f64,
}

/// What the sub gives at the end of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DownholeOutputs {
    /// The high-rate sample, if due.
    pub sample: Option<DownholeSample>,
    /// A telemetry sample arriving at the surface now (taken a latency ago).
    pub telemetry: Option<DownholeSample>,
}

/// The sub and its telemetry link.
#[derive(Debug, Clone)]
pub struct DownholeSub {
    body: usize,
    /// The hinge whose loads the sub reads (the one below its body, or
    /// above it at the bit).
    hinge: Option<usize>,
    depth: f64,
    every: u64,
    telemetry_every: u64,
    latency_steps: u64,
    gravity: f64,
    previous_velocity: Option<Vector3<f64>>,
    in_flight: VecDeque<(u64, DownholeSample)>,
    noise: DownholeParams,
    seed: u64,
    rng: ChaCha8Rng,
}

impl DownholeSub {
    /// The sub of `p` on `sim`'s string; its noise stream from `seed`.
    pub fn new(p: &DownholeParams, sim: &Simulator, gravity: f64, seed: u64) -> DownholeSub {
        // A stream apart from the surface sensors' (which take seed + k x
        // the splitmix64 increment, k = 1..4).
        let seed = seed.wrapping_add(0xD1B5_4A32_D192_ED03);
        let chain = sim.chain();
        let h = sim.time_step();
        let depth = chain.length() - p.distance_above_bit;
        let body = chain.body_at(depth);
        let hinges = chain.hinges.len();
        let hinge = if body < hinges {
            Some(body)
        } else {
            body.checked_sub(1)
        };
        DownholeSub {
            body,
            hinge,
            depth,
            every: crate::runner::steps_per_period(p.rate, h),
            telemetry_every: (p.telemetry_interval / h).round().max(1.0) as u64,
            latency_steps: (p.telemetry_latency / h).round() as u64,
            gravity,
            previous_velocity: None,
            in_flight: VecDeque::new(),
            noise: *p,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    pub fn reset(&mut self) {
        self.previous_velocity = None;
        self.in_flight.clear();
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
    }

    /// The sample with its noise, and whether its telemetry frame is lost.
    fn measure(&mut self, s: DownholeSample) -> (DownholeSample, bool) {
        let p = self.noise;
        let mut n = || -> f64 { self.rng.sample(StandardNormal) };
        let a = Vector3::new(n(), n(), n()) * p.acceleration_noise;
        let noisy = DownholeSample {
            acceleration: s.acceleration + a,
            omega: s.omega + p.speed_noise * n(),
            bending_moment: s.bending_moment + p.bending_noise * n(),
            compression: s.compression + p.wob_noise * n(),
            torque: s.torque + p.tob_noise * n(),
            ..s
        };
        let lost = self.rng.random::<f64>() < p.telemetry_dropout;
        (noisy, lost)
    }

    /// Takes the state at the end of the step that just ended.
    pub fn update(&mut self, sim: &Simulator) -> DownholeOutputs {
        let chain = sim.chain();
        let state = sim.state();
        let h = sim.time_step();
        let b = state.bodies.get(self.body);
        let r = b.orientation;
        // The sub sits on the string's axis, at the body's geometric centre.
        let arm = r * (-chain.bodies[self.body].cg_offset);
        let v = b.velocity + (r * b.omega).cross(&arm);
        let a = self
            .previous_velocity
            .map_or(Vector3::zeros(), |v0| (v - v0) / h);
        self.previous_velocity = Some(v);
        let k = state.steps;
        let mut out = DownholeOutputs::default();
        if k.is_multiple_of(self.every) || k.is_multiple_of(self.telemetry_every) {
            let g = Vector3::new(0.0, 0.0, -self.gravity);
            let eval = sim.last_forces();
            let (bending, compression, torque) = match self.hinge {
                Some(j) => {
                    let rel = state.bodies.orientation.get(j).inverse()
                        * state.bodies.orientation.get(j + 1);
                    let theta = rel.scaled_axis();
                    (
                        chain.hinges[j].k_bending * theta.x.hypot(theta.y),
                        eval.hinge_compression[j],
                        eval.hinge_torque[j],
                    )
                }
                None => (0.0, 0.0, 0.0),
            };
            let (s, lost) = self.measure(DownholeSample {
                time: state.time,
                depth: self.depth,
                acceleration: r.inverse() * (a - g),
                omega: b.omega.z,
                bending_moment: bending,
                compression,
                torque,
            });
            if k.is_multiple_of(self.every) {
                out.sample = Some(s);
            }
            if k.is_multiple_of(self.telemetry_every) && !lost {
                self.in_flight.push_back((k + self.latency_steps, s));
            }
        }
        if self.in_flight.front().is_some_and(|(due, _)| *due <= k) {
            out.telemetry = self.in_flight.pop_front().map(|(_, s)| s);
        }
        out
    }
}
