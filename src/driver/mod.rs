//! Running a scenario: build the grid and the discretisation, converge the flow (steady),
//! step it along the maneuver (unsteady, [`unsteady`]) or couple it to a rigid body (free
//! response, [`free`]), write the results (CSV, VTK, PNG, JSON) into the output folder.

pub mod convergence;
pub mod derivatives;
pub mod free;
pub mod frequency;
pub mod replay;
pub mod setup;
pub mod stability;
pub mod unsteady;
pub mod verification;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use crate::flow::Discretisation;
use crate::flow::forces::surface_pressure;
use crate::geometry::{Grid, GridError};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::maneuver::ManeuverError;
use crate::output::OutputError;
use crate::output::lock::FolderLock;
use crate::output::out_path::{OutKind, check_out_path};
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::output::summary::{DerivativeRecord, SteadyRecord, SteadyValues};
use crate::output::vtk::write_structured_grid;
use crate::scenario::Scenario;
use crate::sensitivity::tangent::zero_tangents;
use crate::sensitivity::{Coefficient, Parameter, TangentSolver};
use crate::time::{ConvergeError, Convergence, IterationReport, SolverError, SteadySolver, Stop};
pub use free::FreeSummary;
pub use frequency::FrequencySummary;
pub use setup::{CfdStart, build_discretisation, build_grid, start_cfd, steady_settings};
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
    Steady(Box<SteadySummary>),
    /// An unsteady run.
    Unsteady(Box<UnsteadySummary>),
    /// A free response.
    Free(Box<FreeSummary>),
    /// A frequency response.
    Frequency(Box<FrequencySummary>),
}

impl RunSummary {
    /// One line for the terminal.
    pub fn headline(&self) -> String {
        match self {
            RunSummary::Steady(s) => {
                format!(
                    "{}: Cl = {:.6}  Cd = {:.6}  Cm = {:.6}  ({} iterations, residual -{:.2} orders{}, {:.1} s)",
                    s.steady.case,
                    s.steady.cl,
                    s.steady.cd,
                    s.steady.cm,
                    s.iterations,
                    s.residual_drop_orders,
                    s.convergence_note
                        .as_ref()
                        .map_or_else(String::new, |note| format!(", {note}")),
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
                        ("harmonic", "frequency-domain model at the motion's k"),
                        ("harmonic_static_curve", "the same with the static curve"),
                        (
                            "harmonic_plunge",
                            "plunge predicted in the frequency domain",
                        ),
                        (
                            "harmonic_plunge_static_curve",
                            "the same with the static curve",
                        ),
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
                        if let (Some(a), Some(c)) =
                            (get("cl_nonlinear_pct"), get("cm_nonlinear_pct"))
                        {
                            line += &format!(
                                "\n    beyond any linear model (the CFD's mean shift and higher \
                                 harmonics): Cl {a:.2} %, Cm {c:.2} %"
                            );
                        }
                    }
                }
                line + &format!(" ({:.1} s)", u.wall_seconds)
            }
            RunSummary::Free(f) => f.headline(),
            RunSummary::Frequency(f) => f.headline(),
        }
    }
}

