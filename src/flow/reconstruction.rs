//! Reconstruction of face states from cell averages along a grid line (MUSCL).
//!
//! For the face between cells `b` and `c` of a line `a, b, c, d`, the left state is
//! `w_b + slope(w_b - w_a, w_c - w_b) / 2` and the right state `w_c - slope(w_c - w_b, w_d - w_c) / 2`,
//! component by component on primitive variables. The limited slopes are smooth functions of
//! the differences (no `min`/`max`), so the residual stays differentiable for the tangents.
//!
//! The limiter's threshold scales with the cell size `h` as Venkatakrishnan's does,
//! `e = (K h)^3` (Venkatakrishnan 1995): differences smaller than about `(K h)^(3/2)`, those
//! of smooth flow, pass unlimited. Without it the limiter switches on differences of the size
//! of round-off: at the extrema of smooth flow it limit-cycles, and the lift becomes a
//! non-smooth function of the motion (a pitch-rate perturbation of 1e-5 changes the slopes
//! the limiter sees by a factor, and the finite-difference Cl_q depends on the step).

use crate::scalar::Real;

/// How face states are obtained from cell averages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reconstruction {
    /// Piecewise constant: first-order upwind.
    FirstOrder,
    /// MUSCL with the van Albada limiter, threshold `(threshold h)^3` for cells of size `h`.
    VanAlbada {
        /// The constant `K` of the threshold, `>= 0`; [`DEFAULT_LIMITER_THRESHOLD`] by default.
        threshold: f64,
    },
}

/// The default constant `K` of the limiter threshold `(K h)^3`.
pub const DEFAULT_LIMITER_THRESHOLD: f64 = 1.0;

impl Default for Reconstruction {
    fn default() -> Self {
        Reconstruction::VanAlbada {
            threshold: DEFAULT_LIMITER_THRESHOLD,
        }
    }
}

/// Absolute floor of the van Albada threshold: keeps the limiter defined where both
/// differences vanish (free stream) when the size-scaled threshold is off (`K = 0`).
const VAN_ALBADA_FLOOR: f64 = 1e-12;

/// The van Albada limited slope (van Albada, van Leer and Roberts 1982) with threshold `e`:
/// `s = (d+ (d-^2 + e) + d- (d+^2 + e)) / (d-^2 + d+^2 + 2e)`, which is the average of the
/// two differences where they agree or are both small against `sqrt(e)`, tends to zero at
/// extrema and is smooth everywhere.
#[inline]
pub fn van_albada_slope<T: Real>(dm: T, dp: T, e: f64) -> T {
    let dm2 = dm * dm;
    let dp2 = dp * dp;
    (dp * (dm2 + e) + dm * (dp2 + e)) / (dm2 + dp2 + 2.0 * e)
}

impl Reconstruction {
    /// Left and right primitive states at the face between `b` and `c` on the line `a, b, c, d`;
    /// `size` holds the sizes of cells `b` and `c`.
    #[inline]
    pub fn face_states<T: Real>(
        &self,
        a: &[T; 4],
        b: &[T; 4],
        c: &[T; 4],
        d: &[T; 4],
        size: [f64; 2],
    ) -> ([T; 4], [T; 4]) {
        match *self {
            Reconstruction::FirstOrder => (*b, *c),
            Reconstruction::VanAlbada { threshold } => {
                let [eb, ec] = size.map(|h| VAN_ALBADA_FLOOR + (threshold * h).powi(3));
                let left = std::array::from_fn(|k| {
                    b[k] + van_albada_slope(b[k] - a[k], c[k] - b[k], eb) * 0.5
                });
                let right = std::array::from_fn(|k| {
                    c[k] - van_albada_slope(c[k] - b[k], d[k] - c[k], ec) * 0.5
                });
                (left, right)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On linear data the limiter is inactive and the face value is exact.
    #[test]
    fn linear_data_is_reconstructed_exactly() {
        let line = |x: f64| [1.0 + 0.1 * x, 0.5 - 0.2 * x, 0.3 * x, 0.7 + 0.05 * x];
        let (l, r) = Reconstruction::default().face_states(
            &line(0.0),
            &line(1.0),
            &line(2.0),
            &line(3.0),
            [0.1, 0.1],
        );
        for k in 0..4 {
            assert!((l[k] - line(1.5)[k]).abs() < 1e-10);
            assert!((r[k] - line(1.5)[k]).abs() < 1e-10);
        }
    }

    /// At an extremum the slope vanishes and no new extremum is created.
    #[test]
    fn extrema_are_not_amplified() {
        assert_eq!(van_albada_slope(1.0, -1.0, 1e-12), 0.0);
        let s = van_albada_slope(1.0, 0.01, 1e-12);
        assert!(s > 0.0 && s < 2.0 * 0.01 + 1e-12);
    }

    /// Differences small against the threshold pass unlimited: the slope at a weak extremum
    /// is their average, as in smooth flow; a strong extremum is still limited.
    #[test]
    fn the_threshold_leaves_small_differences_unlimited() {
        let e = (1.0f64 * 0.01).powi(3);
        let s = van_albada_slope(1e-5, -0.5e-5, e);
        assert!((s - 0.25e-5).abs() < 1e-3 * 0.25e-5, "{s}");
        assert!(van_albada_slope(0.1, -0.1, e).abs() < 1e-12);
    }
}
