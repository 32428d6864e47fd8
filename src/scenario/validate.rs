//! Range checks on a deserialized scenario, and the resolution of `[time]` against
//! `[motion]`.

use super::limits::{
    FREQUENCY_KRYLOV_DIMENSION, SENSITIVITIES_KRYLOV_DIMENSION, SENSITIVITIES_MAX_CYCLES,
    SOLVER_COARSE_LEVELS, SOLVER_KRYLOV_DIMENSION, SOLVER_MAX_ITERATIONS, SOLVER_THREADS,
};
use super::ranges::{count, limited, real, validate_time};
use super::schema::{
    DEFAULT_DT, DEFAULT_INNER_DROP_ORDERS, DEFAULT_INNER_ITERATIONS, DEFAULT_PERIODS,
    DEFAULT_RAMP_SETTLING, DEFAULT_STEPS_PER_PERIOD, TimeTable,
};
use super::{
    FrequencyResponseConfig, GridConfig, InvalidValue, MotionConfig, Scenario, ScenarioErrorKind,
    TimeConfig, TimeScheme, TimeSpan, Unsteady,
};
use crate::geometry::SquareGridParams;
use crate::kinematics::{MAX_REDUCED_FREQUENCY, MIN_MACH, MIN_REDUCED_FREQUENCY};
use crate::output::toml_float;

/// Builds the unsteady part of a scenario from its `[motion]` and `[time]` tables: `[time]`
/// without `[motion]` is rejected, `[time]` keys that do not fit the motion's kind or the
/// scheme are rejected, absent keys take their defaults (which may depend on the motion).
pub(super) fn resolve_unsteady(
    motion: Option<MotionConfig>,
    time: Option<TimeTable>,
) -> Result<Option<Unsteady>, ScenarioErrorKind> {
    let Some(motion) = motion else {
        return match time {
            Some(_) => Err(inapplicable(
                "time",
                "the [time] table sets up an unsteady run and needs a [motion] table; a \
                 scenario without [motion] is steady"
                    .to_owned(),
            )),
            None => Ok(None),
        };
    };
    let table = time.unwrap_or_default();
    let kind = motion.kind();
    let span = match &motion {
        MotionConfig::Pitch(_) | MotionConfig::Plunge(_) => {
            reject_keys(
                &[
                    ("dt", table.dt.is_some()),
                    ("duration", table.duration.is_some()),
                ],
                &format!(
                    "applies to non-periodic motions (ramp, history); a {kind} motion runs for \
                     `time.periods` periods of `time.steps_per_period` steps"
                ),
            )?;
            TimeSpan::Periodic {
                periods: table.periods.unwrap_or(DEFAULT_PERIODS),
                steps_per_period: table.steps_per_period.unwrap_or(DEFAULT_STEPS_PER_PERIOD),
            }
        }
        MotionConfig::Ramp(_) | MotionConfig::History(_) => {
            reject_keys(
                &[
                    ("periods", table.periods.is_some()),
                    ("steps_per_period", table.steps_per_period.is_some()),
                ],
                &format!(
                    "applies to periodic motions (pitch, plunge); a {kind} motion runs for \
                     `time.duration` in steps of `time.dt`"
                ),
            )?;
            let default_duration = match &motion {
                MotionConfig::Ramp(ramp) => Some(ramp.duration + DEFAULT_RAMP_SETTLING),
                _ => None,
            };
            TimeSpan::Stepped {
                dt: table.dt.unwrap_or(DEFAULT_DT),
                duration: table.duration.or(default_duration),
            }
        }
    };
    if table.scheme == TimeScheme::Ssprk3 {
        reject_keys(
            &[
                ("inner_iterations", table.inner_iterations.is_some()),
                ("inner_drop_orders", table.inner_drop_orders.is_some()),
            ],
            "applies to the implicit scheme \"bdf2\" only; \"ssprk3\" is explicit and has no \
             inner iterations",
        )?;
    }
    let time = TimeConfig {
        scheme: table.scheme,
        span,
        inner_iterations: table.inner_iterations.unwrap_or(DEFAULT_INNER_ITERATIONS),
        inner_drop_orders: table.inner_drop_orders.unwrap_or(DEFAULT_INNER_DROP_ORDERS),
        checkpoint_every: table.checkpoint_every,
        vtk_every: table.vtk_every,
    };
    Ok(Some(Unsteady { motion, time }))
}

