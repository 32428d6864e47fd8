//! Setting a run up, the one place every driver, the command line and the FMU build from: the
//! grid and the discretisation of a scenario, its steady settings, the steady start of the CFD
//! (the converged flow and its steady tangents), the maneuver and the time-step plan, and the
//! rigid-body and reduced-order model files of a free response, each checked against the
//! scenario. [`read_inputs`] reads every file a scenario refers to, as a run does before it
//! writes anything, so that `check` and `fmu` refuse what `run` would.

use std::f64::consts::PI;
use std::io;
use std::path::{Path, PathBuf};

use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};

use crate::cfd_model::CfdModel;
use crate::checkpoint::{Checkpoint, CheckpointError, content_digest};
use crate::dynamics::motion::SectionMotion;
use crate::dynamics::{RigidBodyModel, Section, SectionState};
use crate::flow::{Discretisation, FluxScheme, Reconstruction, WallGhost};
use crate::gas::Gas;
use crate::geometry::conformal::{self, SquareGridParams};
use crate::geometry::naca::TrailingEdge;
use crate::geometry::ogrid::{self, OGridParams};
use crate::geometry::plot3d::read_plot3d;
use crate::geometry::{Airfoil, Grid, GridError, Metrics, SectionCoordinates};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::maneuver::{ForcedPitch, ForcedPlunge, Maneuver, PrescribedHistory, Ramp};
use crate::output::summary::SteadyRecord;
use crate::rom::{BuildOptions, LagRom, ModelError, ModelFile, ReducedModel};
use crate::scenario::{
    self, AeroChoice, FreeResponse, GridConfig, MotionConfig, Scenario, SectionChoice, TimeSpan,
    Unsteady,
};
use crate::sensitivity::{TangentReport, TangentSettings, TangentSolver, TimeDomainPoint};
use crate::time::{
    Convergence, DualTimeSettings, IterationReport, Sensitivities, SolverError, SteadySettings,
    SteadySolver,
};

use super::DriverError;
use super::derivatives;

/// Reads and checks every file `scenario` refers to, as a run does before it starts: the
/// grid (read, or generated), the motion history, the rigid-body model, the reduced-order
/// model file and the time-domain runs of a frequency response. Returns the grid, or `None` for a free response flown with a reduced-order
/// model alone, which needs none.
pub fn read_inputs(scenario: &Scenario) -> Result<Option<Grid>, DriverError> {
    if let Some(free) = &scenario.free_response {
        load_section(scenario, free)?;
        load_observer(scenario, free)?;
        if load_rom(scenario, free)?.is_some() {
            return Ok(None);
        }
    }
    if let Some(unsteady) = &scenario.unsteady {
        build_maneuver(scenario, unsteady)?;
    }
    if let Some(frequency) = &scenario.frequency_response {
        time_domain_points(&frequency.time_domain)?;
    }
    build_grid(scenario).map(Some)
}

/// The first harmonics of the forced runs `[frequency_response] time_domain` names, each by
/// its output folder or its `summary.json`.
pub fn time_domain_points(runs: &[PathBuf]) -> Result<Vec<TimeDomainPoint>, DriverError> {
    runs.iter()
        .map(|run| {
            let path = if run.is_dir() {
                run.join("summary.json")
            } else {
                run.clone()
            };
            let bad = |message: String| DriverError::TimeDomainRun {
                path: path.clone(),
                message,
            };
            let text =
                std::fs::read_to_string(&path).map_err(|e| bad(format!("cannot read it: {e}")))?;
            let summary: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| bad(format!("not the summary.json of a run: {e}")))?;
            let point = summary.get("first_harmonic").ok_or_else(|| {
                bad("no first_harmonic: give a forced pitch or plunge run of aerosens".to_owned())
            })?;
            serde_json::from_value(point.clone()).map_err(|e| bad(format!("first_harmonic: {e}")))
        })
        .collect()
}

