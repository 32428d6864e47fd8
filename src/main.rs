//! Command-line interface: parses the arguments, loads the scenario, calls the library and maps
//! failures to exit codes (0 success, 1 runtime failure, 2 bad input).

use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use aerosens::database::{self, DatabaseError, LocalOptions};
use aerosens::driver::{self, DriverError, RunOptions, replay, setup};
use aerosens::export::jsbsim::{self, WingGeometry};
use aerosens::export::jsbsim_tables::{DatabaseTables, database_xml};
use aerosens::fmi::package::{self, PackageError};
use aerosens::geometry::plot3d::write_plot3d;
use aerosens::geometry::quality::GridQuality;
use aerosens::output::out_path::{OutKind, check_out_path};
use aerosens::rom::{BuildOptions, FitSettings, FlutterSweep, ModelError, ModelFile};
use aerosens::scenario::limits::DATABASE_WORKERS;
use aerosens::scenario::{
    EMBEDDED_DEFAULT_ORIGIN, EMBEDDED_DEFAULT_TOML, GridConfig, RomKind, Scenario, ScenarioError,
};
use clap::{Args, Parser, Subcommand, ValueEnum};

/// Static and dynamic stability derivatives of an airfoil section from the Euler equations.
#[derive(Parser)]
#[command(name = "aerosens", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and write its results.
    Run {
        /// Scenario file (TOML); without it, the embedded default (NACA 0012, M = 0.5,
        /// pitching 5 +- 0.2 deg at k = 0.0814 on a coarse 64 x 24 O-grid).
        scenario: Option<PathBuf>,
        /// Output folder [default: out/<case.name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        overrides: Overrides,
        /// Print no progress.
        #[arg(long, short)]
        quiet: bool,
        /// Continue an unsteady run from the checkpoint in the output folder (the scenario
        /// must be the same; more periods may be asked for).
        #[arg(long)]
        resume: bool,
    },
    /// Validate a scenario and print its setup without running it.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Write the scenario's grid (generated, or read from its file) as a Plot3D file for other
    /// tools (SU2, ParaView) and print its quality.
    Grid {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Plot3D file to write (2-D, single block, formatted).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Eigenvalues of a free-response scenario's section flying with its reduced-order model
    /// (`[dynamics] aero = "rom"`), and a typical section's flutter point, without running.
    Stability {
        /// Scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Build or show a reduced-order model file.
    Model {
        #[command(subcommand)]
        action: ModelCommand,
    },
    /// Build an aerodynamic database over a flight envelope from a sweep file (see
    /// docs/database.md), or collect one.
    Database(DatabaseArgs),
    /// Write the `<aerodynamics>` section of a JSBSim aircraft from a model file, or (with
    /// --database) the tables in alpha and Mach of a database.
    ExportJsbsim {
        /// Model file (TOML).
        #[arg(required_unless_present = "database", conflicts_with = "database")]
        model: Option<PathBuf>,
        /// A database folder: write 2-D tables in alpha and Mach of its converged points.
        #[arg(long, value_name = "DIR")]
        database: Option<PathBuf>,
        /// The reduced frequency of the database's rate derivatives [default: its lowest].
        #[arg(long, value_name = "K", requires = "database")]
        k: Option<f64>,
        /// Output XML file.
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Chord of the wing flown with the section, feet.
        #[arg(long, value_name = "C")]
        chord_ft: f64,
        /// Span of the wing, feet (wing area = chord x span).
        #[arg(long, value_name = "B")]
        span_ft: f64,
        /// `lag` (the lag states as JSBSim lag filters, in a system file written beside
        /// --out) or `taylor` (the quasi-steady derivatives) [default: lag where the model
        /// file has a [lag] table].
        #[arg(long, value_name = "KIND", value_parser = parse_rom_kind, conflicts_with = "database")]
        rom_kind: Option<RomKind>,
    },
    /// Grid-convergence study: run a scenario on three or more grids of its family and give
    /// every load and frequency-domain derivative its observed order, Richardson extrapolate
    /// and grid-convergence index (convergence.csv, convergence.png, summary.json).
    Convergence {
        /// Scenario file (TOML) with a generated grid.
        scenario: PathBuf,
        /// Grid sizes, coarsest first, each twice the one before: `grid.n` of the square
        /// family, or `grid.ni` of the O-grid (with `grid.nj` scaled alike).
        #[arg(long, value_name = "N,N,N", value_delimiter = ',', required = true)]
        sizes: Vec<usize>,
        /// Study folder (each grid's run in `n<N>/`).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
        /// Print no progress.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Package the aerodynamic model of a scenario as an FMI 2.0 Co-Simulation FMU.
    Fmu {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// FMU file to write.
        #[arg(long, value_name = "NAME.fmu")]
        out: PathBuf,
        /// Reduced-order model file for `fidelity = "rom"` (then the default fidelity).
        #[arg(long, value_name = "MODEL.toml")]
        model: Option<PathBuf>,
    },
}

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct DatabaseArgs {
    #[command(subcommand)]
    action: Option<DatabaseCommand>,
    /// Sweep file (TOML): base scenario, axes, reduced frequencies.
    #[arg(required = true)]
    sweep: Option<PathBuf>,
    /// Database folder (created, or resumed if it holds this sweep's database).
    #[arg(long, value_name = "DIR", required = true)]
    out: Option<PathBuf>,
    /// Where the points run: on this machine's cores, or as a Slurm job array.
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    executor: Executor,
    /// Lines run at once by the local executor [default: cores / sweep.threads_per_point].
    #[arg(long, value_name = "N")]
    workers: Option<usize>,
    /// Print no progress.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Executor {
    /// All local cores.
    Local,
    /// A Slurm job array submitted with `sbatch`.
    Slurm,
}

#[derive(Subcommand)]
enum DatabaseCommand {
    /// Merge the finished points into database.csv and the plots, and list the points that
    /// did not converge, diverged or are missing.
    Collect {
        /// Database folder.
        dir: PathBuf,
        /// Submit again (with `sbatch`) only the array tasks that hold missing points.
        #[arg(long)]
        resubmit: bool,
    },
    /// Run one array task's points (what each Slurm task runs).
    RunTask {
        /// Database folder.
        dir: PathBuf,
        /// Array task index (`$SLURM_ARRAY_TASK_ID`).
        #[arg(long, value_name = "I")]
        task: usize,
    },
}

#[derive(Subcommand)]
enum ModelCommand {
    /// Build a model file from a run's `summary.json` (and its `scenario.toml`, if present);
    /// from a frequency-response run (its folder holds `frequency_response.csv`) with the
    /// lag model fitted to it.
    Build {
        /// The run's output folder.
        run_dir: PathBuf,
        /// Model file to write (TOML).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Angles of attack the model is declared valid for, degrees [default: from the
        /// scenario's motion, else the reference angle alone].
        #[arg(long, value_name = "LO,HI", value_parser = parse_pair)]
        alpha_range_deg: Option<[f64; 2]>,
        /// The run's scenario, when the run folder holds no `scenario.toml`.
        #[arg(long, value_name = "FILE")]
        scenario: Option<PathBuf>,
        /// Pivot `x,y` in chords, when neither the summary nor a scenario gives it.
        #[arg(long, value_name = "X,Y", value_parser = parse_pair)]
        pivot: Option<[f64; 2]>,
        /// Reference angle of attack, degrees, when neither the summary nor a scenario gives
        /// it (an unsteady run's mean angle).
        #[arg(long, value_name = "DEG")]
        alpha_ref_deg: Option<f64>,
    },
    /// Print a model file: provenance, validity, reference state and derivatives.
    Show {
        /// Model file (TOML).
        model: PathBuf,
    },
    /// Fly a model file along the motion of a recorded CFD history (a time-accurate run's
    /// `history.csv`) and compare its loads with the CFD's: `replay.csv`, `replay.json`,
    /// `replay.png`.
    Replay {
        /// Model file (TOML).
        model: PathBuf,
        /// The CFD history (columns t, alpha_deg, alpha_dot, q, cl, cd, cm).
        #[arg(long, value_name = "FILE")]
        history: PathBuf,
        /// Output folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// `lag` or `taylor` [default: the lag model where the file has one].
        #[arg(long, value_name = "KIND", value_parser = parse_rom_kind)]
        rom_kind: Option<RomKind>,
    },
}

/// `lag` or `taylor`.
fn parse_rom_kind(text: &str) -> Result<RomKind, String> {
    match text {
        "lag" => Ok(RomKind::Lag),
        "taylor" => Ok(RomKind::Taylor),
        _ => Err(format!("`{text}`: expected `lag` or `taylor`")),
    }
}

/// `LO,HI` as two finite numbers.
fn parse_pair(text: &str) -> Result<[f64; 2], String> {
    let numbers: Vec<f64> = text
        .split(',')
        .map(|part| part.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("`{text}`: {e}"))?;
    match numbers[..] {
        [a, b] if a.is_finite() && b.is_finite() => Ok([a, b]),
        _ => Err(format!("`{text}`: two finite numbers `A,B` are expected")),
    }
}

#[derive(Args)]
struct Overrides {
    /// Override a scenario field by its dotted path, such as `--set flow.mach=0.6` or
    /// `--set solver.flux=hllc`; VALUE is read as TOML, else as a string. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

/// Why a command failed, which decides the exit code.
enum Failure {
    /// The user's input is unusable (exit code 2); the one-line message.
    Input(String),
    /// The run itself failed (exit code 1).
    Runtime(anyhow::Error),
}

impl From<ScenarioError> for Failure {
    fn from(error: ScenarioError) -> Self {
        Self::Input(error.to_string())
    }
}

impl From<ModelError> for Failure {
    fn from(error: ModelError) -> Self {
        match error {
            ModelError::Write { .. } => Self::Runtime(error.into()),
            _ => Self::Input(error.to_string()),
        }
    }
}

impl From<DriverError> for Failure {
    fn from(error: DriverError) -> Self {
        if error.is_input_error() {
            Self::Input(error.to_string())
        } else {
            Self::Runtime(error.into())
        }
    }
}

impl From<DatabaseError> for Failure {
    fn from(error: DatabaseError) -> Self {
        if error.is_input_error() {
            Self::Input(error.to_string())
        } else {
            Self::Runtime(error.into())
        }
    }
}

impl From<io::Error> for Failure {
    fn from(error: io::Error) -> Self {
        Self::Runtime(error.into())
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(usage) => {
            // Help and version requests go to stdout with code 0, usage errors to stderr
            // with code 2; a failure to print changes neither.
            let _ = usage.print();
            return ExitCode::from(u8::try_from(usage.exit_code()).unwrap_or(2));
        }
    };
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(error)) => {
            eprintln!("error: {error}");
            ExitCode::from(2)
        }
        Err(Failure::Runtime(error)) => {
            eprintln!("error: {}", one_line(&error));
            ExitCode::from(1)
        }
    }
}

/// The error and its causes on one line, leaving out a cause whose text the line already
/// holds: many errors name their operating-system error in their own message and also carry
/// it as their source, which printed it twice.
fn one_line(error: &anyhow::Error) -> String {
    let mut line = error.to_string();
    for cause in error.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line = format!("{line}: {text}");
        }
    }
    line
}

