//! One-sided amplitude spectra of uniformly sampled signals (rustfft), with
//! a Hann window and interpolated peak frequencies.

use rustfft::{num_complex::Complex, FftPlanner};

/// Amplitude spectrum: `freq[k]` (Hz) and `amplitude[k]` (signal units; a
/// sinusoid of amplitude A reads about A at its bin).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    pub freq: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// Bin spacing (Hz).
    pub resolution: f64,
}

/// Computes the spectrum of `x` sampled every `dt` seconds, after removing
/// the mean and applying a Hann window (amplitude-corrected).
pub fn amplitude_spectrum(x: &[f64], dt: f64) -> Spectrum {
    let n = x.len();
    if n < 2 {
        return Spectrum {
            freq: vec![0.0],
            amplitude: vec![0.0],
            resolution: 0.0,
        };
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
            Complex::new((v - mean) * w, 0.0)
        })
        .collect();
    let fft = FftPlanner::new().plan_fft_forward(n);
    fft.process(&mut buf);
    let bins = n / 2 + 1;
    // Hann window coherent gain is 1/2; one-sided doubles.
    let scale = 4.0 / n as f64;
    let resolution = 1.0 / (n as f64 * dt);
    Spectrum {
        freq: (0..bins).map(|k| k as f64 * resolution).collect(),
        amplitude: buf[..bins].iter().map(|c| c.norm() * scale).collect(),
        resolution,
    }
}

impl Spectrum {
    /// Index of the largest amplitude at or above `f_min` Hz.
    pub fn peak_index(&self, f_min: f64) -> usize {
        let mut best = 0;
        let mut best_a = f64::NEG_INFINITY;
        for (k, (&f, &a)) in self.freq.iter().zip(&self.amplitude).enumerate() {
            if f >= f_min && a > best_a {
                best = k;
                best_a = a;
            }
        }
        best
    }

    /// Frequency of the largest peak at or above `f_min`, refined by a
    /// parabola through the log amplitudes of the three bins around it.
    pub fn peak_frequency(&self, f_min: f64) -> f64 {
        let k = self.peak_index(f_min);
        self.refine(k)
    }

    /// Interpolated frequency of the local peak at bin `k`.
    pub fn refine(&self, k: usize) -> f64 {
        if k == 0 || k + 1 >= self.amplitude.len() {
            return self.freq[k];
        }
        let (a, b, c) = (
            self.amplitude[k - 1].max(1e-300).ln(),
            self.amplitude[k].max(1e-300).ln(),
            self.amplitude[k + 1].max(1e-300).ln(),
        );
        let den = a - 2.0 * b + c;
        let delta = if den.abs() > 0.0 {
            0.5 * (a - c) / den
        } else {
            0.0
        };
        self.freq[k] + delta.clamp(-0.5, 0.5) * self.resolution
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectrum_finds_a_sinusoid_frequency_and_amplitude() {
        let dt = 1e-3;
        let x: Vec<f64> = (0..4000)
            .map(|i| 3.0 * (2.0 * std::f64::consts::PI * 37.3 * i as f64 * dt).sin() + 0.5)
            .collect();
        let s = amplitude_spectrum(&x, dt);
        // Hann-windowed parabolic interpolation on log amplitudes is exact to
        // a few percent of a bin (0.25 Hz here).
        assert!((s.peak_frequency(1.0) - 37.3).abs() < 0.02 * s.resolution + 1e-3);
        // Scalloping loss of a Hann window is at most 15 %.
        let a = s.amplitude[s.peak_index(1.0)];
        assert!(a > 3.0 * 0.84 && a < 3.0 * 1.01, "{a}");
    }
}
