//! VTK structured-grid files of the flow field, for ParaView.
//!
//! The format is VTK's XML structured grid (`.vts`), written by `vtkio` with base64-encoded
//! little-endian binary arrays, uncompressed. (`vtkio`'s legacy binary `.vtk` output reads back
//! as garbage unless written big-endian, so it is not used.)

use std::collections::HashSet;
use std::path::Path;

use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, Extent, StructuredGridPiece, Version, Vtk,
};

use super::OutputError;
use crate::geometry::Grid;

/// Writes `grid` and cell-centred fields to the XML structured-grid file `path` (`.vts`).
///
/// Points are the grid nodes at `z = 0`, `(ni + 1) x (nj + 1) x 1` of them, `i` fastest: the
/// periodic closing line `i = ni` repeats `i = 0`, so the O-grid closes in ParaView. Each field
/// holds one value per cell in the solver's layout, cell `(i, j)` at `j * ni + i`, which is
/// also VTK's cell order. Vectors get a zero z component.
///
/// # Errors
/// [`OutputError::FieldLength`] when a field does not have `ni * nj` values;
/// [`OutputError::Vtk`] when the name does not end in `.vts`, the grid has no cells or its
/// coordinate arrays do not hold `ni * (nj + 1)` nodes, two fields share a name, or `vtkio`
/// fails; [`OutputError::Io`] when the file cannot be written.
pub fn write_structured_grid(
    path: &Path,
    grid: &Grid,
    cell_scalars: &[(&str, &[f64])],
    cell_vectors: &[(&str, &[[f64; 2]])],
) -> Result<(), OutputError> {
    let vtk_error = |message: String| OutputError::Vtk {
        path: path.to_path_buf(),
        message,
    };
    let is_vts = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("vts"));
    if !is_vts {
        return Err(vtk_error("the file name must end in .vts".into()));
    }
    let (ni, nj) = (grid.ni, grid.nj);
    let extent = match (i32::try_from(ni), i32::try_from(nj)) {
        (Ok(ni), Ok(nj)) if ni > 0 && nj > 0 => Extent::Ranges([0..=ni, 0..=nj, 0..=0]),
        _ => {
            return Err(vtk_error(format!(
                "the grid has no cells or too many (ni = {ni}, nj = {nj})"
            )));
        }
    };
    let nodes = ni * (nj + 1);
    if grid.x.len() != nodes || grid.y.len() != nodes {
        return Err(vtk_error(format!(
            "the grid has {} x and {} y coordinates, expected ni * (nj + 1) = {nodes}",
            grid.x.len(),
            grid.y.len()
        )));
    }

    let cells = grid.cell_count();
    let mut names = HashSet::new();
    let lengths = cell_scalars
        .iter()
        .map(|&(name, values)| (name, values.len()))
        .chain(
            cell_vectors
                .iter()
                .map(|&(name, values)| (name, values.len())),
        );
    for (name, len) in lengths {
        if len != cells {
            return Err(OutputError::FieldLength {
                path: path.to_path_buf(),
                field: name.to_string(),
                len,
                expected: cells,
            });
        }
        if !names.insert(name) {
            return Err(vtk_error(format!("two fields are named `{name}`")));
        }
    }

    let mut points = Vec::with_capacity(3 * (ni + 1) * (nj + 1));
    for j in 0..=nj {
        for i in 0..=ni {
            let [x, y] = grid.node(i, j);
            points.extend([x, y, 0.0]);
        }
    }
    let scalars = cell_scalars
        .iter()
        .map(|&(name, values)| Attribute::scalars(name, 1).with_data(values.to_vec()));
    let vectors = cell_vectors.iter().map(|&(name, values)| {
        let data: Vec<f64> = values.iter().flat_map(|&[u, v]| [u, v, 0.0]).collect();
        Attribute::vectors(name).with_data(data)
    });
    let piece = StructuredGridPiece {
        extent,
        points: points.into(),
        data: Attributes {
            point: Vec::new(),
            cell: scalars.chain(vectors).collect(),
        },
    };
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(piece),
    };
    vtk.export(path).map_err(|e| match e {
        vtkio::Error::IO(source) | vtkio::Error::XML(vtkio::xml::Error::IO(source)) => {
            OutputError::Io {
                path: path.to_path_buf(),
                source,
            }
        }
        other => vtk_error(other.to_string()),
    })
}