/// The checkpoint a resumed run continues from, checked against the scenario and the grid.
/// Errors say what is wrong with the file in a sentence of their own and how to start over.
pub fn load_checkpoint(
    path: &Path,
    scenario: &Scenario,
    grid: &Grid,
) -> Result<Checkpoint, DriverError> {
    let refuse = |what: String| DriverError::Resume {
        message: format!("{what}; run without --resume to start over"),
    };
    let checkpoint = Checkpoint::load(path).map_err(|e| match e {
        CheckpointError::Io { source, .. } if source.kind() == io::ErrorKind::NotFound => {
            refuse(format!(
                "{} does not exist (the run wrote none: it had not reached \
                 time.checkpoint_every = {} steps, or that is 0)",
                path.display(),
                scenario
                    .unsteady
                    .as_ref()
                    .map_or(0, |u| u.time.checkpoint_every)
            ))
        }
        CheckpointError::Io { source, .. } => {
            refuse(format!("{} cannot be read ({source})", path.display()))
        }
        e => refuse(e.to_string()),
    })?;
    if checkpoint.scenario_digest != scenario.digest
        || checkpoint.ni != grid.ni
        || checkpoint.nj != grid.nj
    {
        return Err(refuse(format!(
            "{} was written by another scenario or grid",
            path.display()
        )));
    }
    Ok(checkpoint)
}

/// The steady state a time-accurate run starts from at the motion's first instant `k0`: its
/// speed, angle of attack and pitch rate with every other rate zero, a steady pull-up, the one
/// steady state with a pitch rate whose undisturbed air is at rest (starting at rest instead,
/// the sudden pitch rate of the first step sets the far field rotating at `q r`).
pub fn steady_start(k0: &Kinematics) -> Kinematics {
    Kinematics {
        q: k0.q,
        ..Kinematics::steady(k0.v, k0.alpha)
    }
}

/// Builds the grid a scenario asks for: generated around its section, or read from a file.
/// Errors name the grid file, or the scenario's `[grid]` table and what to change there.
pub fn build_grid(scenario: &Scenario) -> Result<Grid, DriverError> {
    let origin = || format!("scenario `{}` [grid]", scenario.case.name);
    let grid_error = |error| DriverError::Grid {
        origin: origin(),
        error,
    };
    let settings = match &scenario.grid {
        GridConfig::File(path) => {
            return read_plot3d(path).map_err(|error| match error {
                // These name the file themselves.
                GridError::Io { .. } | GridError::Malformed { .. } => DriverError::GridFile(error),
                error => DriverError::Grid {
                    origin: path.display().to_string(),
                    error,
                },
            });
        }
        GridConfig::Square(square) => {
            let params = SquareGridParams {
                n: square.n,
                far_field_radius: square.far_field_radius,
            };
            return conformal::generate(&airfoil(scenario)?, &params).map_err(grid_error);
        }
        GridConfig::Generate(settings) => settings,
    };
    let section = airfoil(scenario)?;
    let defaults = OGridParams::for_section(
        &section,
        settings.ni,
        settings.nj,
        settings.far_field_radius,
    );
    let params = OGridParams {
        ni: settings.ni,
        nj: settings.nj,
        far_field_radius: settings.far_field_radius,
        wall_spacing: settings.wall_spacing.unwrap_or(defaults.wall_spacing),
        leading_edge_spacing: settings
            .leading_edge_spacing
            .unwrap_or(defaults.leading_edge_spacing),
        trailing_edge_spacing: settings
            .trailing_edge_spacing
            .unwrap_or(defaults.trailing_edge_spacing),
    };
    ogrid::generate(&section, &params).map_err(|error| {
        // A spacing the user never set is not theirs to fix: name the cell count that made
        // the default misfit and what to set instead.
        if let GridError::InvertedCell { i, j, .. } = error {
            return DriverError::GridDefault {
                origin: origin(),
                message: format!(
                    "grid.ni = {}, grid.nj = {}: the generated grid folds at cell ({i}, {j}), \
                     its wall cells {:.1e} chords long and {:.1e} high are too thin for the \
                     marching; use fewer cells around (grid.ni) or a smaller \
                     grid.wall_spacing",
                    params.ni,
                    params.nj,
                    ogrid::uniform_wall_spacing(&section, params.ni),
                    params.wall_spacing
                ),
            };
        }
        let GridError::InvalidParameter { field, allowed, .. } = &error else {
            return grid_error(error);
        };
        let defaulted = match *field {
            "wall_spacing" => settings.wall_spacing.is_none(),
            "leading_edge_spacing" => settings.leading_edge_spacing.is_none(),
            "trailing_edge_spacing" => settings.trailing_edge_spacing.is_none(),
            _ => false,
        };
        if !defaulted {
            return grid_error(error);
        }
        let message = if *field == "wall_spacing" {
            format!(
                "grid.nj = {}: the default grid.wall_spacing = {} (not set in the scenario) is \
                 {allowed}; set grid.wall_spacing smaller, or use fewer cells outward",
                params.nj, params.wall_spacing
            )
        } else {
            let uniform = ogrid::uniform_wall_spacing(&section, params.ni);
            let default = if *field == "leading_edge_spacing" {
                params.leading_edge_spacing
            } else {
                params.trailing_edge_spacing
            };
            let ni_max = 2 * (uniform * (params.ni / 2) as f64 / default).floor() as usize;
            format!(
                "grid.ni = {}: {} cells around leave a uniform wall spacing of {uniform:.3e} \
                 chords, less than the default grid.{field} = {default} (not set in the \
                 scenario); set grid.leading_edge_spacing and grid.trailing_edge_spacing to \
                 at most {uniform:.3e}, or use at most {ni_max} cells around",
                params.ni, params.ni
            )
        };
        DriverError::GridDefault {
            origin: origin(),
            message,
        }
    })
}

