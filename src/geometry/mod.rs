//! Geometry: airfoil sections (NACA four- and five-digit from their equations, or read from
//! coordinate files), the O-grid generators
//! (hyperbolic marching, and the conformal square grids of a grid-convergence family), grid file
//! I/O, grid quality and the finite-volume metrics the solver reads.

pub mod airfoil;
pub mod conformal;
pub mod coordinates;
pub mod error;
pub mod grid;
pub mod metrics;
pub mod naca;
pub mod ogrid;
pub mod plot3d;
pub mod quality;
pub mod section;
pub mod surface;

pub use airfoil::Airfoil;
pub use conformal::SquareGridParams;
pub use coordinates::{CoordinateFormat, SectionCoordinates};
pub use error::GridError;
pub use grid::Grid;
pub use metrics::Metrics;
pub use naca::{CamberedNaca, MeanLine, NacaDesignation, NacaSection, TrailingEdge};
pub use ogrid::{OGridParams, generate};
pub use plot3d::{read_plot3d, write_plot3d};
pub use quality::{GridQuality, check_cells};
pub use section::CoordinateSection;
pub use surface::{ClosedSurface, leading_edge_radius};
