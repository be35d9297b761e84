//! Dynamics: state, forces, the iteration matrix and its O(N) solvers, the
//! implicit integrator and the static equilibrium solver.

pub mod anderson;
pub mod banded;
pub mod forces;
pub mod iteration_matrix;
pub mod predictor;
pub mod simulator;
pub mod state;
pub mod statics;

pub use simulator::{Simulator, SolverStats, StepError};
pub use state::{BodyState, State};