/// Rejects the first `[time]` key of `keys` that is present, with `reason`.
fn reject_keys(keys: &[(&str, bool)], reason: &str) -> Result<(), ScenarioErrorKind> {
    match keys.iter().find(|(_, present)| *present) {
        Some((key, _)) => Err(inapplicable(&format!("time.{key}"), reason.to_owned())),
        None => Ok(()),
    }
}

fn inapplicable(path: &str, reason: String) -> ScenarioErrorKind {
    ScenarioErrorKind::Inapplicable {
        path: path.to_owned(),
        reason,
    }
}

impl Scenario {
    /// Checks every value against the range its field documents: finite numbers, the Mach
    /// number in (0, 1), cell counts, spacings, the CFL ramp, a usable case name, a non-empty
    /// grid file path, the motion's angles, frequency and duration, the time stepping.
    /// Returns the first violation.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        let name = &self.case.name;
        if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
            return Err(InvalidValue {
                path: "case.name",
                value: format!("{name:?}"),
                allowed: "the case name names the output folder: it must be a non-empty file \
                          name without path separators"
                    .to_owned(),
            });
        }

        let flow = &self.flow;
        real(
            "flow.mach",
            flow.mach,
            (MIN_MACH..1.0).contains(&flow.mach),
            "the Mach number must lie in [0.1, 1): the scheme has no low-Mach preconditioning, \
             and below M = 0.1 its numerical dissipation swamps the flow",
        )?;
        real(
            "flow.alpha_deg",
            flow.alpha_deg,
            flow.alpha_deg.abs() < 30.0,
            "the angle of attack must lie in (-30, 30) degrees",
        )?;
        real(
            "flow.gamma",
            flow.gamma,
            flow.gamma > 1.0,
            "the ratio of specific heats must be > 1",
        )?;

        let pivot = self.geometry.pivot;
        if !pivot.iter().all(|x| x.is_finite()) {
            return Err(InvalidValue {
                path: "geometry.pivot",
                value: format!("[{}, {}]", toml_float(pivot[0]), toml_float(pivot[1])),
                allowed: "the pivot coordinates (chords) must be finite numbers".to_owned(),
            });
        }

        match &self.grid {
            GridConfig::Generate(settings) => {
                count(
                    "grid.ni",
                    settings.ni,
                    settings.ni >= 16 && settings.ni % 2 == 0,
                    "the number of cells around the airfoil must be even and >= 16",
                )?;
                count(
                    "grid.nj",
                    settings.nj,
                    settings.nj >= 2,
                    "the number of cells from the wall to the far field must be >= 2",
                )?;
                real(
                    "grid.far_field_radius",
                    settings.far_field_radius,
                    settings.far_field_radius >= 2.0,
                    "the far-field radius must be >= 2 chords so that the far field lies \
                     outside the body",
                )?;
                let spacings = [
                    ("grid.wall_spacing", settings.wall_spacing),
                    ("grid.leading_edge_spacing", settings.leading_edge_spacing),
                    ("grid.trailing_edge_spacing", settings.trailing_edge_spacing),
                ];
                for (path, spacing) in spacings {
                    if let Some(h) = spacing {
                        real(path, h, h > 0.0, "a grid spacing must be > 0 (chords)")?;
                    }
                }
            }
            GridConfig::Square(settings) => {
                count(
                    "grid.n",
                    settings.n,
                    (SquareGridParams::MIN_N..=SquareGridParams::MAX_N).contains(&settings.n)
                        && settings.n % 2 == 0,
                    "the number of cells each way of the square grid must be even and from 16 \
                     to 2048",
                )?;
                real(
                    "grid.far_field_radius",
                    settings.far_field_radius,
                    settings.far_field_radius >= SquareGridParams::MIN_FAR_FIELD_RADIUS,
                    "the far-field radius must be >= 2 chords so that the far field lies \
                     outside the body",
                )?;
            }
            GridConfig::File(path) => {
                if path.as_os_str().is_empty() {
                    return Err(InvalidValue {
                        path: "grid.file",
                        value: "\"\"".to_owned(),
                        allowed: "the grid file path must not be empty".to_owned(),
                    });
                }
            }
        }

        let solver = &self.solver;
        real(
            "solver.limiter_threshold",
            solver.limiter_threshold,
            solver.limiter_threshold >= 0.0,
            "the limiter threshold constant K must be >= 0",
        )?;
        real(
            "solver.cfl",
            solver.cfl,
            solver.cfl > 0.0,
            "the CFL number must be > 0",
        )?;
        real(
            "solver.cfl_max",
            solver.cfl_max,
            solver.cfl_max >= solver.cfl,
            &format!(
                "the largest CFL number must be >= solver.cfl = {}",
                solver.cfl
            ),
        )?;
        real(
            "solver.cfl_growth",
            solver.cfl_growth,
            solver.cfl_growth >= 1.0,
            "the CFL growth factor per iteration must be >= 1",
        )?;
        limited(&SOLVER_MAX_ITERATIONS, solver.max_iterations)?;
        limited(&SOLVER_KRYLOV_DIMENSION, solver.krylov_dimension)?;
        limited(&SOLVER_THREADS, solver.threads)?;
        limited(&SOLVER_COARSE_LEVELS, solver.coarse_levels)?;
        real(
            "solver.residual_drop_orders",
            solver.residual_drop_orders,
            solver.residual_drop_orders > 0.0,
            "the residual drop must be > 0 orders of magnitude",
        )?;

        let sensitivities = &self.sensitivities;
        real(
            "sensitivities.tolerance",
            sensitivities.tolerance,
            sensitivities.tolerance > 0.0 && sensitivities.tolerance < 1.0,
            "the relative tolerance of the tangent solve must lie in (0, 1)",
        )?;
        real(
            "sensitivities.steady_tolerance",
            sensitivities.steady_tolerance,
            sensitivities.steady_tolerance > 0.0 && sensitivities.steady_tolerance < 1.0,
            "the relative tolerance of the steady tangent solve must lie in (0, 1)",
        )?;
        limited(
            &SENSITIVITIES_KRYLOV_DIMENSION,
            sensitivities.krylov_dimension,
        )?;
        limited(&SENSITIVITIES_MAX_CYCLES, sensitivities.max_cycles)?;
        if let Some(unsteady) = &self.unsteady
            && sensitivities.enabled
            && unsteady.time.scheme == TimeScheme::Ssprk3
        {
            return Err(InvalidValue {
                path: "sensitivities.enabled",
                value: "true".to_owned(),
                allowed: "the tangents are integrated with the implicit scheme only; set \
                          time.scheme = \"bdf2\" or turn the sensitivities off"
                    .to_owned(),
            });
        }
        if sensitivities.plunge_cross_check {
            let pitching = matches!(
                &self.unsteady,
                Some(Unsteady {
                    motion: MotionConfig::Pitch(_),
                    time: TimeConfig {
                        span: TimeSpan::Periodic { .. },
                        ..
                    },
                })
            );
            if !pitching || !sensitivities.enabled {
                return Err(InvalidValue {
                    path: "sensitivities.plunge_cross_check",
                    value: "true".to_owned(),
                    allowed: "the plunge cross-check needs the sensitivities on and a forced \
                              pitching motion ([motion] kind = \"pitch\", periods and \
                              steps_per_period)"
                        .to_owned(),
                });
            }
        }
        if let Some(free) = &self.free_response {
            super::free_response::validate(free)?;
        }
        if let Some(frequency) = &self.frequency_response {
            validate_frequency_response(frequency, self.flow.alpha_deg)?;
        }
        match &self.unsteady {
            Some(unsteady) => validate_unsteady(unsteady),
            None => Ok(()),
        }
    }
}