/// The section of a scenario's `[geometry]`, for the grid generators: a NACA section, or the
/// one through the points of its coordinate file (errors name the file and the line).
pub fn airfoil(scenario: &Scenario) -> Result<Airfoil, DriverError> {
    let geometry = &scenario.geometry;
    match (geometry.section, &geometry.coordinates) {
        (SectionChoice::File, Some(path)) => Airfoil::read(path).map_err(DriverError::GridFile),
        (SectionChoice::Naca(designation), _) => {
            let trailing_edge = match geometry.trailing_edge {
                scenario::TrailingEdge::Sharp => TrailingEdge::Sharp,
                scenario::TrailingEdge::Closed => TrailingEdge::Closed,
            };
            Airfoil::naca(designation, trailing_edge).map_err(|error| DriverError::Grid {
                origin: format!("scenario `{}` [geometry]", scenario.case.name),
                error,
            })
        }
        (SectionChoice::File, None) => Err(DriverError::Grid {
            origin: format!("scenario `{}` [geometry]", scenario.case.name),
            error: GridError::InvalidParameter {
                field: "coordinates",
                value: "(not given)".to_owned(),
                allowed: "section = \"file\" needs the coordinate file geometry.coordinates",
            },
        }),
    }
}

/// The spatial discretisation a scenario asks for, on a grid.
pub fn build_discretisation(scenario: &Scenario, grid: &Grid) -> Discretisation {
    let solver = &scenario.solver;
    let mut disc = Discretisation::new(
        Gas {
            gamma: scenario.flow.gamma,
        },
        Metrics::new(grid),
        match solver.flux {
            scenario::Flux::Hll => FluxScheme::Hll,
            scenario::Flux::Hllc => FluxScheme::Hllc,
            scenario::Flux::Hllem => FluxScheme::Hllem,
        },
        match solver.reconstruction {
            scenario::Reconstruction::Muscl => Reconstruction::VanAlbada {
                threshold: solver.limiter_threshold,
            },
            scenario::Reconstruction::FirstOrder => Reconstruction::FirstOrder,
        },
        solver.vortex_correction,
        scenario.geometry.pivot,
    );
    disc.wall_ghost = match solver.wall_ghost {
        scenario::WallGhost::Mirror => WallGhost::Mirror,
        scenario::WallGhost::Extrapolated => WallGhost::Extrapolated,
    };
    disc
}

