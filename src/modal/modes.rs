//! Natural frequencies, damping ratios and mode shapes of the linearised
//! string: the undamped generalised eigenproblem K phi = w^2 M phi for
//! frequencies and shapes, the state-space eigenvalues of M q'' + C q' + K q
//! for damping ratios, and the buckling check (a negative K eigenvalue).

use nalgebra::{Complex, DMatrix, SymmetricEigen};
use serde::Serialize;
use thiserror::Error;

use super::linear::{Group, LinearModel, OperatingPoint};
use crate::dynamics::StepError;
use crate::params::Params;

/// One natural mode.
/// Which way a mode moves the string.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Axial,
    Torsional,
    Lateral,
}

impl From<Group> for Direction {
    fn from(g: Group) -> Direction {
        match g {
            Group::Axial => Direction::Axial,
            Group::Torsional => Direction::Torsional,
            Group::Lateral | Group::LateralPlane => Direction::Lateral,
        }
    }
}

impl std::fmt::Display for Direction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            Direction::Axial => "axial",
            Direction::Torsional => "torsional",
            Direction::Lateral => "lateral",
        })
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Undamped natural frequency (Hz) and angular frequency (rad/s).
    pub frequency_hz: f64,
    pub omega: f64,
    /// Damping ratio of the matching damped mode, when damping is present.
    pub damping_ratio: Option<f64>,
    /// Damped frequency (Hz), when damping is present and under-critical.
    pub damped_frequency_hz: Option<f64>,
    pub direction: Direction,
    /// A zero-frequency mode: rigid-body motion (or neutral stability,
    /// exactly at a buckling load).
    pub rigid: bool,
    /// Per body: displacement (x, y, z) and rotation (x, y, z), scaled so
    /// the largest translation (or rotation, for torsion) is 1.
    pub shape: Vec<[f64; 6]>,
}

/// Why modal analysis gave no modes.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModalError {
    /// (Not a `#[source]`: the message carries it, and a chain printed
    /// by the binaries would say it twice.)
    #[error("no operating point: {0}")]
    Equilibrium(StepError),
    #[error(
        "the string is buckled: the lateral stiffness at the operating point has a negative \
         eigenvalue ({eigenvalue:.3e} s^-2), so the straight equilibrium is unstable \
         (compression beyond the critical load) and lateral natural frequencies do not exist"
    )]
    Buckled { eigenvalue: f64 },
}

impl From<StepError> for ModalError {
    fn from(e: StepError) -> ModalError {
        ModalError::Equilibrium(e)
    }
}

/// All modes of the non-spinning string (one lateral plane: each lateral
/// mode is a pair, x and y), sorted by frequency, zero-frequency modes first.
pub fn natural_modes(params: &Params) -> Result<Vec<Mode>, ModalError> {
    let op = OperatingPoint::new(params, 0.0)?;
    let mut modes = Vec::new();
    for group in [Group::Axial, Group::Torsional, Group::LateralPlane] {
        let model = op.linearize(group);
        modes.extend(group_modes(&model)?);
    }
    modes.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    Ok(modes)
}

/// Modes of one linear group.
pub fn group_modes(model: &LinearModel) -> Result<Vec<Mode>, ModalError> {
    let dim = model.mass.nrows();
    let minv_sqrt: Vec<f64> = (0..dim).map(|k| 1.0 / model.mass[(k, k)].sqrt()).collect();
    let k_sym = (&model.stiffness + model.stiffness.transpose()) * 0.5;
    let mut a = k_sym.clone();
    for r in 0..dim {
        for c in 0..dim {
            a[(r, c)] *= minv_sqrt[r] * minv_sqrt[c];
        }
    }
    let eig = SymmetricEigen::new(a);
    let scale = eig.eigenvalues.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    // Rigid-body modes have eigenvalues at the round-off of the largest:
    // central differences with 1e-7 steps on forces of at most ~1e6 N give
    // stiffness errors ~1e-16 * 1e6 / 1e-7 = 1e-3 N/m against entries of
    // ~1e9 N/m, i.e. ~1e-12 relative; 1e-11 leaves a margin.
    let rigid = 1e-11 * scale;
    if model.group != Group::Axial && model.group != Group::Torsional {
        let lowest = eig.eigenvalues.iter().fold(f64::INFINITY, |m, v| m.min(*v));
        if lowest < -rigid {
            return Err(ModalError::Buckled { eigenvalue: lowest });
        }
    }
    let damped = damped_eigenvalues(model);
    let comps = model.group.components();
    let mut modes = Vec::new();
    for (k, &lambda) in eig.eigenvalues.iter().enumerate() {
        let is_rigid = lambda <= rigid;
        let omega = if is_rigid { 0.0 } else { lambda.sqrt() };
        let mut shape = vec![[0.0; 6]; model.bodies];
        for r in 0..dim {
            shape[r / comps.len()][comps[r % comps.len()]] =
                eig.eigenvectors[(r, k)] * minv_sqrt[r];
        }
        normalize_shape(&mut shape, model.group);
        let (damping_ratio, damped_frequency_hz) = match &damped {
            Some(ev) if !is_rigid => match_damped(ev, omega),
            _ => (None, None),
        };
        modes.push(Mode {
            frequency_hz: omega / (2.0 * std::f64::consts::PI),
            omega,
            damping_ratio,
            damped_frequency_hz,
            direction: model.group.into(),
            rigid: is_rigid,
            shape,
        });
    }
    Ok(modes)
}