/// The ranges of `[frequency_response]`, about the steady angle `alpha_deg`.
fn validate_frequency_response(
    f: &FrequencyResponseConfig,
    alpha_deg: f64,
) -> Result<(), InvalidValue> {
    if f.k.is_empty() {
        return Err(InvalidValue {
            path: "frequency_response.k",
            value: "[]".to_owned(),
            allowed: "give at least one reduced frequency, such as k = [0.0407, 0.0814]".to_owned(),
        });
    }
    for &k in &f.k {
        real(
            "frequency_response.k",
            k,
            (MIN_REDUCED_FREQUENCY..=MAX_REDUCED_FREQUENCY).contains(&k),
            "each reduced frequency k = omega c / (2 V) must lie in [0.001, 10], as motion.k: \
             below, a period lasts over 6000 chords of travel",
        )?;
    }
    let mut increasing = f.k.clone();
    increasing.sort_by(f64::total_cmp);
    if let Some(pair) = increasing.windows(2).find(|pair| pair[0] == pair[1]) {
        let list: Vec<String> = f.k.iter().map(|&k| toml_float(k)).collect();
        return Err(InvalidValue {
            path: "frequency_response.k",
            value: format!("[{}]", list.join(", ")),
            allowed: format!(
                "k = {} is given twice: give each reduced frequency once",
                toml_float(pair[0])
            ),
        });
    }
    if let Some(t) = f.time_discrete {
        count(
            "frequency_response.time_discrete.steps_per_period",
            t.steps_per_period,
            t.steps_per_period >= 4,
            "the BDF2 symbol needs at least 4 steps per period",
        )?;
    }
    real(
        "frequency_response.tolerance",
        f.tolerance,
        f.tolerance > 0.0 && f.tolerance < 1.0,
        "the relative tolerance of the linear solves must lie in (0, 1)",
    )?;
    limited(&FREQUENCY_KRYLOV_DIMENSION, f.krylov_dimension)?;
    if f.static_alpha_deg.len() == 1 {
        return Err(InvalidValue {
            path: "frequency_response.static_alpha_deg",
            value: format!("{:?}", f.static_alpha_deg),
            allowed: "give at least two angles (the curve's second and third derivatives are \
                      fitted to them), such as [4.5, 4.75, 5.25, 5.5], or none"
                .to_owned(),
        });
    }
    for &alpha in &f.static_alpha_deg {
        real(
            "frequency_response.static_alpha_deg",
            alpha,
            alpha.abs() < 30.0 && alpha != alpha_deg,
            "each angle must satisfy |alpha| < 30 deg and differ from flow.alpha_deg",
        )?;
    }
    Ok(())
}