/// The folder `run` writes into without `--out`, as `out/<case.name>`.
const DEFAULT_OUT: &str = "out";

/// [`check_out_path`] of `--out`, as bad input.
fn check_out(path: &Path, kind: OutKind) -> Result<(), Failure> {
    check_out_path("--out", path, kind).map_err(|e| Failure::Input(e.to_string()))
}

fn dispatch(command: Command) -> Result<(), Failure> {
    match command {
        Command::Run {
            scenario,
            out,
            overrides,
            quiet,
            resume,
        } => {
            let scenario = load(scenario.as_deref(), &overrides.set)?;
            let out_dir = match out {
                Some(out) => out,
                None => {
                    // The default's own folder is made; a folder the user names must exist.
                    let default = Path::new(DEFAULT_OUT);
                    std::fs::create_dir_all(default)?;
                    default.join(&scenario.case.name)
                }
            };
            execute(
                &scenario,
                &out_dir,
                RunOptions {
                    progress: !quiet,
                    resume,
                },
            )
        }
        Command::Convergence {
            scenario: path,
            sizes,
            out,
            overrides,
            quiet,
        } => {
            let (case, levels) = convergence_levels(&path, &overrides.set, &sizes)?;
            check_out(&out, OutKind::Folder)?;
            let summary = driver::convergence::run_convergence(
                &case,
                &levels,
                &out,
                &RunOptions {
                    progress: !quiet,
                    resume: false,
                },
            )?;
            let mut stdout = io::stdout().lock();
            writeln!(stdout, "{}", summary.headline())?;
            writeln!(stdout, "results in {}", out.display())?;
            Ok(())
        }
        Command::Check {
            scenario: path,
            overrides,
        } => {
            let scenario = load(Some(&path), &overrides.set)?;
            // What a run reads; a run with a model file alone needs no grid, but the setup
            // shows the one the scenario describes.
            let grid = match setup::read_inputs(&scenario)? {
                Some(grid) => grid,
                None => setup::build_grid(&scenario)?,
            };
            let quality = GridQuality::of(&grid);
            let mut stdout = io::stdout().lock();
            writeln!(stdout, "{scenario}")?;
            writeln!(stdout, "{quality}")?;
            writeln!(stdout, "{}: valid", path.display())?;
            Ok(())
        }
        Command::Grid {
            scenario: path,
            out,
            overrides,
        } => {
            let scenario = load(Some(&path), &overrides.set)?;
            check_out(&out, OutKind::File("the Plot3D file"))?;
            let grid = setup::build_grid(&scenario)?;
            write_plot3d(&out, &grid).map_err(|e| Failure::Runtime(e.into()))?;
            let mut stdout = io::stdout().lock();
            writeln!(stdout, "{}", GridQuality::of(&grid))?;
            writeln!(stdout, "grid written to {} (Plot3D)", out.display())?;
            Ok(())
        }
        Command::Stability {
            scenario: path,
            overrides,
        } => {
            let scenario = load(Some(&path), &overrides.set)?;
            let Some(free) = &scenario.free_response else {
                return Err(Failure::Input(format!(
                    "{}: the linear analysis needs a free response ([dynamics] with aero = \
                     \"rom\")",
                    path.display()
                )));
            };
            let report = driver::stability::rom_stability(&scenario, free)?;
            let mut stdout = io::stdout().lock();
            let l = &report.linear;
            writeln!(
                stdout,
                "equilibrium  theta = {:.6} deg, h = {:.6} chords",
                l.equilibrium_theta_deg, l.equilibrium_h
            )?;
            for m in &l.modes {
                writeln!(
                    stdout,
                    "mode         omega = {:.7} (k = {:.5}), zeta = {:.6}",
                    m.frequency, m.reduced_frequency, m.damping_ratio
                )?;
            }
            for x in &l.real_eigenvalues {
                writeln!(stdout, "real root    s = {x:.7}")?;
            }
            if let Some([lo, hi]) = report.flutter_sweep_reduced_velocity {
                match &report.flutter {
                    Some(FlutterSweep::Crossing(f)) => writeln!(
                        stdout,
                        "flutter      U* = {:.6}, omega = {:.6} (k = {:.5}); swept U* in [{lo}, {hi}]",
                        f.reduced_velocity, f.frequency, f.reduced_frequency
                    )?,
                    Some(FlutterSweep::UnstableThroughout) => writeln!(
                        stdout,
                        "flutter      unstable already at U* = {lo} (swept U* in [{lo}, {hi}])"
                    )?,
                    _ => writeln!(stdout, "flutter      none for U* in [{lo}, {hi}]")?,
                }
            }
            Ok(())
        }
        Command::Model { action } => model_command(action),
        Command::Database(args) => database_command(args),
        Command::ExportJsbsim {
            model,
            database: database_dir,
            k,
            out,
            chord_ft,
            span_ft,
            rom_kind,
        } => {
            let wing = WingGeometry::new(chord_ft, span_ft).map_err(Failure::Input)?;
            check_out(&out, OutKind::File("the XML file"))?;
            let mut system = None;
            let xml = match (model, database_dir) {
                (_, Some(dir)) => {
                    let plan = database::Plan::load(&dir)?;
                    let collection = database::Collection::read(&dir, &plan)?;
                    let tables = DatabaseTables::new(&plan, &collection, k)
                        .map_err(|e| Failure::Input(format!("{}: {e}", dir.display())))?;
                    database_xml(&tables, &dir.display().to_string(), wing)
                }
                (Some(model), None) => {
                    let origin = model.display().to_string();
                    let file = ModelFile::load(&model)?;
                    let kind = rom_kind.unwrap_or(if file.lag.is_some() {
                        RomKind::Lag
                    } else {
                        RomKind::Taylor
                    });
                    let stem = out
                        .file_stem()
                        .map_or("aero".into(), |s| s.to_string_lossy().into_owned());
                    let system_name = format!("{stem}_lags");
                    let export = jsbsim::aerodynamics_xml(&file, &origin, wing, kind, &system_name)
                        .map_err(Failure::Input)?;
                    system = export
                        .system
                        .map(|xml| (out.with_file_name(format!("{system_name}.xml")), xml));
                    export.aerodynamics
                }
                (None, None) => unreachable!("clap requires a model file or --database"),
            };
            std::fs::write(&out, xml)?;
            let mut stdout = io::stdout().lock();
            writeln!(stdout, "JSBSim aerodynamics in {}", out.display())?;
            if let Some((path, xml)) = system {
                std::fs::write(&path, xml)?;
                writeln!(
                    stdout,
                    "its lag states in {} (the aircraft includes it as a <system>)",
                    path.display()
                )?;
            }
            Ok(())
        }
        Command::Fmu {
            scenario,
            out,
            model,
        } => {
            let packaged = package::library_beside_executable()
                .and_then(|library| package::write_fmu(&scenario, model.as_deref(), &library, &out))
                .map_err(|e| match e {
                    PackageError::Scenario(e) => Failure::from(e),
                    PackageError::Model(e) => Failure::from(e),
                    PackageError::Inputs(e) => Failure::from(e),
                    e @ PackageError::Out(_) => Failure::Input(e.to_string()),
                    e => Failure::Runtime(e.into()),
                })?;
            let mut stdout = io::stdout().lock();
            writeln!(stdout, "FMU {} (guid {})", out.display(), packaged.guid)?;
            writeln!(stdout, "resources: {}", packaged.resources.join(", "))?;
            Ok(())
        }
    }
}

