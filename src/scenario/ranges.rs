//! The range checks every table's validation shares: finite numbers in a range, counts, the
//! `[time]` table (prescribed motions and free responses step alike).

use super::limits::{CountLimit, TIME_INNER_ITERATIONS};
use super::{InvalidValue, TimeConfig, TimeSpan};
use crate::output::toml_float;

/// Most physical time steps a run may take.
const MAX_TIME_STEPS: f64 = 1e6;

/// The ranges of `[time]`.
pub(super) fn validate_time(time: &TimeConfig) -> Result<(), InvalidValue> {
    match time.span {
        TimeSpan::Periodic {
            periods,
            steps_per_period,
        } => {
            count(
                "time.steps_per_period",
                steps_per_period,
                steps_per_period >= 4,
                "the number of time steps per period must be >= 4",
            )?;
            let steps = periods * steps_per_period as f64;
            real(
                "time.periods",
                periods,
                periods > 0.0 && (1.0..=MAX_TIME_STEPS).contains(&steps),
                &format!(
                    "the run must take from 1 to {MAX_TIME_STEPS:e} time steps: \
                     time.periods x time.steps_per_period = {} x {steps_per_period} = {}",
                    toml_float(periods),
                    toml_float(steps)
                ),
            )?;
        }
        TimeSpan::Stepped { dt, duration } => {
            real(
                "time.dt",
                dt,
                dt > 0.0,
                "the time step must be > 0 (time units c / a_inf)",
            )?;
            if let Some(duration) = duration {
                real(
                    "time.duration",
                    duration,
                    duration > 0.0 && duration / dt <= MAX_TIME_STEPS,
                    &format!(
                        "the run's duration must be > 0 (time units c / a_inf) and take at most \
                         {MAX_TIME_STEPS:e} time steps of time.dt = {}",
                        toml_float(dt)
                    ),
                )?;
            }
        }
    }
    limited(&TIME_INNER_ITERATIONS, time.inner_iterations)?;
    real(
        "time.inner_drop_orders",
        time.inner_drop_orders,
        time.inner_drop_orders > 0.0,
        "the inner residual drop must be > 0 orders of magnitude",
    )
}

/// Requires `value` to be finite and `in_range` to hold.
pub(super) fn real(
    path: &'static str,
    value: f64,
    in_range: bool,
    allowed: &str,
) -> Result<(), InvalidValue> {
    if value.is_finite() && in_range {
        return Ok(());
    }
    let allowed = if value.is_finite() {
        allowed.to_owned()
    } else {
        format!("not a finite number; {allowed}")
    };
    Err(InvalidValue {
        path,
        value: toml_float(value),
        allowed,
    })
}

/// Requires `in_range` to hold for the integer `value`.
pub(super) fn count(
    path: &'static str,
    value: usize,
    in_range: bool,
    allowed: &str,
) -> Result<(), InvalidValue> {
    if in_range {
        Ok(())
    } else {
        Err(InvalidValue {
            path,
            value: value.to_string(),
            allowed: allowed.to_owned(),
        })
    }
}

/// Requires the integer `value` to lie within `limit`.
pub(super) fn limited(limit: &CountLimit, value: usize) -> Result<(), InvalidValue> {
    count(limit.key, value, limit.contains(value), &limit.allowed())
}
