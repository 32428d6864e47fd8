//! NACA sections, unit chord, leading edge at `(0, 0)`, trailing edge at `(1, 0)`: the
//! symmetric four-digit `00tt` ([`NacaSection`]), and the cambered four-digit `mptt` and
//! five-digit `LP0tt` ([`CamberedNaca`]), each a parametrised surface, named by a
//! [`NacaDesignation`].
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
use super::surface::ClosedSurface;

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

/// The parametrised surface of a symmetric section, for the grid generators.
impl ClosedSurface for NacaSection {
    fn surface_point(&self, u: f64) -> [f64; 2] {
        NacaSection::surface_point(self, u)
    }

    fn surface_derivative(&self, u: f64) -> [f64; 2] {
        NacaSection::surface_derivative(self, u)
    }

    fn is_symmetric(&self) -> bool {
        true
    }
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

/// A NACA designation: the symmetric and cambered four-digit sections `mptt` and the standard
/// five-digit sections `LPQtt` (Abbott and von Doenhoff 1959, sections 6.4 and 6.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NacaDesignation {
    /// `mptt`: maximum camber `m` percent of chord at `p` tenths (both zero for a symmetric
    /// section), thickness `tt` percent.
    FourDigit {
        /// `m`, percent of chord.
        camber: u8,
        /// `p`, tenths of chord.
        position: u8,
        /// `tt`, percent of chord.
        thickness: u8,
    },
    /// `LP0tt`: design lift coefficient `0.15 L`, maximum camber at `P / 20` of the chord
    /// (`P` 1 to 5), the standard (not reflexed) mean line, thickness `tt` percent.
    FiveDigit {
        /// `L`: the design lift coefficient is `0.15 L`.
        lift: u8,
        /// `P`: the maximum camber lies at `P / 20` of the chord.
        position: u8,
        /// `tt`, percent of chord.
        thickness: u8,
    },
}

impl NacaDesignation {
    /// Parses `"2412"`, `"naca23012"` or `"NACA 0012"`: four digits `mptt` (`m` and `p` both
    /// zero or both non-zero) or five digits `LP0tt` (`L` 1 to 9, `P` 1 to 5), `tt` from 01 to
    /// 40 (the thickness equation is meaningless well before that).
    pub fn parse(designation: &str) -> Result<Self, GridError> {
        let invalid = |message: &str| GridError::InvalidDesignation {
            designation: designation.to_string(),
            message: message.to_string(),
        };
        let digits = designation_digits(designation);
        if !(digits.len() == 4 || digits.len() == 5) || !digits.bytes().all(|b| b.is_ascii_digit())
        {
            return Err(invalid(
                "expected four digits (\"0012\", \"2412\") or five (\"23012\") after \"naca\"",
            ));
        }
        let digit = |k: usize| digits.as_bytes()[k] - b'0';
        let n = digits.len();
        let thickness = 10 * digit(n - 2) + digit(n - 1);
        if thickness == 0 || f64::from(thickness) / 100.0 > NacaSection::MAX_THICKNESS {
            return Err(invalid("the thickness digits (last two) must be 01 to 40"));
        }
        if n == 4 {
            let (camber, position) = (digit(0), digit(1));
            if (camber == 0) != (position == 0) {
                return Err(invalid(
                    "the camber digit (first) and its position (second) must be both zero or \
                     both non-zero",
                ));
            }
            return Ok(Self::FourDigit {
                camber,
                position,
                thickness,
            });
        }
        let (lift, position, reflex) = (digit(0), digit(1), digit(2));
        if lift == 0 {
            return Err(invalid(
                "the first digit of a five-digit section (the design lift coefficient over 0.15) \
                 must be 1 to 9",
            ));
        }
        if !(1..=5).contains(&position) {
            return Err(invalid(
                "the second digit of a five-digit section (the camber position in twentieths) \
                 must be 1 to 5",
            ));
        }
        if reflex != 0 {
            return Err(invalid(
                "only the standard five-digit mean lines (third digit 0) are built in; give a \
                 reflexed section as a coordinate file (geometry.section = \"file\")",
            ));
        }
        Ok(Self::FiveDigit {
            lift,
            position,
            thickness,
        })
    }

    /// The thickness `t` in chords, `tt / 100`.
    pub fn thickness_ratio(self) -> f64 {
        let (Self::FourDigit { thickness, .. } | Self::FiveDigit { thickness, .. }) = self;
        f64::from(thickness) / 100.0
    }

    /// The mean line, `None` for a symmetric section.
    pub fn mean_line(self) -> Option<MeanLine> {
        match self {
            Self::FourDigit { camber: 0, .. } => None,
            Self::FourDigit {
                camber, position, ..
            } => Some(MeanLine::FourDigit {
                camber: f64::from(camber) / 100.0,
                position: f64::from(position) / 10.0,
            }),
            Self::FiveDigit { lift, position, .. } => {
                let (r, k1) = FIVE_DIGIT_MEAN_LINES[usize::from(position) - 1];
                Some(MeanLine::FiveDigit {
                    r,
                    k1: k1 * f64::from(lift) / 2.0,
                })
            }
        }
    }
}

