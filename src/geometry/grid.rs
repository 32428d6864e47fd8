//! The structured O-grid: node coordinates only, no solver data.

/// A structured O-grid of `ni x nj` quadrilateral cells around a closed body.
///
/// Nodes are `(i, j)` with `i = 0..ni` around the body and `j = 0..=nj` outward. The grid is
/// periodic in `i`: node `ni` is node `0`, so only `ni` distinct nodes are stored per ring.
/// `j = 0` is the body surface, `j = nj` the far-field boundary.
///
/// Orientation: `i` starts at the trailing edge and runs along the lower surface to the leading
/// edge, then back along the upper surface. With `j` pointing outward this makes the node loop
/// `(i,j) -> (i+1,j) -> (i+1,j+1) -> (i,j+1)` counter-clockwise, so every cell area is positive.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Cells around the body (also the number of distinct nodes per ring).
    pub ni: usize,
    /// Cells from the body to the far field.
    pub nj: usize,
    /// Node x coordinates, index `j * ni + i`.
    pub x: Vec<f64>,
    /// Node y coordinates, index `j * ni + i`.
    pub y: Vec<f64>,
}

impl Grid {
    /// Node coordinates; `i` is taken modulo `ni`.
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> [f64; 2] {
        let k = j * self.ni + i % self.ni;
        [self.x[k], self.y[k]]
    }

    /// Number of cells, `ni * nj`.
    pub fn cell_count(&self) -> usize {
        self.ni * self.nj
    }
}
