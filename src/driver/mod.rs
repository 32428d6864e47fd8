//! Running a scenario: build the grid and the discretisation, converge the flow (steady),
//! step it along the maneuver (unsteady, [`unsteady`]) or couple it to a rigid body (free
//! response, [`free`]), write the results (CSV, VTK, PNG, JSON) into the output folder.

pub mod derivatives;
pub mod free;
pub mod stability;
pub mod unsteady;
pub mod verification;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use crate::cfd_model::CfdModel;
use crate::flow::forces::surface_pressure;
use crate::flow::{Discretisation, FluxScheme, Reconstruction};
use crate::gas::Gas;
use crate::geometry::naca::{NacaSection, TrailingEdge};
use crate::geometry::ogrid::{self, OGridParams};
use crate::geometry::plot3d::read_plot3d;
use crate::geometry::{Grid, GridError, Metrics};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::maneuver::ManeuverError;
use crate::output::OutputError;
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::output::vtk::write_structured_grid;
use crate::scenario::{self, GridConfig, Scenario};
use crate::sensitivity::tangent::zero_tangents;
use crate::sensitivity::{TangentReport, TangentSettings, TangentSolver};
use crate::time::{
    DualTimeSettings, IterationReport, Sensitivities, SolverError, SteadySettings, SteadySolver,
};
pub use free::FreeSummary;
pub use unsteady::UnsteadySummary;

/// How to run.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Show a progress bar on the terminal.
    pub progress: bool,
    /// Continue an unsteady run from the checkpoint in the output folder.
    pub resume: bool,
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub enum RunSummary {
    /// A steady run.
    Steady(SteadySummary),
    /// An unsteady run.
    Unsteady(Box<UnsteadySummary>),
    /// A free response.
    Free(Box<FreeSummary>),
}

impl RunSummary {
    /// One line for the terminal.
    pub fn headline(&self) -> String {
        match self {
            RunSummary::Steady(s) => {
                format!(
                    "{}: Cl = {:.6}  Cd = {:.6}  Cm = {:.6}  ({} iterations, residual -{:.2} orders{}, {:.1} s)",
                    s.case,
                    s.cl,
                    s.cd,
                    s.cm,
                    s.iterations,
                    s.residual_drop_orders,
                    if s.converged { "" } else { ", NOT converged" },
                    s.wall_seconds
                ) + &steady_derivative_line(s)
            }
            RunSummary::Unsteady(u) => {
                let mut line = format!(
                    "{}: {} steps to t = {:.3}, Cl = {:.6}  Cm = {:.6}",
                    u.case, u.steps, u.t_end, u.cl, u.cm
                );
                if let (Some(l), Some(m)) = (&u.cl_cycle, &u.cm_cycle) {
                    line += &format!(
                        "; last cycle: Cl {:.6} +- {:.6} ({:+.2} deg), Cm {:.6} +- {:.6} ({:+.2} deg)",
                        l.mean, l.amplitude, l.phase_deg, m.mean, m.amplitude, m.phase_deg
                    );
                }
                if let Some(d) = &u.derivatives {
                    for (prefix, what) in [
                        ("recon", "rebuilt from the derivatives"),
                        ("linear", "linear model of the cycle-mean derivatives"),
                        ("plunge", "plunge predicted from the pitching derivatives"),
                    ] {
                        let get =
                            |k: &str| d.get(&format!("{prefix}_{k}")).and_then(|v| v.as_f64());
                        if let (Some(a), Some(b), Some(c), Some(e)) = (
                            get("cl_rms_pct"),
                            get("cl_max_pct"),
                            get("cm_rms_pct"),
                            get("cm_max_pct"),
                        ) {
                            line += &format!(
                                "\n  {what}: Cl rms {a:.2} % max {b:.2} %, Cm rms {c:.2} % max \
                                 {e:.2} % of the CFD peak-to-peak"
                            );
                        }
                    }
                }
                line + &format!(" ({:.1} s)", u.wall_seconds)
            }
            RunSummary::Free(f) => f.headline(),
        }
    }
}

/// The steady derivatives for the terminal, when computed.
fn steady_derivative_line(s: &SteadySummary) -> String {
    let get = |k: &str| s.derivatives.get(k).copied();
    match (get("cl_alpha"), get("cm_alpha"), get("cl_q"), get("cm_q")) {
        (Some(cla), Some(cma), Some(clq), Some(cmq)) => format!(
            "\n  Cl_alpha = {cla:.4}  Cm_alpha = {cma:.4}  Cl_q = {clq:.4}  Cm_q = {cmq:.4} \
             (per rad, per q c/(2V); all fifteen in derivatives.csv); tangent defect {:.1e} \
             of the forcing in {} GMRES iterations, {:.1} s",
            s.tangent_relative_defect.unwrap_or(f64::NAN),
            s.tangent_krylov_iterations.unwrap_or(0),
            s.tangent_seconds.unwrap_or(0.0),
        ),
        _ => String::new(),
    }
}

