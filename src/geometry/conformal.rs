//! The conformal square O-grid: `N x N` cells of aspect ratio about one from the wall to a far
//! field about 150 chords away, in a family where each grid is exactly every other line of the
//! next finer one (refinement ratio exactly 2), the grids of the grid-convergence study of
//! J. C. Vassberg and A. Jameson, "In pursuit of grid convergence for two-dimensional Euler
//! solutions", J. Aircraft 47(4), 2010.
//!
//! # Method
//!
//! 1. **Karman-Trefftz map.** With `Z` the physical plane (as a complex number), `Z1` the
//!    trailing edge and `Z2` a point inside the nose, half the leading-edge radius `r_LE` behind
//!    the leading edge along its inward normal, the map
//!
//!    ```text
//!    (Z - Z1) / (Z - Z2) = ((zeta - b) / (zeta + b))^n,   n = 2 - tau / pi,   b = 1,
//!    ```
//!
//!    is the Karman-Trefftz map `z = n b [(zeta + b)^n + (zeta - b)^n] / [(zeta + b)^n -
//!    (zeta - b)^n]` of the translated and scaled plane `z = n b (2 Z - Z1 - Z2) / (Z1 - Z2)`,
//!    whose singular points `z = +-n b` are `Z1` and `Z2`. `tau` is the trailing-edge included
//!    angle, measured from the surface tangents there; the exponent `1 / n` opens the wedge
//!    `tau` to a straight angle, so the section maps to a smooth near-circle through
//!    `zeta = b` (the trailing edge) around `zeta = -b` (the nose point). Forward,
//!    `omega = ((Z - Z1) / (Z - Z2))^(1/n)` on the principal branch, `zeta = b (1 + omega) /
//!    (1 - omega)`: the ratio is real and negative only on the segment from `Z2` to `Z1`,
//!    inside the section, so the branch is continuous along the surface and in the whole field.
//!    Back, `omega = (zeta - b) / (zeta + b)`, `Z = Z1 + (Z1 - Z2) omega^n / (1 - omega^n)`.
//! 2. **Wall nodes at uniform angle.** In the `zeta` plane take polar coordinates about the
//!    centre `c = (zeta_TE + zeta_LE) / 2` of the near-circle (the midpoint of the images of the
//!    trailing and leading edges), the angle `phi` measured clockwise from the trailing edge,
//!    the direction of the grid index `i` (trailing edge, lower surface, leading edge, upper
//!    surface). Wall node `i` sits at `phi_i = -2 pi i / N`, found on the exact surface by
//!    bisection on the surface parameter `u` (the angle decreases monotonically from 0 at
//!    `u = -1` to `-2 pi` at `u = 1`), to round-off in `u`.
//! 3. **Rings.** Node `(i, j)` is `zeta = c + (zeta_wall,i - c) exp(L j / N)`, mapped back to
//!    `Z`; the wall ring `j = 0` is the surface point itself. In the polar coordinates
//!    `(ln r, phi)` the cells are rectangles of sides `L / N` and `2 pi / N`, square for
//!    `L = 2 pi` on a circle; the map is conformal, so they stay square in `Z` up to the
//!    near-circle's departure from a circle (the rays are not exactly normal to it where its
//!    radius varies, by `atan(d ln R_wall / d phi)`) and to the singular trailing edge, where
//!    `|dZ / dzeta|` vanishes and varies fastest.
//! 4. **Far field.** Far from the body `Z ~ Z_mid + A (zeta - c)` with `|A| = |Z1 - Z2| /
//!    (2 n b)`, so the far-field ring has a mean distance `|A| R_wall_mean exp(L)` from mid-chord
//!    `Z_mid` (the midpoint of the leading and trailing edges), to second order in
//!    `1 / far_field_radius`. Hence `L = ln(far_field_radius / (|A| R_wall_mean))`, with
//!    `R_wall_mean` the mean of `|zeta_wall - c|` over 1024 uniform angles. For the NACA 0012
//!    (sharp trailing edge, `tau = 16.15` degrees, `n = 1.9103`) the default 150 chords gives
//!    `L = 6.3019`, 0.3 % above `2 pi` (which would put the far field at 147.2 chords).
//!
//! Every node is a fixed function of `(i / N, j / N)`: `L`, `c` and the map do not depend on
//! `N`, and `i / N` rounds to the same double as `2 i / 2 N`. The grid of `N / 2` is therefore
//! exactly every other node of the grid of `N`, the refinement ratio exactly 2.

