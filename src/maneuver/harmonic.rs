//! Harmonic motions: forced pitch about the pivot and pure plunge, both with
//! `alpha = alpha0 + alpha1 sin(omega t)`.

use super::{
    Maneuver, ManeuverError, constant_speed, degrees, require, require_angle, require_speed,
};
use crate::kinematics::Kinematics;

/// The harmonic angle-of-attack law at constant speed `V`,
/// `alpha(t) = alpha0 + alpha1 sin(omega t)` with `omega = 2 V k / c` (chord `c = 1`, `k` the
/// reduced frequency), so
/// `alpha_dot = alpha1 omega cos(omega t)` and `alpha_ddot = -alpha1 omega^2 sin(omega t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid {
    v: f64,
    alpha0: f64,
    alpha1: f64,
    k: f64,
}

impl Sinusoid {
    /// The law at speed `v` (`motion.mach`, in `[0.1, 1)`), mean angle `alpha0_deg` and amplitude
    /// `alpha1_deg` (degrees, finite; a negative amplitude shifts the phase by half a period) and
    /// reduced frequency `k` (`motion.k`, positive and finite).
    pub fn new(v: f64, alpha0_deg: f64, alpha1_deg: f64, k: f64) -> Result<Self, ManeuverError> {
        require_speed(v)?;
        require_angle("motion.alpha0_deg", alpha0_deg)?;
        require_angle("motion.alpha1_deg", alpha1_deg)?;
        require(
            "motion.k",
            k,
            k > 0.0 && k.is_finite(),
            "the reduced frequency must be a positive finite number",
        )?;
        Ok(Self {
            v,
            alpha0: alpha0_deg.to_radians(),
            alpha1: alpha1_deg.to_radians(),
            k,
        })
    }

    /// Flight speed `V` (Mach number).
    pub fn v(&self) -> f64 {
        self.v
    }

    /// Mean angle of attack `alpha0`, radians.
    pub fn alpha0(&self) -> f64 {
        self.alpha0
    }

    /// Amplitude `alpha1`, radians.
    pub fn alpha1(&self) -> f64 {
        self.alpha1
    }

    /// Reduced frequency `k = omega c / (2 V)`.
    pub fn k(&self) -> f64 {
        self.k
    }

    /// Angular frequency `omega = 2 V k / c`, rad per time unit `c / a_inf`.
    pub fn omega(&self) -> f64 {
        2.0 * self.v * self.k
    }

    /// Period `2 pi / omega = pi c / (V k)`.
    pub fn period(&self) -> f64 {
        std::f64::consts::TAU / self.omega()
    }

    /// `[alpha, alpha_dot, alpha_ddot]` at time `t`.
    pub fn angle(&self, t: f64) -> [f64; 3] {
        let omega = self.omega();
        let (s, c) = (omega * t).sin_cos();
        [
            self.alpha0 + self.alpha1 * s,
            self.alpha1 * omega * c,
            -self.alpha1 * omega * omega * s,
        ]
    }

    fn description(&self, what: &str) -> String {
        format!(
            "{what}: alpha = {} + {} sin(omega t) deg, M = {}, k = {} (omega = {:.6}, \
             period {:.4})",
            degrees(self.alpha0),
            degrees(self.alpha1),
            self.v,
            self.k,
            self.omega(),
            self.period()
        )
    }
}

/// Wind-tunnel pitching about the pivot (the frame origin) at constant speed: the
/// [`Sinusoid`] law with `q = alpha_dot`, `q_dot = alpha_ddot`, `V_dot = 0`, so the pivot is at
/// rest and `a0 = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedPitch {
    law: Sinusoid,
}

impl ForcedPitch {
    /// Pitching at speed `v` about `alpha0_deg` with amplitude `alpha1_deg` and reduced
    /// frequency `k`; ranges as in [`Sinusoid::new`].
    pub fn new(v: f64, alpha0_deg: f64, alpha1_deg: f64, k: f64) -> Result<Self, ManeuverError> {
        Sinusoid::new(v, alpha0_deg, alpha1_deg, k).map(|law| Self { law })
    }

    /// The angle-of-attack law.
    pub fn law(&self) -> &Sinusoid {
        &self.law
    }
}

impl Maneuver for ForcedPitch {
    /// `alpha = alpha0 + alpha1 sin(omega t)`, `q = alpha_dot`, `q_dot = alpha_ddot`.
    fn kinematics(&self, t: f64) -> Kinematics<f64> {
        constant_speed(self.law.v, self.law.angle(t), true)
    }

    fn describe(&self) -> String {
        self.law.description("forced pitch about the pivot")
    }

    /// `2 pi / omega = pi c / (V k)`.
    fn period(&self) -> Option<f64> {
        Some(self.law.period())
    }
}

/// Pure plunge at constant speed and attitude: the [`Sinusoid`] law with `q = q_dot = 0`,
/// `V_dot = 0`. The flight path turns at `-alpha_dot`, so the frame origin accelerates by
/// `a0 = -V alpha_dot n_L` (docs/design.md section 4).
///
/// A classical heave `h(t)` at constant horizontal speed `U` gives
/// `tan(alpha - alpha0) = -h_dot / U` and a speed `V = U / cos(alpha - alpha0)` that varies by
/// `U (alpha - alpha0)^2 / 2`, of order `alpha1^2`; this law keeps `V` constant instead, and
/// its vertical speed is `-V sin(alpha - alpha0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedPlunge {
    law: Sinusoid,
}

impl ForcedPlunge {
    /// Plunging at speed `v` with `alpha` oscillating about `alpha0_deg` with amplitude
    /// `alpha1_deg` at reduced frequency `k`; ranges as in [`Sinusoid::new`].
    pub fn new(v: f64, alpha0_deg: f64, alpha1_deg: f64, k: f64) -> Result<Self, ManeuverError> {
        Sinusoid::new(v, alpha0_deg, alpha1_deg, k).map(|law| Self { law })
    }

    /// The angle-of-attack law.
    pub fn law(&self) -> &Sinusoid {
        &self.law
    }
}

impl Maneuver for ForcedPlunge {
    /// `alpha = alpha0 + alpha1 sin(omega t)`, `q = q_dot = 0`.
    fn kinematics(&self, t: f64) -> Kinematics<f64> {
        constant_speed(self.law.v, self.law.angle(t), false)
    }

    fn describe(&self) -> String {
        self.law.description("pure plunge")
    }

    /// `2 pi / omega = pi c / (V k)`.
    fn period(&self) -> Option<f64> {
        Some(self.law.period())
    }
}