fn database_command(args: DatabaseArgs) -> Result<(), Failure> {
    let mut stdout = io::stdout().lock();
    match args.action {
        Some(DatabaseCommand::Collect { dir, resubmit }) => {
            // A folder that holds no database is refused before the lock would make it.
            database::Plan::load(&dir)?;
            let _lock = database::lock(&dir)?;
            let (plan, collection) = database::collect(&dir)?;
            writeln!(stdout, "{}", collection.report(&plan))?;
            writeln!(
                stdout,
                "table in {}",
                dir.join(database::collect::CSV_FILE).display()
            )?;
            let tasks = collection.missing_tasks(&plan);
            if resubmit && !tasks.is_empty() {
                let job = database::slurm::submit(&dir, &plan, Some(&tasks))?;
                let list: Vec<String> = tasks.iter().map(usize::to_string).collect();
                writeln!(
                    stdout,
                    "resubmitted array tasks {} as job {job}",
                    list.join(",")
                )?;
            }
            Ok(())
        }
        Some(DatabaseCommand::RunTask { dir, task }) => {
            let points = database::run_task(&dir, task)?;
            writeln!(stdout, "task {task}: {points} points in {}", dir.display())?;
            Ok(())
        }
        None => {
            let (Some(sweep), Some(dir)) = (args.sweep, args.out) else {
                unreachable!("clap requires SWEEP and --out without a subcommand")
            };
            if let Some(workers) = args.workers.filter(|&n| !DATABASE_WORKERS.contains(n)) {
                return Err(Failure::Input(format!(
                    "{} {workers}: {}",
                    DATABASE_WORKERS.key,
                    DATABASE_WORKERS.allowed()
                )));
            }
            check_out(&dir, OutKind::Folder)?;
            if args.executor == Executor::Slurm {
                database::slurm::find_sbatch()?;
                database::slurm::check_folder(&dir)?;
            }
            let (plan, resumed, _lock) = database::create(&sweep, &dir)?;
            match args.executor {
                Executor::Local => {
                    let mut options = LocalOptions::all_cores(&plan, !args.quiet);
                    options.workers = args.workers.unwrap_or(options.workers);
                    let report = database::run_local(&dir, &plan, options)?;
                    let (plan, collection) = database::collect(&dir)?;
                    writeln!(
                        stdout,
                        "{} points run, {} complete before{}",
                        report.run,
                        report.skipped,
                        if resumed { " (resumed)" } else { "" }
                    )?;
                    writeln!(stdout, "{}", collection.report(&plan))?;
                    writeln!(stdout, "results in {}", dir.display())?;
                }
                Executor::Slurm => {
                    let job = database::slurm::submit(&dir, &plan, None)?;
                    writeln!(
                        stdout,
                        "submitted job {job}: {} array tasks for {} points; `aerosens database                          collect {}` when they are done",
                        plan.task_count(),
                        plan.points.len(),
                        dir.display()
                    )?;
                }
            }
            Ok(())
        }
    }
}