/// The ranges of `[motion]` and `[time]`.
fn validate_unsteady(unsteady: &Unsteady) -> Result<(), InvalidValue> {
    match &unsteady.motion {
        MotionConfig::Pitch(harmonic) | MotionConfig::Plunge(harmonic) => {
            real(
                "motion.alpha0_deg",
                harmonic.alpha0_deg,
                harmonic.alpha0_deg.abs() < 30.0,
                "the mean angle of attack must lie in (-30, 30) degrees",
            )?;
            real(
                "motion.alpha1_deg",
                harmonic.alpha1_deg,
                harmonic.alpha0_deg.abs() + harmonic.alpha1_deg.abs() < 30.0,
                &format!(
                    "the angle of attack alpha0 +- alpha1 must stay in (-30, 30) degrees, so \
                     |alpha1| < {} with alpha0 = {}",
                    30.0 - harmonic.alpha0_deg.abs(),
                    harmonic.alpha0_deg
                ),
            )?;
            real(
                "motion.k",
                harmonic.k,
                (MIN_REDUCED_FREQUENCY..=MAX_REDUCED_FREQUENCY).contains(&harmonic.k),
                "the reduced frequency k = omega c / (2 V) must lie in [0.001, 10]: below, a \
                 period lasts over 6000 chords of travel; above, a period is shorter than the \
                 time sound takes to cross a tenth of the chord",
            )?;
        }
        MotionConfig::Ramp(ramp) => {
            for (path, alpha) in [
                ("motion.alpha_start_deg", ramp.alpha_start_deg),
                ("motion.alpha_end_deg", ramp.alpha_end_deg),
            ] {
                real(
                    path,
                    alpha,
                    alpha.abs() < 30.0,
                    "the angle of attack must lie in (-30, 30) degrees",
                )?;
            }
            real(
                "motion.duration",
                ramp.duration,
                ramp.duration > 0.0,
                "the ramp duration must be > 0 (time units c / a_inf)",
            )?;
        }
        MotionConfig::History(history) => {
            if history.file.as_os_str().is_empty() {
                return Err(InvalidValue {
                    path: "motion.file",
                    value: "\"\"".to_owned(),
                    allowed: "the motion history file path must not be empty".to_owned(),
                });
            }
        }
    }

    validate_time(&unsteady.time)
}
