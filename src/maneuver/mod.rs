//! Prescribed maneuvers: motion laws `t -> Kinematics` (docs/design.md sections 3 and 4).
//!
//! A [`Maneuver`] gives the [`Kinematics`] of the body frame at any time `t` (units `c / a_inf`,
//! `t = 0` the start of the maneuver). Angles are in radians inside the laws; constructors take
//! degrees, as the scenario's `[motion]` table does, and reject values outside their range with a
//! [`ManeuverError`] naming the scenario field (`motion.k`, `motion.alpha1_deg`, ...).
//!
//! Pitching and plunging differ only in the pitch rate: a pitching law sets `q = alpha_dot`
//! (the pivot is at rest, `a0 = 0`), a plunging law sets `q = 0` (the flight path turns at
//! `-alpha_dot`, `a0 = -V alpha_dot n_L`); [`Kinematics::frame_acceleration`] derives `a0`.

mod error;
mod harmonic;
mod history;
mod ramp;
mod spline;

pub use error::ManeuverError;
pub use harmonic::{ForcedPitch, ForcedPlunge, Sinusoid};
pub use history::PrescribedHistory;
pub use ramp::Ramp;

use crate::kinematics::{Kinematics, MIN_MACH};

/// A prescribed motion of the body frame.
pub trait Maneuver {
    /// The kinematics at time `t` (units `c / a_inf`, `t = 0` the start).
    fn kinematics(&self, t: f64) -> Kinematics<f64>;

    /// One line saying what the motion is, with its parameters (angles in degrees).
    fn describe(&self) -> String;

    /// The period `2 pi / omega` of a periodic motion; `None` (the default) otherwise.
    fn period(&self) -> Option<f64> {
        None
    }
}

/// The kinematics at constant speed `v` from the angle of attack and its two rates
/// `[alpha, alpha_dot, alpha_ddot]`: pitching (`q = alpha_dot`, `q_dot = alpha_ddot`) or
/// plunging (`q = q_dot = 0`).
fn constant_speed(v: f64, [alpha, alpha_dot, alpha_ddot]: [f64; 3], pitching: bool) -> Kinematics {
    let (q, q_dot) = if pitching {
        (alpha_dot, alpha_ddot)
    } else {
        (0.0, 0.0)
    };
    Kinematics {
        v,
        v_dot: 0.0,
        alpha,
        alpha_dot,
        alpha_ddot,
        q,
        q_dot,
    }
}

/// Ok when `valid`, else [`ManeuverError::InvalidParameter`] for `field = value`.
fn require(
    field: &'static str,
    value: f64,
    valid: bool,
    allowed: &'static str,
) -> Result<(), ManeuverError> {
    if valid {
        Ok(())
    } else {
        Err(ManeuverError::InvalidParameter {
            field,
            value,
            allowed,
        })
    }
}

/// Checks the flight speed `motion.mach`: `0.1 <= V < 1`.
fn require_speed(v: f64) -> Result<(), ManeuverError> {
    require(
        "motion.mach",
        v,
        (MIN_MACH..1.0).contains(&v),
        "the flight speed (Mach number) must lie in [0.1, 1), as flow.mach",
    )
}

/// Checks an angle in degrees: finite.
fn require_angle(field: &'static str, degrees: f64) -> Result<(), ManeuverError> {
    require(
        field,
        degrees,
        degrees.is_finite(),
        "the angle (degrees) must be a finite number",
    )
}

/// An angle given in radians, in degrees with at most 10 decimals and no trailing zeros, so that
/// `5 deg` prints as `5` after the round trip through radians.
fn degrees(radians: f64) -> String {
    let text = format!("{:.10}", radians.to_degrees());
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}