fn model_command(action: ModelCommand) -> Result<(), Failure> {
    match action {
        ModelCommand::Build {
            run_dir,
            out,
            alpha_range_deg,
            scenario,
            pivot,
            alpha_ref_deg,
        } => {
            let echo = run_dir.join("scenario.toml");
            let scenario = match scenario {
                Some(path) => Some(Scenario::from_file(path)?),
                None if echo.is_file() => Some(Scenario::from_file(echo)?),
                None => None,
            };
            let mut options = scenario
                .as_ref()
                .map_or_else(BuildOptions::default, setup::build_options);
            options.alpha_range_deg = alpha_range_deg.or(options.alpha_range_deg);
            options.pivot = pivot.or(options.pivot);
            options.alpha_ref_deg = alpha_ref_deg.or(options.alpha_ref_deg);
            check_out(&out, OutKind::File("the model file"))?;
            let model = ModelFile::from_run_dir(&run_dir, &options, &FitSettings::default())?;
            model.save(&out)?;
            let mut stdout = io::stdout().lock();
            writeln!(stdout, "{model}")?;
            writeln!(stdout, "model written to {}", out.display())?;
            Ok(())
        }
        ModelCommand::Replay {
            model,
            history,
            out,
            rom_kind,
        } => {
            check_out(&out, OutKind::Folder)?;
            let summary = replay::replay(&model, rom_kind, &history, &out, true).map_err(
                |error| match error.is_input_error() {
                    true => Failure::Input(error.to_string()),
                    false => Failure::Runtime(error.into()),
                },
            )?;
            if let Some(warning) = &summary.outside_validity {
                eprintln!(
                    "warning: {} against {}: {warning}",
                    history.display(),
                    model.display()
                );
            }
            let e = &summary.error;
            let pct = |x: Option<f64>| x.map_or("-".to_owned(), |p| format!("{p:.2} %"));
            let mut stdout = io::stdout().lock();
            writeln!(
                stdout,
                "{} model along {} ({} steps): RMS error Cl {}, Cd {}, Cm {} of the CFD \
                 peak-to-peak (largest Cl {}, Cm {})",
                summary.rom_kind,
                history.display(),
                e.steps,
                pct(e.cl.rms_pct),
                pct(e.cd.rms_pct),
                pct(e.cm.rms_pct),
                pct(e.cl.max_pct),
                pct(e.cm.max_pct),
            )?;
            writeln!(stdout, "results written to {}", out.display())?;
            Ok(())
        }
        ModelCommand::Show { model: path } => {
            let model = ModelFile::load(&path)?;
            let mut stdout = io::stdout().lock();
            writeln!(stdout, "model        {}", path.display())?;
            writeln!(stdout, "{model}")?;
            Ok(())
        }
    }
}

