//! A section from coordinate points: a parametric cubic spline in chord length, in the unit-chord
//! frame, as a [`ClosedSurface`].
//!
//! The spline interpolates `x(t)` and `y(t)` through the points with `t` the cumulative distance
//! between them (chord-length parametrisation), not-a-knot at both ends (the third derivative
//! is continuous across the second and the last-but-one knot), so the error is of fourth order
//! in the spacing up to the trailing edge, where a natural end (zero curvature) would impose a
//! second-order error. The system for the second derivatives is tridiagonal after the two
//! not-a-knot rows are eliminated, and diagonally dominant, solved by the Thomas algorithm. No
//! spline crate is used: the cubic-spline crates looked at offer natural ends only or have had
//! no release since 2021, and the solve is thirty lines.

use std::path::Path;

use super::GridError;
use super::coordinates::SectionCoordinates;
use super::surface::ClosedSurface;

/// An airfoil section through coordinate points, scaled to unit chord, rotated so the chord is
/// the x axis (the angle of attack is measured from it), leading edge at `(0, 0)`, trailing edge
/// at `(1, 0)`.
///
/// The trailing edge is the midpoint of the first and the last point, the leading edge the
/// point of the spline farthest from it. The parameter is that of [`ClosedSurface`] and of
/// [`super::NacaSection`]: `u = -1` the trailing edge along the lower surface, `u = 0` the
/// leading edge, `u = 1` the trailing edge along the upper surface. With `w = (1 + u) / 2` the
/// chord-length parameter is `t = T w / (w + k (1 - w))`, `k = (T - t_LE) / t_LE`, `T` the
/// length round the points: a smooth increasing map with `t(0) = t_LE`, the identity for a
/// symmetric section.
///
/// **Blunt trailing edge.** The surface must be closed at the trailing edge (the conformal map
/// opens a wedge there). A blunt trailing edge (first and last points apart by the gap `g`) is
/// closed by moving every point by `(m - p_first) (1 - 2 t / T)`, `m` the midpoint of the ends,
/// `t` the chord-length position: each end moves to `m`, the points half-way round do not move.
/// The displacement is linear in arc length, the gentlest closure: it turns the surfaces by
/// about `g / T` radians (0.07 degrees for the 0.25 % gap of the original NACA 0012) and leaves
/// the trailing edge, the leading edge and the chord where they were.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateSection {
    name: String,
    spline: Spline,
    leading_edge: [f64; 2],
    axis: [f64; 2],
    chord: f64,
    t_le: f64,
    gap: f64,
}

impl CoordinateSection {
    /// Reads the coordinate file at `path` (see [`SectionCoordinates`]) and builds its section.
    pub fn read(path: &Path) -> Result<Self, GridError> {
        Ok(Self::new(&SectionCoordinates::read(path)?))
    }

    /// The section through validated coordinates.
    pub fn new(coordinates: &SectionCoordinates) -> Self {
        // The surface order of ClosedSurface: lower trailing edge first.
        let mut points: Vec<[f64; 2]> = coordinates.points().iter().rev().copied().collect();
        let n = points.len();
        let (first, last) = (points[0], points[n - 1]);
        let te = [0.5 * (first[0] + last[0]), 0.5 * (first[1] + last[1])];
        let shift = [te[0] - first[0], te[1] - first[1]];
        let lengths = chord_lengths(&points);
        let total = lengths[n - 1];
        for (p, t) in points.iter_mut().zip(&lengths) {
            let f = 1.0 - 2.0 * t / total;
            p[0] += shift[0] * f;
            p[1] += shift[1] * f;
        }
        let spline = Spline::new(chord_lengths(&points), points);
        let t_le = spline.farthest_from(te);
        let leading_edge = spline.point(t_le);
        let d = [te[0] - leading_edge[0], te[1] - leading_edge[1]];
        let chord = d[0].hypot(d[1]);
        Self {
            name: coordinates.name().to_string(),
            spline,
            leading_edge,
            axis: [d[0] / chord, d[1] / chord],
            chord,
            t_le,
            gap: (2.0 * shift[0]).hypot(2.0 * shift[1]) / chord,
        }
    }

