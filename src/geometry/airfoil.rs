//! The section a grid is generated around: a NACA section from its equations, or a section
//! through the points of a coordinate file.

use std::path::Path;

use super::GridError;
use super::naca::{CamberedNaca, NacaDesignation, NacaSection, TrailingEdge};
use super::section::CoordinateSection;
use super::surface::ClosedSurface;

/// Any section the generators take, as one [`ClosedSurface`].
#[derive(Debug, Clone, PartialEq)]
pub enum Airfoil {
    /// A symmetric NACA four-digit section.
    Symmetric(NacaSection),
    /// A cambered NACA four- or five-digit section.
    Cambered(CamberedNaca),
    /// A section through the points of a coordinate file.
    Coordinates(CoordinateSection),
}

impl Airfoil {
    /// The NACA section of `designation` with the trailing edge `trailing_edge`.
    pub fn naca(
        designation: NacaDesignation,
        trailing_edge: TrailingEdge,
    ) -> Result<Self, GridError> {
        let thickness = NacaSection::new(designation.thickness_ratio(), trailing_edge)?;
        Ok(match designation.mean_line() {
            None => Self::Symmetric(thickness),
            Some(line) => Self::Cambered(CamberedNaca::new(line, thickness)),
        })
    }

    /// The section through the coordinate file at `path` (Selig or Lednicer).
    pub fn read(path: &Path) -> Result<Self, GridError> {
        CoordinateSection::read(path).map(Self::Coordinates)
    }
}

impl ClosedSurface for Airfoil {
    fn surface_point(&self, u: f64) -> [f64; 2] {
        match self {
            Self::Symmetric(s) => ClosedSurface::surface_point(s, u),
            Self::Cambered(s) => s.surface_point(u),
            Self::Coordinates(s) => s.surface_point(u),
        }
    }

    fn surface_derivative(&self, u: f64) -> [f64; 2] {
        match self {
            Self::Symmetric(s) => ClosedSurface::surface_derivative(s, u),
            Self::Cambered(s) => s.surface_derivative(u),
            Self::Coordinates(s) => s.surface_derivative(u),
        }
    }

    fn is_symmetric(&self) -> bool {
        matches!(self, Self::Symmetric(_))
    }
}
