//! `[dynamics]`: a free response, the motion coming from a rigid-body model integrated together
//! with the flow (issue 6), instead of a prescribed `[motion]`. `[time]` sets the length and the
//! step of the run in periods of the model's fastest wind-off mode.

use std::fmt;
use std::path::PathBuf;

use serde::Deserialize;

use super::limits::{
    DYNAMICS_RELEASE_PITCH_DEG, DYNAMICS_RELEASE_PLUNGE, DYNAMICS_SUB_ITERATION_TOLERANCE,
    DYNAMICS_SUB_ITERATIONS, DYNAMICS_SWAP_TO_ROM_AFTER_PERIODS,
};
use super::ranges::{bounded, limited, real, validate_time};
use super::schema::{
    DEFAULT_INNER_DROP_ORDERS, DEFAULT_INNER_ITERATIONS, DEFAULT_PERIODS, DEFAULT_STEPS_PER_PERIOD,
    TimeTable,
};
use super::{InvalidValue, MotionConfig, ScenarioErrorKind, TimeConfig, TimeScheme, TimeSpan};

/// `[dynamics]`: the rigid-body model and how it is released and coupled.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsConfig {
    /// Rigid-body model file (`models/*.toml`, required, non-empty); a relative path is resolved
    /// against the scenario file's folder. Read by the run, which checks its values.
    pub model: PathBuf,
    /// Plant backend; default [`PlantBackend::Ode`].
    #[serde(default)]
    pub backend: PlantBackend,
    /// Initial pitch above the spring's rest angle, degrees (default 0), finite, `|x| < 30`.
    /// The run starts from rest there, in the converged steady flow.
    #[serde(default)]
    pub release_pitch_deg: f64,
    /// Initial plunge, chords, positive up (default 0; typical sections only), finite,
    /// `|h| <= 1`.
    #[serde(default)]
    pub release_plunge: f64,
    /// Largest number of repeated flow steps per time step until the motion converges
    /// (default 0: one predictor-corrector pass).
    #[serde(default)]
    pub sub_iterations: usize,
    /// Sub-iterations stop when pitch (radians) and plunge (chords) change by at most this
    /// (default 1e-8), finite, `> 0`.
    #[serde(default = "default_tolerance")]
    pub sub_iteration_tolerance: f64,
    /// Which aerodynamics the section flies with; default [`AeroChoice::Cfd`].
    #[serde(default)]
    pub aero: AeroChoice,
    /// Reduced-order model file (`models/paper_*.toml`): flown with `aero = "rom"` (required
    /// there); with `aero = "cfd"` its lag model runs beside the CFD as an observer with its
    /// own states (`rom_monitor.csv`) and is what the swap continues with. A relative path is
    /// resolved against the scenario file's folder. The run checks its Mach number, pivot and
    /// angle-of-attack range against the scenario.
    #[serde(default)]
    pub rom_model: Option<PathBuf>,
    /// Which model of the file: `"taylor"` (the five derivatives) or `"lag"` (the lag states
    /// of its `[lag]` table); default `lag` where the file has one, else `taylor`. An
    /// observer beside the CFD is always the lag model.
    #[serde(default)]
    pub rom_kind: Option<RomKind>,
    /// With `aero = "cfd"` and the sensitivities on: run the CFD for this many periods of the
    /// fastest wind-off mode, then continue with the reduced-order model of the last step's
    /// live derivatives (default: no swap); finite, `> 0` and below `time.periods`.
    #[serde(default)]
    pub swap_to_rom_after_periods: Option<f64>,
}

/// The aerodynamic model of a free response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AeroChoice {
    /// `"cfd"`: the Euler solver every step (with the live reduced-order monitor when the
    /// sensitivities are on).
    #[default]
    Cfd,
    /// `"rom"`: the reduced-order model of `dynamics.rom_model` alone; no grid, no flow.
    Rom,
}

impl fmt::Display for AeroChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Cfd => "CFD",
            Self::Rom => "reduced-order model",
        })
    }
}

pub use crate::rom::RomKind;

fn default_tolerance() -> f64 {
    1e-8
}

/// Which integrator carries the rigid body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantBackend {
    /// `"ode"`: Dop853 (`ode_solvers`) over each step; inelastic stops at step ends.
    #[default]
    Ode,
    /// `"rapier"`: rapier2d bodies and joints, first-order symplectic Euler.
    Rapier,
}

impl fmt::Display for PlantBackend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Ode => "ode_solvers Dop853",
            Self::Rapier => "rapier2d",
        })
    }
}

/// A free-response run: `[dynamics]` and `[time]`.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeResponse {
    /// `[dynamics]`.
    pub dynamics: DynamicsConfig,
    /// `[time]`: `periods` and `steps_per_period` count periods of the fastest wind-off mode of
    /// the model (defaults 3 and 128); BDF2 only.
    pub time: TimeConfig,
}

