//! O-grid generator for any closed section ([`ClosedSurface`]): clustered wall points,
//! hyperbolic marching outward, blended onto a circular far field.
//!
//! # Method
//!
//! 1. **Wall points.** The surface is parametrised by `u` (see [`ClosedSurface`])
//!    and its arc length tabulated by Gauss-Legendre quadrature. Each half (trailing edge to
//!    leading edge) gets `ni / 2` intervals distributed in arc length by Vinokur's two-sided
//!    tanh stretching (M. Vinokur, "On one-dimensional stretching functions for finite-difference
//!    calculations", J. Comput. Phys. 50, 1983, pp. 215-234),
//!    `s(xi) = U(xi) / (A + (1 - A) U(xi))`, `U = 1/2 (1 + tanh(B (xi - 1/2)) / tanh(B / 2))`,
//!    `A = sqrt(S1 / S0)`, `sinh(B) / B = 1 / sqrt(S0 S1)`, with the end slopes `S0, S1`
//!    corrected iteratively until the first and last intervals equal the requested leading- and
//!    trailing-edge spacings (to 1e-12 relative), each half in its own arc length (for
//!    a symmetric section the lower half is the mirror image of the upper); node `ni / 2` is the
//!    leading edge `(0, 0)`, node 0 the trailing edge `(1, 0)`. The default leading-edge
//!    spacing follows the section's leading-edge radius ([`OGridParams::for_section`]).
//! 2. **Layer heights.** Geometric: `h_j = wall_spacing * r^j`, `j = 0..nj`, with `r` solved so
//!    that `sum h_j = D = far_field_radius - P / (2 pi)` (P the perimeter of the section): a front
//!    marched a distance D from a convex body has a mean radius of about `D + P / (2 pi)`.
//! 3. **Hyperbolic marching** (J. L. Steger and D. S. Chaussee, "Generation of body-fitted
//!    coordinates using hyperbolic partial differential equations", SIAM J. Sci. Stat. Comput. 1,
//!    1980; W. M. Chan and J. L. Steger, Appl. Math. Comput. 51, 1992). Each new layer satisfies
//!    the linearised orthogonality and cell-area conditions
//!    `x_xi x_eta + y_xi y_eta = 0`, `x_xi y_eta - y_xi x_eta = dA`, giving the implicit,
//!    periodic 2x2 block-tridiagonal system
//!    `[I + C delta_xi - eps_i nabla_delta] dr = r_eta0 + eps_e nabla_delta r_eta0`, `C = B^-1 A`,
//!    where `r_eta0 = h_j n` is the orthogonal step of the target height along the unit normal and
//!    `dr` the increment to the next layer; the explicit term smooths the step vectors (their
//!    directions and lengths), so it scales with the step. The target areas `dA = h_j |r_xi|` are smoothed along
//!    the front (more passes further out), which lets convex corners such as the sharp trailing
//!    edge march faster and fan out smoothly (`ceil(20 j / nj)` passes of weight 1/2). The
//!    dissipation grows with the layer index, `eps_e = 0.5 sqrt(j / nj)`, `eps_i = 2 eps_e`.
//!    The first layer is the explicit orthogonal step `dr = h_0 n` (no implicit coupling): at the
//!    sharp trailing edge the linearised constraints are singular-like (the central difference
//!    of the corner), and the explicit step makes the first `j`-lines leave the wall exactly
//!    along the discrete normal, the trailing-edge line along the bisector.
//!    A layer taller than a quarter of the distance already marched is marched in sub-steps of
//!    at most that quarter (geometrically growing; needed for coarse `nj`).
//! 4. **Redistribution.** After each later step the nodes slide along the new front (piecewise
//!    linear) toward equal arc-length spacing: normalised arc-length positions
//!    `sigma_i <- (1 - w) sigma_i + w i / ni`, `w = 1 - exp(-h_j / 1 chord)`. The wall clustering
//!    therefore fades out over about a chord and the far-field nodes are near-uniform in angle,
//!    independent of `ni` and `nj` (pure hyperbolic marching keeps the rays off the flat
//!    mid-chord surface nearly parallel, crowding them above and below the section).
//! 5. **Far field.** The marched outer front is projected radially onto the circle of radius
//!    `far_field_radius` centred at mid-chord `(0.5, 0)`, and the shift is blended into the outer
//!    layers with the weight `((S_j - S_1) / (S_nj - S_1))^2`, `S_j` the marched distance of
//!    layer `j` (so the first layer keeps its exact height).
//! 6. The grid of a symmetric section is made exactly symmetric about `y = 0` (averaging the
//!    mirror nodes, which differ by round-off only) and every cell is checked ([`check_cells`]); an inverted cell is returned as
//!    [`GridError::InvertedCell`].