/// What a steady run produced (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadySummary {
    /// Scenario name.
    pub case: String,
    /// Free-stream Mach number.
    pub mach: f64,
    /// Angle of attack, degrees.
    pub alpha_deg: f64,
    /// Cells around the body.
    pub ni: usize,
    /// Cells outward.
    pub nj: usize,
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient (spurious, numerical, in inviscid subsonic flow).
    pub cd: f64,
    /// Pitching-moment coefficient about the pivot, positive nose up.
    pub cm: f64,
    /// Orders of magnitude the density residual dropped.
    pub residual_drop_orders: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the requested residual drop was reached.
    pub converged: bool,
    /// Wall-clock time of the iterations, seconds.
    pub wall_seconds: f64,
    /// With sensitivities on: the steady tangent solve's wall-clock time, seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tangent_seconds: Option<f64>,
    /// With sensitivities on: GMRES iterations of the steady tangent solve.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tangent_krylov_iterations: Option<usize>,
    /// With sensitivities on: the largest defect of the tangent equations relative to their
    /// forcing at the end of the solve (above `sensitivities.tolerance` if the cycle limit
    /// stopped it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tangent_relative_defect: Option<f64>,
    /// With sensitivities on: the steady stability derivatives, non-dimensional, as flat keys
    /// `cl_alpha`, `cl_alphadot`, ..., `cm_qdot`.
    #[serde(flatten)]
    pub derivatives: std::collections::BTreeMap<String, f64>,
}

/// What can stop a run.
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    /// The grid could not be built or read (bad input).
    #[error("{origin}: {error}")]
    Grid {
        /// The scenario or grid file the problem comes from.
        origin: String,
        /// The geometry error.
        error: GridError,
    },
    /// The iteration diverged; results up to then are in the output folder.
    #[error("{error}; the history so far is in {}", out_dir.display())]
    Diverged {
        /// The solver error, with iteration and cell.
        error: SolverError,
        /// The output folder.
        out_dir: PathBuf,
    },
    /// The motion could not be built (bad input).
    #[error("{origin}: {error}")]
    Motion {
        /// Where the motion comes from.
        origin: String,
        /// The maneuver error.
        error: ManeuverError,
    },
    /// A time step diverged; the last checkpoint remains.
    #[error("time step {step} (t = {time:.4}) diverged: {error}; the last good checkpoint is {}", checkpoint.display())]
    DivergedStep {
        /// The step that failed, from 1.
        step: usize,
        /// The time it was to reach.
        time: f64,
        /// The solver error.
        error: SolverError,
        /// The checkpoint file.
        checkpoint: PathBuf,
    },
    /// A checkpoint could not be written, read or used.
    #[error("{message}")]
    Resume {
        /// What is wrong, naming the file.
        message: String,
    },
    /// The rigid-body model file is unusable (bad input).
    #[error(transparent)]
    Model(crate::dynamics::ModelError),
    /// The reduced-order model file is unusable or does not fit the scenario (bad input).
    #[error(transparent)]
    RomModel(crate::rom::ModelError),
    /// The rigid-body model does not fit the scenario (bad input).
    #[error("{origin}: {message}")]
    DynamicsInput {
        /// The scenario table the problem comes from.
        origin: String,
        /// What does not fit, naming the model file.
        message: String,
    },
    /// A coupled step of a free response failed; the history so far is in the output folder.
    #[error("coupled step {step} (t = {time:.4}) failed: {error}; the history so far is in {}", out_dir.display())]
    CoupledStep {
        /// The step that failed, from 1.
        step: usize,
        /// The time it was to reach.
        time: f64,
        /// What failed.
        error: crate::dynamics::CouplingError,
        /// The output folder.
        out_dir: PathBuf,
    },
    /// Writing results failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl DriverError {
    /// Whether the error comes from the user's input (exit status 2) rather than the run.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            DriverError::Grid { .. }
                | DriverError::Motion { .. }
                | DriverError::Model(_)
                | DriverError::RomModel(_)
                | DriverError::DynamicsInput { .. }
        )
    }
}

