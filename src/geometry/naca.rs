//! NACA four-digit sections, unit chord, leading edge at `(0, 0)`, trailing edge at `(1, 0)`:
//! the symmetric `00tt` ([`NacaSection`]) as a parametrised surface, the cambered `mptt`
//! ([`NacaFourDigit`]) as points.
//!
//! The half-thickness of the original NACA four-digit equation (Abbott and von Doenhoff,
//! *Theory of Wing Sections*, 1959, eq. 6.2; Jacobs, Ward and Pinkerton, NACA Report 460, 1933) is
//!
//! ```text
//! y_t(x) = 5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 + a4 x^4)
//! ```
//!
//! with `t` the thickness in chords. Two trailing-edge variants:
//!
//! - [`TrailingEdge::Sharp`] (project default): `a4 = -0.1015`, the original equation. It does not
//!   vanish at `x = 1` (`y_t(1) = 0.00126` for `t = 0.12`) but closes at
//!   `x_c = 1.008930411365...`, where the bracket is zero. The root does not depend on `t`. The
//!   curve is extended to `x_c` and then scaled uniformly (x and y) by `1 / x_c` so the chord is
//!   exactly 1: `y(x) = y_t(x_c x) / x_c`. The thickness ratio is therefore `t / x_c` (0.11894 for
//!   the 0012), maximum at `x = 0.2998 / x_c`. This is the geometry of Vassberg and Jameson
//!   (2010) rescaled; see `shared/reference/README.md`.
//! - [`TrailingEdge::Closed`]: `a4 = -0.1036`, the common modification that closes at `x = 1`
//!   exactly with nearly the same shape; thickness ratio `t` at `x = 0.30`.
//!
//! For the grid generator the surface is parametrised by `u` in `[-1, 1]` with `x = u^2`, the
//! lower surface for `u < 0` and the upper for `u > 0`: `(x, y) = (u^2, sign(u) y(u^2))`. In `u`
//! the square root at the leading edge becomes linear, so the curve is smooth in `u` with a
//! non-zero tangent everywhere, including the leading edge.

use super::GridError;

/// Coefficients of the bracket of the NACA four-digit thickness equation for
/// `sqrt(x), x, x^2, x^3` (the `x^4` coefficient depends on the trailing edge).
const A0: f64 = 0.2969;
const A1: f64 = -0.1260;
const A2: f64 = -0.3516;
const A3: f64 = 0.2843;

/// How the trailing edge of a four-digit section is closed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrailingEdge {
    /// Original equation (`x^4` coefficient `-0.1015`), extended to its sharp closure at
    /// `x = 1.008930411365` and scaled uniformly to unit chord. The project default.
    #[default]
    Sharp,
    /// Modified equation with `x^4` coefficient `-0.1036`, which closes at `x = 1` exactly.
    Closed,
}

impl TrailingEdge {
    /// The `x^4` coefficient of the thickness bracket: `-0.1015` (sharp) or `-0.1036` (closed).
    pub fn x4_coefficient(self) -> f64 {
        match self {
            Self::Sharp => -0.1015,
            Self::Closed => -0.1036,
        }
    }
}

/// A symmetric NACA four-digit section `00tt` of unit chord.
///
/// See the module documentation for the formula and the two trailing-edge variants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NacaSection {
    thickness: f64,
    trailing_edge: TrailingEdge,
    closure: f64,
}

impl NacaSection {
    /// Largest thickness accepted, in chords (the equation is meaningless well before 1).
    pub const MAX_THICKNESS: f64 = 0.4;

    /// A section of thickness `thickness` (in chords, as the `tt` digits / 100 of the designation,
    /// in `(0, 0.4]`).
    pub fn new(thickness: f64, trailing_edge: TrailingEdge) -> Result<Self, GridError> {
        if !(thickness.is_finite() && thickness > 0.0 && thickness <= Self::MAX_THICKNESS) {
            return Err(GridError::InvalidParameter {
                field: "thickness",
                value: thickness.to_string(),
                allowed: "the section thickness must be finite, > 0 and <= 0.4 chords",
            });
        }
        let closure = match trailing_edge {
            TrailingEdge::Sharp => sharp_closure(),
            TrailingEdge::Closed => 1.0,
        };
        Ok(Self {
            thickness,
            trailing_edge,
            closure,
        })
    }

