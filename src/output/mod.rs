//! Outputs in the formats users already open: CSV, VTK (ParaView), PNG, JSON.

pub mod error;
pub mod plots;
pub mod vtk;

pub use error::OutputError;