/// Builds the grid a scenario asks for: generated around its section, or read from a file.
/// Errors name the grid file, or the scenario's `[grid]` table.
pub fn build_grid(scenario: &Scenario) -> Result<Grid, DriverError> {
    let origin = match &scenario.grid {
        GridConfig::File(path) => path.display().to_string(),
        GridConfig::Generate(_) => format!("scenario `{}` [grid]", scenario.case.name),
    };
    grid_of(scenario).map_err(|error| DriverError::Grid { origin, error })
}

fn grid_of(scenario: &Scenario) -> Result<Grid, GridError> {
    match &scenario.grid {
        GridConfig::File(path) => read_plot3d(path),
        GridConfig::Generate(settings) => {
            let trailing_edge = match scenario.geometry.trailing_edge {
                scenario::TrailingEdge::Sharp => TrailingEdge::Sharp,
                scenario::TrailingEdge::Closed => TrailingEdge::Closed,
            };
            let section =
                NacaSection::new(scenario.geometry.section.thickness_ratio(), trailing_edge)?;
            let defaults = OGridParams::default();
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
            ogrid::generate(&section, &params)
        }
    }
}

/// The spatial discretisation a scenario asks for, on a grid.
pub fn build_discretisation(scenario: &Scenario, grid: &Grid) -> Discretisation {
    let solver = &scenario.solver;
    Discretisation::new(
        Gas {
            gamma: scenario.flow.gamma,
        },
        Metrics::new(grid),
        match solver.flux {
            scenario::Flux::Hll => FluxScheme::Hll,
            scenario::Flux::Hllc => FluxScheme::Hllc,
        },
        match solver.reconstruction {
            scenario::Reconstruction::Muscl => Reconstruction::VanAlbada {
                threshold: solver.limiter_threshold,
            },
            scenario::Reconstruction::FirstOrder => Reconstruction::FirstOrder,
        },
        solver.vortex_correction,
        scenario.geometry.pivot,
    )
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
        first_order_iterations: s.first_order_iterations,
        krylov_dimension: s.krylov_dimension,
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

/// The CFD of a time-accurate run at its start: the steady flow at the start kinematics,
/// converged, ready to step, carrying its steady tangents when sensitivities are on.
pub struct CfdStart {
    /// The flow behind the [`AeroModel`](crate::aero_model::AeroModel) interface.
    pub model: CfdModel,
    /// Steady iterations run.
    pub steady_iterations: usize,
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
    let steady_iterations = loop {
        let report = steady.iterate()?;
        on_iteration(&report);
        if steady.converged(&report) || report.iteration >= scenario.solver.max_iterations {
            break report.iteration;
        }
    };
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
        steady_iterations,
        coefficients,
        tangents: report,
    })
}

/// One row of `history.csv`.
#[derive(Debug, Serialize)]
struct HistoryRow {
    iteration: usize,
    res_density: f64,
    res_x_momentum: f64,
    res_y_momentum: f64,
    res_energy: f64,
    drop_orders: f64,
    cfl: f64,
    krylov_iterations: usize,
    cl: f64,
    cd: f64,
    cm: f64,
}

impl From<&IterationReport> for HistoryRow {
    fn from(r: &IterationReport) -> Self {
        Self {
            iteration: r.iteration,
            res_density: r.residual[0],
            res_x_momentum: r.residual[1],
            res_y_momentum: r.residual[2],
            res_energy: r.residual[3],
            drop_orders: r.drop_orders,
            cfl: r.cfl,
            krylov_iterations: r.krylov_iterations,
            cl: r.coefficients.cl,
            cd: r.coefficients.cd,
            cm: r.coefficients.cm,
        }
    }
}

pub(crate) fn io_error(path: &Path, source: std::io::Error) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

pub(crate) fn csv_error(path: &Path, e: csv::Error) -> OutputError {
    io_error(path, std::io::Error::other(e))
}

