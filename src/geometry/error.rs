//! Errors of the geometry layer.

use std::path::PathBuf;

/// What can go wrong building or reading a grid.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    /// A generator parameter is outside its allowed range.
    #[error("grid parameter `{field}` = {value}: {allowed}")]
    InvalidParameter {
        /// Parameter name as in the scenario's `[grid]` table.
        field: &'static str,
        /// The offending value, formatted.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// An airfoil designation that is malformed or not a supported (symmetric four-digit) section.
    #[error("NACA designation `{designation}`: {message}")]
    InvalidDesignation {
        /// The designation as given.
        designation: String,
        /// What is wrong with it.
        message: String,
    },
    /// A grid file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A grid file is not a valid 2-D single-block Plot3D O-grid.
    #[error("{path}: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line or the index where it shows.
        message: String,
    },
    /// An airfoil coordinate file (Selig or Lednicer format) that cannot be read as a section.
    #[error("{path}, line {line}: {message}")]
    SectionFile {
        /// The file.
        path: PathBuf,
        /// The 1-based line where the problem shows.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A cell has zero or negative area.
    #[error("cell ({i}, {j}) has non-positive area {area:e}")]
    InvertedCell {
        /// Index around the body.
        i: usize,
        /// Index outward.
        j: usize,
        /// The signed area.
        area: f64,
    },
}