/// Builds the free response from `[dynamics]` and `[time]`: `[motion]` is rejected beside it,
/// and so are the `[time]` keys of non-periodic motions and the explicit scheme.
pub(super) fn resolve(
    dynamics: DynamicsConfig,
    motion: Option<MotionConfig>,
    time: Option<TimeTable>,
) -> Result<FreeResponse, ScenarioErrorKind> {
    let inapplicable = |path: &str, reason: &str| ScenarioErrorKind::Inapplicable {
        path: path.to_owned(),
        reason: reason.to_owned(),
    };
    if motion.is_some() {
        return Err(inapplicable(
            "motion",
            "a scenario with [dynamics] takes its motion from the rigid-body model: give either \
             [motion] (prescribed) or [dynamics] (free response)",
        ));
    }
    match (dynamics.aero, &dynamics.rom_model) {
        (AeroChoice::Rom, None) => {
            return Err(ScenarioErrorKind::MissingField {
                table: "dynamics".to_owned(),
                field: "rom_model".to_owned(),
            });
        }
        (AeroChoice::Cfd, Some(_)) if dynamics.rom_kind == Some(RomKind::Taylor) => {
            return Err(inapplicable(
                "dynamics.rom_kind",
                "beside the CFD a model file runs as a lag-state observer (aero = \"cfd\" \
                 builds its Taylor model from the live derivatives)",
            ));
        }
        _ => {}
    }
    if dynamics.aero == AeroChoice::Rom && dynamics.swap_to_rom_after_periods.is_some() {
        return Err(inapplicable(
            "dynamics.swap_to_rom_after_periods",
            "the swap ends a CFD window: it needs aero = \"cfd\"",
        ));
    }
    let table = time.unwrap_or_default();
    let periodic = "a free response runs for `time.periods` periods of the model's fastest \
                    wind-off mode, in `time.steps_per_period` steps each";
    if table.dt.is_some() {
        return Err(inapplicable("time.dt", periodic));
    }
    if table.duration.is_some() {
        return Err(inapplicable("time.duration", periodic));
    }
    if table.scheme != TimeScheme::Bdf2 {
        return Err(inapplicable(
            "time.scheme",
            "a free response couples the flow through BDF2 dual time stepping (\"bdf2\")",
        ));
    }
    Ok(FreeResponse {
        dynamics,
        time: TimeConfig {
            scheme: table.scheme,
            span: TimeSpan::Periodic {
                periods: table.periods.unwrap_or(DEFAULT_PERIODS),
                steps_per_period: table.steps_per_period.unwrap_or(DEFAULT_STEPS_PER_PERIOD),
            },
            inner_iterations: table.inner_iterations.unwrap_or(DEFAULT_INNER_ITERATIONS),
            inner_drop_orders: table.inner_drop_orders.unwrap_or(DEFAULT_INNER_DROP_ORDERS),
            checkpoint_every: table.checkpoint_every,
            vtk_every: table.vtk_every,
        },
    })
}

/// The ranges of `[dynamics]` and `[time]`.
pub(super) fn validate(free: &FreeResponse) -> Result<(), InvalidValue> {
    let d = &free.dynamics;
    if d.model.as_os_str().is_empty() {
        return Err(InvalidValue {
            path: "dynamics.model",
            value: "\"\"".to_owned(),
            allowed: "the rigid-body model file path must not be empty".to_owned(),
        });
    }
    bounded(&DYNAMICS_RELEASE_PITCH_DEG, d.release_pitch_deg)?;
    bounded(&DYNAMICS_RELEASE_PLUNGE, d.release_plunge)?;
    limited(&DYNAMICS_SUB_ITERATIONS, d.sub_iterations)?;
    bounded(&DYNAMICS_SUB_ITERATION_TOLERANCE, d.sub_iteration_tolerance)?;
    if let (Some(window), TimeSpan::Periodic { periods, .. }) =
        (d.swap_to_rom_after_periods, free.time.span)
    {
        real(
            DYNAMICS_SWAP_TO_ROM_AFTER_PERIODS.key,
            window,
            window > 0.0 && window < periods,
            &format!(
                "{}, time.periods = {}",
                DYNAMICS_SWAP_TO_ROM_AFTER_PERIODS.allowed,
                crate::output::toml_float(periods)
            ),
        )?;
    }
    validate_time(&free.time)
}

impl fmt::Display for FreeResponse {
    /// One line for the dynamics, one for the time stepping.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = &self.dynamics;
        write!(
            f,
            "dynamics  free response of {} ({} backend), released {} deg above rest",
            d.model.display(),
            d.backend,
            d.release_pitch_deg
        )?;
        if d.release_plunge != 0.0 {
            write!(f, " and {} chords up", d.release_plunge)?;
        }
        match &d.rom_model {
            Some(rom) => write!(f, ", flying the {} {}", d.aero, rom.display())?,
            None => write!(f, ", flying the {}", d.aero)?,
        }
        if let Some(periods) = d.swap_to_rom_after_periods {
            write!(
                f,
                " for {periods} periods, then the reduced-order model of its live derivatives"
            )?;
        }
        if d.sub_iterations > 0 {
            write!(
                f,
                ", up to {} sub-iterations to {}",
                d.sub_iterations, d.sub_iteration_tolerance
            )?;
        }
        writeln!(f)?;
        if let TimeSpan::Periodic {
            periods,
            steps_per_period,
        } = self.time.span
        {
            writeln!(
                f,
                "time      BDF2, {periods} periods of the fastest wind-off mode, {steps_per_period} \
                 steps each, inner iterations <= {} to -{} orders",
                self.time.inner_iterations, self.time.inner_drop_orders
            )?;
        }
        Ok(())
    }
}