    /// The name line of the file.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The leading edge in the frame and units of the points.
    pub fn leading_edge(&self) -> [f64; 2] {
        self.leading_edge
    }

    /// The chord in the units of the points.
    pub fn chord(&self) -> f64 {
        self.chord
    }

    /// The angle of the chord line (leading to trailing edge) in the frame of the points, in
    /// radians, counter-clockwise from the x axis.
    pub fn chord_angle(&self) -> f64 {
        self.axis[1].atan2(self.axis[0])
    }

    /// The trailing-edge gap of the points before the closure, in chords (zero if sharp).
    pub fn trailing_edge_gap(&self) -> f64 {
        self.gap
    }

    /// `w = (1 + u) / 2`, the chord-length parameter `t(u)` and `dt / du`.
    fn parameter(&self, u: f64) -> (f64, f64) {
        let total = self.spline.total();
        let k = (total - self.t_le) / self.t_le;
        let w = 0.5 * (1.0 + u.clamp(-1.0, 1.0));
        let q = w + k * (1.0 - w);
        (total * w / q, 0.5 * total * k / (q * q))
    }

    /// The vector `d` in the unit-chord frame (rotated and scaled, not translated).
    fn to_frame(&self, d: [f64; 2]) -> [f64; 2] {
        let [a, b] = self.axis;
        [
            (d[0] * a + d[1] * b) / self.chord,
            (a * d[1] - b * d[0]) / self.chord,
        ]
    }
}

impl ClosedSurface for CoordinateSection {
    fn surface_point(&self, u: f64) -> [f64; 2] {
        let p = self.spline.point(self.parameter(u).0);
        self.to_frame([p[0] - self.leading_edge[0], p[1] - self.leading_edge[1]])
    }

    fn surface_derivative(&self, u: f64) -> [f64; 2] {
        let (t, dt) = self.parameter(u);
        let d = self.spline.derivative(t);
        self.to_frame([d[0] * dt, d[1] * dt])
    }
}

/// Cumulative distances from the first point.
fn chord_lengths(points: &[[f64; 2]]) -> Vec<f64> {
    let mut t = 0.0;
    let mut lengths = vec![0.0];
    for w in points.windows(2) {
        t += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        lengths.push(t);
    }
    lengths
}

/// A not-a-knot cubic spline `r(t)` through `points` at the increasing `knots` (at least four).
#[derive(Debug, Clone, PartialEq)]
struct Spline {
    knots: Vec<f64>,
    points: Vec<[f64; 2]>,
    /// `r''` at the knots.
    second: Vec<[f64; 2]>,
}

/// One interval of the spline, as [`Spline::segment`] returns it.
#[derive(Debug, Clone, Copy)]
struct Segment {
    h: f64,
    a: f64,
    b: f64,
    p: [f64; 2],
    q: [f64; 2],
    mp: [f64; 2],
    mq: [f64; 2],
}

