//! The iteration matrix a step or a static solve uses: the straight
//! string's decoupled one in the vertical hole (`iteration_matrix`), the
//! coupled block one in a curved hole (`curved_matrix`), behind one
//! interface.

use nalgebra::{Matrix3, Vector3};

use super::curved_matrix::CurvedMatrix;
use super::iteration_matrix::{BitState, IterationMatrix, Preload, Scales, Singular};
use crate::model::Chain;

// A solver holds one per sub-step depth (a handful): their size is no
// matter, and a box would only add an indirection to every solve.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum StepMatrix {
    Straight(IterationMatrix),
    Curved(CurvedMatrix),
}

impl StepMatrix {
    /// S for the chain's hole with scales `scales` (and, for a static
    /// solve, the geometric stiffness of `preload`), built for the chain's
    /// reference configuration.
    pub fn new(
        chain: &Chain,
        scales: Scales,
        preload: Option<&Preload>,
    ) -> Result<StepMatrix, Singular> {
        Ok(match chain.hole {
            None => StepMatrix::Straight(IterationMatrix::with_preload(chain, scales, preload)?),
            Some(_) => StepMatrix::Curved(CurvedMatrix::new(chain, scales)),
        })
    }

    /// Brings S up to the configuration's rotations, contact states and
    /// bit terms (refactorizing only what changed enough to matter).
    pub fn update(
        &mut self,
        chain: &Chain,
        rotation: &[Matrix3<f64>],
        contacts: impl Iterator<Item = bool>,
        bit: BitState,
        preload: Option<&Preload>,
    ) -> Result<(), Singular> {
        match self {
            StepMatrix::Straight(m) => {
                m.set_stabilizer_contacts(contacts)?;
                m.set_bit_state(bit)
            }
            StepMatrix::Curved(m) => m.update(chain, rotation, contacts, bit, preload),
        }
    }

    /// Solves S [dv; dw] = -[rv; rw] in place (inertial components).
    pub fn solve(&mut self, rv: &mut [Vector3<f64>], rw: &mut [Vector3<f64>]) {
        match self {
            StepMatrix::Straight(m) => m.solve(rv, rw),
            StepMatrix::Curved(m) => m.solve(rv, rw),
        }
    }
}
