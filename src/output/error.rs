//! Errors of the output layer.

use std::path::PathBuf;

/// What can go wrong writing an output file. Every message starts with the file's path.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file could not be created or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A chart could not be drawn or its image encoded.
    #[error("{}: cannot draw the plot: {message}", path.display())]
    Plot {
        /// The image file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The grid or the fields cannot be written as a VTK structured grid.
    #[error("{}: cannot write the VTK file: {message}", path.display())]
    Vtk {
        /// The VTK file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A field does not have one value per grid cell.
    #[error("{}: field `{field}` has {len} values, the grid has {expected} cells", path.display())]
    FieldLength {
        /// The file being written.
        path: PathBuf,
        /// The field's name.
        field: String,
        /// Number of values given.
        len: usize,
        /// Number of cells, `ni * nj`.
        expected: usize,
    },
}