use nalgebra::{Matrix2, Matrix2x3, Vector2};

use super::naca::{NacaSection, TrailingEdge};
use super::quality::{check_cells, ring_tangent};
use super::surface::{ClosedSurface, leading_edge_radius};
use super::{Grid, GridError};

/// Parameters of the O-grid generator. Lengths are in chords.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OGridParams {
    /// Cells around the body (even, >= 16). Default 300.
    pub ni: usize,
    /// Cells from the wall to the far field (>= 2). Default 100.
    pub nj: usize,
    /// Far-field circle radius about mid-chord `(0.5, 0)` (>= 2). Default 50.
    pub far_field_radius: f64,
    /// Height of the first cell layer at the wall. Default 0.002 on 300 x 100 (scaling like
    /// `1 / nj`, [`OGridParams::refined`]): about the leading-edge
    /// spacing, so the leading-edge cells are near-square, which is what an inviscid solver
    /// wants where the suction peak and the supersonic pocket sit (the cells then grow by about
    /// 7.8 % per layer to reach 50 chords in 100 layers).
    pub wall_spacing: f64,
    /// Arc length of the wall intervals next to the leading edge. Default 0.002 on 300 x 100
    /// (scaling like `1 / ni`; about an eighth
    /// of the 0012 nose radius `1.1019 t^2 = 0.0159`, some 25 intervals around the nose).
    pub leading_edge_spacing: f64,
    /// Arc length of the wall intervals next to the trailing edge. Default as the leading edge's, to resolve
    /// the pressure recovery and the Kutta condition at the sharp edge.
    pub trailing_edge_spacing: f64,
}

impl Default for OGridParams {
    fn default() -> Self {
        Self::refined(300, 100, 50.0)
    }
}

/// Largest number of cells in either direction accepted.
const MAX_CELLS_PER_DIRECTION: usize = 100_000;
/// Largest total cell count accepted.
pub(crate) const MAX_CELLS: usize = 100_000_000;
/// Smallest far-field radius accepted, in chords about mid-chord.
const MIN_FAR_FIELD_RADIUS: f64 = 2.0;
/// Centre of the far-field circle: mid-chord.
const FAR_FIELD_CENTRE: [f64; 2] = [0.5, 0.0];

impl OGridParams {
    /// The default grid of `ni x nj` cells: every spacing scales with the cell count, the wall
    /// spacing like `0.002 * 100 / nj` and the edge spacings like `0.002 * 300 / ni`, so that a
    /// grid sequence (150 x 50, 300 x 100, 600 x 200) refines every length by the same factor
    /// and the 300 x 100 grid keeps its 0.002 chords.
    pub fn refined(ni: usize, nj: usize, far_field_radius: f64) -> Self {
        let edge = 0.002 * 300.0 / ni.max(1) as f64;
        Self {
            ni,
            nj,
            far_field_radius,
            wall_spacing: 0.002 * 100.0 / nj.max(1) as f64,
            leading_edge_spacing: edge,
            trailing_edge_spacing: edge,
        }
    }

    /// The default grid of `ni x nj` cells around `section`: [`OGridParams::refined`] with the
    /// leading-edge spacing scaled by the section's leading-edge radius over the NACA 0012's
    /// (sharp trailing edge, 0.01573 chords) where that is smaller, so a thinner nose keeps the
    /// 0012's some 25 intervals round it; a blunter nose keeps the 0012's spacing.
    pub fn for_section(
        section: &impl ClosedSurface,
        ni: usize,
        nj: usize,
        far_field_radius: f64,
    ) -> Self {
        let params = Self::refined(ni, nj, far_field_radius);
        let naca0012 =
            NacaSection::new(0.12, TrailingEdge::Sharp).expect("the NACA 0012 is a valid section");
        let ratio = leading_edge_radius(section) / leading_edge_radius(&naca0012);
        Self {
            leading_edge_spacing: params.leading_edge_spacing * ratio.min(1.0),
            ..params
        }
    }

