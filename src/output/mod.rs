//! Outputs in the formats users already open: CSV, VTK (ParaView), PNG, JSON, XML text; and the
//! per-cycle analysis of periodic histories ([`cycles`]) for the JSON summary.

pub mod cycles;
pub mod error;
pub mod plots;
pub mod vtk;
pub mod xml;

pub use error::OutputError;