    /// Parses a four-digit designation such as `"0012"` (optionally prefixed `"NACA"`, with or
    /// without a space). Only symmetric sections (`00tt`, first two digits zero) are accepted;
    /// `tt` is the thickness in percent of chord and must be at least 01.
    pub fn from_designation(
        designation: &str,
        trailing_edge: TrailingEdge,
    ) -> Result<Self, GridError> {
        let invalid = |message: &str| GridError::InvalidDesignation {
            designation: designation.to_string(),
            message: message.to_string(),
        };
        let digits = designation_digits(designation);
        if digits.len() != 4 || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return Err(invalid(
                "expected a NACA four-digit designation of four decimal digits, e.g. \"0012\"",
            ));
        }
        if !digits.starts_with("00") {
            return Err(invalid(
                "only symmetric sections are supported: the camber digits (first two) must be \
                 \"00\", e.g. \"0012\"",
            ));
        }
        let percent: u32 = digits[2..]
            .parse()
            .map_err(|_| invalid("the thickness digits are not a number"))?;
        if percent == 0 {
            return Err(invalid("the thickness digits must be at least 01"));
        }
        Self::new(f64::from(percent) / 100.0, trailing_edge)
    }

    /// Thickness parameter `t` of the designation, in chords (0.12 for the 0012). For the sharp
    /// variant the actual thickness ratio is `t / closure_x()`.
    pub fn thickness(&self) -> f64 {
        self.thickness
    }

    /// The trailing-edge variant.
    pub fn trailing_edge(&self) -> TrailingEdge {
        self.trailing_edge
    }

    /// Where the unscaled equation closes: `1.008930411365` for [`TrailingEdge::Sharp`]
    /// (independent of thickness), `1` for [`TrailingEdge::Closed`]. This is the chord of the
    /// unscaled section in the units of the equation.
    pub fn closure_x(&self) -> f64 {
        self.closure
    }

    /// Half-thickness `y(x)` of the unit-chord section, for `x` in `[0, 1]` (zero outside):
    /// `y(x) = y_t(x_c x) / x_c` with `x_c = closure_x()`. Exactly zero at `x = 0` and `x = 1`.
    pub fn half_thickness(&self, x: f64) -> f64 {
        if !(x > 0.0 && x < 1.0) {
            return 0.0;
        }
        self.scaled_bracket(x.sqrt())
    }

    /// Surface point at parameter `u` in `[-1, 1]` (clamped): `(u^2, sign(u) y(u^2))`. `u = -1` is
    /// the trailing edge reached along the lower surface, `u = 0` the leading edge, `u = 1` the
    /// trailing edge along the upper surface.
    pub fn surface_point(&self, u: f64) -> [f64; 2] {
        let u = u.clamp(-1.0, 1.0);
        let w = u.abs();
        let y = if w >= 1.0 {
            0.0
        } else {
            self.scaled_bracket(w)
        };
        [u * u, y.copysign(u)]
    }

    /// Derivative `d(x, y)/du` of [`Self::surface_point`]; never zero on `[-1, 1]`.
    pub fn surface_derivative(&self, u: f64) -> [f64; 2] {
        let u = u.clamp(-1.0, 1.0);
        let w = u.abs();
        // y(w) = (5t / x_c) p(v), v = sqrt(x_c) w, p(v) = A0 v + A1 v^2 + A2 v^4 + A3 v^6 + a4 v^8;
        // d(sign(u) y(|u|))/du = y'(|u|) for either sign.
        let s = self.closure.sqrt();
        let v = s * w;
        let a4 = self.trailing_edge.x4_coefficient();
        let v2 = v * v;
        let dp = A0 + v * (2.0 * A1 + v2 * (4.0 * A2 + v2 * (6.0 * A3 + v2 * 8.0 * a4)));
        [2.0 * u, 5.0 * self.thickness / self.closure * s * dp]
    }

    /// `2 intervals + 1` surface points in Selig order (trailing edge, upper surface, leading
    /// edge, lower surface, trailing edge), `intervals + 1` per surface at cosine spacing in x,
    /// `x_k = (1 - cos(pi k / intervals)) / 2`: at `u = sin(pi k / (2 intervals))`, since
    /// `x = u^2`. The two surfaces are mirror images to the bit.
    pub fn cosine_spaced_points(&self, intervals: usize) -> Vec<[f64; 2]> {
        let u = |k: usize| (std::f64::consts::FRAC_PI_2 * k as f64 / intervals as f64).sin();
        let upper = (0..=intervals).rev().map(|k| self.surface_point(u(k)));
        let lower = (1..=intervals).map(|k| self.surface_point(-u(k)));
        upper.chain(lower).collect()
    }

    /// `y(w^2)` for `w` in `[0, 1)`, from the bracket in `v = sqrt(x_c) w`.
    fn scaled_bracket(&self, w: f64) -> f64 {
        let v = self.closure.sqrt() * w;
        let p = bracket(v, self.trailing_edge.x4_coefficient());
        (5.0 * self.thickness / self.closure * p).max(0.0)
    }
}