/// The steady-iteration settings of a scenario.
pub fn steady_settings(scenario: &Scenario) -> SteadySettings {
    let s = &scenario.solver;
    SteadySettings {
        cfl: s.cfl,
        cfl_max: s.cfl_max,
        cfl_growth: s.cfl_growth,
        max_iterations: s.max_iterations,
        residual_drop_orders: s.residual_drop_orders,
        stall_iterations: s.stall_iterations,
        first_order_iterations: s.first_order_iterations,
        krylov_dimension: s.krylov_dimension,
        coarse_levels: s.coarse_levels,
        preconditioner: match s.preconditioner {
            scenario::Preconditioner::LineGaussSeidel => {
                crate::time::Preconditioner::LineGaussSeidel
            }
            scenario::Preconditioner::BlockGaussSeidel => {
                crate::time::Preconditioner::BlockGaussSeidel
            }
            scenario::Preconditioner::LuSgs => crate::time::Preconditioner::LuSgs,
        },
        ..SteadySettings::default()
    }
}

/// How the steady start of a time-accurate run ended (keys of its `summary.json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyStart {
    /// Iterations run.
    pub steady_iterations: usize,
    /// Orders the density residual dropped.
    pub steady_start_drop_orders: f64,
    /// Whether the drop reached `solver.residual_drop_orders` (else it stalled or hit the
    /// iteration limit, and the run started from that state).
    pub steady_start_converged: bool,
}

impl From<Convergence> for SteadyStart {
    fn from(c: Convergence) -> Self {
        Self {
            steady_iterations: c.last.iteration,
            steady_start_drop_orders: c.last.drop_orders,
            steady_start_converged: c.converged(),
        }
    }
}

/// Refuses to start `what` from a steady state that reached only `drop_orders` (not
/// converged), unless the scenario allows it by `solver.allow_unconverged_start`.
pub fn require_converged_start(
    scenario: &Scenario,
    converged: bool,
    drop_orders: f64,
    what: &'static str,
) -> Result<(), DriverError> {
    if converged || scenario.solver.allow_unconverged_start {
        return Ok(());
    }
    Err(DriverError::UnconvergedStart {
        case: scenario.case.name.clone(),
        what,
        drop_orders,
        required: scenario.solver.residual_drop_orders,
    })
}

/// Shows a steady iteration's residual on `bar`: the steady start of a long run can take
/// minutes on a fine grid.
pub fn show_residual(bar: &ProgressBar) -> impl FnMut(&IterationReport) + '_ {
    |report| {
        bar.set_position(report.iteration as u64);
        bar.set_message(format!(
            "residual {:.2e} (-{:.2} orders)  Cl {:.6}",
            report.residual[0], report.drop_orders, report.coefficients.cl
        ));
    }
}

/// The CFD of a time-accurate run at its start: the steady flow at the start kinematics,
/// converged, ready to step, carrying its steady tangents when sensitivities are on.
pub struct CfdStart {
    /// The flow behind the [`AeroModel`](crate::aero_model::AeroModel) interface.
    pub model: CfdModel,
    /// How the steady iteration ended.
    pub steady: SteadyStart,
    /// Cl, Cd, Cm of the converged steady flow.
    pub coefficients: ForceCoefficients<f64>,
    /// The steady tangent solve, when sensitivities are on: the derivatives at the start.
    pub tangents: Option<TangentReport>,
}

/// Converges the steady flow of `disc` at `start` with the scenario's steady settings (until
/// converged or at the iteration limit, `on_iteration` told of each iteration), solves its
/// steady tangents when `tangents` is given, and starts the CFD model from there.
pub fn start_cfd(
    scenario: &Scenario,
    disc: Discretisation,
    start: Kinematics,
    dual_time: DualTimeSettings,
    tangents: Option<TangentSettings>,
    mut on_iteration: impl FnMut(&IterationReport),
) -> Result<CfdStart, SolverError> {
    let mut steady = SteadySolver::new(disc, start, steady_settings(scenario));
    let steady_start = SteadyStart::from(steady.converge(&mut on_iteration)?);
    let coefficients = steady.current_coefficients();
    let start_tangents = tangents.map(|t| (t, derivatives::steady_tangents(&steady, t)));
    let solver = start_tangents
        .as_ref()
        .map(|(t, _)| TangentSolver::new(steady.discretisation(), *t));
    let mut model = CfdModel::new(steady, dual_time);
    let mut report = None;
    if let (Some(solver), Some((_, (r, initial)))) = (solver, start_tangents) {
        model = model.with_sensitivities(Sensitivities::new(solver, initial));
        report = Some(r);
    }
    Ok(CfdStart {
        model,
        steady: steady_start,
        coefficients,
        tangents: report,
    })
}

