//! Campbell diagram: lateral natural frequencies against rotary speed (the
//! gyroscopic terms split each lateral pair into forward and backward whirl)
//! and the critical speeds where a whirl branch crosses an excitation line
//! k x rotation frequency (1x unbalance, 3x tri-cone bit).

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use super::linear::{Group, OperatingPoint};
use super::modes::{state_matrix, ModalError};
use crate::params::Params;

/// Whirl direction of a lateral mode relative to the rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Whirl {
    Forward,
    Backward,
}

/// Lateral modes at one rotary speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampbellPoint {
    pub rpm: f64,
    /// Damped frequencies (Hz), ascending, per whirl direction.
    pub forward_hz: Vec<f64>,
    pub backward_hz: Vec<f64>,
    /// Largest real part of any lateral eigenvalue (1/s): positive means the
    /// string whirls unstably at this speed.
    pub max_growth_rate: f64,
}

/// A critical speed: a whirl branch crossing an excitation line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriticalSpeed {
    pub rpm: f64,
    /// Order of the excitation line (1 = 1x rotation).
    pub order: u32,
    pub whirl: Whirl,
    /// Index of the branch (0 = lowest) within its whirl direction.
    pub branch: usize,
    pub frequency_hz: f64,
}

/// Lateral eigen-analysis at each speed of `rpms`, keeping `count` branches.
pub fn campbell(
    params: &Params,
    rpms: &[f64],
    count: usize,
) -> Result<Vec<CampbellPoint>, ModalError> {
    let mut out = Vec::with_capacity(rpms.len());
    for &rpm in rpms {
        let spin = rpm * 2.0 * std::f64::consts::PI / 60.0;
        let op = OperatingPoint::new(params, spin)?;
        let model = op.linearize(Group::Lateral);
        // Buckling is a property of the stiffness, independent of speed.
        let k_sym = (&model.stiffness + model.stiffness.transpose()) * 0.5;
        let lowest = k_sym
            .symmetric_eigenvalues()
            .iter()
            .fold(f64::INFINITY, |m, v| m.min(*v));
        let scale = k_sym.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if lowest < -1e-9 * scale {
            return Err(ModalError::Buckled {
                eigenvalue: lowest / model.mass[(0, 0)],
            });
        }
        let a = state_matrix(&model);
        let eigs = a.clone().complex_eigenvalues();
        let growth = eigs.iter().fold(f64::NEG_INFINITY, |m, l| m.max(l.re));
        // Oscillatory (under-damped) modes, lowest first; each lateral mode
        // appears once per whirl direction, so 2 count + 2 of them (and their
        // eigenvectors, by inverse iteration) cover `count` per direction.
        let mut osc: Vec<Complex<f64>> = eigs
            .iter()
            .copied()
            .filter(|l| l.im > 1e-6 * l.norm() && l.im > 0.0)
            .collect();
        osc.sort_by(|a, b| a.im.total_cmp(&b.im));
        osc.truncate(2 * count + 2);
        let mut forward = Vec::new();
        let mut backward = Vec::new();
        for l in &osc {
            let v = eigenvector(&a, *l);
            // Lateral unknowns per body: x, y, th_x, th_y; the orbit of the
            // displacements turns with the rotation (forward) if
            // sum Im(conj(x) y) < 0 for the e^{i w t} convention.
            let turn: f64 = (0..model.bodies)
                .map(|b| (v[4 * b].conj() * v[4 * b + 1]).im)
                .sum();
            let f = l.im / (2.0 * std::f64::consts::PI);
            let forward_whirl = if spin >= 0.0 { turn < 0.0 } else { turn > 0.0 };
            if forward_whirl {
                forward.push(f);
            } else {
                backward.push(f);
            }
        }
        if spin == 0.0 {
            // Without rotation the two whirl directions coincide: each
            // lateral pair (x and y planes) is one forward and one backward.
            let mut all: Vec<f64> = forward.drain(..).chain(backward.drain(..)).collect();
            all.sort_by(f64::total_cmp);
            all.dedup_by(|a, b| (*a - *b).abs() <= 1e-6 * b.abs());
            forward = all.clone();
            backward = all;
        }
        forward.sort_by(f64::total_cmp);
        backward.sort_by(f64::total_cmp);
        forward.truncate(count);
        backward.truncate(count);
        out.push(CampbellPoint {
            rpm,
            forward_hz: forward,
            backward_hz: backward,
            max_growth_rate: growth,
        });
    }
    Ok(out)
}

/// Largest real part (1/s) of the lateral eigenvalues at `rpm`: the whirl
/// growth rate (negative: every lateral mode decays).
pub fn lateral_growth_rate(params: &Params, rpm: f64) -> Result<f64, ModalError> {
    let spin = rpm * 2.0 * std::f64::consts::PI / 60.0;
    let op = OperatingPoint::new(params, spin)?;
    let model = op.linearize(Group::Lateral);
    let eigs = state_matrix(&model).complex_eigenvalues();
    Ok(eigs.iter().fold(f64::NEG_INFINITY, |m, l| m.max(l.re)))
}

/// Eigenvector of `a` for eigenvalue `l` by inverse iteration.
fn eigenvector(a: &DMatrix<f64>, l: Complex<f64>) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let shift = l + Complex::new(1e-9 * l.norm().max(1.0), 0.0);
    let mut m: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    for k in 0..n {
        m[(k, k)] -= shift;
    }
    let lu = m.lu();
    let mut v = DVector::from_fn(n, |k, _| Complex::new(1.0 + 0.01 * k as f64, 0.3));
    for _ in 0..3 {
        match lu.solve(&v) {
            Some(w) => {
                let norm = w.norm();
                if norm == 0.0 || !norm.is_finite() {
                    break;
                }
                v = w / Complex::new(norm, 0.0);
            }
            None => break,
        }
    }
    v
}

/// Speeds (rpm) where a whirl branch crosses the line order x rpm / 60,
/// by linear interpolation between the sweep's points.
pub fn critical_speeds(points: &[CampbellPoint], orders: &[u32]) -> Vec<CriticalSpeed> {
    let mut out = Vec::new();
    for &order in orders {
        for whirl in [Whirl::Forward, Whirl::Backward] {
            let branches = points
                .iter()
                .map(|p| branch(p, whirl).len())
                .min()
                .unwrap_or(0);
            for b in 0..branches {
                for pair in points.windows(2) {
                    let (p0, p1) = (&pair[0], &pair[1]);
                    let g0 = branch(p0, whirl)[b] - order as f64 * p0.rpm / 60.0;
                    let g1 = branch(p1, whirl)[b] - order as f64 * p1.rpm / 60.0;
                    if g0.signum() != g1.signum() && g1 != 0.0 {
                        let t = if g0 == g1 { 0.0 } else { g0 / (g0 - g1) };
                        let rpm = p0.rpm + t * (p1.rpm - p0.rpm);
                        out.push(CriticalSpeed {
                            rpm,
                            order,
                            whirl,
                            branch: b,
                            frequency_hz: order as f64 * rpm / 60.0,
                        });
                    }
                }
            }
        }
    }
    out.sort_by(|a, b| a.rpm.total_cmp(&b.rpm));
    out
}

fn branch(p: &CampbellPoint, whirl: Whirl) -> &[f64] {
    match whirl {
        Whirl::Forward => &p.forward_hz,
        Whirl::Backward => &p.backward_hz,
    }
}