/// A cambered NACA four-digit section `mptt` of unit chord, as points (Abbott and von Doenhoff
/// 1959, section 6.4): the mean line
///
/// ```text
/// y_c = m / p^2 (2 p x - x^2)                       for x < p,
/// y_c = m / (1 - p)^2 (1 - 2 p + 2 p x - x^2)       for x >= p,
/// ```
///
/// with `m` the first digit / 100 and `p` the second / 10, and the thickness `y` of the
/// [`NacaSection`] of the last two digits laid off normal to it: `(x -+ y sin theta, y_c +- y
/// cos theta)`, `theta = atan(dy_c / dx)`, upper and lower. The leading and trailing edges of the
/// mean line are `(0, 0)` and `(1, 0)`; the point of the surface farthest from the trailing edge
/// (the leading edge of [`super::CoordinateSection`]) lies slightly off it for `m > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NacaFourDigit {
    camber: f64,
    position: f64,
    thickness: NacaSection,
}

/// The digits of a designation: `"NACA 2412"`, `"naca2412"` and `"2412"` give `"2412"`.
fn designation_digits(designation: &str) -> &str {
    let trimmed = designation.trim();
    trimmed
        .strip_prefix("NACA")
        .or_else(|| trimmed.strip_prefix("naca"))
        .unwrap_or(trimmed)
        .trim_start()
}

impl NacaFourDigit {
    /// Parses a designation such as `"2412"` (optionally prefixed `"NACA"`). The camber digit may
    /// be 0 only with the position digit 0 (a symmetric section), else both are 1 to 9.
    pub fn from_designation(
        designation: &str,
        trailing_edge: TrailingEdge,
    ) -> Result<Self, GridError> {
        let digits = designation_digits(designation);
        let invalid = |message: &str| GridError::InvalidDesignation {
            designation: designation.to_string(),
            message: message.to_string(),
        };
        if digits.len() != 4 || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return Err(invalid(
                "expected a NACA four-digit designation of four decimal digits, e.g. \"2412\"",
            ));
        }
        let digit = |k: usize| f64::from(digits.as_bytes()[k] - b'0');
        let (camber, position) = (digit(0) / 100.0, digit(1) / 10.0);
        if (camber == 0.0) != (position == 0.0) {
            return Err(invalid(
                "the camber digit (first) and its position (second) must be both zero or both \
                 non-zero",
            ));
        }
        let thickness =
            NacaSection::from_designation(&format!("00{}", &digits[2..]), trailing_edge)
                .map_err(|_| invalid("the thickness digits must be at least 01"))?;
        Ok(Self {
            camber,
            position,
            thickness,
        })
    }

    /// The mean line `y_c(x)` and its slope.
    pub fn mean_line(&self, x: f64) -> (f64, f64) {
        let (m, p) = (self.camber, self.position);
        if m == 0.0 {
            (0.0, 0.0)
        } else if x < p {
            (
                m / (p * p) * (2.0 * p * x - x * x),
                2.0 * m / (p * p) * (p - x),
            )
        } else {
            let q = (1.0 - p) * (1.0 - p);
            (
                m / q * (1.0 - 2.0 * p + 2.0 * p * x - x * x),
                2.0 * m / q * (p - x),
            )
        }
    }

    /// The points of [`NacaSection::cosine_spaced_points`] with the thickness laid off normal to
    /// the mean line, in Selig order.
    pub fn cosine_spaced_points(&self, intervals: usize) -> Vec<[f64; 2]> {
        self.thickness
            .cosine_spaced_points(intervals)
            .into_iter()
            .map(|[x, y]| {
                let (yc, slope) = self.mean_line(x);
                let (sin, cos) = slope.atan().sin_cos();
                [x - y * sin, yc + y * cos]
            })
            .collect()
    }
}