impl Spline {
    fn new(knots: Vec<f64>, points: Vec<[f64; 2]>) -> Self {
        let n = knots.len();
        let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
        let slope = |i: usize, k: usize| (points[i + 1][k] - points[i][k]) / h[i];
        // Rows i = 1 ..= n - 2 of h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1] = rhs[i],
        // with M[0] and M[n-1] eliminated by the not-a-knot conditions
        // (M[1] - M[0]) / h[0] = (M[2] - M[1]) / h[1] and its mirror at the end.
        let m = n - 2;
        let mut sub = vec![0.0; m];
        let mut diag = vec![0.0; m];
        let mut sup = vec![0.0; m];
        let mut rhs = vec![[0.0; 2]; m];
        for r in 0..m {
            let i = r + 1;
            sub[r] = h[i - 1];
            diag[r] = 2.0 * (h[i - 1] + h[i]);
            sup[r] = h[i];
            rhs[r] = [0, 1].map(|k| 6.0 * (slope(i, k) - slope(i - 1, k)));
        }
        let (h0, h1) = (h[0], h[1]);
        diag[0] = (h0 + h1) * (h0 + 2.0 * h1) / h1;
        sup[0] = (h1 - h0) * (h1 + h0) / h1;
        let (a, b) = (h[n - 3], h[n - 2]);
        sub[m - 1] = (a - b) * (a + b) / a;
        diag[m - 1] = (a + b) * (2.0 * a + b) / a;
        for r in 1..m {
            let f = sub[r] / diag[r - 1];
            diag[r] -= f * sup[r - 1];
            rhs[r] = [0, 1].map(|k| rhs[r][k] - f * rhs[r - 1][k]);
        }
        let mut inner = vec![[0.0; 2]; m];
        inner[m - 1] = rhs[m - 1].map(|v| v / diag[m - 1]);
        for r in (0..m - 1).rev() {
            inner[r] = [0, 1].map(|k| (rhs[r][k] - sup[r] * inner[r + 1][k]) / diag[r]);
        }
        let first = [0, 1].map(|k| ((h0 + h1) * inner[0][k] - h0 * inner[1][k]) / h1);
        let last = [0, 1].map(|k| ((a + b) * inner[m - 1][k] - b * inner[m - 2][k]) / a);
        let mut second = vec![first];
        second.extend(inner);
        second.push(last);
        Self {
            knots,
            points,
            second,
        }
    }

    fn total(&self) -> f64 {
        self.knots[self.knots.len() - 1]
    }

    /// The interval holding `t`: its length `h`, the weights `A = (t[i+1] - t) / h` and
    /// `B = 1 - A`, its end points and their second derivatives.
    fn segment(&self, t: f64) -> Segment {
        let n = self.knots.len();
        let i = self.knots.partition_point(|&k| k <= t).clamp(1, n - 1) - 1;
        let h = self.knots[i + 1] - self.knots[i];
        let b = (t - self.knots[i]) / h;
        Segment {
            h,
            a: 1.0 - b,
            b,
            p: self.points[i],
            q: self.points[i + 1],
            mp: self.second[i],
            mq: self.second[i + 1],
        }
    }

    fn point(&self, t: f64) -> [f64; 2] {
        let Segment {
            h,
            a,
            b,
            p,
            q,
            mp,
            mq,
        } = self.segment(t);
        [0, 1].map(|k| {
            a * p[k] + b * q[k] + ((a * a * a - a) * mp[k] + (b * b * b - b) * mq[k]) * h * h / 6.0
        })
    }

    fn derivative(&self, t: f64) -> [f64; 2] {
        let Segment {
            h,
            a,
            b,
            p,
            q,
            mp,
            mq,
        } = self.segment(t);
        [0, 1].map(|k| {
            (q[k] - p[k]) / h
                + ((1.0 - 3.0 * a * a) * mp[k] + (3.0 * b * b - 1.0) * mq[k]) * h / 6.0
        })
    }

