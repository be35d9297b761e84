//! Dynamics: state, forces, the iteration matrix and its O(N) solvers, the
//! step solver (implicit midpoint rule), the simulator that ties model,
//! state and solver together, and the static equilibrium solver.

pub mod anderson;
pub mod banded;
pub mod configuration;
pub mod contact_slopes;
pub mod curved_matrix;
pub mod forces;
pub mod hinges;
pub mod iteration_matrix;
pub mod krylov;
pub mod lanes;
pub mod lu6;
pub mod predictor;
pub mod rotation;
pub mod simulator;
pub mod soa;
pub mod solver;
pub mod state;
pub mod statics;
pub mod step_matrix;
pub mod wall_lanes;

pub use simulator::Simulator;
pub use solver::{SolverSettings, SolverStats, StepError, StepSolver};
pub use state::{BodyState, State};