/// Runs a steady scenario and writes its results into `out_dir`.
pub fn run(
    scenario: &Scenario,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<RunSummary, DriverError> {
    if let Some(free) = &scenario.free_response {
        // Bad model input fails before the grid is built and anything is written.
        free::load_section(scenario, free)?;
        free::load_observer(scenario, free)?;
        if let Some(rom) = free::load_rom(scenario, free)? {
            // The reduced-order model alone: no grid, no flow.
            fs::create_dir_all(out_dir).map_err(|e| io_error(out_dir, e))?;
            return free::run_free_rom(scenario, free, rom, out_dir, options)
                .map(|s| RunSummary::Free(Box::new(s)));
        }
    }
    let grid = build_grid(scenario)?;
    fs::create_dir_all(out_dir).map_err(|e| io_error(out_dir, e))?;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(scenario.solver.threads)
        .build()
        .map_err(|e| io_error(out_dir, std::io::Error::other(e)))?;
    pool.install(|| match (&scenario.unsteady, &scenario.free_response) {
        (None, Some(free)) => {
            let disc = build_discretisation(scenario, &grid);
            free::run_free(scenario, free, &grid, disc, out_dir, options)
                .map(|s| RunSummary::Free(Box::new(s)))
        }
        (None, None) => run_steady(scenario, &grid, out_dir, options).map(RunSummary::Steady),
        (Some(unsteady), _) => {
            let disc = build_discretisation(scenario, &grid);
            unsteady::run_unsteady(scenario, unsteady, &grid, disc, out_dir, options)
                .map(|s| RunSummary::Unsteady(Box::new(s)))
        }
    })
}

/// A progress bar of `len` steps labelled `what`, or a hidden one.
pub(crate) fn progress_bar(options: &RunOptions, len: usize, what: &str) -> ProgressBar {
    if !options.progress {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} {what} [{{bar:30}}] {{pos}}/{{len}}  {{msg}}"
        ))
        .expect("the progress template is valid")
        .progress_chars("=> "),
    );
    bar
}

/// Writes a JSON value, pretty-printed, to `path`.
pub(crate) fn write_json(path: &Path, value: &impl Serialize) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| io_error(path, std::io::Error::other(e)))?;
    let mut file = fs::File::create(path).map_err(|e| io_error(path, e))?;
    writeln!(file, "{text}").map_err(|e| io_error(path, e))
}

/// Writes the flow field of a conservative state as a VTK structured grid: density,
/// pressure, Cp, Mach number and the velocity relative to the body.
pub(crate) fn write_field(
    path: &Path,
    grid: &Grid,
    disc: &Discretisation,
    state: &[[f64; 4]],
    mach: f64,
) -> Result<(), OutputError> {
    let gas = disc.gas;
    let prim: Vec<[f64; 4]> = state.iter().map(|u| gas.primitive(u)).collect();
    let density: Vec<f64> = prim.iter().map(|w| w[0]).collect();
    let pressure: Vec<f64> = prim.iter().map(|w| w[3]).collect();
    let q_inf = 0.5 * mach * mach;
    let cp: Vec<f64> = pressure.iter().map(|p| (p - gas.p_inf()) / q_inf).collect();
    let local_mach: Vec<f64> = prim
        .iter()
        .map(|w| w[1].hypot(w[2]) / gas.sound_speed(w[0], w[3]))
        .collect();
    let velocity: Vec<[f64; 2]> = prim.iter().map(|w| [w[1], w[2]]).collect();
    write_structured_grid(
        path,
        grid,
        &[
            ("density", &density),
            ("pressure", &pressure),
            ("cp", &cp),
            ("mach", &local_mach),
        ],
        &[("velocity", &velocity)],
    )
}