/// The thickness bracket as a polynomial in `v = sqrt(x)`:
/// `A0 v + A1 v^2 + A2 v^4 + A3 v^6 + a4 v^8`.
fn bracket(v: f64, a4: f64) -> f64 {
    let v2 = v * v;
    v * A0 + v2 * (A1 + v2 * (A2 + v2 * (A3 + v2 * a4)))
}

/// Closing point of the original (sharp) equation: the root near 1 of the bracket, by Newton's
/// method in `v = sqrt(x)` (converges in a few steps from `v = 1`).
fn sharp_closure() -> f64 {
    let a4 = TrailingEdge::Sharp.x4_coefficient();
    let mut v: f64 = 1.0;
    for _ in 0..50 {
        let v2 = v * v;
        let dp = A0 + v * (2.0 * A1 + v2 * (4.0 * A2 + v2 * (6.0 * A3 + v2 * 8.0 * a4)));
        let step = bracket(v, a4) / dp;
        v -= step;
        if step.abs() < 1e-16 {
            break;
        }
    }
    v * v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::conformal::assert_derivative_is_the_central_difference;

    #[test]
    fn zero_camber_four_digit_section_is_the_symmetric_one() {
        let naca = NacaSection::new(0.12, TrailingEdge::Sharp).unwrap();
        let four = NacaFourDigit::from_designation("NACA 0012", TrailingEdge::Sharp).unwrap();
        assert_eq!(four.cosine_spaced_points(16), naca.cosine_spaced_points(16));
    }

    /// The 2412 mean line peaks at 2 % chord at 40 % chord, continuous in value and slope there.
    #[test]
    fn naca2412_mean_line_has_its_maximum_camber_at_forty_percent() {
        let s = NacaFourDigit::from_designation("2412", TrailingEdge::Sharp).unwrap();
        let (below, above) = (s.mean_line(0.4 - 1e-12), s.mean_line(0.4));
        assert!((above.0 - 0.02).abs() < 1e-15 && above.1 == 0.0);
        assert!((below.0 - above.0).abs() < 1e-13 && below.1.abs() < 1e-12);
        assert_eq!(s.mean_line(0.0).0, 0.0);
        assert!(s.mean_line(1.0).0.abs() < 1e-17);
        for bad in ["2012", "0412", "24123", "24x2", "2400"] {
            assert!(
                NacaFourDigit::from_designation(bad, TrailingEdge::Sharp).is_err(),
                "{bad}"
            );
        }
    }

    #[test]
    fn sharp_closure_is_the_published_value() {
        assert!((sharp_closure() - 1.008930411365).abs() < 1e-12);
    }

    #[test]
    fn surface_derivative_matches_central_difference() {
        for te in [TrailingEdge::Sharp, TrailingEdge::Closed] {
            assert_derivative_is_the_central_difference(
                &NacaSection::new(0.12, te).unwrap(),
                &[-0.9, -0.5, -0.1, 0.05, 0.3, 0.7, 0.95],
            );
        }
    }
}