    /// Checks the parameters for `section`: `ni` even and >= 16, `nj` >= 2, lengths finite and
    /// positive, far field at least 2 chords from mid-chord, end spacings at most the uniform
    /// spacing of the shorter half surface, `wall_spacing * nj` less than the marching distance.
    pub fn validate(&self, section: &impl ClosedSurface) -> Result<(), GridError> {
        if self.ni < 16 || !self.ni.is_multiple_of(2) || self.ni > MAX_CELLS_PER_DIRECTION {
            return Err(invalid(
                "ni",
                self.ni,
                "ni must be even, >= 16 and <= 100000",
            ));
        }
        if self.nj < 2 || self.nj > MAX_CELLS_PER_DIRECTION {
            return Err(invalid("nj", self.nj, "nj must be >= 2 and <= 100000"));
        }
        if self.ni * self.nj > MAX_CELLS {
            return Err(invalid(
                "nj",
                self.nj,
                "ni * nj must not exceed 100 million cells",
            ));
        }
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(invalid(field, value, "must be finite and > 0 (chords)"))
            }
        };
        positive("far_field_radius", self.far_field_radius)?;
        positive("wall_spacing", self.wall_spacing)?;
        positive("leading_edge_spacing", self.leading_edge_spacing)?;
        positive("trailing_edge_spacing", self.trailing_edge_spacing)?;
        if self.far_field_radius < MIN_FAR_FIELD_RADIUS {
            return Err(invalid(
                "far_field_radius",
                self.far_field_radius,
                "the far field must lie outside the body: radius >= 2 chords about mid-chord",
            ));
        }
        let surface = Surface::new(section);
        let uniform = surface.uniform_spacing(self.ni);
        if self.leading_edge_spacing > uniform {
            return Err(invalid(
                "leading_edge_spacing",
                self.leading_edge_spacing,
                "must not exceed the uniform wall spacing, the shorter half surface's arc \
                 length / (ni / 2)",
            ));
        }
        if self.trailing_edge_spacing > uniform {
            return Err(invalid(
                "trailing_edge_spacing",
                self.trailing_edge_spacing,
                "must not exceed the uniform wall spacing, the shorter half surface's arc \
                 length / (ni / 2)",
            ));
        }
        if self.wall_spacing * self.nj as f64 >= marching_distance(self, &surface) {
            return Err(invalid(
                "wall_spacing",
                self.wall_spacing,
                "too large: wall_spacing * nj must be less than the wall-to-far-field distance \
                 (far_field_radius - perimeter / (2 pi)) so the cells can grow geometrically \
                 to the far field",
            ));
        }
        Ok(())
    }
}

/// The wall spacing of `ni` equal cells around the shorter half of `section`: its arc length
/// / (ni / 2), the largest leading- and trailing-edge spacing [`OGridParams::validate`] accepts.
pub fn uniform_wall_spacing(section: &impl ClosedSurface, ni: usize) -> f64 {
    Surface::new(section).uniform_spacing(ni)
}

fn invalid(field: &'static str, value: impl ToString, allowed: &'static str) -> GridError {
    GridError::InvalidParameter {
        field,
        value: value.to_string(),
        allowed,
    }
}

/// Generates the O-grid of `section` (see the module documentation for the method). The result
/// has the [`Grid`] layout and orientation and only positive cell areas.
pub fn generate(section: &impl ClosedSurface, params: &OGridParams) -> Result<Grid, GridError> {
    params.validate(section)?;
    let (ni, nj) = (params.ni, params.nj);
    let surface = Surface::new(section);
    let wall = wall_nodes(section, &surface, params);
    let heights = layer_heights(params.wall_spacing, nj, marching_distance(params, &surface));

    let mut x = Vec::with_capacity(ni * (nj + 1));
    let mut y = Vec::with_capacity(ni * (nj + 1));
    let mut front = wall;
    push_ring(&mut x, &mut y, &front);
    let mut distance = Vec::with_capacity(nj + 1);
    distance.push(0.0);
    for (j, &h) in heights.iter().enumerate() {
        // sub-steps of at most MAX_STEP_FRACTION of the distance marched so far keep the
        // linearisation valid when a coarse nj asks for huge layers
        let mut marched = 0.0;
        while marched < h {
            let sub = if j == 0 {
                h
            } else {
                (h - marched).min(MAX_STEP_FRACTION * (distance[j] + marched))
            };
            front = march_layer(&front, sub, j, nj);
            if j > 0 {
                front = redistribute(&front, 1.0 - (-sub / REDISTRIBUTION_LENGTH).exp());
            }
            marched += sub;
        }
        push_ring(&mut x, &mut y, &front);
        distance.push(distance[j] + h);
    }
    let mut grid = Grid { ni, nj, x, y };
    blend_to_far_field(&mut grid, &distance, params.far_field_radius);
    if section.is_symmetric() {
        symmetrise(&mut grid);
    }
    check_cells(&grid)?;
    Ok(grid)
}

