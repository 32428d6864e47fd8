//! The range checks every table's validation shares: finite numbers in a range, counts, the
//! `[time]` table (prescribed motions and free responses step alike).

use super::limits::{
    CountLimit, RealLimit, TIME_CHECKPOINT_EVERY, TIME_DT, TIME_DURATION, TIME_INNER_DROP_ORDERS,
    TIME_INNER_ITERATIONS, TIME_PERIODS, TIME_STEPS_PER_PERIOD, TIME_VTK_EVERY,
};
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
                TIME_STEPS_PER_PERIOD.key,
                steps_per_period,
                steps_per_period >= 4,
                TIME_STEPS_PER_PERIOD.allowed,
            )?;
            let steps = periods * steps_per_period as f64;
            real(
                TIME_PERIODS.key,
                periods,
                periods > 0.0 && (1.0..=MAX_TIME_STEPS).contains(&steps),
                &format!(
                    "{}: time.periods x time.steps_per_period = {} x {steps_per_period} = {}",
                    TIME_PERIODS.allowed,
                    toml_float(periods),
                    toml_float(steps)
                ),
            )?;
        }
        TimeSpan::Stepped { dt, duration } => {
            bounded(&TIME_DT, dt)?;
            if let Some(duration) = duration {
                real(
                    TIME_DURATION.key,
                    duration,
                    duration > 0.0 && duration / dt <= MAX_TIME_STEPS,
                    &format!("{} of time.dt = {}", TIME_DURATION.allowed, toml_float(dt)),
                )?;
            }
        }
    }
    limited(&TIME_INNER_ITERATIONS, time.inner_iterations)?;
    limited(&TIME_CHECKPOINT_EVERY, time.checkpoint_every)?;
    limited(&TIME_VTK_EVERY, time.vtk_every)?;
    bounded(&TIME_INNER_DROP_ORDERS, time.inner_drop_orders)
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

/// Requires `value` to be finite and lie within `limit`.
pub(super) fn bounded(limit: &RealLimit, value: f64) -> Result<(), InvalidValue> {
    real(limit.key, value, limit.contains(value), limit.allowed)
}

/// Requires the integer `value` to lie within `limit`.
pub(super) fn limited(limit: &CountLimit, value: usize) -> Result<(), InvalidValue> {
    count(limit.key, value, limit.contains(value), &limit.allowed())
}