use std::f64::consts::{PI, TAU};

use nalgebra::Complex;

use super::ogrid::MAX_CELLS;
use super::quality::check_cells;
use super::surface::{ClosedSurface, leading_edge_radius};
use super::{Grid, GridError};

/// Parameters of the square grid. Lengths are in chords.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquareGridParams {
    /// Cells each way, around the body and outward (even, 16 to 2048). Default 256.
    pub n: usize,
    /// Mean distance of the far-field nodes from mid-chord (>= 2). Default 150.
    pub far_field_radius: f64,
}

impl Default for SquareGridParams {
    fn default() -> Self {
        Self {
            n: 256,
            far_field_radius: 150.0,
        }
    }
}

// The largest square grid stays within the total-cell limit of the marching generator.
const _: () = assert!(SquareGridParams::MAX_N * SquareGridParams::MAX_N <= MAX_CELLS);

impl SquareGridParams {
    /// Fewest cells each way accepted.
    pub const MIN_N: usize = 16;
    /// Most cells each way accepted.
    pub const MAX_N: usize = 2048;
    /// Smallest far-field radius accepted, in chords about mid-chord.
    pub const MIN_FAR_FIELD_RADIUS: f64 = 2.0;

    /// Checks `n` (even, `16 ..= 2048`) and the far-field radius (finite, `>= 2` chords).
    pub fn validate(&self) -> Result<(), GridError> {
        if self.n < Self::MIN_N || self.n > Self::MAX_N || !self.n.is_multiple_of(2) {
            return Err(GridError::InvalidParameter {
                field: "n",
                value: self.n.to_string(),
                allowed: "the number of cells each way must be even and from 16 to 2048",
            });
        }
        if !(self.far_field_radius.is_finite()
            && self.far_field_radius >= Self::MIN_FAR_FIELD_RADIUS)
        {
            return Err(GridError::InvalidParameter {
                field: "far_field_radius",
                value: self.far_field_radius.to_string(),
                allowed: "the far field must lie outside the body: radius >= 2 chords about \
                          mid-chord",
            });
        }
        Ok(())
    }
}

/// Generates the square grid of `section` (see the module documentation for the method). The
/// result has the [`Grid`] layout and orientation, `n x n` cells, and only positive cell areas.
pub fn generate<S: ClosedSurface>(
    section: &S,
    params: &SquareGridParams,
) -> Result<Grid, GridError> {
    params.validate()?;
    let circle = NearCircle::new(section);
    let l = circle.log_radius_ratio(params.far_field_radius);
    if l.is_nan() || l <= 0.0 {
        return Err(GridError::InvalidParameter {
            field: "far_field_radius",
            value: params.far_field_radius.to_string(),
            allowed: "the far field must lie outside the body",
        });
    }
    let n = params.n;
    let wall: Vec<(f64, Complex<f64>)> = (0..n)
        .map(|i| circle.wall(-TAU * (i as f64 / n as f64)))
        .collect();
    let mut x = Vec::with_capacity(n * (n + 1));
    let mut y = Vec::with_capacity(n * (n + 1));
    for &(u, _) in &wall {
        let p = section.surface_point(u);
        x.push(p[0]);
        y.push(p[1]);
    }
    for j in 1..=n {
        let growth = (l * (j as f64 / n as f64)).exp();
        for &(_, zeta) in &wall {
            let z = circle
                .map
                .z_of(circle.centre + (zeta - circle.centre) * growth);
            x.push(z.re);
            y.push(z.im);
        }
    }
    let grid = Grid { ni: n, nj: n, x, y };
    check_cells(&grid)?;
    Ok(grid)
}

/// The Karman-Trefftz map with `b = 1` and its singular points at `Z1` and `Z2`.
#[derive(Debug, Clone, Copy)]
struct KarmanTrefftz {
    /// The trailing edge, image of `zeta = 1`.
    z1: Complex<f64>,
    /// The point inside the nose, image of `zeta = -1`.
    z2: Complex<f64>,
    /// The exponent `n = 2 - tau / pi`.
    n: f64,
}

