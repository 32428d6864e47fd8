//! Command-line interface: parses the arguments, loads the scenario, calls the library and maps
//! failures to exit codes (0 success, 1 runtime failure, 2 bad input).

use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use aerosens::driver::{self, RunOptions};
use aerosens::geometry::quality::GridQuality;
use aerosens::scenario::{EMBEDDED_DEFAULT_ORIGIN, EMBEDDED_DEFAULT_TOML, Scenario, ScenarioError};
use clap::{Args, Parser, Subcommand};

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
        /// alpha = 1.25 deg, 300 x 100 O-grid).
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
            eprintln!("error: {error:#}");
            ExitCode::from(1)
        }
    }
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
            let out_dir = out.unwrap_or_else(|| Path::new("out").join(&scenario.case.name));
            execute(
                &scenario,
                &out_dir,
                RunOptions {
                    progress: !quiet,
                    resume,
                },
            )
        }
        Command::Check {
            scenario: path,
            overrides,
        } => {
            let scenario = load(Some(&path), &overrides.set)?;
            if let Some(free) = &scenario.free_response {
                driver::free::load_section(&scenario, free)
                    .map_err(|e| Failure::Input(e.to_string()))?;
            }
            let quality = check_grid(&scenario)?;
            let mut stdout = io::stdout().lock();
            writeln!(stdout, "{scenario}")?;
            writeln!(stdout, "{quality}")?;
            writeln!(stdout, "{}: valid", path.display())?;
            Ok(())
        }
    }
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
    let summary = match driver::run(scenario, out_dir, &options) {
        Ok(summary) => summary,
        Err(e) if e.is_input_error() => return Err(Failure::Input(e.to_string())),
        Err(e) => return Err(Failure::Runtime(e.into())),
    };
    let mut stdout = io::stdout().lock();
    writeln!(stdout, "{}", summary.headline())?;
    writeln!(stdout, "results in {}", out_dir.display())?;
    Ok(())
}

/// Builds the grid of a validated scenario, without running, and measures its quality.
fn check_grid(scenario: &Scenario) -> Result<GridQuality, Failure> {
    let grid = driver::build_grid(scenario).map_err(|e| Failure::Input(e.to_string()))?;
    Ok(GridQuality::of(&grid))
}
