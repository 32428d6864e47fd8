//! Grid-quality summary and the cell-validity check.
//!
//! Measures, per cell `(i, j)` with nodes `p(i, j)`:
//!
//! - side lengths along `i` and `j`, each the mean of the cell's two opposite edges:
//!   `l_i = (|p(i+1,j) - p(i,j)| + |p(i+1,j+1) - p(i,j+1)|) / 2`,
//!   `l_j = (|p(i,j+1) - p(i,j)| + |p(i+1,j+1) - p(i+1,j)|) / 2`;
//! - aspect ratio `max(l_i, l_j) / min(l_i, l_j)`;
//! - stretching ratio: the ratio (>= 1) of the side lengths of neighbouring cells in the same
//!   direction, `l_i` of `(i, j)` and `(i+1, j)` (periodic), `l_j` of `(i, j)` and `(i, j+1)`;
//! - wall orthogonality: at each wall node, the angle between the first `j`-line
//!   `p(i,1) - p(i,0)` and the wall tangent; the tangent is the second-order estimate on the
//!   unevenly spaced wall nodes, `t = (h_- d_+ + h_+ d_-) / (h_+ + h_-)` with `d_+-` the unit
//!   vectors of the adjacent wall segments and `h_+-` their lengths (at a corner such as the sharp
//!   trailing edge this is the bisector of the two segments).
//!
//! Areas are the finite-volume areas of [`Metrics`].

use std::fmt;

use super::{Grid, GridError, Metrics};

/// Quality figures of a grid, as computed by [`GridQuality::of`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridQuality {
    /// Cells around the body.
    pub ni: usize,
    /// Cells outward.
    pub nj: usize,
    /// Smallest cell area (chords^2).
    pub min_area: f64,
    /// Largest cell area (chords^2).
    pub max_area: f64,
    /// Largest cell aspect ratio, longer over shorter side length (>= 1).
    pub max_aspect_ratio: f64,
    /// Largest ratio of the side lengths of neighbouring cells in `i` or `j` (>= 1).
    pub max_stretching_ratio: f64,
    /// Largest deviation from 90 degrees of the first `j`-line against the wall, in degrees.
    pub max_wall_orthogonality_deviation_deg: f64,
    /// Smallest first-cell height `|p(i,1) - p(i,0)|` at the wall (chords).
    pub min_wall_spacing: f64,
    /// Largest first-cell height at the wall (chords).
    pub max_wall_spacing: f64,
    /// Smallest distance from a far-field node to the nearest wall node (chords).
    pub min_far_field_distance: f64,
    /// Largest distance from a far-field node to the nearest wall node (chords).
    pub max_far_field_distance: f64,
}

impl GridQuality {
    /// Measures `grid` (see the module documentation for the definitions).
    pub fn of(grid: &Grid) -> Self {
        let (ni, nj) = (grid.ni, grid.nj);
        let metrics = Metrics::new(grid);
        let (min_area, max_area) = metrics
            .area
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
                (lo.min(a), hi.max(a))
            });

        let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        let mut len_i = vec![0.0; ni * nj];
        let mut len_j = vec![0.0; ni * nj];
        for j in 0..nj {
            for i in 0..ni {
                len_i[j * ni + i] = 0.5
                    * (dist(grid.node(i, j), grid.node(i + 1, j))
                        + dist(grid.node(i, j + 1), grid.node(i + 1, j + 1)));
                len_j[j * ni + i] = 0.5
                    * (dist(grid.node(i, j), grid.node(i, j + 1))
                        + dist(grid.node(i + 1, j), grid.node(i + 1, j + 1)));
            }
        }
        let ratio = |a: f64, b: f64| a.max(b) / a.min(b);
        let mut max_aspect_ratio: f64 = 1.0;
        let mut max_stretching_ratio: f64 = 1.0;
        for j in 0..nj {
            for i in 0..ni {
                let c = j * ni + i;
                max_aspect_ratio = max_aspect_ratio.max(ratio(len_i[c], len_j[c]));
                let east = j * ni + (i + 1) % ni;
                max_stretching_ratio = max_stretching_ratio.max(ratio(len_i[c], len_i[east]));
                if j + 1 < nj {
                    max_stretching_ratio = max_stretching_ratio.max(ratio(len_j[c], len_j[c + ni]));
                }
            }
        }

        let mut max_dev: f64 = 0.0;
        let mut min_wall_spacing = f64::INFINITY;
        let mut max_wall_spacing: f64 = 0.0;
        for i in 0..ni {
            let t = wall_tangent(grid, i);
            let p0 = grid.node(i, 0);
            let p1 = grid.node(i, 1);
            let d = [p1[0] - p0[0], p1[1] - p0[1]];
            let h = d[0].hypot(d[1]);
            min_wall_spacing = min_wall_spacing.min(h);
            max_wall_spacing = max_wall_spacing.max(h);
            let cos = (t[0] * d[0] + t[1] * d[1]) / (t[0].hypot(t[1]) * h);
            let angle = cos.clamp(-1.0, 1.0).acos().to_degrees();
            max_dev = max_dev.max((90.0 - angle).abs());
        }

        let mut min_far_field_distance = f64::INFINITY;
        let mut max_far_field_distance: f64 = 0.0;
        for i in 0..ni {
            let q = grid.node(i, nj);
            let nearest = (0..ni)
                .map(|k| dist(q, grid.node(k, 0)))
                .fold(f64::INFINITY, f64::min);
            min_far_field_distance = min_far_field_distance.min(nearest);
            max_far_field_distance = max_far_field_distance.max(nearest);
        }

        Self {
            ni,
            nj,
            min_area,
            max_area,
            max_aspect_ratio,
            max_stretching_ratio,
            max_wall_orthogonality_deviation_deg: max_dev,
            min_wall_spacing,
            max_wall_spacing,
            min_far_field_distance,
            max_far_field_distance,
        }
    }
}