fn push_ring(x: &mut Vec<f64>, y: &mut Vec<f64>, ring: &[[f64; 2]]) {
    x.extend(ring.iter().map(|p| p[0]));
    y.extend(ring.iter().map(|p| p[1]));
}

/// Distance to march: `far_field_radius - P / (2 pi)`, P the section perimeter.
fn marching_distance<S: ClosedSurface>(params: &OGridParams, surface: &Surface<'_, S>) -> f64 {
    params.far_field_radius - surface.perimeter() / (2.0 * std::f64::consts::PI)
}

/// Geometric layer heights `h_j = h0 r^j`, `j = 0..n`, summing to `total` (requires
/// `h0 n < total`); `r` by bisection on `h0 (r^n - 1) / (r - 1) = total`.
fn layer_heights(h0: f64, n: usize, total: f64) -> Vec<f64> {
    let sum = |r: f64| (0..n).map(|j| h0 * r.powi(j as i32)).sum::<f64>();
    let (mut lo, mut hi) = (1.0, 2.0);
    while sum(hi) < total {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if sum(mid) < total {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let r = 0.5 * (lo + hi);
    (0..n).map(|j| h0 * r.powi(j as i32)).collect()
}

/// Gauss-Legendre nodes and weights on `[-1, 1]`, five points (exact for degree 9).
const GAUSS_5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// The two half surfaces of a section, each with its arc-length table.
struct Surface<'a, S> {
    lower: SurfaceTable<'a, S>,
    upper: SurfaceTable<'a, S>,
}

impl<'a, S: ClosedSurface> Surface<'a, S> {
    fn new(section: &'a S) -> Self {
        Self {
            lower: SurfaceTable::new(section, -1.0),
            upper: SurfaceTable::new(section, 1.0),
        }
    }

    fn perimeter(&self) -> f64 {
        self.lower.half_length() + self.upper.half_length()
    }

    /// The spacing of `ni / 2` equal intervals along the shorter half.
    fn uniform_spacing(&self, ni: usize) -> f64 {
        self.lower.half_length().min(self.upper.half_length()) / (ni / 2).max(1) as f64
    }
}

/// Arc length of one half surface, `sign u in [0, 1]` from the leading edge (`sign` 1 the
/// upper, -1 the lower), tabulated on a uniform grid of `|u|`.
struct SurfaceTable<'a, S> {
    section: &'a S,
    sign: f64,
    /// Cumulative arc length at `|u| = k / (len - 1)`.
    cumulative: Vec<f64>,
}

impl<'a, S: ClosedSurface> SurfaceTable<'a, S> {
    const INTERVALS: usize = 2048;

    fn new(section: &'a S, sign: f64) -> Self {
        let mut cumulative = Vec::with_capacity(Self::INTERVALS + 1);
        cumulative.push(0.0);
        let du = 1.0 / Self::INTERVALS as f64;
        for k in 0..Self::INTERVALS {
            let a = k as f64 * du;
            let s = cumulative[k] + arc(section, sign, a, a + du);
            cumulative.push(s);
        }
        Self {
            section,
            sign,
            cumulative,
        }
    }

    /// Arc length from the leading edge to the trailing edge along this half.
    fn half_length(&self) -> f64 {
        self.cumulative[Self::INTERVALS]
    }

    /// The parameter `|u| in [0, 1]` at arc length `s` from the leading edge (Newton's method
    /// in the tabulated interval).
    fn parameter_at(&self, s: f64) -> f64 {
        if s <= 0.0 {
            return 0.0;
        }
        if s >= self.half_length() {
            return 1.0;
        }
        let k = self.cumulative.partition_point(|&c| c <= s) - 1;
        let du = 1.0 / Self::INTERVALS as f64;
        let a = k as f64 * du;
        let mut u =
            a + du * (s - self.cumulative[k]) / (self.cumulative[k + 1] - self.cumulative[k]);
        for _ in 0..8 {
            let g = self.cumulative[k] + arc(self.section, self.sign, a, u) - s;
            let step = g / speed(self.section, self.sign * u);
            u = (u - step).clamp(a, a + du);
            if step.abs() < 1e-15 {
                break;
            }
        }
        u
    }
}

