//! The motion of the body frame at one instant: the whole coupling interface from motion to
//! aerodynamics (docs/design.md sections 2 and 4).
//!
//! Body axes: x along the chord towards the trailing edge, y up, origin at the pivot. Angles
//! and rates in flight-mechanics signs (nose up positive), so the frame's counter-clockwise
//! angular velocity is `omega = -q`.

use crate::scalar::Real;

/// Smallest flight speed (Mach number) a run may have; the largest is 1, excluded. The scheme
/// has no low-Mach preconditioning, and below M = 0.1 its numerical dissipation swamps the flow.
pub const MIN_MACH: f64 = 0.1;

/// Smallest reduced frequency `k = omega c / (2 V)` a motion or a structure may have: below, a
/// period lasts over 6000 chords of travel.
pub const MIN_REDUCED_FREQUENCY: f64 = 1e-3;

/// Largest reduced frequency: above, a period is shorter than the time sound takes to cross a
/// tenth of the chord.
pub const MAX_REDUCED_FREQUENCY: f64 = 10.0;

/// Speed, angle of attack and pitch rate of the body frame, with their time derivatives.
///
/// The five motion parameters the sensitivities are taken with respect to (`alpha`,
/// `alpha_dot`, `alpha_ddot`, `q`, `q_dot`) are of the scalar type `T`; the speed is not.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Kinematics<T = f64> {
    /// Flight speed `V` in units of `a_inf` (the Mach number).
    pub v: f64,
    /// `dV/dt`.
    pub v_dot: f64,
    /// Angle of attack, radians.
    pub alpha: T,
    /// `d alpha / dt`, rad per time unit `c / a_inf`.
    pub alpha_dot: T,
    /// `d^2 alpha / dt^2`.
    pub alpha_ddot: T,
    /// Pitch rate `q = d theta / dt`, positive nose up.
    pub q: T,
    /// `dq/dt`.
    pub q_dot: T,
}

impl Kinematics {
    /// The same kinematics in the scalar `T`, every parameter a constant (zero tangent).
    pub fn lifted<T: Real>(&self) -> Kinematics<T> {
        Kinematics {
            v: self.v,
            v_dot: self.v_dot,
            alpha: T::cst(self.alpha),
            alpha_dot: T::cst(self.alpha_dot),
            alpha_ddot: T::cst(self.alpha_ddot),
            q: T::cst(self.q),
            q_dot: T::cst(self.q_dot),
        }
    }
}

impl<T: Real> Kinematics<T> {
    /// Steady flight at speed `v` and angle of attack `alpha`: all rates zero.
    pub fn steady(v: f64, alpha: T) -> Self {
        let zero = T::cst(0.0);
        Self {
            v,
            v_dot: 0.0,
            alpha,
            alpha_dot: zero,
            alpha_ddot: zero,
            q: zero,
            q_dot: zero,
        }
    }

    /// Relative wind direction `w = (cos a, sin a)`.
    pub fn wind_direction(&self) -> [T; 2] {
        let (s, c) = self.alpha.sin_cos();
        [c, s]
    }

    /// Lift direction `n_L = (-sin a, cos a)`.
    pub fn lift_direction(&self) -> [T; 2] {
        let (s, c) = self.alpha.sin_cos();
        [-s, c]
    }

    /// The uniform relative wind `W = V w(alpha)`.
    pub fn relative_wind(&self) -> [T; 2] {
        let [c, s] = self.wind_direction();
        [c * self.v, s * self.v]
    }

    /// Counter-clockwise angular velocity of the frame, `omega = -q`.
    pub fn omega(&self) -> T {
        -self.q
    }

    /// Its rate, `omega_dot = -q_dot`.
    pub fn omega_dot(&self) -> T {
        -self.q_dot
    }

    /// Inertial acceleration of the frame origin in body axes,
    /// `a0 = -V_dot w - V (alpha_dot - q) n_L`, from `W = -V0` and `a0 = -dW/dt - omega x W`.
    /// Zero for wind-tunnel pitching (`alpha_dot = q`) at constant speed.
    pub fn frame_acceleration(&self) -> [T; 2] {
        let w = self.wind_direction();
        let n = self.lift_direction();
        let k = (self.alpha_dot - self.q) * (-self.v);
        [
            w[0] * (-self.v_dot) + n[0] * k,
            w[1] * (-self.v_dot) + n[1] * k,
        ]
    }

    /// The relative velocity of the undisturbed air at a point `r` from the pivot,
    /// `W - omega z x r = (V cos a - q y, V sin a + q x)`.
    pub fn local_relative_wind(&self, r: [f64; 2]) -> [T; 2] {
        let [wx, wy] = self.relative_wind();
        [wx - self.q * r[1], wy + self.q * r[0]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wind-tunnel pitching: the pivot is at rest, so the frame does not accelerate.
    #[test]
    fn tunnel_pitching_has_no_frame_acceleration() {
        let k = Kinematics {
            v: 0.5,
            v_dot: 0.0,
            alpha: 0.1,
            alpha_dot: 0.03,
            alpha_ddot: 0.002,
            q: 0.03,
            q_dot: 0.002,
        };
        assert_eq!(k.frame_acceleration(), [0.0, 0.0]);
    }

    /// Pure plunge at constant speed (q = 0): the flight path turns at `-alpha_dot`, and the
    /// origin accelerates along the lift direction by `-V alpha_dot`.
    #[test]
    fn plunge_accelerates_the_frame_along_the_lift_direction() {
        let (v, alpha, alpha_dot) = (0.5, 0.2f64, 0.04);
        let k = Kinematics {
            alpha_dot,
            ..Kinematics::steady(v, alpha)
        };
        let a0 = k.frame_acceleration();
        let expected = [v * alpha_dot * alpha.sin(), -v * alpha_dot * alpha.cos()];
        assert!((a0[0] - expected[0]).abs() < 1e-16 && (a0[1] - expected[1]).abs() < 1e-16);
    }

    /// `a0 = -dW/dt - omega x W` checked by a finite difference of `W(t)` along a motion
    /// with speed change, pitching and plunging at once.
    #[test]
    fn frame_acceleration_follows_from_the_relative_wind() {
        let at = |t: f64| Kinematics {
            v: 0.5 + 0.1 * t,
            v_dot: 0.1,
            alpha: 0.1 + 0.3 * t + 0.05 * t * t,
            alpha_dot: 0.3 + 0.1 * t,
            alpha_ddot: 0.1,
            q: -0.2 + 0.4 * t,
            q_dot: 0.4,
        };
        let (t, h) = (0.7, 1e-5);
        let k = at(t);
        let (wp, wm) = (at(t + h).relative_wind(), at(t - h).relative_wind());
        let w = k.relative_wind();
        let omega = k.omega();
        // omega z x W = (-omega W_y, omega W_x)
        let expected = [
            -(wp[0] - wm[0]) / (2.0 * h) + omega * w[1],
            -(wp[1] - wm[1]) / (2.0 * h) - omega * w[0],
        ];
        let a0 = k.frame_acceleration();
        assert!((a0[0] - expected[0]).abs() < 1e-9, "{a0:?} {expected:?}");
        assert!((a0[1] - expected[1]).abs() < 1e-9, "{a0:?} {expected:?}");
    }
}
