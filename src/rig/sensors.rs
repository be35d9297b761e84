//! The rig's surface sensors: each samples its true signal at its own rate
//! through a first-order lag, adds seeded Gaussian noise, quantises to its
//! resolution and may drop a sample. Every channel has its own random
//! stream, seeded from the run's seed and the channel, and draws the same
//! numbers whether a sample is dropped or not, so a run and its replay
//! give the same readings bit for bit. A channel can be failed by an
//! incident (frozen, drifting or silent) and repaired.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::params::SensorParams;
use crate::rig::incidents::SensorFailure;

/// One reading of a sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Sim time it was taken (s).
    pub time: f64,
    /// What the sensor reports.
    pub value: f64,
    /// The true value at that instant.
    pub true_value: f64,
    /// Variance of its noise.
    pub variance: f64,
}

/// One sensor channel and its state.
#[derive(Debug, Clone)]
pub struct Sensor {
    config: SensorParams,
    /// Steps between samples, and the lag's factor per step.
    every: u64,
    lag: f64,
    seed: u64,
    filtered: Option<f64>,
    rng: ChaCha8Rng,
    /// The failure in force and when it began (s).
    failure: Option<(SensorFailure, f64)>,
    /// The last value reported.
    last: Option<f64>,
}

impl Sensor {
    /// A sensor sampled at `config.rate` on the step grid of `h`, its
    /// stream seeded from `seed`.
    pub fn new(config: SensorParams, h: f64, seed: u64) -> Sensor {
        let lag = if config.time_constant > 0.0 {
            1.0 - (-h / config.time_constant).exp()
        } else {
            1.0
        };
        Sensor {
            every: crate::runner::steps_per_period(config.rate, h),
            lag,
            seed,
            filtered: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            failure: None,
            last: None,
            config,
        }
    }

    /// Fails the sensor from sim time `time` on (`None`: repaired).
    pub fn fail(&mut self, failure: Option<SensorFailure>, time: f64) {
        self.failure = failure.map(|f| (f, time));
    }

    /// Back to the start: no history, the stream from its seed.
    pub fn reset(&mut self) {
        self.filtered = None;
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.failure = None;
        self.last = None;
    }

    /// Takes the true value at the end of step `step` (time `time`) and
    /// returns the reading if one is due and not dropped.
    pub fn update(&mut self, step: u64, time: f64, truth: f64) -> Option<Reading> {
        let f = match self.filtered {
            Some(f) => f + self.lag * (truth - f),
            None => truth,
        };
        self.filtered = Some(f);
        if !step.is_multiple_of(self.every) {
            return None;
        }
        let noise: f64 = self.rng.sample(StandardNormal);
        let dropped = self.rng.random::<f64>() < self.config.dropout;
        let mut value = f + self.config.noise * noise;
        match self.failure {
            None => {}
            Some((SensorFailure::Dropout, _)) => return None,
            Some((SensorFailure::Frozen, _)) => value = self.last.unwrap_or(value),
            Some((SensorFailure::Drift { rate }, since)) => value += rate * (time - since),
        }
        if self.config.resolution > 0.0 {
            value = (value / self.config.resolution).round() * self.config.resolution;
        }
        if !dropped {
            self.last = Some(value);
        }
        (!dropped).then_some(Reading {
            time,
            value,
            true_value: truth,
            variance: self.config.noise * self.config.noise,
        })
    }
}

/// What the surface sensors measure, true values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceTruth {
    /// Motor torque at the quill (N m).
    pub torque: f64,
    /// Quill speed (rad/s).
    pub speed: f64,
    /// Hook load (N).
    pub hook_load: f64,
    /// Height of the top of the string, the block (m).
    pub block_position: f64,
}

impl SurfaceTruth {
    /// The values in the order of `Sensors::NAMES`.
    pub fn values(&self) -> [f64; 4] {
        [self.torque, self.speed, self.hook_load, self.block_position]
    }
}

/// The four surface sensors, in the order of `Sensors::NAMES`.
#[derive(Debug, Clone)]
pub struct SurfaceSensors {
    channels: [Sensor; 4],
}

