//! Range checks on a deserialized scenario, and the resolution of `[time]` against
//! `[motion]`.

use super::limits::{
    CASE_NAME, FLOW_ALPHA_DEG, FLOW_GAMMA, FLOW_MACH, FREQUENCY_KRYLOV_DIMENSION,
    FREQUENCY_RESPONSE_K, FREQUENCY_RESPONSE_STATIC_ALPHA_DEG, FREQUENCY_RESPONSE_STEPS_PER_PERIOD,
    FREQUENCY_RESPONSE_TOLERANCE, GEOMETRY_PIVOT, GRID_FAR_FIELD_RADIUS, GRID_LEADING_EDGE_SPACING,
    GRID_N, GRID_NI, GRID_NJ, GRID_TRAILING_EDGE_SPACING, GRID_WALL_SPACING, MOTION_ALPHA_END_DEG,
    MOTION_ALPHA_START_DEG, MOTION_ALPHA0_DEG, MOTION_ALPHA1_DEG, MOTION_DURATION, MOTION_K,
    SENSITIVITIES_KRYLOV_DIMENSION, SENSITIVITIES_MAX_CYCLES, SENSITIVITIES_STEADY_TOLERANCE,
    SENSITIVITIES_TOLERANCE, SOLVER_CFL, SOLVER_CFL_GROWTH, SOLVER_CFL_MAX, SOLVER_COARSE_LEVELS,
    SOLVER_FIRST_ORDER_ITERATIONS, SOLVER_KRYLOV_DIMENSION, SOLVER_LIMITER_THRESHOLD,
    SOLVER_MAX_ITERATIONS, SOLVER_RESIDUAL_DROP_ORDERS, SOLVER_STALL_ITERATIONS, SOLVER_THREADS,
};
use super::ranges::{bounded, count, limited, real, validate_time};
use super::schema::{
    DEFAULT_DT, DEFAULT_INNER_DROP_ORDERS, DEFAULT_INNER_ITERATIONS, DEFAULT_PERIODS,
    DEFAULT_RAMP_SETTLING, DEFAULT_STEPS_PER_PERIOD, TimeTable,
};
use super::{
    FrequencyResponseConfig, GridConfig, InvalidValue, MotionConfig, Scenario, ScenarioErrorKind,
    SectionChoice, TimeConfig, TimeScheme, TimeSpan, TrailingEdge, Unsteady,
};
use crate::geometry::SquareGridParams;
use crate::output::toml_float;