/// The section of the scenario's model, checked against the scenario: the pivot must be the
/// scenario's moment reference, a release plunge needs a plunge degree of freedom, the release
/// must lie within the stops. Errors are input errors naming the model file.
pub fn load_section(scenario: &Scenario, free: &FreeResponse) -> Result<Section, DriverError> {
    let path = &free.dynamics.model;
    let model = RigidBodyModel::from_file(path).map_err(DriverError::Model)?;
    let section = model.section(scenario.flow.mach);
    let input = |message: String| DriverError::DynamicsInput {
        origin: format!("scenario `{}` [dynamics]", scenario.case.name),
        message,
    };
    let pivot = scenario.geometry.pivot;
    if (0..2).any(|i| (pivot[i] - section.pivot[i]).abs() > 1e-12) {
        return Err(input(format!(
            "the model {} has its pivot at [{}, {}] chords but geometry.pivot = [{}, {}]: the \
             moment reference of the flow must be the model's pivot",
            path.display(),
            section.pivot[0],
            section.pivot[1],
            pivot[0],
            pivot[1]
        )));
    }
    if section.plunge.is_none() && free.dynamics.release_plunge != 0.0 {
        return Err(input(format!(
            "dynamics.release_plunge = {}: the {} model {} has no plunge degree of freedom",
            free.dynamics.release_plunge,
            model.kind(),
            path.display()
        )));
    }
    let theta = section.rest_angle + free.dynamics.release_pitch_deg.to_radians();
    if !section.within_stops(theta) {
        return Err(input(format!(
            "dynamics.release_pitch_deg = {}: the release at {:.3} deg lies beyond the stops of {}",
            free.dynamics.release_pitch_deg,
            theta.to_degrees(),
            path.display()
        )));
    }
    Ok(section)
}

/// The model file of `dynamics.rom_model`, if any, checked against the scenario: the
/// model's Mach number and pivot must be the scenario's, and the section's rest angle (the
/// attitude the oscillation is about) must lie within the model's angle-of-attack range.
fn load_model_file(
    scenario: &Scenario,
    free: &FreeResponse,
) -> Result<Option<(ModelFile, String)>, DriverError> {
    let Some(path) = &free.dynamics.rom_model else {
        return Ok(None);
    };
    let origin = path.display().to_string();
    let model = ModelFile::load(path).map_err(DriverError::RomModel)?;
    let section = load_section(scenario, free)?;
    model
        .check_conditions(
            &origin,
            scenario.flow.mach,
            scenario.geometry.pivot,
            section.rest_angle.to_degrees(),
        )
        .map_err(DriverError::RomModel)?;
    Ok(Some((model, origin)))
}

/// The reduced-order model of `dynamics.rom_model` for `aero = "rom"` (`None` otherwise), of
/// the kind `dynamics.rom_kind` (default: lag where the file has a `[lag]` table), the lag
/// model at rest at the release. Errors are input errors naming the model file and key.
pub fn load_rom(
    scenario: &Scenario,
    free: &FreeResponse,
) -> Result<Option<ReducedModel>, DriverError> {
    if free.dynamics.aero != AeroChoice::Rom {
        return Ok(None);
    }
    let Some((model, origin)) = load_model_file(scenario, free)? else {
        return Ok(None);
    };
    let kinematics = release_kinematics(scenario, release_state(scenario, free)?);
    ReducedModel::from_model_file(&model, free.dynamics.rom_kind, &kinematics, &origin)
        .map(Some)
        .map_err(DriverError::RomModel)
}