fn normalize_shape(shape: &mut [[f64; 6]], group: Group) {
    let range = if group == Group::Torsional {
        3..6
    } else {
        0..3
    };
    let mut big = 0.0_f64;
    let mut sign = 1.0;
    for s in shape.iter() {
        for c in range.clone() {
            if s[c].abs() > big {
                big = s[c].abs();
                sign = s[c].signum();
            }
        }
    }
    if big > 0.0 {
        for s in shape.iter_mut() {
            for v in s.iter_mut() {
                *v *= sign / big;
            }
        }
    }
}

/// Eigenvalues of the state-space matrix [0 I; -M^-1 K, -M^-1 C], or
/// `None` if the model has no damping at all.
pub fn damped_eigenvalues(model: &LinearModel) -> Option<Vec<Complex<f64>>> {
    if model.damping.iter().all(|c| *c == 0.0) {
        return None;
    }
    Some(
        state_matrix(model)
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect(),
    )
}

/// The first-order system matrix of a linear model.
pub fn state_matrix(model: &LinearModel) -> DMatrix<f64> {
    let dim = model.mass.nrows();
    let mut a = DMatrix::zeros(2 * dim, 2 * dim);
    for k in 0..dim {
        a[(k, dim + k)] = 1.0;
    }
    for r in 0..dim {
        let minv = 1.0 / model.mass[(r, r)];
        for c in 0..dim {
            a[(dim + r, c)] = -model.stiffness[(r, c)] * minv;
            a[(dim + r, dim + c)] = -model.damping[(r, c)] * minv;
        }
    }
    a
}

/// Damping ratio and damped frequency of the damped eigenvalue closest in
/// modulus to `omega`.
fn match_damped(eigs: &[Complex<f64>], omega: f64) -> (Option<f64>, Option<f64>) {
    let best = eigs.iter().filter(|l| l.im >= 0.0).min_by(|a, b| {
        (a.norm() - omega)
            .abs()
            .total_cmp(&(b.norm() - omega).abs())
    });
    match best {
        Some(l) if l.norm() > 0.0 => {
            let zeta = -l.re / l.norm();
            let fd = (l.im > 0.0).then(|| l.im / (2.0 * std::f64::consts::PI));
            (Some(zeta), fd)
        }
        _ => (None, None),
    }
}

/// Writes mode shapes: `.json` (the modes with their shapes) or `.csv`
/// (one row per mode and body: mode, frequency_hz, direction, body, depth,
/// dx, dy, dz, rx, ry, rz).
pub fn write_shapes(path: &str, modes: &[Mode], body_depths: &[f64]) -> std::io::Result<()> {
    use std::io::Write;
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    if path.ends_with(".json") {
        serde_json::to_writer_pretty(&mut out, modes)?;
        writeln!(out)?;
    } else {
        writeln!(
            out,
            "mode,frequency_hz,direction,body,depth,dx,dy,dz,rx,ry,rz"
        )?;
        for (k, m) in modes.iter().enumerate() {
            for (i, s) in m.shape.iter().enumerate() {
                writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},{},{},{}",
                    k + 1,
                    m.frequency_hz,
                    m.direction,
                    i,
                    body_depths[i],
                    s[0],
                    s[1],
                    s[2],
                    s[3],
                    s[4],
                    s[5]
                )?;
            }
        }
    }
    out.flush()
}
