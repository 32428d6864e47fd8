//! Time integration: pseudo-time marching to a steady state (later: dual time stepping).

pub mod krylov;
pub mod steady;

pub use steady::{IterationReport, SolverError, SteadySettings, SteadySolver};
