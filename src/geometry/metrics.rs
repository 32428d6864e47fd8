//! Finite-volume metrics of a [`Grid`]: cell areas and centroids, face normals.
//!
//! Face normals are stored scaled by the face length, so a flux through a face is
//! `F(U) . n` with `n` taken as is.

use super::Grid;

/// Cell and face geometry of a grid, in the solver's index layout.
///
/// - cell `(i, j)`, `i < ni`, `j < nj`: index `j * ni + i`;
/// - i-face `(i, j)` between cells `(i-1, j)` and `(i, j)` (periodic), along the node segment
///   `(i, j) -> (i, j+1)`; normal toward `+i`; index `j * ni + i`;
/// - j-face `(i, j)`, `j = 0..=nj`, between cells `(i, j-1)` and `(i, j)`, along the node segment
///   `(i, j) -> (i+1, j)`; normal toward `+j` (so out of the body at `j = 0` and out of the
///   domain at `j = nj`); index `j * ni + i`.
#[derive(Debug, Clone)]
pub struct Metrics {
    /// Cells around the body.
    pub ni: usize,
    /// Cells outward.
    pub nj: usize,
    /// Cell areas.
    pub area: Vec<f64>,
    /// Cell centroids.
    pub centroid: Vec<[f64; 2]>,
    /// Scaled normals of the i-faces.
    pub i_normal: Vec<[f64; 2]>,
    /// Scaled normals of the j-faces (`ni * (nj + 1)` of them).
    pub j_normal: Vec<[f64; 2]>,
    /// Midpoints of the j-faces (the wall faces are the first `ni`).
    pub j_face_centre: Vec<[f64; 2]>,
}

impl Metrics {
    /// Computes the metrics of `grid`.
    pub fn new(grid: &Grid) -> Self {
        let (ni, nj) = (grid.ni, grid.nj);
        let mut area = Vec::with_capacity(ni * nj);
        let mut centroid = Vec::with_capacity(ni * nj);
        for j in 0..nj {
            for i in 0..ni {
                let p = [
                    grid.node(i, j),
                    grid.node(i + 1, j),
                    grid.node(i + 1, j + 1),
                    grid.node(i, j + 1),
                ];
                let (a, c) = quad_area_centroid(&p);
                area.push(a);
                centroid.push(c);
            }
        }
        let mut i_normal = Vec::with_capacity(ni * nj);
        for j in 0..nj {
            for i in 0..ni {
                let [x0, y0] = grid.node(i, j);
                let [x1, y1] = grid.node(i, j + 1);
                i_normal.push([y1 - y0, -(x1 - x0)]);
            }
        }
        let mut j_normal = Vec::with_capacity(ni * (nj + 1));
        let mut j_face_centre = Vec::with_capacity(ni * (nj + 1));
        for j in 0..=nj {
            for i in 0..ni {
                let [x0, y0] = grid.node(i, j);
                let [x1, y1] = grid.node(i + 1, j);
                j_normal.push([-(y1 - y0), x1 - x0]);
                j_face_centre.push([0.5 * (x0 + x1), 0.5 * (y0 + y1)]);
            }
        }
        Self {
            ni,
            nj,
            area,
            centroid,
            i_normal,
            j_normal,
            j_face_centre,
        }
    }

    /// Index of cell `(i, j)`.
    #[inline]
    pub fn cell(&self, i: usize, j: usize) -> usize {
        j * self.ni + i
    }
}

/// Area (shoelace formula) and centroid of a quadrilateral given counter-clockwise.
fn quad_area_centroid(p: &[[f64; 2]; 4]) -> (f64, [f64; 2]) {
    let mut a = 0.0;
    let mut cx = 0.0;
    let mut cy = 0.0;
    for k in 0..4 {
        let [x0, y0] = p[k];
        let [x1, y1] = p[(k + 1) % 4];
        let cross = x0 * y1 - x1 * y0;
        a += cross;
        cx += (x0 + x1) * cross;
        cy += (y0 + y1) * cross;
    }
    let a = 0.5 * a;
    (a, [cx / (6.0 * a), cy / (6.0 * a)])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An annulus grid: every cell's face normals must close (sum to zero).
    #[test]
    fn cell_faces_close() {
        let (ni, nj) = (16, 5);
        let mut x = Vec::new();
        let mut y = Vec::new();
        for j in 0..=nj {
            let r = 1.0 + j as f64 * 0.3;
            for i in 0..ni {
                // clockwise in i, as the Grid orientation requires
                let t = -(i as f64) * 2.0 * std::f64::consts::PI / ni as f64;
                x.push(r * t.cos());
                y.push(r * t.sin());
            }
        }
        let m = Metrics::new(&Grid { ni, nj, x, y });
        for j in 0..nj {
            for i in 0..ni {
                let c = m.cell(i, j);
                assert!(m.area[c] > 0.0);
                let ip = m.cell((i + 1) % ni, j);
                let s: Vec<f64> = (0..2)
                    .map(|d| {
                        -m.i_normal[c][d] + m.i_normal[ip][d] - m.j_normal[c][d]
                            + m.j_normal[c + ni][d]
                    })
                    .collect();
                assert!(s[0].abs() < 1e-14 && s[1].abs() < 1e-14);
            }
        }
    }
}
