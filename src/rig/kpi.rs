//! Drilling KPIs over a sliding window of sim time, from the bit's samples:
//! the stick-slip index, the mechanical specific energy (Teale 1965), the
//! count of bit bounces (the bit leaving the hole bottom) and the whirl
//! indicator (the bit centre's mean orbital speed about the hole axis over
//! its spin speed, with the RMS of its distance from the axis).

use std::collections::VecDeque;

/// One sample of what the KPIs are computed from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BitSample {
    /// Sim time (s).
    pub time: f64,
    /// Bit rotation speed (rad/s).
    pub omega: f64,
    /// Weight on bit (N), torque on bit (N m), rate of penetration (m/s).
    pub wob: f64,
    pub tob: f64,
    pub rop: f64,
    /// Whether the bit touches the hole bottom.
    pub on_bottom: bool,
    /// Lateral position of the bit's centre from the hole axis (m).
    pub lateral_x: f64,
    pub lateral_y: f64,
}

/// The KPIs of one window.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kpis {
    /// Span of sim time the window holds (s).
    pub window: f64,
    /// (max - min) / (2 mean) of the bit speed; 0 when the mean is not
    /// positive (a bit at rest has no stick-slip to speak of).
    pub stick_slip_index: f64,
    /// Mean, least and largest bit speed (rad/s).
    pub omega_mean: f64,
    pub omega_min: f64,
    pub omega_max: f64,
    /// Teale's mechanical specific energy from the window means (Pa):
    /// WOB / A + 2 pi N TOB / (A ROP), N in rev/s, A the bit's area;
    /// 0 while the mean ROP is 0 (nothing is being drilled).
    pub mse: f64,
    /// Times the bit left the hole bottom within the window.
    pub bit_bounces: u32,
    /// Whirl ratio: the mean orbital speed of the bit's centre about the
    /// hole axis (its polar angle unwrapped over the window) over the mean
    /// spin speed. +1: forward synchronous whirl (an unbalance); negative:
    /// backward whirl (rolling on the wall); 0 when the mean spin is not
    /// positive or the bit sits on the axis.
    pub whirl_ratio: f64,
    /// RMS distance of the bit's centre from the hole axis (m).
    pub lateral_rms: f64,
}

/// A sliding window of bit samples.
#[derive(Debug, Clone, PartialEq)]
pub struct KpiWindow {
    length: f64,
    bit_area: f64,
    samples: VecDeque<BitSample>,
}

impl KpiWindow {
    /// A window `length` s long for a bit of radius `bit_radius` (m).
    pub fn new(length: f64, bit_radius: f64) -> KpiWindow {
        KpiWindow {
            length,
            bit_area: std::f64::consts::PI * bit_radius * bit_radius,
            samples: VecDeque::new(),
        }
    }

    /// Adds a sample and drops those older than the window.
    pub fn push(&mut self, s: BitSample) {
        self.samples.push_back(s);
        while let Some(first) = self.samples.front() {
            if s.time - first.time > self.length {
                self.samples.pop_front();
            } else {
                break;
            }
        }
    }

    pub fn clear(&mut self) {
        self.samples.clear();
    }