impl std::fmt::Display for NacaDesignation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Self::FourDigit {
                camber,
                position,
                thickness,
            } => write!(f, "NACA {camber}{position}{thickness:02}"),
            Self::FiveDigit {
                lift,
                position,
                thickness,
            } => write!(f, "NACA {lift}{position}0{thickness:02}"),
        }
    }
}

/// `(r, k1)` of the standard five-digit mean lines 210 to 250 at the design lift coefficient
/// 0.3 (Abbott and von Doenhoff 1959, section 6.5; `k1` scales with the design lift).
const FIVE_DIGIT_MEAN_LINES: [(f64, f64); 5] = [
    (0.0580, 361.400),
    (0.1260, 51.640),
    (0.2025, 15.957),
    (0.2900, 6.643),
    (0.3910, 3.230),
];

/// A NACA mean line `y_c(x)` on the unit chord, from `(0, 0)` to `(1, 0)`.
///
/// ```text
/// four-digit:  y_c = m / p^2 (2 p x - x^2)                   x < p
///              y_c = m / (1 - p)^2 (1 - 2 p + 2 p x - x^2)   x >= p
/// five-digit:  y_c = k1 / 6 (x^3 - 3 r x^2 + r^2 (3 - r) x)  x < r
///              y_c = k1 r^3 / 6 (1 - x)                      x >= r
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MeanLine {
    /// Maximum camber `camber` (chords) at `position` (chords).
    FourDigit {
        /// `m`.
        camber: f64,
        /// `p`.
        position: f64,
    },
    /// The cubic of the standard five-digit line, joined to a straight line at `r`.
    FiveDigit {
        /// Where the cubic ends.
        r: f64,
        /// Its coefficient.
        k1: f64,
    },
}

impl MeanLine {
    /// `y_c(x)`, its slope and its second derivative.
    pub fn at(&self, x: f64) -> [f64; 3] {
        match *self {
            Self::FourDigit {
                camber: m,
                position: p,
            } => {
                if x < p {
                    let c = m / (p * p);
                    [c * (2.0 * p * x - x * x), 2.0 * c * (p - x), -2.0 * c]
                } else {
                    let c = m / ((1.0 - p) * (1.0 - p));
                    [
                        c * (1.0 - 2.0 * p + 2.0 * p * x - x * x),
                        2.0 * c * (p - x),
                        -2.0 * c,
                    ]
                }
            }
            Self::FiveDigit { r, k1 } => {
                if x < r {
                    [
                        k1 / 6.0 * (x * x * x - 3.0 * r * x * x + r * r * (3.0 - r) * x),
                        k1 / 6.0 * (3.0 * x * x - 6.0 * r * x + r * r * (3.0 - r)),
                        k1 * (x - r),
                    ]
                } else {
                    let c = k1 * r * r * r / 6.0;
                    [c * (1.0 - x), -c, 0.0]
                }
            }
        }
    }
}

/// A cambered NACA section: the thickness of the [`NacaSection`] of its last two digits laid off
/// normal to its [`MeanLine`], `(x -+ y sin theta, y_c +- y cos theta)` upper and lower,
/// `theta = atan(dy_c / dx)`, on the unit chord from the leading edge of the mean line `(0, 0)`
/// to its trailing edge `(1, 0)`; the angle of attack is measured from that chord, as in the
/// NACA reports.
///
/// The parameter is [`NacaSection`]'s, `x = u^2` at the thickness station. With the sharp
/// trailing edge the thickness is the scaled one of [`NacaSection`] (closing at `x = 1`), and the
/// mean line spans the same unit chord. The mean lines are continuous in slope but not in
/// curvature (at `p` or `r`), so the surface tangent turns by `y dtheta` there: the section's
/// own kink, of order 1e-3 radians, which the NACA definition has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CamberedNaca {
    mean_line: MeanLine,
    thickness: NacaSection,
}

impl CamberedNaca {
    /// The section of `mean_line` and `thickness`.
    pub fn new(mean_line: MeanLine, thickness: NacaSection) -> Self {
        Self {
            mean_line,
            thickness,
        }
    }

    /// The mean line.
    pub fn mean_line(&self) -> MeanLine {
        self.mean_line
    }

    /// `2 intervals + 1` surface points in Selig order at the parameters of
    /// [`NacaSection::cosine_spaced_points`] (cosine spacing of the thickness stations).
    pub fn cosine_spaced_points(&self, intervals: usize) -> Vec<[f64; 2]> {
        let u = |k: usize| (std::f64::consts::FRAC_PI_2 * k as f64 / intervals as f64).sin();
        let upper = (0..=intervals).rev().map(|k| self.surface_point(u(k)));
        let lower = (1..=intervals).map(|k| self.surface_point(-u(k)));
        upper.chain(lower).collect()
    }
}

