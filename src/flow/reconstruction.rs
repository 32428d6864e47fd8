//! Reconstruction of face states from cell averages along a grid line (MUSCL).
//!
//! For the face between cells `b` and `c` of a line `a, b, c, d`, the left state is
//! `w_b + slope(w_b - w_a, w_c - w_b) / 2` and the right state `w_c - slope(w_c - w_b, w_d - w_c) / 2`,
//! component by component on primitive variables. The limited slopes are smooth functions of
//! the differences (no `min`/`max`), so the residual stays differentiable for the tangents.

use crate::scalar::Real;

/// How face states are obtained from cell averages.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Reconstruction {
    /// Piecewise constant: first-order upwind.
    FirstOrder,
    /// MUSCL with the van Albada limiter, the default.
    #[default]
    VanAlbada,
}

/// Floor of the van Albada denominator: keeps the limiter smooth where both differences
/// vanish (free stream), far below the differences of any resolved flow.
const VAN_ALBADA_EPSILON2: f64 = 1e-12;

/// The van Albada limited slope (van Albada, van Leer and Roberts 1982):
/// `s = (d+ (d-^2 + e) + d- (d+^2 + e)) / (d-^2 + d+^2 + 2e)`, which is the average of the
/// two differences where they agree, tends to zero at extrema and is smooth everywhere.
#[inline]
pub fn van_albada_slope<T: Real>(dm: T, dp: T) -> T {
    let e = VAN_ALBADA_EPSILON2;
    let dm2 = dm * dm;
    let dp2 = dp * dp;
    (dp * (dm2 + e) + dm * (dp2 + e)) / (dm2 + dp2 + 2.0 * e)
}

impl Reconstruction {
    /// Left and right primitive states at the face between `b` and `c` on the line `a, b, c, d`.
    #[inline]
    pub fn face_states<T: Real>(
        &self,
        a: &[T; 4],
        b: &[T; 4],
        c: &[T; 4],
        d: &[T; 4],
    ) -> ([T; 4], [T; 4]) {
        match self {
            Reconstruction::FirstOrder => (*b, *c),
            Reconstruction::VanAlbada => {
                let left = std::array::from_fn(|k| {
                    b[k] + van_albada_slope(b[k] - a[k], c[k] - b[k]) * 0.5
                });
                let right = std::array::from_fn(|k| {
                    c[k] - van_albada_slope(c[k] - b[k], d[k] - c[k]) * 0.5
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
        let (l, r) =
            Reconstruction::VanAlbada.face_states(&line(0.0), &line(1.0), &line(2.0), &line(3.0));
        for k in 0..4 {
            assert!((l[k] - line(1.5)[k]).abs() < 1e-10);
            assert!((r[k] - line(1.5)[k]).abs() < 1e-10);
        }
    }

    /// At an extremum the slope vanishes and no new extremum is created.
    #[test]
    fn extrema_are_not_amplified() {
        assert_eq!(van_albada_slope(1.0, -1.0), 0.0);
        let s = van_albada_slope(1.0, 0.01);
        assert!(s > 0.0 && s < 2.0 * 0.01 + 1e-12);
    }
}