/// `|d(x, y)/du|`.
fn speed(section: &impl ClosedSurface, u: f64) -> f64 {
    let d = section.surface_derivative(u);
    d[0].hypot(d[1])
}

/// Arc length between the parameters `sign a` and `sign b`, `0 <= a <= b` (five-point
/// Gauss-Legendre).
fn arc(section: &impl ClosedSurface, sign: f64, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    GAUSS_5
        .iter()
        .map(|&(t, w)| w * speed(section, sign * (mid + half * t)))
        .sum::<f64>()
        * half
}

/// The `ni` wall nodes in grid order: trailing edge, lower surface, leading edge at `ni / 2`,
/// upper surface.
fn wall_nodes<S: ClosedSurface>(
    section: &S,
    surface: &Surface<'_, S>,
    params: &OGridParams,
) -> Vec<[f64; 2]> {
    let half = params.ni / 2;
    let parameters = |table: &SurfaceTable<'_, S>| -> Vec<f64> {
        let length = table.half_length();
        two_sided_stretching(
            half,
            params.leading_edge_spacing / length,
            params.trailing_edge_spacing / length,
        )
        .iter()
        .map(|&s| table.parameter_at(s * length))
        .collect()
    };
    let (lower, upper) = (parameters(&surface.lower), parameters(&surface.upper));
    let mut nodes = Vec::with_capacity(params.ni);
    // lower surface, trailing edge (u = -1) to just before the leading edge
    nodes.extend((0..half).map(|k| section.surface_point(-lower[half - k])));
    // leading edge and upper surface up to just before the trailing edge
    nodes.extend((0..half).map(|k| section.surface_point(upper[k])));
    nodes[0] = [1.0, 0.0];
    nodes[half] = [0.0, 0.0];
    nodes
}

/// Vinokur's two-sided stretching: `n + 1` points on `[0, 1]` whose first and last intervals are
/// `first` and `last` (fractions of the length, each at most `1 / n`).
fn two_sided_stretching(n: usize, first: f64, last: f64) -> Vec<f64> {
    let dxi = 1.0 / n as f64;
    let (mut slope0, mut slope1) = (first / dxi, last / dxi);
    let mut points = vinokur(n, slope0, slope1);
    for _ in 0..100 {
        let got_first = points[1];
        let got_last = 1.0 - points[n - 1];
        let (e0, e1) = (got_first / first - 1.0, got_last / last - 1.0);
        if e0.abs() < 1e-12 && e1.abs() < 1e-12 {
            break;
        }
        slope0 *= first / got_first;
        slope1 *= last / got_last;
        points = vinokur(n, slope0, slope1);
    }
    points
}

/// Vinokur's distribution with end slopes `ds/dxi = slope0` at 0 and `slope1` at 1.
fn vinokur(n: usize, slope0: f64, slope1: f64) -> Vec<f64> {
    let a = (slope1 / slope0).sqrt();
    let b = 1.0 / (slope0 * slope1).sqrt();
    let shape = StretchShape::for_ratio(b);
    (0..=n)
        .map(|k| {
            let xi = k as f64 / n as f64;
            let u = shape.eval(xi);
            u / (a + (1.0 - a) * u)
        })
        .collect()
}

/// The symmetric part `U(xi)` of Vinokur's function for `sinh(B)/B = b` (b > 1, clustering at
/// both ends), `sin(B)/B = b` (b < 1) or the identity (b = 1).
enum StretchShape {
    Tanh(f64),
    Tan(f64),
    Linear,
}

impl StretchShape {
    fn for_ratio(b: f64) -> Self {
        if (b - 1.0).abs() < 1e-12 {
            return Self::Linear;
        }
        if b > 1.0 {
            let mut hi: f64 = 1.0;
            while hi.sinh() / hi < b {
                hi *= 2.0;
            }
            Self::Tanh(bisect(|x| x.sinh() / x - b, 1e-300, hi))
        } else {
            // sin(B)/B decreases from 1 to 0 on (0, pi)
            let pi = std::f64::consts::PI;
            Self::Tan(bisect(|x| b - x.sin() / x, 1e-300, pi * (1.0 - 1e-12)))
        }
    }

