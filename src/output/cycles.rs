//! Cycle-by-cycle analysis of a periodic signal (a load coefficient or a derivative along a
//! forced oscillation), for `summary.json`: how far the run is from a periodic state.
//!
//! The samples `(t, y)` are cut into cycles of the known period `T`, starting at the first
//! sample: cycle `c` holds the samples with `t0 + c T <= t < t0 + (c + 1) T`. On each complete
//! cycle the first harmonic is fitted by least squares,
//!
//! ```text
//! y ≈ a0 + a1 cos(omega t) + b1 sin(omega t) = mean + amp sin(omega t + phase),
//! omega = 2 pi / T,  amp = sqrt(a1^2 + b1^2),  phase = atan2(a1, b1),
//! ```
//!
//! with the absolute time `t`, so the phase is relative to `sin(omega t)` and comparable
//! between cycles (for a pitching motion `alpha = alpha0 + alpha1 sin(omega t)` it is the
//! phase lead of `y` over `alpha`). On samples spread evenly over whole cycles the constant
//! and the first harmonic are orthogonal to every higher harmonic, so these do not bias the
//! fit; on uneven samples they can.
//!
//! Conventions:
//! - A cycle is complete when its samples reach within one sample spacing (its largest) of
//!   both its ends; an incomplete cycle (the last one of a run that stopped mid-cycle) is
//!   left out. Cycle boundaries carry a tolerance of `1e-9 T`, so a sample computed as
//!   `k T / n` lands in the cycle it belongs to despite round-off.
//! - A cycle with fewer than [`MIN_SAMPLES_PER_CYCLE`] samples is left out, so too few samples
//!   give an empty result.
//! - Non-finite or decreasing inputs are errors ([`CycleError`]), not skipped: a NaN in a
//!   load history means the run failed, which the summary must not hide.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// Fewest samples a cycle is fitted on (as `time.steps_per_period >= 4` of a scenario).
pub const MIN_SAMPLES_PER_CYCLE: usize = 4;

/// An amplitude at most this fraction of a cycle's largest magnitude counts as zero: a
/// relative change from it would be round-off noise.
pub const ZERO_AMPLITUDE: f64 = 1e-12;

/// Relative tolerance, in periods, of the cycle boundaries and of the sample-spacing test.
const BOUNDARY_TOLERANCE: f64 = 1e-9;

/// Statistics of one complete cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleStats {
    /// Cycle number, 0 for the cycle starting at the first sample.
    pub cycle: usize,
    /// Start of the cycle, `t0 + cycle T`.
    pub t_start: f64,
    /// End of the cycle, `t_start + T`.
    pub t_end: f64,
    /// Samples in the cycle.
    pub samples: usize,
    /// Mean, the fitted constant `a0`.
    pub mean: f64,
    /// First-harmonic amplitude `sqrt(a1^2 + b1^2)`, `>= 0`.
    pub amplitude: f64,
    /// First-harmonic phase relative to `sin(omega t)` in degrees, in `(-180, 180]`:
    /// `y ≈ mean + amplitude sin(omega t + phase)`.
    pub phase_deg: f64,
    /// Smallest sample in the cycle.
    pub min: f64,
    /// Largest sample in the cycle.
    pub max: f64,
}

/// The change from one cycle to the next.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleChange {
    /// The later of the two cycles; the earlier is `cycle - 1`.
    pub cycle: usize,
    /// `mean[cycle] - mean[cycle - 1]`, in the signal's units.
    pub mean_change: f64,
    /// `100 (amp[cycle] - amp[cycle - 1]) / amp[cycle - 1]`; `None` if the earlier amplitude
    /// is zero to round-off (at most [`ZERO_AMPLITUDE`] times the largest magnitude of the
    /// earlier cycle's samples).
    pub amplitude_change_percent: Option<f64>,
    /// `phase[cycle] - phase[cycle - 1]` in degrees, wrapped into `(-180, 180]`.
    pub phase_change_deg: f64,
}

/// Inputs [`cycle_statistics`] refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CycleError {
    /// `t` and `y` differ in length.
    #[error("{t} times but {y} values")]
    LengthMismatch {
        /// Length of `t`.
        t: usize,
        /// Length of `y`.
        y: usize,
    },
    /// The period is not a finite positive number.
    #[error("the period must be a finite number > 0, not {0}")]
    Period(f64),
    /// A time or value is NaN or infinite.
    #[error("sample {index} is not finite: t = {t}, y = {y}")]
    NonFinite {
        /// Index of the sample.
        index: usize,
        /// Its time.
        t: f64,
        /// Its value.
        y: f64,
    },
    /// The times do not increase strictly.
    #[error("the times must increase: t[{index}] = {t} follows {previous}")]
    NotIncreasing {
        /// Index of the sample.
        index: usize,
        /// Its time.
        t: f64,
        /// The time before it.
        previous: f64,
    },
}