/// Most cells around the airfoil (`grid.ni`) and outward (`grid.nj`) of a generated O-grid:
/// the generator's own bound, which also holds `ni x nj` to 1e8 cells.
const MAX_NI: usize = 100_000;
const MAX_NJ: usize = 100_000;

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
    /// A coordinate file with `section = "file"` and only then, and not with a grid file; no
    /// NACA trailing-edge variant for it.
    fn validate_section(&self) -> Result<(), InvalidValue> {
        let geometry = &self.geometry;
        let refuse = |path, value: String, allowed: String| {
            Err(InvalidValue {
                path,
                value,
                allowed,
            })
        };
        match (geometry.section, &geometry.coordinates) {
            (SectionChoice::File, None) => refuse(
                "geometry.coordinates",
                "(not given)".to_owned(),
                "geometry.section = \"file\" needs the coordinate file: geometry.coordinates = \
                 \"PATH\" (Selig or Lednicer format)"
                    .to_owned(),
            ),
            (SectionChoice::Naca(designation), Some(path)) => refuse(
                "geometry.coordinates",
                format!("{:?}", path.display().to_string()),
                format!(
                    "a coordinate file is the section only with geometry.section = \"file\"; the \
                     section is {designation}"
                ),
            ),
            (SectionChoice::File, Some(path)) if path.as_os_str().is_empty() => refuse(
                "geometry.coordinates",
                "\"\"".to_owned(),
                "the coordinate file path must not be empty".to_owned(),
            ),
            (SectionChoice::File, Some(_)) if geometry.trailing_edge == TrailingEdge::Closed => {
                refuse(
                    "geometry.trailing_edge",
                    "\"closed\"".to_owned(),
                    "the closed variant is a NACA equation's; a coordinate file's trailing edge \
                     is its own (a blunt one is closed at the midpoint of its ends): leave \
                     trailing_edge at \"sharp\""
                        .to_owned(),
                )
            }
            (SectionChoice::File, Some(_)) if matches!(self.grid, GridConfig::File(_)) => refuse(
                "geometry.coordinates",
                "(given with grid.file)".to_owned(),
                "a grid file brings its own section: give either geometry.coordinates or \
                 grid.file"
                    .to_owned(),
            ),
            _ => Ok(()),
        }
    }

    /// Checks every value against the range its field documents: finite numbers, the Mach
    /// number in (0, 1), cell counts, spacings, the CFL ramp, a usable case name, a non-empty
    /// grid file path, the motion's angles, frequency and duration, the time stepping.
    /// Returns the first violation.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        let name = &self.case.name;
        if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
            return Err(InvalidValue {
                path: CASE_NAME.key,
                value: format!("{name:?}"),
                allowed: CASE_NAME.allowed.to_owned(),
            });
        }

        let flow = &self.flow;
        bounded(&FLOW_MACH, flow.mach)?;
        bounded(&FLOW_ALPHA_DEG, flow.alpha_deg)?;
        bounded(&FLOW_GAMMA, flow.gamma)?;

        let pivot = self.geometry.pivot;
        if !pivot.iter().all(|x| x.is_finite()) {
            return Err(InvalidValue {
                path: GEOMETRY_PIVOT.key,
                value: format!("[{}, {}]", toml_float(pivot[0]), toml_float(pivot[1])),
                allowed: GEOMETRY_PIVOT.allowed.to_owned(),
            });
        }
        self.validate_section()?;

        match &self.grid {
            GridConfig::Generate(settings) => {
                count(
                    GRID_NI.key,
                    settings.ni,
                    (16..=MAX_NI).contains(&settings.ni) && settings.ni % 2 == 0,
                    GRID_NI.allowed,
                )?;
                count(
                    GRID_NJ.key,
                    settings.nj,
                    (2..=MAX_NJ).contains(&settings.nj),
                    GRID_NJ.allowed,
                )?;
                bounded(&GRID_FAR_FIELD_RADIUS, settings.far_field_radius)?;
                let spacings = [
                    (GRID_WALL_SPACING, settings.wall_spacing),
                    (GRID_LEADING_EDGE_SPACING, settings.leading_edge_spacing),
                    (GRID_TRAILING_EDGE_SPACING, settings.trailing_edge_spacing),
                ];
                for (limit, spacing) in spacings {
                    if let Some(h) = spacing {
                        bounded(&limit, h)?;
                    }
                }
            }
            GridConfig::Square(settings) => {
                count(
                    GRID_N.key,
                    settings.n,
                    (SquareGridParams::MIN_N..=SquareGridParams::MAX_N).contains(&settings.n)
                        && settings.n % 2 == 0,
                    GRID_N.allowed,
                )?;
                real(
                    GRID_FAR_FIELD_RADIUS.key,
                    settings.far_field_radius,
                    settings.far_field_radius >= SquareGridParams::MIN_FAR_FIELD_RADIUS,
                    GRID_FAR_FIELD_RADIUS.allowed,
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
        bounded(&SOLVER_LIMITER_THRESHOLD, solver.limiter_threshold)?;
        bounded(&SOLVER_CFL, solver.cfl)?;
        real(
            SOLVER_CFL_MAX.key,
            solver.cfl_max,
            solver.cfl_max >= solver.cfl,
            &format!("{} = {}", SOLVER_CFL_MAX.allowed, solver.cfl),
        )?;
        bounded(&SOLVER_CFL_GROWTH, solver.cfl_growth)?;
        limited(&SOLVER_MAX_ITERATIONS, solver.max_iterations)?;
        limited(&SOLVER_KRYLOV_DIMENSION, solver.krylov_dimension)?;
        limited(&SOLVER_THREADS, solver.threads)?;
        limited(&SOLVER_COARSE_LEVELS, solver.coarse_levels)?;
        limited(&SOLVER_STALL_ITERATIONS, solver.stall_iterations)?;
        limited(
            &SOLVER_FIRST_ORDER_ITERATIONS,
            solver.first_order_iterations,
        )?;
        bounded(&SOLVER_RESIDUAL_DROP_ORDERS, solver.residual_drop_orders)?;

        let sensitivities = &self.sensitivities;
        bounded(&SENSITIVITIES_TOLERANCE, sensitivities.tolerance)?;
        bounded(
            &SENSITIVITIES_STEADY_TOLERANCE,
            sensitivities.steady_tolerance,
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
        bounded(&FREQUENCY_RESPONSE_K, k)?;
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
            FREQUENCY_RESPONSE_STEPS_PER_PERIOD.key,
            t.steps_per_period,
            t.steps_per_period >= 4,
            FREQUENCY_RESPONSE_STEPS_PER_PERIOD.allowed,
        )?;
    }
    bounded(&FREQUENCY_RESPONSE_TOLERANCE, f.tolerance)?;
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
            FREQUENCY_RESPONSE_STATIC_ALPHA_DEG.key,
            alpha,
            alpha.abs() < 30.0 && alpha != alpha_deg,
            FREQUENCY_RESPONSE_STATIC_ALPHA_DEG.allowed,
        )?;
    }
    Ok(())
}

/// The ranges of `[motion]` and `[time]`.
fn validate_unsteady(unsteady: &Unsteady) -> Result<(), InvalidValue> {
    match &unsteady.motion {
        MotionConfig::Pitch(harmonic) | MotionConfig::Plunge(harmonic) => {
            bounded(&MOTION_ALPHA0_DEG, harmonic.alpha0_deg)?;
            real(
                MOTION_ALPHA1_DEG.key,
                harmonic.alpha1_deg,
                harmonic.alpha0_deg.abs() + harmonic.alpha1_deg.abs() < 30.0,
                &format!(
                    "{}, so |alpha1| < {} with alpha0 = {}",
                    MOTION_ALPHA1_DEG.allowed,
                    toml_float(30.0 - harmonic.alpha0_deg.abs()),
                    toml_float(harmonic.alpha0_deg)
                ),
            )?;
            bounded(&MOTION_K, harmonic.k)?;
        }
        MotionConfig::Ramp(ramp) => {
            bounded(&MOTION_ALPHA_START_DEG, ramp.alpha_start_deg)?;
            bounded(&MOTION_ALPHA_END_DEG, ramp.alpha_end_deg)?;
            bounded(&MOTION_DURATION, ramp.duration)?;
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