    fn eval(&self, xi: f64) -> f64 {
        match *self {
            Self::Linear => xi,
            Self::Tanh(b) => 0.5 * (1.0 + (b * (xi - 0.5)).tanh() / (0.5 * b).tanh()),
            Self::Tan(b) => 0.5 * (1.0 + (b * (xi - 0.5)).tan() / (0.5 * b).tan()),
        }
    }
}

/// Root of an increasing function `f` on `[lo, hi]` by bisection.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Largest explicit dissipation coefficient (reached at the far field).
const DISSIPATION: f64 = 0.5;
/// Weight of one area-smoothing pass, `dA_i <- (1 - w) dA_i + w (dA_{i-1} + dA_{i+1}) / 2`.
const AREA_SMOOTHING_WEIGHT: f64 = 0.5;
/// Area-smoothing passes at the far field (fewer nearer the wall, none on the first layer).
const AREA_SMOOTHING_PASSES: f64 = 20.0;

/// Largest marching sub-step as a fraction of the distance already marched.
const MAX_STEP_FRACTION: f64 = 0.25;
/// Marched distance (chords) over which the fronts relax toward equal arc-length spacing:
/// the non-uniform part of the distribution decays like `exp(-S / length)`.
const REDISTRIBUTION_LENGTH: f64 = 1.0;
/// One hyperbolic marching step from `front` (layer `j`) by height `h`.
fn march_layer(front: &[[f64; 2]], h: f64, j: usize, nj: usize) -> Vec<[f64; 2]> {
    let n = front.len();
    let at = |i: isize| front[i.rem_euclid(n as isize) as usize];
    let progress = j as f64 / nj as f64;
    let eps_e = if j == 0 {
        0.0
    } else {
        DISSIPATION * progress.sqrt()
    };
    let eps_i = 2.0 * eps_e;

    let mut length = Vec::with_capacity(n);
    let mut tangent = Vec::with_capacity(n);
    for i in 0..n as isize {
        let (prev, p, next) = (at(i - 1), at(i), at(i + 1));
        let forward = (next[0] - p[0]).hypot(next[1] - p[1]);
        let backward = (p[0] - prev[0]).hypot(p[1] - prev[1]);
        length.push(0.5 * (forward + backward));
        let t = ring_tangent(prev, p, next);
        let norm = t[0].hypot(t[1]);
        tangent.push([t[0] / norm, t[1] / norm]);
    }
    let mut area: Vec<f64> = length.iter().map(|&l| h * l).collect();
    let passes = if j == 0 {
        0
    } else {
        (AREA_SMOOTHING_PASSES * progress).ceil() as usize
    };
    for _ in 0..passes {
        let old = area.clone();
        for i in 0..n {
            let neighbours = old[(i + n - 1) % n] + old[(i + 1) % n];
            area[i] =
                (1.0 - AREA_SMOOTHING_WEIGHT) * old[i] + 0.5 * AREA_SMOOTHING_WEIGHT * neighbours;
        }
    }

    // orthogonal steps r_eta0 = (dA / |r_xi|) n
    let steps: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let [tx, ty] = tangent[i];
            let step = area[i] / length[i];
            [-ty * step, tx * step]
        })
        .collect();
    let mut lower = Vec::with_capacity(n);
    let mut diag = Vec::with_capacity(n);
    let mut upper = Vec::with_capacity(n);
    let mut rhs = Vec::with_capacity(n);
    let eye = Matrix2::identity();
    for i in 0..n {
        let [tx, ty] = tangent[i];
        let (xx, yx) = (length[i] * tx, length[i] * ty);
        let [xe, ye] = steps[i];
        let l2 = length[i] * length[i];
        let c11 = (xx * xe - yx * ye) / l2;
        let c12 = (xx * ye + yx * xe) / l2;
        let c = Matrix2::new(c11, c12, c12, -c11);
        lower.push(-0.5 * c - eps_i * eye);
        diag.push((1.0 + 2.0 * eps_i) * eye);
        upper.push(0.5 * c - eps_i * eye);
        let (prev, next) = (steps[(i + n - 1) % n], steps[(i + 1) % n]);
        rhs.push(Vector2::new(
            xe + eps_e * (next[0] - 2.0 * xe + prev[0]),
            ye + eps_e * (next[1] - 2.0 * ye + prev[1]),
        ));
    }
    let increment = if j == 0 {
        rhs.clone()
    } else {
        solve_periodic_block_tridiagonal(&lower, &diag, &upper, &rhs)
    };
    front
        .iter()
        .zip(&increment)
        .map(|(p, d)| [p[0] + d[0], p[1] + d[1]])
        .collect()
}

