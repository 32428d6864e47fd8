//! Geometry: airfoil sections, the O-grid generator, grid file I/O, grid quality and the
//! finite-volume metrics the solver reads.

pub mod error;
pub mod grid;
pub mod metrics;
pub mod naca;
pub mod ogrid;
pub mod plot3d;
pub mod quality;

pub use error::GridError;
pub use grid::Grid;
pub use metrics::Metrics;
