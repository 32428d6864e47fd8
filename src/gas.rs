//! Ideal-gas parameters and conversions between conservative and primitive variables.
//!
//! Conservative `U = (rho, rho u, rho v, rho E)`, primitive `W = (rho, u, v, p)`, with
//! `E = p / ((gamma - 1) rho) + (u^2 + v^2) / 2`. Non-dimensional: `rho_inf = 1`, `a_inf = 1`,
//! so `p_inf = 1 / gamma` and the free-stream speed is the Mach number.

use crate::scalar::Real;

/// Index of the density in a state vector.
pub const DENSITY: usize = 0;
/// Index of the x momentum (conservative) or x velocity (primitive).
pub const X_MOMENTUM: usize = 1;
/// Index of the y momentum (conservative) or y velocity (primitive).
pub const Y_MOMENTUM: usize = 2;
/// Index of the total energy (conservative) or pressure (primitive).
pub const ENERGY: usize = 3;
/// Index of the pressure in a primitive state.
pub const PRESSURE: usize = 3;

/// A calorically perfect gas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gas {
    /// Ratio of specific heats; default 1.4 (air).
    pub gamma: f64,
}

impl Default for Gas {
    fn default() -> Self {
        Self { gamma: 1.4 }
    }
}

impl Gas {
    /// Free-stream pressure in the non-dimensionalisation `rho_inf = a_inf = 1`.
    pub fn p_inf(&self) -> f64 {
        1.0 / self.gamma
    }

    /// Primitive `(rho, u, v, p)` from conservative variables.
    #[inline]
    pub fn primitive<T: Real>(&self, u: &[T; 4]) -> [T; 4] {
        let rho = u[DENSITY];
        let vx = u[X_MOMENTUM] / rho;
        let vy = u[Y_MOMENTUM] / rho;
        let p = (u[ENERGY] - (u[X_MOMENTUM] * vx + u[Y_MOMENTUM] * vy) * 0.5) * (self.gamma - 1.0);
        [rho, vx, vy, p]
    }

    /// Conservative variables from primitive `(rho, u, v, p)`.
    #[inline]
    pub fn conservative<T: Real>(&self, w: &[T; 4]) -> [T; 4] {
        let [rho, vx, vy, p] = *w;
        [
            rho,
            rho * vx,
            rho * vy,
            p / (self.gamma - 1.0) + rho * (vx * vx + vy * vy) * 0.5,
        ]
    }

    /// Speed of sound `sqrt(gamma p / rho)`.
    #[inline]
    pub fn sound_speed<T: Real>(&self, rho: T, p: T) -> T {
        (p * self.gamma / rho).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_round_trip() {
        let gas = Gas::default();
        let w = [1.2, 0.3, -0.4, 0.9];
        let back = gas.primitive(&gas.conservative(&w));
        for k in 0..4 {
            assert!((back[k] - w[k]).abs() < 1e-15);
        }
        assert!((gas.sound_speed(1.0, gas.p_inf()) - 1.0).abs() < 1e-15);
    }
}