/// Solves the periodic block-tridiagonal system
/// `lower_i x_{i-1} + diag_i x_i + upper_i x_{i+1} = rhs_i` (indices modulo n, n >= 3) by
/// eliminating `x_0`: `x_i = p_i + Q_i x_0` from the open system on `1..n`, then row 0 for `x_0`.
/// A singular pivot block (not met in practice: the diagonal is `(1 + 2 eps_i) I`) contributes a
/// zero instead of a panic; a grid damaged that way is caught by [`check_cells`].
fn solve_periodic_block_tridiagonal(
    lower: &[Matrix2<f64>],
    diag: &[Matrix2<f64>],
    upper: &[Matrix2<f64>],
    rhs: &[Vector2<f64>],
) -> Vec<Vector2<f64>> {
    let n = rhs.len();
    let m = n - 1;
    let zero = Matrix2::zeros();
    // unknowns 1..n-1 stored at k = i - 1; right-hand sides [d | coupling to x_0]
    let mut d: Vec<Matrix2x3<f64>> = (1..n)
        .map(|i| {
            let coupling = if i == 1 {
                -lower[1]
            } else if i == n - 1 {
                -upper[n - 1]
            } else {
                zero
            };
            Matrix2x3::from_columns(&[rhs[i], coupling.column(0).into(), coupling.column(1).into()])
        })
        .collect();
    let mut b: Vec<Matrix2<f64>> = (1..n).map(|i| diag[i]).collect();
    for k in 1..m {
        let i = k + 1;
        let inv = b[k - 1].try_inverse().unwrap_or(zero);
        let w = lower[i] * inv;
        b[k] -= w * upper[i - 1];
        let prev = d[k - 1];
        d[k] -= w * prev;
    }
    let mut sol = vec![Matrix2x3::zeros(); m];
    sol[m - 1] = b[m - 1].try_inverse().unwrap_or(zero) * d[m - 1];
    for k in (0..m - 1).rev() {
        let i = k + 1;
        sol[k] = b[k].try_inverse().unwrap_or(zero) * (d[k] - upper[i] * sol[k + 1]);
    }
    let split = |s: &Matrix2x3<f64>| {
        (
            Vector2::new(s[(0, 0)], s[(1, 0)]),
            Matrix2::new(s[(0, 1)], s[(0, 2)], s[(1, 1)], s[(1, 2)]),
        )
    };
    let (p1, q1) = split(&sol[0]);
    let (pl, ql) = split(&sol[m - 1]);
    let system = diag[0] + lower[0] * ql + upper[0] * q1;
    let x0 = system.try_inverse().unwrap_or(zero) * (rhs[0] - lower[0] * pl - upper[0] * p1);
    let mut x = Vec::with_capacity(n);
    x.push(x0);
    x.extend(sol.iter().map(|s| {
        let (p, q) = split(s);
        p + q * x0
    }));
    x
}