/// The lag model that observes the CFD (`aero = "cfd"` with `dynamics.rom_model`), at rest
/// at the release; `None` without a model file. The file must have a `[lag]` table.
pub fn load_observer(
    scenario: &Scenario,
    free: &FreeResponse,
) -> Result<Option<LagRom>, DriverError> {
    if free.dynamics.aero != AeroChoice::Cfd {
        return Ok(None);
    }
    let Some((model, origin)) = load_model_file(scenario, free)? else {
        return Ok(None);
    };
    let Some(lag) = model.lag_model() else {
        return Err(DriverError::RomModel(ModelError::MissingKey {
            origin,
            key: "lag".to_owned(),
            hint: " (a model file beside the CFD runs as a lag-state observer: build it from \
                   a frequency response)"
                .to_owned(),
        }));
    };
    let kinematics = release_kinematics(scenario, release_state(scenario, free)?);
    Ok(Some(LagRom::at_rest(lag, &kinematics)))
}

/// The section's state at the release: the rest angle plus the release pitch, the release
/// plunge, at rest.
pub fn release_state(
    scenario: &Scenario,
    free: &FreeResponse,
) -> Result<SectionState, DriverError> {
    let section = load_section(scenario, free)?;
    Ok(SectionState {
        h: free.dynamics.release_plunge,
        theta: section.rest_angle + free.dynamics.release_pitch_deg.to_radians(),
        ..SectionState::default()
    })
}

/// The kinematics of the section at rest in `state`.
pub fn release_kinematics(scenario: &Scenario, state: SectionState) -> Kinematics {
    SectionMotion {
        state,
        ..SectionMotion::default()
    }
    .kinematics(scenario.flow.mach)
}

/// The maneuver of a scenario's `[motion]` table, and for a prescribed history the last time
/// of its table (where a run without `time.duration` ends).
pub fn build_maneuver(
    scenario: &Scenario,
    unsteady: &Unsteady,
) -> Result<(Box<dyn Maneuver + Sync>, Option<f64>), DriverError> {
    let v = scenario.flow.mach;
    let origin = format!("scenario `{}` [motion]", scenario.case.name);
    let motion: Result<Box<dyn Maneuver + Sync>, _> = match &unsteady.motion {
        MotionConfig::Pitch(h) => ForcedPitch::new(v, h.alpha0_deg, h.alpha1_deg, h.k)
            .map(|m| Box::new(m) as Box<dyn Maneuver + Sync>),
        MotionConfig::Plunge(h) => ForcedPlunge::new(v, h.alpha0_deg, h.alpha1_deg, h.k)
            .map(|m| Box::new(m) as Box<dyn Maneuver + Sync>),
        MotionConfig::Ramp(r) => Ramp::new(
            v,
            r.alpha_start_deg,
            r.alpha_end_deg,
            r.duration,
            r.pitching,
        )
        .map(|m| Box::new(m) as Box<dyn Maneuver + Sync>),
        MotionConfig::History(h) => {
            let history =
                PrescribedHistory::from_csv(&h.file, v).map_err(|error| DriverError::Motion {
                    origin: origin.clone(),
                    error,
                })?;
            // Runs start at t = 0 on the table's own time axis.
            let (_, last) = history.span();
            let end = match unsteady.time.span {
                TimeSpan::Stepped {
                    duration: Some(d), ..
                } => d,
                _ => last,
            };
            history
                .check_covers(0.0, end)
                .map_err(|error| DriverError::Motion {
                    origin: origin.clone(),
                    error,
                })?;
            return Ok((Box::new(history), Some(last)));
        }
    };
    motion
        .map(|m| (m, None))
        .map_err(|error| DriverError::Motion { origin, error })
}