impl SurfaceSensors {
    /// The sensors of `p` (in the order of `Sensors::NAMES`) on the step
    /// grid of `h`, seeded from `seed`.
    pub fn new(p: &[SensorParams; 4], h: f64, seed: u64) -> SurfaceSensors {
        // Distinct, well-spread seeds per channel (splitmix64's increment),
        // channel k from k + 1.
        SurfaceSensors {
            channels: std::array::from_fn(|k| {
                let s = seed.wrapping_add((k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
                Sensor::new(p[k], h, s)
            }),
        }
    }

    pub fn reset(&mut self) {
        self.channels.iter_mut().for_each(Sensor::reset);
    }

    /// Fails channel `k` (in `Sensors::NAMES` order) from `time` on, or
    /// repairs it (`None`).
    pub fn fail(&mut self, k: usize, failure: Option<SensorFailure>, time: f64) {
        if let Some(c) = self.channels.get_mut(k) {
            c.fail(failure, time);
        }
    }

    /// Feeds the true values at the end of step `step`; the readings due,
    /// per channel.
    pub fn update(&mut self, step: u64, time: f64, t: SurfaceTruth) -> [Option<Reading>; 4] {
        let values = t.values();
        std::array::from_fn(|k| self.channels[k].update(step, time, values[k]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensor(rate: f64, tau: f64, resolution: f64, noise: f64, dropout: f64) -> Sensor {
        let p = SensorParams {
            rate,
            time_constant: tau,
            resolution,
            noise,
            dropout,
        };
        Sensor::new(p, 1e-3, 7)
    }

    #[test]
    fn the_lag_is_first_order_and_the_rate_is_kept() {
        let mut s = sensor(100.0, 0.05, 0.0, 0.0, 0.0);
        s.update(0, 0.0, 0.0);
        let mut got = Vec::new();
        for k in 1..=1000u64 {
            if let Some(r) = s.update(k, k as f64 * 1e-3, 1.0) {
                got.push(r);
            }
        }
        assert_eq!(got.len(), 100);
        for r in &got {
            let want = 1.0 - (-r.time / 0.05).exp();
            assert!((r.value - want).abs() < 1e-12, "{} {}", r.time, r.value);
            assert_eq!(r.true_value, 1.0);
        }
    }

    #[test]
    fn noise_has_its_variance_quantisation_its_step_and_dropouts_their_share() {
        let n = 40_000u64;
        let mut s = sensor(1000.0, 0.0, 0.0, 2.0, 0.0);
        let x: Vec<f64> = (0..n)
            .filter_map(|k| s.update(k, 0.0, 5.0))
            .map(|r| r.value)
            .collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard errors over 40 000 samples: mean 0.01, variance 4 x 0.7 %.
        assert!((mean - 5.0).abs() < 0.04, "{mean}");
        assert!((var / 4.0 - 1.0).abs() < 0.03, "{var}");
        let mut q = sensor(1000.0, 0.0, 0.5, 2.0, 0.0);
        assert!((0..1000)
            .filter_map(|k| q.update(k, 0.0, 5.0))
            .all(|r| (r.value / 0.5).fract() == 0.0));
        let mut d = sensor(1000.0, 0.0, 0.0, 0.0, 0.2);
        let kept = (0..n).filter(|&k| d.update(k, 0.0, 1.0).is_some()).count() as f64;
        // Binomial: sd sqrt(n p (1 - p)) = 80 of 32 000 kept.
        assert!((kept / n as f64 - 0.8).abs() < 0.01, "{kept}");
        // The same seed gives the same readings; a reset starts them again.
        let mut a = sensor(1000.0, 0.01, 0.0, 1.0, 0.1);
        let first: Vec<_> = (0..500).map(|k| a.update(k, 0.0, 3.0)).collect();
        a.reset();
        let again: Vec<_> = (0..500).map(|k| a.update(k, 0.0, 3.0)).collect();
        assert_eq!(first, again);
    }

    #[test]
    fn a_failed_sensor_freezes_drifts_or_falls_silent_and_a_repair_restores_it() {
        let mut s = sensor(1000.0, 0.0, 0.0, 0.0, 0.0);
        let ramp = |k: u64| k as f64 * 0.5;
        let read = |s: &mut Sensor, k: u64| s.update(k, k as f64 * 1e-3, ramp(k));
        assert_eq!(read(&mut s, 10).map(|r| r.value), Some(5.0));
        s.fail(Some(SensorFailure::Frozen), 0.010);
        for k in 11..20 {
            let r = read(&mut s, k).unwrap();
            assert_eq!((r.value, r.true_value), (5.0, ramp(k)));
        }
        s.fail(Some(SensorFailure::Drift { rate: 100.0 }), 0.020);
        let r = read(&mut s, 30).unwrap();
        assert!(
            (r.value - (15.0 + 100.0 * 0.010)).abs() < 1e-9,
            "{}",
            r.value
        );
        s.fail(Some(SensorFailure::Dropout), 0.030);
        assert!((31..40).all(|k| read(&mut s, k).is_none()));
        s.fail(None, 0.040);
        assert_eq!(read(&mut s, 40).map(|r| r.value), Some(20.0));
    }
}