/// Slides the nodes of a closed front along it (piecewise linear) so that their normalised
/// arc-length positions become `(1 - w) sigma_i + w i / n`, `sigma_i` the current ones; node 0
/// stays in place.
fn redistribute(front: &[[f64; 2]], w: f64) -> Vec<[f64; 2]> {
    let n = front.len();
    let mut cumulative = Vec::with_capacity(n + 1);
    cumulative.push(0.0);
    for i in 0..n {
        let (a, b) = (front[i], front[(i + 1) % n]);
        cumulative.push(cumulative[i] + (b[0] - a[0]).hypot(b[1] - a[1]));
    }
    let total = cumulative[n];
    let mut segment = 0;
    (0..n)
        .map(|i| {
            let target = (1.0 - w) * cumulative[i] + w * total * i as f64 / n as f64;
            while segment + 1 < n && cumulative[segment + 1] < target {
                segment += 1;
            }
            let (a, b) = (front[segment], front[(segment + 1) % n]);
            let span = cumulative[segment + 1] - cumulative[segment];
            let t = if span > 0.0 {
                ((target - cumulative[segment]) / span).clamp(0.0, 1.0)
            } else {
                0.0
            };
            [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
        })
        .collect()
}

/// Projects the outer ring radially onto the far-field circle and blends the shift inward with
/// weight `((S_j - S_1) / (S_nj - S_1))^2` (zero on the first layer).
fn blend_to_far_field(grid: &mut Grid, distance: &[f64], radius: f64) {
    let (ni, nj) = (grid.ni, grid.nj);
    let [cx, cy] = FAR_FIELD_CENTRE;
    let (first, total) = (distance[1], distance[nj]);
    for i in 0..ni {
        let k = nj * ni + i;
        let (dx, dy) = (grid.x[k] - cx, grid.y[k] - cy);
        let r = dx.hypot(dy);
        let shift = [
            cx + radius * dx / r - grid.x[k],
            cy + radius * dy / r - grid.y[k],
        ];
        for (j, s) in distance.iter().enumerate().skip(1) {
            let w = ((s - first) / (total - first)).powi(2);
            grid.x[j * ni + i] += w * shift[0];
            grid.y[j * ni + i] += w * shift[1];
        }
    }
}

/// Makes the grid exactly symmetric about `y = 0`: node `ni - i` is the mirror of node `i`, nodes
/// 0 (trailing-edge line) and `ni / 2` (leading-edge line) lie on the axis.
fn symmetrise(grid: &mut Grid) {
    let ni = grid.ni;
    for j in 0..=grid.nj {
        let row = j * ni;
        for i in 1..ni / 2 {
            let (a, b) = (row + i, row + ni - i);
            let x = 0.5 * (grid.x[a] + grid.x[b]);
            let y = 0.5 * (grid.y[a] - grid.y[b]);
            grid.x[a] = x;
            grid.x[b] = x;
            grid.y[a] = y;
            grid.y[b] = -y;
        }
        grid.y[row] = 0.0;
        grid.y[row + ni / 2] = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretching_hits_both_end_spacings() {
        let s = two_sided_stretching(150, 0.002, 0.003);
        assert!((s[1] - 0.002).abs() < 1e-12);
        assert!((1.0 - s[149] - 0.003).abs() < 1e-12);
        assert!(s.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(s[0], 0.0);
        assert!((s[150] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn layer_heights_sum_to_the_distance() {
        let h = layer_heights(0.002, 100, 49.7);
        assert!((h.iter().sum::<f64>() - 49.7).abs() < 1e-9);
        assert_eq!(h[0], 0.002);
    }

    #[test]
    fn periodic_solver_solves() {
        let n = 7;
        let lower: Vec<_> = (0..n)
            .map(|i| Matrix2::new(0.3, -0.1 * i as f64, 0.2, 0.1))
            .collect();
        let diag: Vec<_> = (0..n)
            .map(|i| Matrix2::new(3.0, 0.1, -0.2, 2.5 + 0.1 * i as f64))
            .collect();
        let upper: Vec<_> = (0..n)
            .map(|i| Matrix2::new(-0.4, 0.2, 0.05 * i as f64, 0.3))
            .collect();
        let rhs: Vec<_> = (0..n)
            .map(|i| Vector2::new(i as f64, 1.0 - i as f64))
            .collect();
        let x = solve_periodic_block_tridiagonal(&lower, &diag, &upper, &rhs);
        for i in 0..n {
            let r = lower[i] * x[(i + n - 1) % n] + diag[i] * x[i] + upper[i] * x[(i + 1) % n];
            assert!((r - rhs[i]).norm() < 1e-12);
        }
    }

    #[test]
    fn arc_length_inversion_is_consistent() {
        let section = NacaSection::new(0.12, TrailingEdge::Sharp).unwrap();
        let table = SurfaceTable::new(&section, 1.0);
        for &s in &[0.001, 0.01, 0.3, 0.9, 1.0] {
            let u = table.parameter_at(s);
            // independent composite quadrature on a finer, non-aligned partition
            let n = 3001;
            let fine: f64 = (0..n)
                .map(|k| {
                    arc(
                        &section,
                        1.0,
                        u * k as f64 / n as f64,
                        u * (k + 1) as f64 / n as f64,
                    )
                })
                .sum();
            assert!((fine - s).abs() < 1e-12, "s = {s}: {fine}");
        }
    }
}