/// The steady derivatives for the terminal, when computed.
fn steady_derivative_line(s: &SteadySummary) -> String {
    match s.derivatives.map(|r| r.derivatives) {
        Some(d) => format!(
            "\n  Cl_alpha = {:.4}  Cm_alpha = {:.4}  Cl_q = {:.4}  Cm_q = {:.4} \
             (per rad, per q c/(2V); all fifteen in derivatives.csv); tangent defect {:.1e} \
             of the forcing in {} GMRES iterations, {:.1} s",
            d.get(Coefficient::Cl, Parameter::Alpha),
            d.get(Coefficient::Cm, Parameter::Alpha),
            d.get(Coefficient::Cl, Parameter::Q),
            d.get(Coefficient::Cm, Parameter::Q),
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
    /// Case, conditions, grid and loads.
    #[serde(flatten)]
    pub steady: SteadyRecord,
    /// Orders of magnitude the density residual dropped.
    pub residual_drop_orders: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the requested residual drop was reached.
    pub converged: bool,
    /// When the residual stalled: the last iteration that gained 0.1 orders.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stalled_since_iteration: Option<usize>,
    /// When not converged: why, in one phrase (stalled or at the iteration limit, and what
    /// to change).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub convergence_note: Option<String>,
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
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub derivatives: Option<DerivativeRecord<SteadyValues>>,
}

/// What can stop a run.
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    /// The grid file could not be read (bad input); the error names the file.
    #[error(transparent)]
    GridFile(GridError),
    /// The grid could not be generated, or its file holds an unusable grid (bad input).
    #[error("{origin}: {error}")]
    Grid {
        /// The scenario or grid file the problem comes from.
        origin: String,
        /// The geometry error.
        error: GridError,
    },
    /// The steady iteration diverged.
    #[error("{error}{}", history_so_far(history.as_deref()))]
    Diverged {
        /// The solver error, with iteration and cell.
        error: SolverError,
        /// The iteration history written up to then, if the run had started one.
        history: Option<PathBuf>,
    },
    /// The steady state a tangent, frequency-domain or time-accurate solve would start from did
    /// not converge, and the scenario did not allow it.
    #[error(
        "scenario `{case}`: the steady state did not converge ({drop_orders:.2} orders of \
         {required} asked for) and the {what} would start from it; converge it (more \
         solver.max_iterations or solver.krylov_dimension, see the steady history) or set \
         solver.allow_unconverged_start = true to run from it anyway"
    )]
    UnconvergedStart {
        /// Scenario name.
        case: String,
        /// What would have started: "steady tangent solve", "frequency response", ...
        what: &'static str,
        /// The residual drop reached, orders.
        drop_orders: f64,
        /// The drop asked for, orders.
        required: f64,
    },
    /// The motion could not be built (bad input).
    #[error("{origin}: {error}")]
    Motion {
        /// Where the motion comes from.
        origin: String,
        /// The maneuver error.
        error: ManeuverError,
    },
    /// A time step diverged; the history so far and the last checkpoint, if any, remain.
    #[error(
        "time step {step} (t = {time:.4}) diverged: {error}; the history so far is in {}{}",
        history.display(),
        match checkpoint {
            Some(c) => format!(", the last good checkpoint is {}", c.display()),
            None => String::new(),
        }
    )]
    DivergedStep {
        /// The step that failed, from 1.
        step: usize,
        /// The time it was to reach.
        time: f64,
        /// The solver error.
        error: SolverError,
        /// The history file.
        history: PathBuf,
        /// The last checkpoint written, if any.
        checkpoint: Option<PathBuf>,
    },
    /// `--resume` cannot be honoured: no usable checkpoint, or a run that writes none (bad
    /// input).
    #[error("cannot resume: {message}")]
    Resume {
        /// What is wrong, naming the file.
        message: String,
    },
    /// A checkpoint could not be written.
    #[error(transparent)]
    Checkpoint(crate::checkpoint::CheckpointError),
    /// The output folder cannot be made or written to (bad input).
    #[error("--out {}: {reason}", path.display())]
    OutputFolder {
        /// The folder asked for.
        path: PathBuf,
        /// Why it is unusable.
        reason: String,
    },
    /// A generated grid's spacing the scenario left at its default does not fit its cell
    /// counts (bad input).
    #[error("{origin}: {message}")]
    GridDefault {
        /// The scenario table.
        origin: String,
        /// What to change.
        message: String,
    },
    /// A run named by `[frequency_response] time_domain` is unusable (bad input).
    #[error("{}: frequency_response.time_domain: {message}", path.display())]
    TimeDomainRun {
        /// The file read.
        path: PathBuf,
        /// What is wrong with it.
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

/// `; the history so far is in FILE` when there is one.
fn history_so_far(history: Option<&Path>) -> String {
    history.map_or_else(String::new, |h| {
        format!("; the history so far is in {}", h.display())
    })
}

impl DriverError {
    /// Whether the error comes from the user's input (exit status 2) rather than the run.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            DriverError::Grid { .. }
                | DriverError::GridFile(_)
                | DriverError::GridDefault { .. }
                | DriverError::Motion { .. }
                | DriverError::Resume { .. }
                | DriverError::OutputFolder { .. }
                | DriverError::TimeDomainRun { .. }
                | DriverError::Model(_)
                | DriverError::RomModel(_)
                | DriverError::DynamicsInput { .. }
        )
    }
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