    /// The KPIs of the samples in the window.
    pub fn kpis(&self) -> Kpis {
        let n = self.samples.len();
        let (Some(first), Some(last)) = (self.samples.front(), self.samples.back()) else {
            return Kpis::default();
        };
        let mean = |f: fn(&BitSample) -> f64| self.samples.iter().map(f).sum::<f64>() / n as f64;
        let omega_mean = mean(|s| s.omega);
        let omega_min = self
            .samples
            .iter()
            .map(|s| s.omega)
            .fold(f64::INFINITY, f64::min);
        let omega_max = self
            .samples
            .iter()
            .map(|s| s.omega)
            .fold(f64::NEG_INFINITY, f64::max);
        let stick_slip_index = if omega_mean > 0.0 {
            (omega_max - omega_min) / (2.0 * omega_mean)
        } else {
            0.0
        };
        let (wob, tob, rop) = (mean(|s| s.wob), mean(|s| s.tob), mean(|s| s.rop));
        let revs_per_s = omega_mean / (2.0 * std::f64::consts::PI);
        let mse = if rop > 0.0 {
            wob / self.bit_area
                + 2.0 * std::f64::consts::PI * revs_per_s * tob / (self.bit_area * rop)
        } else {
            0.0
        };
        // The orbit: polar-angle steps between samples, each taken the
        // short way round (samples much faster than the orbit).
        let mut swept = 0.0;
        for (a, b) in self.samples.iter().zip(self.samples.iter().skip(1)) {
            if a.lateral_x.hypot(a.lateral_y) > 0.0 && b.lateral_x.hypot(b.lateral_y) > 0.0 {
                let d = b.lateral_y.atan2(b.lateral_x) - a.lateral_y.atan2(a.lateral_x);
                swept += (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                    - std::f64::consts::PI;
            }
        }
        let span = last.time - first.time;
        let whirl_ratio = if omega_mean > 0.0 && span > 0.0 {
            swept / span / omega_mean
        } else {
            0.0
        };
        let lateral_rms = mean(|s| s.lateral_x * s.lateral_x + s.lateral_y * s.lateral_y).sqrt();
        let bit_bounces = self
            .samples
            .iter()
            .zip(self.samples.iter().skip(1))
            .filter(|(a, b)| a.on_bottom && !b.on_bottom)
            .count() as u32;
        Kpis {
            window: last.time - first.time,
            stick_slip_index,
            omega_mean,
            omega_min,
            omega_max,
            mse,
            bit_bounces,
            whirl_ratio,
            lateral_rms,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(time: f64, omega: f64, on_bottom: bool) -> BitSample {
        BitSample {
            time,
            omega,
            wob: 1.0e5,
            tob: 5.0e3,
            rop: 0.01,
            on_bottom,
            lateral_x: 0.0,
            lateral_y: 0.0,
        }
    }

    #[test]
    fn the_whirl_ratio_is_the_orbit_over_the_spin_with_its_direction() {
        // Spin 10 rad/s; the centre orbits 2 mm off the axis at +10 rad/s
        // (forward synchronous) or -30 rad/s (backward), sampled at 1 kHz.
        for orbit in [10.0, -30.0] {
            let mut w = KpiWindow::new(2.0, 0.1);
            for k in 0..=2000 {
                let t = k as f64 * 1e-3;
                let mut s = sample(t, 10.0, true);
                s.lateral_x = 0.002 * (orbit * t).cos();
                s.lateral_y = 0.002 * (orbit * t).sin();
                w.push(s);
            }
            let k = w.kpis();
            assert!(
                (k.whirl_ratio - orbit / 10.0).abs() < 1e-9,
                "{}",
                k.whirl_ratio
            );
            assert!((k.lateral_rms - 0.002).abs() < 1e-12);
        }
    }

    #[test]
    fn the_index_is_half_the_spread_over_the_mean_and_old_samples_leave() {
        let mut w = KpiWindow::new(1.0, 0.1);
        // A bit speed 10 +- 4 rad/s: index 8 / 20 = 0.4.
        for k in 0..=1000 {
            let t = k as f64 * 1e-3;
            w.push(sample(
                t,
                10.0 + 4.0 * (2.0 * std::f64::consts::PI * 5.0 * t).sin(),
                true,
            ));
        }
        let k = w.kpis();
        assert!(
            (k.stick_slip_index - 0.4).abs() < 1e-6,
            "{}",
            k.stick_slip_index
        );
        assert!((k.window - 1.0).abs() < 1e-12);
        // Full stick-slip: the bit stops, then spins to twice the mean.
        for k in 1001..=3000 {
            let t = k as f64 * 1e-3;
            let phase = (t * 2.0).fract();
            w.push(sample(t, if phase < 0.5 { 0.0 } else { 20.0 }, true));
        }
        let k = w.kpis();
        assert!(
            (k.stick_slip_index - 1.0).abs() < 1e-2,
            "{}",
            k.stick_slip_index
        );
        assert!(k.omega_min == 0.0 && k.omega_max == 20.0);
    }

    #[test]
    fn mse_is_teales_and_bounces_count_each_lift_off() {
        let mut w = KpiWindow::new(10.0, 0.1);
        for k in 0..10 {
            w.push(sample(k as f64 * 0.1, 10.0, k % 4 != 3));
        }
        let k = w.kpis();
        let a = std::f64::consts::PI * 0.01;
        let teale = 1.0e5 / a + 10.0 * 5.0e3 / (a * 0.01);
        assert!((k.mse / teale - 1.0).abs() < 1e-12);
        // On bottom at 0, 1, 2, off at 3, on 4-6, off at 7, on 8, 9.
        assert_eq!(k.bit_bounces, 2);
    }
}
