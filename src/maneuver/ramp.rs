//! A smooth ramp of the angle of attack, pitching or plunging.

use super::{
    Maneuver, ManeuverError, constant_speed, degrees, require, require_angle, require_speed,
};
use crate::kinematics::Kinematics;

/// A ramp of `alpha` from `alpha_start` to `alpha_end` over `0 <= t <= T` at constant speed,
/// constant before and after, by the quintic smoothstep
///
/// ```text
/// s = t / T,   S(s) = 10 s^3 - 15 s^4 + 6 s^5,   S'(s) = 30 s^2 (1 - s)^2,
/// S''(s) = 60 s (1 - s) (1 - 2 s)
/// alpha = alpha_start (1 - S) + alpha_end S,   alpha_dot = (alpha_end - alpha_start) S' / T,
/// alpha_ddot = (alpha_end - alpha_start) S'' / T^2
/// ```
///
/// `S' = S'' = 0` at both ends, so `alpha` is C2 in time (its third derivative jumps at the
/// ends), and `alpha` equals `alpha_start` for `t <= 0` and `alpha_end` for `t >= T` exactly.
/// A pitch ramp (`pitching`) has `q = alpha_dot`, `q_dot = alpha_ddot` (pivot at rest); a plunge
/// ramp has `q = q_dot = 0` (`a0 = -V alpha_dot n_L`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    v: f64,
    alpha_start: f64,
    alpha_end: f64,
    duration: f64,
    pitching: bool,
}

impl Ramp {
    /// A ramp at speed `v` (`motion.mach`, in `[0.1, 1)`) from `alpha_start_deg` to
    /// `alpha_end_deg` (degrees, finite) lasting `duration` (`motion.duration`, units
    /// `c / a_inf`, positive and finite); `pitching` chooses a pitch ramp over a plunge ramp.
    pub fn new(
        v: f64,
        alpha_start_deg: f64,
        alpha_end_deg: f64,
        duration: f64,
        pitching: bool,
    ) -> Result<Self, ManeuverError> {
        require_speed(v)?;
        require_angle("motion.alpha_start_deg", alpha_start_deg)?;
        require_angle("motion.alpha_end_deg", alpha_end_deg)?;
        require(
            "motion.duration",
            duration,
            duration > 0.0 && duration.is_finite(),
            "the ramp duration (units c / a_inf) must be a positive finite number",
        )?;
        Ok(Self {
            v,
            alpha_start: alpha_start_deg.to_radians(),
            alpha_end: alpha_end_deg.to_radians(),
            duration,
            pitching,
        })
    }

    /// Flight speed `V` (Mach number).
    pub fn v(&self) -> f64 {
        self.v
    }

    /// Angle of attack before the ramp, radians.
    pub fn alpha_start(&self) -> f64 {
        self.alpha_start
    }

    /// Angle of attack after the ramp, radians.
    pub fn alpha_end(&self) -> f64 {
        self.alpha_end
    }

    /// Ramp duration `T`, units `c / a_inf`.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Whether the body pitches (`q = alpha_dot`) rather than plunges (`q = 0`).
    pub fn pitching(&self) -> bool {
        self.pitching
    }

    /// `[alpha, alpha_dot, alpha_ddot]` at time `t`.
    pub fn angle(&self, t: f64) -> [f64; 3] {
        let s = t / self.duration;
        if s <= 0.0 {
            return [self.alpha_start, 0.0, 0.0];
        }
        if s >= 1.0 {
            return [self.alpha_end, 0.0, 0.0];
        }
        let step = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
        let slope = 30.0 * s * s * (1.0 - s) * (1.0 - s);
        let curvature = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
        let change = self.alpha_end - self.alpha_start;
        [
            self.alpha_start * (1.0 - step) + self.alpha_end * step,
            change * slope / self.duration,
            change * curvature / (self.duration * self.duration),
        ]
    }
}

impl Maneuver for Ramp {
    /// The ramp's `alpha(t)` with `q = alpha_dot` (pitching) or `q = 0` (plunging).
    fn kinematics(&self, t: f64) -> Kinematics<f64> {
        constant_speed(self.v, self.angle(t), self.pitching)
    }

    fn describe(&self) -> String {
        format!(
            "{} ramp: alpha from {} to {} deg over t = 0 to {} (quintic smoothstep), M = {}",
            if self.pitching { "pitch" } else { "plunge" },
            degrees(self.alpha_start),
            degrees(self.alpha_end),
            self.duration,
            self.v
        )
    }
}