/// The scenario at `path` on each grid of `sizes`: three or more, each twice the one before,
/// set on the scenario's own grid family after the user's overrides.
fn convergence_levels(
    path: &Path,
    overrides: &[String],
    sizes: &[usize],
) -> Result<(String, Vec<driver::convergence::Level>), Failure> {
    let base = load(Some(path), overrides)?;
    let origin = path.display();
    if sizes.len() < 3 || sizes.windows(2).any(|w| w[1] != 2 * w[0]) {
        return Err(Failure::Input(format!(
            "--sizes {sizes:?}: a study needs three or more grid sizes, each twice the one \
             before (e.g. 64,128,256)"
        )));
    }
    let grid_sizes = |n: usize| -> Result<Vec<String>, Failure> {
        match &base.grid {
            GridConfig::Square(_) => Ok(vec![format!("grid.n={n}")]),
            GridConfig::Generate(grid) => {
                let nj = (n * grid.nj).div_ceil(grid.ni).max(2);
                Ok(vec![format!("grid.ni={n}"), format!("grid.nj={nj}")])
            }
            GridConfig::File(_) => Err(Failure::Input(format!(
                "{origin}: [grid] reads a file; a convergence study needs a generated grid \
                 family"
            ))),
        }
    };
    let levels = sizes
        .iter()
        .map(|&n| {
            let mut set = overrides.to_vec();
            set.extend(grid_sizes(n)?);
            let mut scenario = load(Some(path), &set)?;
            scenario.case.name = format!("{}_n{n}", base.case.name);
            Ok(driver::convergence::Level { n, scenario })
        })
        .collect::<Result<_, Failure>>()?;
    Ok((base.case.name, levels))
}

/// Loads the scenario file at `path`, or the embedded default without one.
fn load(path: Option<&Path>, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    match path {
        Some(path) => Scenario::from_file_with_overrides(path, overrides),
        None => Scenario::from_toml_str_with_overrides(
            EMBEDDED_DEFAULT_TOML,
            EMBEDDED_DEFAULT_ORIGIN,
            overrides,
        ),
    }
}

/// Runs the validated `scenario`, writing its results into `out_dir`, and prints the outcome.
fn execute(scenario: &Scenario, out_dir: &Path, options: RunOptions) -> Result<(), Failure> {
    let summary = driver::run(scenario, out_dir, &options)?;
    let mut stdout = io::stdout().lock();
    writeln!(stdout, "{}", summary.headline())?;
    writeln!(stdout, "results in {}", out_dir.display())?;
    Ok(())
}
