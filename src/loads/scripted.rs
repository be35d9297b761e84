//! Scripted experiment loads (a point force or torque at a body, as an
//! impulse, a step or a harmonic) and the VARD tool's harmonic force.

use crate::params::{LoadKind, LoadProfile, ScriptedLoad};

/// A scripted load resolved to the body it acts on.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedLoad {
    pub load: ScriptedLoad,
    pub body: usize,
    /// Offset of the loaded point from the body's geometric centre along its
    /// axis (m): a force acts at the material point at the load's depth.
    pub axial_offset: f64,
}

impl AppliedLoad {
    pub fn is_torque(&self) -> bool {
        self.load.kind == LoadKind::Torque
    }

    /// The value to apply over the step [t0, t0 + h].
    ///
    /// Impulses and steps are averaged over the step, so that the impulse
    /// delivered (force times time) is exact whatever the step size; a
    /// harmonic is sampled at the midpoint, as the midpoint rule does.
    pub fn value_over_step(&self, t0: f64, h: f64) -> f64 {
        let l = &self.load;
        match l.profile {
            LoadProfile::Impulse => {
                l.magnitude * overlap(t0, t0 + h, l.start_time, l.start_time + l.duration) / h
            }
            LoadProfile::Step => l.magnitude * overlap(t0, t0 + h, l.start_time, f64::INFINITY) / h,
            LoadProfile::Harmonic => {
                let tm = t0 + h / 2.0;
                if tm < l.start_time {
                    0.0
                } else {
                    l.magnitude
                        * (2.0 * std::f64::consts::PI * l.frequency * (tm - l.start_time)).sin()
                }
            }
        }
    }
}

fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// Advances the VARD phase by one step of frequency `f` (Hz) and returns
/// (phase at the step's midpoint, phase at its end), both in [0, 2 pi).
/// Integrating the phase keeps the force continuous when the commanded
/// frequency changes at run time.
pub fn vard_phase(phase: f64, f: f64, h: f64) -> (f64, f64) {
    let tau = 2.0 * std::f64::consts::PI;
    let half = std::f64::consts::PI * f * h;
    (
        (phase + half).rem_euclid(tau),
        (phase + 2.0 * half).rem_euclid(tau),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Axis;

    fn impulse(start: f64, duration: f64) -> AppliedLoad {
        AppliedLoad {
            load: ScriptedLoad {
                name: "k".into(),
                kind: LoadKind::Force,
                profile: LoadProfile::Impulse,
                depth: 0.0,
                axis: Axis::X,
                magnitude: 2000.0,
                start_time: start,
                duration,
                frequency: 0.0,
            },
            body: 0,
            axial_offset: 0.0,
        }
    }

    #[test]
    fn impulse_delivered_is_exact_for_any_step() {
        // 2000 N for 3.3 ms = 6.6 N s, with steps that do not divide it.
        let l = impulse(0.10123, 0.0033);
        for h in [1e-4, 3.7e-4, 1e-3, 7e-3] {
            let steps = (0.2 / h) as usize;
            let total: f64 = (0..steps)
                .map(|i| l.value_over_step(i as f64 * h, h) * h)
                .sum();
            assert!((total - 6.6).abs() < 1e-9, "h = {h}: {total}");
        }
    }
}
