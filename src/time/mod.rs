//! Time integration: pseudo-time marching to a steady state, implicit dual time stepping
//! (BDF2) and the explicit SSP-RK3 reference.

pub mod dual_time;
pub mod ssprk3;
pub mod steady;

pub use dual_time::{Bdf2, DualTimeSettings, Sensitivities, StepReport};
pub use ssprk3::SspRk3;
pub use steady::{
    ConvergeError, Convergence, IterationReport, PhysicalTime, Preconditioner, SolverError,
    StallWatch, SteadySettings, SteadySolver, Stop,
};