/// Runs a scenario and writes its results into `out_dir`. Every input file is read and
/// checked ([`setup::read_inputs`]) before anything is written.
pub fn run(
    scenario: &Scenario,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<RunSummary, DriverError> {
    if options.resume && scenario.unsteady.is_none() {
        return Err(DriverError::Resume {
            message: format!(
                "only runs of a prescribed [motion] write checkpoints; scenario `{}` is {}: \
                 run without --resume",
                scenario.case.name,
                if scenario.free_response.is_some() {
                    "a free response"
                } else if scenario.frequency_response.is_some() {
                    "a frequency response"
                } else {
                    "steady"
                }
            ),
        });
    }
    let grid = setup::read_inputs(scenario)?;
    let _lock = prepare_output_folder(out_dir)?;
    if !options.resume {
        remove_previous_results(out_dir).map_err(|e| io_error(out_dir, e))?;
    }
    let echo = out_dir.join(crate::scenario::SCENARIO_ECHO_FILE);
    fs::write(&echo, scenario.as_run_toml()).map_err(|e| io_error(&echo, e))?;
    let Some(grid) = grid else {
        // A free response with the reduced-order model alone: no grid, no flow.
        let free = scenario
            .free_response
            .as_ref()
            .expect("only a free response flies without a grid");
        let rom = setup::load_rom(scenario, free)?.expect("a grid-free run flies a model file");
        return free::run_free_rom(scenario, free, rom, out_dir, options)
            .map(|s| RunSummary::Free(Box::new(s)));
    };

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
        (None, None) => match &scenario.frequency_response {
            Some(config) => frequency::run_frequency(scenario, config, &grid, out_dir, options)
                .map(|s| RunSummary::Frequency(Box::new(s))),
            None => run_steady(scenario, &grid, out_dir, options)
                .map(|s| RunSummary::Steady(Box::new(s))),
        },
        (Some(unsteady), _) => {
            let disc = build_discretisation(scenario, &grid);
            unsteady::run_unsteady(scenario, unsteady, &grid, disc, out_dir, options)
                .map(|s| RunSummary::Unsteady(Box::new(s)))
        }
    })
}

/// Makes the output folder and locks it for this run, so that a bad `--out`, or a folder
/// another run is writing, fails before the flow is computed. The run holds the lock until
/// the returned guard is dropped.
fn prepare_output_folder(out_dir: &Path) -> Result<FolderLock, DriverError> {
    let refuse = |reason: String| DriverError::OutputFolder {
        path: out_dir.to_path_buf(),
        reason,
    };
    check_out_path("--out", out_dir, OutKind::Folder).map_err(|e| refuse(e.reason))?;
    fs::create_dir_all(out_dir)
        .map_err(|e| refuse(format!("cannot create the results folder ({e})")))?;
    FolderLock::acquire(out_dir).map_err(|e| refuse(e.to_string()))
}

/// The extensions of the files a run writes into its results folder.
const RESULT_EXTENSIONS: [&str; 5] = ["csv", "png", "vts", "json", "bin"];
/// The subfolders a forced run writes: the plunge cross-check and the harmonic model's run.
const RESULT_FOLDERS: [&str; 2] = ["plunge", "harmonic"];

/// Removes what an earlier run left in `out_dir`, so that the folder holds this run's results
/// only (a steady run into an old forced run's folder kept its derivatives.csv): when the
/// folder holds a run's scenario echo, its result files (by extension) and the subfolders a
/// run writes. A folder that no run wrote, and files of other kinds, are left alone.
fn remove_previous_results(out_dir: &Path) -> std::io::Result<()> {
    if !out_dir.join(crate::scenario::SCENARIO_ECHO_FILE).is_file() {
        return Ok(());
    }
    for entry in fs::read_dir(out_dir)? {
        let path = entry?.path();
        if path.is_dir() {
            if path
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| RESULT_FOLDERS.contains(&n))
            {
                fs::remove_dir_all(&path)?;
            }
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| RESULT_EXTENSIONS.contains(&e))
        {
            fs::remove_file(&path)?;
        }
    }
    Ok(())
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