/// Mean, first harmonic, min and max of each complete cycle of `y(t)` with period `period`
/// (see the module documentation for how cycles are cut and which are left out).
///
/// Returns an empty list if no cycle is complete with at least [`MIN_SAMPLES_PER_CYCLE`]
/// samples, and an error if the lengths differ, the period is not finite and positive, a
/// sample is not finite, or the times do not increase strictly.
pub fn cycle_statistics(t: &[f64], y: &[f64], period: f64) -> Result<Vec<CycleStats>, CycleError> {
    check_inputs(t, y, period)?;
    let Some(&t0) = t.first() else {
        return Ok(Vec::new());
    };
    let omega = 2.0 * PI / period;
    let cycle_of = |time: f64| ((time - t0) / period + BOUNDARY_TOLERANCE).floor();
    let mut stats = Vec::new();
    let mut first = 0;
    while first < t.len() {
        let number = cycle_of(t[first]);
        let len = t[first..]
            .iter()
            .take_while(|&&time| cycle_of(time) == number)
            .count();
        let range = first..first + len;
        first += len;
        let start = t0 + number * period;
        let cycle = Cycle {
            number: number as usize,
            start,
            period,
            omega,
        };
        stats.extend(fit_cycle(&cycle, &t[range.clone()], &y[range]));
    }
    Ok(stats)
}

/// The changes between consecutive cycles of `stats` (pairs whose cycle numbers differ by
/// one; a gap left by an unfitted cycle yields no change across it).
pub fn cycle_changes(stats: &[CycleStats]) -> Vec<CycleChange> {
    stats
        .windows(2)
        .filter(|pair| pair[1].cycle == pair[0].cycle + 1)
        .map(|pair| {
            let (before, after) = (&pair[0], &pair[1]);
            CycleChange {
                cycle: after.cycle,
                mean_change: after.mean - before.mean,
                amplitude_change_percent: (before.amplitude
                    > ZERO_AMPLITUDE * before.min.abs().max(before.max.abs()))
                .then(|| 100.0 * (after.amplitude - before.amplitude) / before.amplitude),
                phase_change_deg: wrap_degrees(after.phase_deg - before.phase_deg),
            }
        })
        .collect()
}

fn check_inputs(t: &[f64], y: &[f64], period: f64) -> Result<(), CycleError> {
    if t.len() != y.len() {
        return Err(CycleError::LengthMismatch {
            t: t.len(),
            y: y.len(),
        });
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(CycleError::Period(period));
    }
    for (index, (&time, &value)) in t.iter().zip(y).enumerate() {
        if !(time.is_finite() && value.is_finite()) {
            return Err(CycleError::NonFinite {
                index,
                t: time,
                y: value,
            });
        }
    }
    match t.windows(2).position(|pair| pair[1] <= pair[0]) {
        Some(before) => Err(CycleError::NotIncreasing {
            index: before + 1,
            t: t[before + 1],
            previous: t[before],
        }),
        None => Ok(()),
    }
}

/// One cycle `[start, start + period)`.
struct Cycle {
    number: usize,
    start: f64,
    period: f64,
    omega: f64,
}

/// The statistics of `cycle` from the samples `(t, y)` inside it, or `None` if it is
/// incomplete, has too few samples, or cannot be fitted.
fn fit_cycle(cycle: &Cycle, t: &[f64], y: &[f64]) -> Option<CycleStats> {
    let (&first, &last) = (t.first()?, t.last()?);
    if t.len() < MIN_SAMPLES_PER_CYCLE {
        return None;
    }
    let Cycle {
        number,
        start,
        period,
        omega,
    } = *cycle;
    let end = start + period;
    let spacing = t
        .windows(2)
        .map(|pair| pair[1] - pair[0])
        .fold(0.0, f64::max);
    let allowed_gap = spacing * (1.0 + BOUNDARY_TOLERANCE) + BOUNDARY_TOLERANCE * period;
    if first - start > allowed_gap || end - last > allowed_gap {
        return None;
    }

    let mut normal = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for (&time, &value) in t.iter().zip(y) {
        let (s, c) = (omega * time).sin_cos();
        let basis = Vector3::new(1.0, c, s);
        normal += basis * basis.transpose();
        rhs += basis * value;
    }
    let [a0, a1, b1] = normal.lu().solve(&rhs)?.into();
    let (min, max) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    Some(CycleStats {
        cycle: number,
        t_start: start,
        t_end: end,
        samples: t.len(),
        mean: a0,
        amplitude: a1.hypot(b1),
        phase_deg: wrap_degrees(a1.atan2(b1).to_degrees()),
        min,
        max,
    })
}

/// `angle` in degrees wrapped into `(-180, 180]`.
fn wrap_degrees(angle: f64) -> f64 {
    let wrapped = angle - 360.0 * (angle / 360.0).round();
    if wrapped <= -180.0 {
        wrapped + 360.0
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_wrap_into_the_half_open_interval() {
        for (angle, wrapped) in [
            (0.0, 0.0),
            (180.0, 180.0),
            (-180.0, 180.0),
            (190.0, -170.0),
            (-190.0, 170.0),
            (358.0, -2.0),
            (720.5, 0.5),
        ] {
            assert!((wrap_degrees(angle) - wrapped).abs() < 1e-12, "{angle}");
        }
    }
}