/// The time step and the number of steps of a run: enough steps to cover `time.duration`,
/// and for a prescribed history without it, as many as end on or before the table's last
/// row `history_end` (a step beyond it would fly the motion held there, its rates jumping to
/// zero). A ratio within rounding of a whole number counts as that number.
pub fn step_plan(
    scenario: &Scenario,
    unsteady: &Unsteady,
    history_end: Option<f64>,
) -> (f64, usize) {
    let v = scenario.flow.mach;
    match unsteady.time.span {
        TimeSpan::Periodic {
            periods,
            steps_per_period,
        } => {
            let dt = unsteady.time_step(v).unwrap_or(1.0);
            (dt, (periods * steps_per_period as f64).round() as usize)
        }
        TimeSpan::Stepped { dt, duration } => {
            let slack = 1e-9;
            let steps = match (duration, history_end) {
                (Some(end), _) => (end / dt - slack).ceil(),
                (None, Some(end)) => (end / dt + slack).floor(),
                (None, None) => 1.0,
            };
            (dt, steps.max(1.0) as usize)
        }
    }
}

/// The time step and the number of steps of a free response: `time.steps_per_period` steps
/// per period of the fastest wind-off mode of `section`, for `time.periods` periods.
pub fn release_step_plan(section: &Section, free: &FreeResponse) -> (f64, usize) {
    let fastest = section
        .wind_off_frequencies()
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let TimeSpan::Periodic {
        periods,
        steps_per_period,
    } = free.time.span
    else {
        unreachable!("a free response's time span is periodic (scenario::free_response)");
    };
    let dt = 2.0 * PI / fastest / steps_per_period as f64;
    (dt, (periods * steps_per_period as f64).round() as usize)
}

/// The record of the steady flow of `scenario` on `grid` with the loads `coefficients`, as
/// a steady or frequency-response run's `summary.json` starts.
pub fn steady_record(
    scenario: &Scenario,
    grid: &Grid,
    coefficients: &ForceCoefficients<f64>,
) -> SteadyRecord {
    SteadyRecord {
        case: scenario.case.name.clone(),
        mach: scenario.flow.mach,
        alpha_deg: scenario.flow.alpha_deg,
        ni: grid.ni,
        nj: grid.nj,
        cl: coefficients.cl,
        cd: coefficients.cd,
        cm: coefficients.cm,
    }
}