fn run_steady(
    scenario: &Scenario,
    grid: &Grid,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<SteadySummary, DriverError> {
    let disc = build_discretisation(scenario, grid);
    let settings = steady_settings(scenario);
    let kinematics = Kinematics::steady(scenario.flow.mach, scenario.flow.alpha_deg.to_radians());
    let mut solver = SteadySolver::new(disc, kinematics, settings);

    let history_path = out_dir.join("history.csv");
    let mut history =
        csv::Writer::from_path(&history_path).map_err(|e| csv_error(&history_path, e))?;
    let bar = progress_bar(options, settings.max_iterations, "iterations");

    let start = Instant::now();
    let mut reports: Vec<IterationReport> = Vec::with_capacity(settings.max_iterations);
    let mut failure = None;
    for _ in 0..settings.max_iterations {
        match solver.iterate() {
            Ok(report) => {
                history
                    .serialize(HistoryRow::from(&report))
                    .map_err(|e| csv_error(&history_path, e))?;
                bar.set_position(report.iteration as u64);
                bar.set_message(format!(
                    "residual {:.2e} (-{:.2} orders)  Cl {:.6}",
                    report.residual[0], report.drop_orders, report.coefficients.cl
                ));
                let done = solver.converged(&report);
                reports.push(report);
                if done {
                    break;
                }
            }
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
        if reports.len().is_multiple_of(20) {
            history.flush().map_err(|e| io_error(&history_path, e))?;
        }
    }
    history.flush().map_err(|e| io_error(&history_path, e))?;
    bar.finish_and_clear();
    let wall_seconds = start.elapsed().as_secs_f64();

    if let Some(error) = failure {
        if scenario.output.plots {
            plot_convergence(out_dir, &reports, None)?;
        }
        return Err(DriverError::Diverged {
            error,
            out_dir: out_dir.to_path_buf(),
        });
    }

    let last = reports.last().copied();
    let coefficients = last.map_or(ForceCoefficients::default(), |r| r.coefficients);
    let tangents = scenario.sensitivities.settings().map(|settings| {
        let start = Instant::now();
        let disc = solver.discretisation();
        let mut tangent_solver = TangentSolver::new(disc, settings);
        let mut fields = zero_tangents(solver.state().len());
        let report = tangent_solver.solve(
            disc,
            solver.state(),
            solver.kinematics(),
            None,
            solver.time_term(),
            &mut fields,
        );
        (report, start.elapsed().as_secs_f64())
    });
    let derivatives = tangents
        .as_ref()
        .map(|(r, _)| r.derivatives(scenario.flow.mach));
    let summary = SteadySummary {
        case: scenario.case.name.clone(),
        mach: scenario.flow.mach,
        alpha_deg: scenario.flow.alpha_deg,
        ni: grid.ni,
        nj: grid.nj,
        cl: coefficients.cl,
        cd: coefficients.cd,
        cm: coefficients.cm,
        residual_drop_orders: last.map_or(0.0, |r| r.drop_orders),
        iterations: reports.len(),
        converged: last.is_some_and(|r| solver.converged(&r)),
        wall_seconds,
        tangent_seconds: tangents.as_ref().map(|(_, s)| *s),
        tangent_krylov_iterations: tangents.as_ref().map(|(r, _)| r.krylov_iterations),
        tangent_relative_defect: tangents.as_ref().map(|(r, _)| r.relative_defect),
        derivatives: derivatives.map_or_else(Default::default, |d| d.named().into_iter().collect()),
    };
    if let Some(d) = &derivatives {
        derivatives::write_steady(&out_dir.join("derivatives.csv"), d, scenario.flow.mach)?;
    }
    write_results(scenario, grid, &solver, &reports, &summary, out_dir)?;
    Ok(summary)
}

fn write_results(
    scenario: &Scenario,
    grid: &Grid,
    solver: &SteadySolver,
    reports: &[IterationReport],
    summary: &SteadySummary,
    out_dir: &Path,
) -> Result<(), OutputError> {
    let disc = solver.discretisation();
    let mach = scenario.flow.mach;
    let surface = surface_pressure(
        &disc.metrics,
        disc.gas.p_inf(),
        solver.wall_pressure(),
        mach,
    );
    let surface_path = out_dir.join("surface.csv");
    let mut writer =
        csv::Writer::from_path(&surface_path).map_err(|e| csv_error(&surface_path, e))?;
    for point in &surface {
        writer
            .serialize(point)
            .map_err(|e| csv_error(&surface_path, e))?;
    }
    writer.flush().map_err(|e| io_error(&surface_path, e))?;

    if scenario.output.vtk {
        write_field(&out_dir.join("field.vts"), grid, disc, solver.state(), mach)?;
    }
    if scenario.output.plots {
        plot_convergence(out_dir, reports, Some(&surface))?;
    }
    write_json(&out_dir.join("summary.json"), summary)
}

/// `steady.png`: the surface Cp (negative up) beside the residual history.
fn plot_convergence(
    out_dir: &Path,
    reports: &[IterationReport],
    surface: Option<&[crate::loads::SurfacePoint]>,
) -> Result<(), OutputError> {
    let names = ["density", "x momentum", "y momentum", "energy"];
    let residuals = Chart {
        title: "Convergence".into(),
        x_label: "iteration".into(),
        y_label: "RMS residual / cell area".into(),
        series: (0..4)
            .map(|k| {
                Series::new(
                    names[k],
                    reports
                        .iter()
                        .map(|r| (r.iteration as f64, r.residual[k]))
                        .collect(),
                    SeriesStyle::Line,
                )
            })
            .collect(),
        log_y: true,
        invert_y: false,
    };
    let mut charts = vec![];
    if let Some(surface) = surface {
        charts.push(Chart {
            title: "Surface pressure".into(),
            x_label: "x / c".into(),
            y_label: "Cp".into(),
            series: vec![Series::new(
                "Cp",
                surface.iter().map(|p| (p.x, p.cp)).collect(),
                SeriesStyle::LineMarkers,
            )],
            log_y: false,
            invert_y: true,
        });
    }
    charts.push(residuals);
    save_png(&out_dir.join("steady.png"), &charts, 2)
}