    /// The parameter of the point of the curve farthest from `target` near the farthest knot:
    /// bisection on the sign of `(r - target) . r'`, the derivative of half the squared distance.
    fn farthest_from(&self, target: [f64; 2]) -> f64 {
        let outward = |t: f64| {
            let (p, d) = (self.point(t), self.derivative(t));
            (p[0] - target[0]) * d[0] + (p[1] - target[1]) * d[1]
        };
        let distance = |p: &[f64; 2]| (p[0] - target[0]).hypot(p[1] - target[1]);
        let k = (0..self.points.len()).fold(0, |best, i| {
            if distance(&self.points[i]) > distance(&self.points[best]) {
                i
            } else {
                best
            }
        });
        let (mut lo, mut hi) = if outward(self.knots[k]) > 0.0 {
            (self.knots[k], self.knots[k + 1])
        } else {
            (self.knots[k - 1], self.knots[k])
        };
        loop {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                return mid;
            }
            if outward(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::conformal::{SquareGridParams, generate};
    use crate::geometry::coordinates::format_selig;
    use crate::geometry::surface::assert_derivative_is_the_central_difference;
    use crate::geometry::{Airfoil, NacaDesignation, NacaSection, TrailingEdge};

    fn naca0012() -> NacaSection {
        NacaSection::new(0.12, TrailingEdge::Sharp).unwrap()
    }

    fn shipped(text: &str) -> CoordinateSection {
        CoordinateSection::new(&SectionCoordinates::parse(text, Path::new("naca0012.dat")).unwrap())
    }

    fn selig_section() -> CoordinateSection {
        shipped(include_str!("../../models/sections/naca0012.dat"))
    }

    fn section_of(points: &[[f64; 2]]) -> CoordinateSection {
        let text = format_selig("test", points);
        CoordinateSection::new(&SectionCoordinates::parse(&text, Path::new("t.dat")).unwrap())
    }

    /// 201 parameters, uniform in `[-1, 1]`.
    fn parameters() -> impl Iterator<Item = f64> {
        (0..=200).map(|i| -1.0 + i as f64 / 100.0)
    }

    fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    /// Distance of `p` from the analytic surface: the foot point by Gauss-Newton steps in the
    /// analytic parameter from `sign(y) sqrt(x)`.
    fn distance_to_naca(naca: &NacaSection, p: [f64; 2]) -> f64 {
        let mut v = p[0].max(0.0).sqrt().copysign(p[1]);
        for _ in 0..50 {
            let (q, d) = (naca.surface_point(v), naca.surface_derivative(v));
            v += ((p[0] - q[0]) * d[0] + (p[1] - q[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]);
        }
        distance(p, naca.surface_point(v))
    }

    #[test]
    fn selig_and_lednicer_files_give_the_same_surface() {
        let selig = selig_section();
        let lednicer = shipped(include_str!("../../models/sections/naca0012_lednicer.dat"));
        for u in parameters() {
            assert_eq!(selig.surface_point(u), lednicer.surface_point(u), "u = {u}");
            assert_eq!(selig.surface_derivative(u), lednicer.surface_derivative(u));
        }
    }

    /// The spline through the 129 points of the shipped file (eight decimals) against the
    /// equation it was written from: 4.0e-7 chords at most (measured). The bound leaves room.
    #[test]
    fn section_from_the_file_lies_on_the_analytic_naca0012() {
        let (naca, section) = (naca0012(), selig_section());
        let worst = parameters()
            .map(|u| distance_to_naca(&naca, section.surface_point(u)))
            .fold(0.0, f64::max);
        assert!(worst < 2e-5, "{worst:e}");
    }

    #[test]
    fn chord_is_one_with_the_leading_edge_at_the_origin() {
        let section = selig_section();
        let le = section.surface_point(0.0);
        assert!(le[0].abs() < 1e-15 && le[1].abs() < 1e-15, "{le:?}");
        for u in [-1.0, 1.0] {
            assert!(distance(section.surface_point(u), [1.0, 0.0]) < 1e-15);
        }
        // No surface point lies farther from the trailing edge than the leading edge.
        for u in parameters() {
            assert!(distance(section.surface_point(u), [1.0, 0.0]) <= 1.0 + 1e-15);
        }
        assert_eq!(section.trailing_edge_gap(), 0.0);
    }

    /// The frame is the chord's: the points scaled by 3, turned by 10 degrees and moved give the
    /// same section to round-off.
    #[test]
    fn scaled_turned_and_moved_points_give_the_same_section() {
        let points = naca0012().cosine_spaced_points(64);
        let (s, c) = 10.0_f64.to_radians().sin_cos();
        let moved: Vec<[f64; 2]> = points
            .iter()
            .map(|p| {
                [
                    3.0 * (c * p[0] - s * p[1]) - 2.0,
                    3.0 * (s * p[0] + c * p[1]) + 0.5,
                ]
            })
            .collect();
        let (a, b) = (section_of(&points), section_of(&moved));
        let worst = parameters()
            .map(|u| distance(a.surface_point(u), b.surface_point(u)))
            .fold(0.0, f64::max);
        assert!(worst < 1e-7, "{worst:e}");
    }

    #[test]
    fn surface_derivative_matches_central_difference() {
        assert_derivative_is_the_central_difference(
            &selig_section(),
            &[-0.9, -0.4, -0.01, 0.0, 0.02, 0.5, 0.97],
        );
    }

    /// A blunt trailing edge (the NACA 0012 opened by 0.2 % chord, linearly in x) is closed at
    /// the midpoint of its ends; the surface moves 1.5e-5 chords at most from the sharp one
    /// (measured, at the same parameter), within half the gap.
    #[test]
    fn blunt_trailing_edge_is_closed_at_the_midpoint() {
        let points = naca0012().cosine_spaced_points(64);
        let opened: Vec<[f64; 2]> = points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let side = if i <= 64 { 1.0 } else { -1.0 };
                [p[0], p[1] + side * 0.001 * p[0]]
            })
            .collect();
        let (sharp, blunt) = (section_of(&points), section_of(&opened));
        assert!((blunt.trailing_edge_gap() - 0.002).abs() < 1e-8);
        for u in [-1.0, 1.0] {
            assert!(distance(blunt.surface_point(u), [1.0, 0.0]) < 1e-15);
        }
        let worst = parameters()
            .map(|u| distance(blunt.surface_point(u), sharp.surface_point(u)))
            .fold(0.0, f64::max);
        assert!(worst <= 0.001, "{worst:e}");
    }

    /// The cambered 2412 from its equations (129 points) passes the checks, with no tolerance at
    /// the nose; the point farthest from its trailing edge lies ahead of and above the origin of
    /// the equations, so its chord is longer and turned: measured (-7.6e-5, 1.56e-3), chord
    /// 1 + 7.7e-5, angle -0.0894 degrees (a leading-edge circle of radius 0.0159 centred on the
    /// mean line of slope 0.1 puts it at (-8e-5, 1.6e-3)).
    #[test]
    fn naca2412_chord_runs_from_its_farthest_point() {
        let d = NacaDesignation::parse("2412").unwrap();
        let Ok(Airfoil::Cambered(naca)) = Airfoil::naca(d, TrailingEdge::Sharp) else {
            panic!("2412 is cambered");
        };
        let section = section_of(&naca.cosine_spaced_points(64));
        let (le, chord, angle) = (
            section.leading_edge(),
            section.chord(),
            section.chord_angle(),
        );
        eprintln!(
            "2412: LE {le:?}, chord {chord}, angle {} deg",
            angle.to_degrees()
        );
        assert!(distance(le, [0.0, 0.0]) < 2e-3);
        assert!(distance(section.surface_point(0.0), [0.0, 0.0]) < 1e-15);
    }

    /// The conformal generator takes the section from the file: its wall nodes lie on the
    /// analytic surface. They sit up to 5.1e-4 chords (measured) along it from those of the
    /// analytic section's grid, because the map is built from the leading-edge radius, which the
    /// spline gives as 0.01530 against 0.01573 (the spacing round the nose is a quarter of the
    /// radius), while the trailing-edge angle agrees to 0.002 degrees.
    #[test]
    fn conformal_grid_of_the_file_has_its_wall_on_the_analytic_section() {
        let params = SquareGridParams {
            n: 64,
            ..SquareGridParams::default()
        };
        let naca = naca0012();
        let file = generate(&selig_section(), &params).unwrap();
        let exact = generate(&naca, &params).unwrap();
        let (mut off_surface, mut shift) = (0.0_f64, 0.0_f64);
        for i in 0..64 {
            off_surface = off_surface.max(distance_to_naca(&naca, file.node(i, 0)));
            shift = shift.max(distance(file.node(i, 0), exact.node(i, 0)));
        }
        assert!(off_surface < 2e-5, "{off_surface:e}");
        assert!(shift < 1e-3, "{shift:e}");
    }
}