impl KarmanTrefftz {
    /// `zeta = (1 + omega) / (1 - omega)`, `omega = ((Z - Z1) / (Z - Z2))^(1/n)`.
    fn zeta_of(&self, z: Complex<f64>) -> Complex<f64> {
        let omega = ((z - self.z1) / (z - self.z2)).powf(1.0 / self.n);
        (1.0 + omega) / (1.0 - omega)
    }

    /// `Z = Z1 + (Z1 - Z2) omega^n / (1 - omega^n)`, `omega = (zeta - 1) / (zeta + 1)`.
    fn z_of(&self, zeta: Complex<f64>) -> Complex<f64> {
        let power = ((zeta - 1.0) / (zeta + 1.0)).powf(self.n);
        self.z1 + (self.z1 - self.z2) * power / (1.0 - power)
    }

    /// `|A| = |Z1 - Z2| / (2 n)`: far away `Z - Z_mid ~ A (zeta - c)`.
    fn far_field_scale(&self) -> f64 {
        (self.z1 - self.z2).norm() / (2.0 * self.n)
    }
}

/// A section's image in the `zeta` plane, with the polar coordinates about its centre.
struct NearCircle<'a, S> {
    section: &'a S,
    map: KarmanTrefftz,
    /// `c = (zeta_TE + zeta_LE) / 2`.
    centre: Complex<f64>,
    /// `zeta_TE - c`, the direction of angle zero.
    trailing_edge: Complex<f64>,
}

/// Uniform angles of the mean wall radius `R_wall_mean` (fixed, so `L` does not depend on `N`).
const MEAN_RADIUS_SAMPLES: usize = 1024;
/// Width in `u` at which the bisection stops (below the spacing of doubles near `u = -+1`).
const BISECTION_TOLERANCE: f64 = 1e-17;
impl<'a, S: ClosedSurface> NearCircle<'a, S> {
    fn new(section: &'a S) -> Self {
        let point = |u| {
            let p = section.surface_point(u);
            Complex::new(p[0], p[1])
        };
        let derivative = |u| {
            let d = section.surface_derivative(u);
            Complex::new(d[0], d[1])
        };
        // Included angle between the lower surface leaving the trailing edge (d/du at -1) and
        // the upper surface leaving it (-d/du at 1).
        let (lower, upper) = (derivative(-1.0), -derivative(1.0));
        let tau = (lower.conj() * upper).arg().abs();
        let radius = leading_edge_radius(section);
        let d0 = derivative(0.0);
        // The inward normal at the leading edge: the tangent (the curve runs clockwise) turned
        // a right angle clockwise.
        let inward = Complex::new(d0.im, -d0.re) / d0.norm();
        let leading_edge = point(0.0);
        let map = KarmanTrefftz {
            z1: point(-1.0),
            z2: leading_edge + inward * (0.5 * radius),
            n: 2.0 - tau / PI,
        };
        let te = Complex::new(1.0, 0.0);
        let centre = 0.5 * (te + map.zeta_of(leading_edge));
        Self {
            section,
            map,
            centre,
            trailing_edge: te - centre,
        }
    }

    /// The clockwise polar angle `phi` of `zeta` about the centre from the trailing edge, in
    /// `(-2 pi, 0]` for points off the ray through the trailing edge.
    fn angle(&self, zeta: Complex<f64>) -> f64 {
        let w = (zeta - self.centre) / self.trailing_edge;
        (-w.im).atan2(-w.re) - PI
    }

    /// The surface parameter `u` and the image `zeta` of the wall point at angle `phi` in
    /// `(-2 pi, 0]`: the trailing edge for `phi = 0`, else by bisection on `u` in `(-1, 1)`.
    fn wall(&self, phi: f64) -> (f64, Complex<f64>) {
        if phi == 0.0 {
            return (-1.0, Complex::new(1.0, 0.0));
        }
        let image = |u| {
            let p = self.section.surface_point(u);
            self.map.zeta_of(Complex::new(p[0], p[1]))
        };
        let (mut lo, mut hi, mut u) = (-1.0_f64, 1.0_f64, 0.0_f64);
        loop {
            let zeta = image(u);
            let residual = self.angle(zeta) - phi;
            if residual > 0.0 {
                lo = u;
            } else if residual < 0.0 {
                hi = u;
            } else {
                return (u, zeta);
            }
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi || hi - lo < BISECTION_TOLERANCE {
                return (u, zeta);
            }
            u = mid;
        }
    }