impl ClosedSurface for CamberedNaca {
    fn surface_point(&self, u: f64) -> [f64; 2] {
        let u = u.clamp(-1.0, 1.0);
        if u.abs() == 1.0 {
            return [1.0, 0.0];
        }
        let [x, y] = self.thickness.surface_point(u);
        let [yc, slope, _] = self.mean_line.at(x);
        let (sin, cos) = slope.atan().sin_cos();
        [x - y * sin, yc + y * cos]
    }

    fn surface_derivative(&self, u: f64) -> [f64; 2] {
        let u = u.clamp(-1.0, 1.0);
        let [x, y] = self.thickness.surface_point(u);
        let [dx, dy] = self.thickness.surface_derivative(u);
        let [_, slope, curvature] = self.mean_line.at(x);
        let (sin, cos) = slope.atan().sin_cos();
        let dtheta = curvature / (1.0 + slope * slope) * dx;
        [
            dx - dy * sin - y * cos * dtheta,
            slope * dx + dy * cos - y * sin * dtheta,
        ]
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
    use crate::geometry::surface::assert_derivative_is_the_central_difference;

    fn cambered(designation: &str) -> CamberedNaca {
        let d = NacaDesignation::parse(designation).unwrap();
        let thickness = NacaSection::new(d.thickness_ratio(), TrailingEdge::Sharp).unwrap();
        CamberedNaca::new(d.mean_line().unwrap(), thickness)
    }

    /// The 2412 mean line peaks at 2 % chord at 40 % chord, continuous in value and slope there.
    #[test]
    fn naca2412_mean_line_has_its_maximum_camber_at_forty_percent() {
        let line = cambered("2412").mean_line();
        let (below, above) = (line.at(0.4 - 1e-12), line.at(0.4));
        assert!((above[0] - 0.02).abs() < 1e-15 && above[1] == 0.0);
        assert!((below[0] - above[0]).abs() < 1e-13 && below[1].abs() < 1e-12);
        assert_eq!(line.at(0.0)[0], 0.0);
        assert!(line.at(1.0)[0].abs() < 1e-17);
    }

    /// The 230 mean line: continuous in value and slope at `r = 0.2025`, its maximum camber
    /// (where the slope vanishes, `x = r (1 - sqrt(r / 3))` = 0.1499) at 15 % of the chord, as
    /// the second digit says, and the camber there 1.84 % (Abbott and von Doenhoff's table of
    /// the 23012 gives 1.836 %).
    #[test]
    fn naca23012_mean_line_peaks_at_fifteen_percent() {
        let line = cambered("23012").mean_line();
        let r = 0.2025;
        let (below, above) = (line.at(r - 1e-12), line.at(r));
        assert!((below[0] - above[0]).abs() < 1e-12 && (below[1] - above[1]).abs() < 1e-9);
        let peak = r * (1.0 - (r / 3.0).sqrt());
        assert!((peak - 0.15).abs() < 2e-4, "{peak}");
        assert!(line.at(peak)[1].abs() < 1e-12);
        assert!(
            (line.at(peak)[0] - 0.01836).abs() < 5e-5,
            "{}",
            line.at(peak)[0]
        );
    }

    #[test]
    fn designations_outside_the_families_are_refused() {
        for bad in [
            "2012", "0412", "241234", "24x2", "2400", "0041", "03012", "26012", "23112", "",
        ] {
            assert!(NacaDesignation::parse(bad).is_err(), "{bad}");
        }
        for (good, shown) in [
            ("naca0012", "NACA 0012"),
            ("NACA 2412", "NACA 2412"),
            ("23012", "NACA 23012"),
        ] {
            assert_eq!(NacaDesignation::parse(good).unwrap().to_string(), shown);
        }
        assert!(
            NacaDesignation::parse("0012")
                .unwrap()
                .mean_line()
                .is_none()
        );
    }

    /// With no camber the cambered construction is the symmetric section to round-off.
    #[test]
    fn a_flat_mean_line_gives_the_symmetric_section() {
        let naca = NacaSection::new(0.12, TrailingEdge::Sharp).unwrap();
        let flat = CamberedNaca::new(MeanLine::FiveDigit { r: 0.2, k1: 0.0 }, naca);
        for k in 0..=40 {
            let u = -1.0 + k as f64 / 20.0;
            assert_eq!(flat.surface_point(u), NacaSection::surface_point(&naca, u));
        }
    }

    #[test]
    fn cambered_surface_derivative_matches_central_difference() {
        for designation in ["2412", "4415", "23012", "25012"] {
            assert_derivative_is_the_central_difference(
                &cambered(designation),
                &[-0.9, -0.5, -0.1, 0.0, 0.05, 0.3, 0.7, 0.95],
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