/// Iterates `solver` to convergence, a stall or its iteration limit, writing `history.csv`
/// into `out_dir` as it goes and showing the residual on a progress bar; returns the
/// iterations' reports, how the iteration ended and the wall-clock seconds. A divergence leaves the history (and `steady.png`)
/// and is an error.
pub(crate) fn converge_steady(
    scenario: &Scenario,
    solver: &mut SteadySolver,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<(Vec<IterationReport>, Convergence, f64), DriverError> {
    let max_iterations = solver.settings().max_iterations;
    let history_path = out_dir.join("history.csv");
    let mut history =
        csv::Writer::from_path(&history_path).map_err(|e| csv_error(&history_path, e))?;
    let bar = progress_bar(options, max_iterations, "iterations");

    let start = Instant::now();
    let mut reports: Vec<IterationReport> = Vec::with_capacity(max_iterations);
    let converged = solver.try_converge(|report| {
        history
            .serialize(HistoryRow::from(report))
            .map_err(|e| csv_error(&history_path, e))?;
        bar.set_position(report.iteration as u64);
        bar.set_message(format!(
            "residual {:.2e} (-{:.2} orders)  Cl {:.6}",
            report.residual[0], report.drop_orders, report.coefficients.cl
        ));
        reports.push(*report);
        if reports.len().is_multiple_of(20) {
            history.flush().map_err(|e| io_error(&history_path, e))?;
        }
        Ok::<(), OutputError>(())
    });
    history.flush().map_err(|e| io_error(&history_path, e))?;
    bar.finish_and_clear();
    let wall_seconds = start.elapsed().as_secs_f64();

    match converged {
        Err(ConvergeError::Observer(error)) => Err(error.into()),
        Err(ConvergeError::Solver(error)) => {
            if scenario.output.plots {
                plot_convergence(out_dir, &reports, None)?;
            }
            Err(DriverError::Diverged {
                error,
                history: Some(history_path),
            })
        }
        Ok(convergence) => Ok((reports, convergence, wall_seconds)),
    }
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
    let (reports, convergence, wall_seconds) =
        converge_steady(scenario, &mut solver, out_dir, options)?;

    let last = reports.last().copied();
    let coefficients = last.map_or(ForceCoefficients::default(), |r| r.coefficients);
    if scenario.sensitivities.settings().is_some() {
        setup::require_converged_start(
            scenario,
            convergence.converged(),
            convergence.last.drop_orders,
            "steady tangent solve",
        )?;
    }
    let tangents = scenario.sensitivities.settings().map(|settings| {
        let start = Instant::now();
        let disc = solver.discretisation();
        let mut tangent_solver = TangentSolver::new(disc, settings);
        let mut fields = zero_tangents(solver.state().len());
        let report = tangent_solver.solve(
            solver.linearised(),
            solver.kinematics(),
            None,
            None,
            &mut fields,
        );
        (report, start.elapsed().as_secs_f64())
    });
    let derivatives = tangents
        .as_ref()
        .map(|(r, _)| r.derivatives(scenario.flow.mach));
    let summary = SteadySummary {
        steady: setup::steady_record(scenario, grid, &coefficients),
        residual_drop_orders: last.map_or(0.0, |r| r.drop_orders),
        iterations: reports.len(),
        converged: convergence.converged(),
        stalled_since_iteration: match convergence.stop {
            Stop::Stalled { since, .. } => Some(since),
            _ => None,
        },
        convergence_note: (!convergence.converged()).then(|| convergence.shortfall()),
        wall_seconds,
        tangent_seconds: tangents.as_ref().map(|(_, s)| *s),
        tangent_krylov_iterations: tangents.as_ref().map(|(r, _)| r.krylov_iterations),
        tangent_relative_defect: tangents.as_ref().map(|(r, _)| r.relative_defect),
        derivatives: derivatives.map(DerivativeRecord::new),
    };
    if let Some(d) = &derivatives {
        derivatives::write_steady(&out_dir.join("derivatives.csv"), d, scenario.flow.mach)?;
    }
    write_results(scenario, grid, &solver, &reports, &summary, out_dir)?;
    Ok(summary)
}

/// One CSV row per element of `rows`, the header from their field names.
pub(crate) fn write_rows<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), OutputError> {
    let mut writer = csv::Writer::from_path(path).map_err(|e| csv_error(path, e))?;
    for row in rows {
        writer.serialize(row).map_err(|e| csv_error(path, e))?;
    }
    writer.flush().map_err(|e| io_error(path, e))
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
    write_rows(&out_dir.join("surface.csv"), &surface)?;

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