    /// `L = ln(far_field_radius / (|A| R_wall_mean))`.
    fn log_radius_ratio(&self, far_field_radius: f64) -> f64 {
        let mean_radius = (0..MEAN_RADIUS_SAMPLES)
            .map(|k| {
                let (_, zeta) = self.wall(-TAU * (k as f64 / MEAN_RADIUS_SAMPLES as f64));
                (zeta - self.centre).norm()
            })
            .sum::<f64>()
            / MEAN_RADIUS_SAMPLES as f64;
        (far_field_radius / (self.map.far_field_scale() * mean_radius)).ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::naca::{NacaSection, TrailingEdge};

    fn naca0012() -> NacaSection {
        NacaSection::new(0.12, TrailingEdge::Sharp).unwrap()
    }

    fn grid(n: usize) -> Grid {
        let params = SquareGridParams {
            n,
            ..SquareGridParams::default()
        };
        generate(&naca0012(), &params).unwrap()
    }

    fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    /// Aspect ratio of cell `(i, j)`: longer over shorter mean side (as in `quality.rs`).
    fn aspect_ratio(g: &Grid, i: usize, j: usize) -> f64 {
        let along = 0.5
            * (distance(g.node(i, j), g.node(i + 1, j))
                + distance(g.node(i, j + 1), g.node(i + 1, j + 1)));
        let across = 0.5
            * (distance(g.node(i, j), g.node(i, j + 1))
                + distance(g.node(i + 1, j), g.node(i + 1, j + 1)));
        along.max(across) / along.min(across)
    }

    /// Deviation from 90 degrees of the angle between the `i`- and `j`-lines through the interior
    /// node `(i, j)`, from central differences.
    fn crossing_deviation_deg(g: &Grid, i: usize, j: usize) -> f64 {
        let n = g.ni;
        let (e, w) = (g.node(i + 1, j), g.node(i + n - 1, j));
        let (north, south) = (g.node(i, j + 1), g.node(i, j - 1));
        let a = [e[0] - w[0], e[1] - w[1]];
        let b = [north[0] - south[0], north[1] - south[1]];
        let cos = (a[0] * b[0] + a[1] * b[1]) / (a[0].hypot(a[1]) * b[0].hypot(b[1]));
        (90.0 - cos.clamp(-1.0, 1.0).acos().to_degrees()).abs()
    }

    #[test]
    fn coarser_grid_is_every_other_line_of_the_finer() {
        let (coarse, fine) = (grid(32), grid(64));
        let mut worst: f64 = 0.0;
        for j in 0..=32 {
            for i in 0..32 {
                worst = worst.max(distance(coarse.node(i, j), fine.node(2 * i, 2 * j)));
            }
        }
        assert!(worst < 1e-12, "largest mismatch {worst:e}");
    }

    #[test]
    fn wall_nodes_lie_on_the_section_at_uniform_angles() {
        let section = naca0012();
        let circle = NearCircle::new(&section);
        let n = 128;
        let g = grid(n);
        for i in 0..n {
            let [x, y] = g.node(i, 0);
            // the analytic surface: y = -+ y_t(x) on the lower and upper surface
            let side = if i < n / 2 { -1.0 } else { 1.0 };
            let off = (y - side * section.half_thickness(x)).abs();
            assert!(
                off < 1e-12,
                "node {i} ({x}, {y}) is {off:e} off the surface"
            );
            // at the polar angle -2 pi i / n of the near-circle
            if i > 0 {
                let phi = circle.angle(circle.map.zeta_of(Complex::new(x, y)));
                let expected = -TAU * i as f64 / n as f64;
                assert!(
                    (phi - expected).abs() < 1e-12,
                    "node {i}: {phi} vs {expected}"
                );
            }
        }
        assert_eq!(g.node(0, 0), [1.0, 0.0]);
        assert!(distance(g.node(n / 2, 0), [0.0, 0.0]) < 1e-15);
    }

    /// Measured: mirror asymmetry 1.6e-11 chords at 150 chords on 256^2, 1e-13 of the radius,
    /// the round-off of the back map far out (`1 - omega^n` cancels like `1 / |zeta|`).
    #[test]
    fn order_and_symmetry_match_the_o_grid() {
        let n = 64;
        let g = grid(n);
        for j in 0..=n {
            assert!(
                g.node(0, j)[0] >= 1.0 && g.node(0, j)[1] == 0.0,
                "TE line, j = {j}"
            );
            assert!(g.node(n / 2, j)[0] <= 0.0, "LE line, j = {j}");
            let scale = distance(g.node(0, j), [0.5, 0.0]);
            for i in 1..n / 2 {
                let (lower, upper) = (g.node(i, j), g.node(n - i, j));
                assert!(lower[1] < 0.0, "node ({i}, {j}) is not below the axis");
                let mirror = (lower[0] - upper[0]).hypot(lower[1] + upper[1]);
                assert!(mirror < 1e-12 * scale, "({i}, {j}): asymmetry {mirror:e}");
            }
        }
    }

    #[test]
    fn every_cell_has_positive_area() {
        for n in [16, 64, 256] {
            check_cells(&grid(n)).unwrap();
        }
    }

    /// Measured on 64^2: mean distance from mid-chord 1 - 8e-5 of the request at 2 chords,
    /// 1 - 2e-6 at 20, 1 - 6e-7 at 150; the nodes spread over -2.0 % .. +2.6 % of it (the
    /// near-circle's radius varies by -+2.3 %), -3.4 % .. +4.9 % at 2 chords.
    #[test]
    fn far_field_lies_at_the_requested_radius() {
        for (n, radius, mean_tolerance, spread) in [
            (64, 2.0, 1e-4, 0.06),
            (64, 20.0, 1e-5, 0.03),
            (64, 150.0, 1e-5, 0.03),
            (256, 150.0, 1e-5, 0.03),
        ] {
            let params = SquareGridParams {
                n,
                far_field_radius: radius,
            };
            let g = generate(&naca0012(), &params).unwrap();
            let r: Vec<f64> = (0..n)
                .map(|i| distance(g.node(i, n), [0.5, 0.0]) / radius)
                .collect();
            let mean = r.iter().sum::<f64>() / n as f64;
            let (lo, hi) = r.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
            assert!(
                (mean - 1.0).abs() < mean_tolerance,
                "n = {n}, R = {radius}: mean {mean}"
            );
            assert!(
                lo > 1.0 - spread && hi < 1.0 + spread,
                "n = {n}, R = {radius}: {lo} .. {hi}"
            );
        }
    }

    /// Measured (32^2 to 256^2): largest aspect ratio 1.040 over all cells, in the first layer
    /// at the trailing edge; 1.016 .. 1.019 from `j = 2` on, 1.005 .. 1.008 from `j = 4` on.
    #[test]
    fn cells_are_square_away_from_the_trailing_edge() {
        for n in [64, 256] {
            let g = grid(n);
            let worst_from = |first: usize| {
                (first..n)
                    .flat_map(|j| (0..n).map(move |i| (i, j)))
                    .map(|(i, j)| aspect_ratio(&g, i, j))
                    .fold(1.0, f64::max)
            };
            let (all, from_second) = (worst_from(0), worst_from(2));
            assert!(all < 1.05, "n = {n}: aspect ratio {all}");
            assert!(
                from_second < 1.025,
                "n = {n}: aspect ratio {from_second} for j >= 2"
            );
        }
    }

    /// Measured: the grid lines cross within 3.4 degrees of a right angle at every interior
    /// node (32^2 to 256^2), the departure of the rays from the near-circle's normal,
    /// `atan(d ln R_wall / d phi)`; the trailing edge is no worse in this measure.
    #[test]
    fn grid_lines_cross_at_right_angles() {
        let n = 128;
        let g = grid(n);
        let worst = (1..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .map(|(i, j)| crossing_deviation_deg(&g, i, j))
            .fold(0.0, f64::max);
        assert!(worst < 4.0, "largest deviation {worst} deg");
    }

    #[test]
    fn parameters_out_of_range_are_rejected() {
        let section = naca0012();
        for (n, radius, field) in [
            (15, 150.0, "n"),
            (14, 150.0, "n"),
            (4096, 150.0, "n"),
            (64, 1.5, "far_field_radius"),
            (64, f64::NAN, "far_field_radius"),
        ] {
            let params = SquareGridParams {
                n,
                far_field_radius: radius,
            };
            match generate(&section, &params) {
                Err(GridError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
                other => panic!("n = {n}, R = {radius}: {other:?}"),
            }
        }
    }
}