/// What a run's scenario says for building a model from the run
/// ([`ModelFile::from_run_dir`](crate::rom::ModelFile::from_run_dir)): the pivot; the angle of
/// attack (`flow.alpha_deg` for a steady run, `alpha0_deg` of a harmonic motion) and its
/// range (`alpha0 -+ alpha1`, or the ends of a ramp); the cells of a generated grid; `[k, k]`
/// of a harmonic motion; the section, with the digest of its file as it is now (a coordinate
/// or grid file that has gone is named without a digest).
pub fn build_options(scenario: &Scenario) -> BuildOptions {
    let grid = match &scenario.grid {
        GridConfig::Generate(settings) => Some([settings.ni, settings.nj]),
        GridConfig::Square(settings) => Some([settings.n, settings.n]),
        GridConfig::File(_) => None,
    };
    let (alpha_ref_deg, alpha_range_deg, reduced_frequency_range) =
        match scenario.unsteady.as_ref().map(|u| &u.motion) {
            None => {
                // A frequency response's steady points span the angles its model has seen.
                let a = scenario.flow.alpha_deg;
                let range = scenario
                    .frequency_response
                    .iter()
                    .flat_map(|f| &f.static_alpha_deg)
                    .fold([a, a], |[lo, hi], &p| [lo.min(p), hi.max(p)]);
                (Some(a), Some(range), None)
            }
            Some(MotionConfig::Pitch(h) | MotionConfig::Plunge(h)) => {
                let amplitude = h.alpha1_deg.abs();
                (
                    Some(h.alpha0_deg),
                    Some([h.alpha0_deg - amplitude, h.alpha0_deg + amplitude]),
                    Some([h.k, h.k]),
                )
            }
            Some(MotionConfig::Ramp(r)) => (
                None,
                Some([
                    r.alpha_start_deg.min(r.alpha_end_deg),
                    r.alpha_start_deg.max(r.alpha_end_deg),
                ]),
                None,
            ),
            Some(MotionConfig::History(_)) => (None, None, None),
        };
    let (section, section_file) = match (&scenario.grid, &scenario.geometry.coordinates) {
        (GridConfig::File(path), _) => (format!("grid file {}", path.display()), Some(path)),
        (_, Some(path)) => {
            let name = SectionCoordinates::read(path)
                .map(|c| format!(" ({})", c.name()))
                .unwrap_or_default();
            (
                format!("coordinate file {}{name}", path.display()),
                Some(path),
            )
        }
        (_, None) => (
            format!(
                "{}, {}",
                scenario.geometry.section, scenario.geometry.trailing_edge
            ),
            None,
        ),
    };
    BuildOptions {
        pivot: Some(scenario.geometry.pivot),
        alpha_ref_deg,
        alpha_range_deg,
        grid,
        reduced_frequency_range,
        section: Some(section),
        section_digest: section_file
            .and_then(|path| std::fs::read(path).ok())
            .map(|bytes| content_digest(&bytes)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A duration is covered; a history's table is not run past, and a ratio a rounding away
    /// from a whole number is that number (628.3 / 0.4 ran one step beyond the multisine's
    /// table before).
    #[test]
    fn steps_cover_the_duration_and_stay_within_a_history() {
        let text = "[case]\nname = \"t\"\n[flow]\nmach = 0.5\nalpha_deg = 5.0\n[geometry]\n\
                    section = \"naca0012\"\npivot = [0.25, 0.0]\n[grid]\nni = 16\nnj = 4\n\
                    [motion]\nkind = \"ramp\"\nalpha_start_deg = 5.0\nalpha_end_deg = 5.5\n\
                    duration = 1.0\n[time]\nscheme = \"bdf2\"\ndt = 0.1\n";
        let scenario = Scenario::from_toml_str(text, "t.toml").unwrap();
        let plan = |dt: f64, duration: Option<f64>, history_end: Option<f64>| {
            let mut unsteady = scenario.unsteady.clone().unwrap();
            unsteady.time.span = TimeSpan::Stepped { dt, duration };
            step_plan(&scenario, &unsteady, history_end).1
        };
        assert_eq!(plan(0.3, Some(1.0), None), 4);
        assert_eq!(plan(0.1, Some(0.3), None), 3);
        assert_eq!(plan(0.4, None, Some(628.3)), 1570);
        assert_eq!(plan(0.1, None, Some(0.3)), 3);
        assert_eq!(plan(0.3, None, Some(1.0)), 3);
    }

    /// The reference pitching scenario gives what its unsteady summary lacks: the mean angle,
    /// its range alpha0 -+ alpha1, the reduced frequency, the pivot and the grid.
    #[test]
    fn conditions_of_the_reference_pitching_scenario() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_k0814.toml");
        let options = build_options(&Scenario::from_file(path).unwrap());
        assert_eq!(options.alpha_ref_deg, Some(5.0));
        let [lo, hi] = options.alpha_range_deg.unwrap();
        assert!(
            (lo - 4.8).abs() < 1e-12 && (hi - 5.2).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert_eq!(options.reduced_frequency_range, Some([0.0814, 0.0814]));
        assert_eq!(options.pivot, Some([0.25, 0.0]));
        assert_eq!(options.grid, Some([300, 100]));
    }

    /// A frequency response's model holds between its steady points: the range spans them
    /// and the reference angle.
    #[test]
    fn a_frequency_response_ranges_over_its_steady_points() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_frequency.toml");
        let range = |points: &str| {
            let set = format!("frequency_response.static_alpha_deg={points}");
            let scenario = Scenario::from_file_with_overrides(&path, &[set]).unwrap();
            build_options(&scenario).alpha_range_deg
        };
        assert_eq!(range("[4.5, 5.5]"), Some([4.5, 5.5]));
        assert_eq!(range("[5.25, 5.75]"), Some([5.0, 5.75]));
        assert_eq!(range("[]"), Some([5.0, 5.0]));
    }
}
