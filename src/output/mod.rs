//! Outputs in the formats users already open: CSV, VTK (ParaView), PNG, JSON.

pub mod plots;
pub mod vtk;
