//! The spatial discretisation of the Euler equations: numerical fluxes, reconstruction,
//! boundary states and the one generic residual built from them.

pub mod boundary;
pub mod flux;
pub mod forces;
pub mod jacobian;
pub mod reconstruction;
pub mod residual;

pub use flux::FluxScheme;
pub use reconstruction::Reconstruction;
pub use residual::{Discretisation, InnerBoundary, WallGhost, Workspace};