impl fmt::Display for GridQuality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "O-grid {} x {} cells ({} nodes per ring, {} rings)",
            self.ni,
            self.nj,
            self.ni,
            self.nj + 1
        )?;
        writeln!(
            f,
            "  cell area            {:.3e} .. {:.3e} chord^2",
            self.min_area, self.max_area
        )?;
        writeln!(
            f,
            "  first-cell height    {:.3e} .. {:.3e} chord",
            self.min_wall_spacing, self.max_wall_spacing
        )?;
        writeln!(
            f,
            "  far field            {:.2} .. {:.2} chords from the wall",
            self.min_far_field_distance, self.max_far_field_distance
        )?;
        writeln!(f, "  max aspect ratio     {:.2}", self.max_aspect_ratio)?;
        writeln!(
            f,
            "  max stretching ratio {:.3} (neighbouring cell sizes in i or j)",
            self.max_stretching_ratio
        )?;
        write!(
            f,
            "  wall orthogonality   {:.2} deg max deviation from 90 deg",
            self.max_wall_orthogonality_deviation_deg
        )
    }
}

/// Checks that every cell has a positive (finite) area; returns [`GridError::InvertedCell`] for
/// the first cell, in storage order (`j` outer, `i` inner), that does not.
pub fn check_cells(grid: &Grid) -> Result<(), GridError> {
    let metrics = Metrics::new(grid);
    for j in 0..grid.nj {
        for i in 0..grid.ni {
            let area = metrics.area[metrics.cell(i, j)];
            if !(area > 0.0 && area.is_finite()) {
                return Err(GridError::InvertedCell { i, j, area });
            }
        }
    }
    Ok(())
}

/// Unnormalised tangent of the wall ring at node `i` in the direction of increasing `i`: the
/// second-order estimate on uneven spacing (see the module documentation).
pub(crate) fn wall_tangent(grid: &Grid, i: usize) -> [f64; 2] {
    let ni = grid.ni;
    let p = grid.node(i, 0);
    let next = grid.node(i + 1, 0);
    let prev = grid.node(i + ni - 1, 0);
    ring_tangent(prev, p, next)
}

/// Tangent at `p` of a curve through `prev -> p -> next`, second order on uneven spacing.
pub(crate) fn ring_tangent(prev: [f64; 2], p: [f64; 2], next: [f64; 2]) -> [f64; 2] {
    let dp = [next[0] - p[0], next[1] - p[1]];
    let dm = [p[0] - prev[0], p[1] - prev[1]];
    let hp = dp[0].hypot(dp[1]);
    let hm = dm[0].hypot(dm[1]);
    let (wp, wm) = (hm / (hp * (hp + hm)), hp / (hm * (hp + hm)));
    [wp * dp[0] + wm * dm[0], wp * dp[1] + wm * dm[1]]
}
