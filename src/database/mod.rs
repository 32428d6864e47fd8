//! Aerodynamic databases over a flight envelope (docs/design.md section 9): a sweep file
//! ([`sweep`]) names a base scenario and the axes (Mach, alpha, any dotted key) and reduced
//! frequencies; the plan ([`plan`]) fixes the points, their continuation lines and the array
//! tasks; each point ([`point`]) converges its steady flow and solves the frequency-domain
//! derivatives into its own folder; the points run on the local cores ([`local`]) or as a
//! Slurm job array ([`slurm`]); [`collect`](mod@collect) merges them into `database.csv` and carpet plots,
//! and `export::jsbsim_tables` writes the JSBSim tables.

pub mod collect;
pub mod local;
pub mod plan;
pub mod point;
pub mod slurm;
pub mod sweep;

use std::path::Path;

pub use collect::Collection;
pub use local::{LocalOptions, LocalReport, run_local};
pub use plan::Plan;
pub use point::PointResult;
pub use sweep::{Continuation, Sweep};

use crate::driver::DriverError;
use crate::output::OutputError;
use crate::output::lock::{FolderLock, LockError};

/// Why a database command failed.
#[derive(Debug, thiserror::Error)]
pub enum DatabaseError {
    /// Unusable input (a sweep file, a folder that is not a database, a missing `sbatch`):
    /// one line naming the file or flag and what is allowed.
    #[error("{0}")]
    Input(String),
    /// A point's run failed for a reason other than its flow (a grid, a file).
    #[error(transparent)]
    Driver(#[from] DriverError),
    /// A result could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A file of the database folder is unreadable or damaged.
    #[error("{0}")]
    Corrupt(String),
    /// `sbatch` failed.
    #[error("{0}")]
    Scheduler(String),
}

impl DatabaseError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Output(OutputError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Whether the error is the user's input (exit code 2).
    pub fn is_input_error(&self) -> bool {
        match self {
            Self::Input(_) => true,
            Self::Driver(e) => e.is_input_error(),
            _ => false,
        }
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so
/// that a reader (or a killed run) sees the old file or the whole new one, never a part.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), DatabaseError> {
    let mut temporary = path.as_os_str().to_owned();
    temporary.push(format!(".{}.tmp", std::process::id()));
    let temporary = std::path::PathBuf::from(temporary);
    std::fs::write(&temporary, bytes).map_err(|e| DatabaseError::io(&temporary, e))?;
    std::fs::rename(&temporary, path).map_err(|e| DatabaseError::io(path, e))
}

/// Makes the database folder `dir` if it does not exist and locks it for this process, so
/// that a second `database` or `collect` on it is refused while this one writes (the array
/// tasks of a Slurm job run without it, each in its own points' folders). The lock is held
/// until the returned guard is dropped.
pub fn lock(dir: &Path) -> Result<FolderLock, DatabaseError> {
    std::fs::create_dir_all(dir).map_err(|e| DatabaseError::io(dir, e))?;
    FolderLock::acquire(dir).map_err(|e| match e {
        LockError::Held { .. } => DatabaseError::Input(format!("{}: {e}", dir.display())),
        LockError::Io(source) => DatabaseError::io(dir, source),
    })
}

/// Reads the sweep at `sweep_path` and creates the database folder `dir` for it, or checks
/// that `dir` already holds this database (then its complete points are kept), holding the
/// folder's [`lock`] from before it writes anything. Returns the plan, whether the folder
/// existed, and the lock.
pub fn create(sweep_path: &Path, dir: &Path) -> Result<(Plan, bool, FolderLock), DatabaseError> {
    let sweep = Sweep::from_file(sweep_path)?;
    let plan = Plan::new(&sweep)?;
    let lock = lock(dir)?;
    let resumed = plan.create_or_resume(dir)?;
    Ok((plan, resumed, lock))
}

/// Runs array task `task` of the database in `dir` (what each Slurm task does): its lines,
/// skipping complete points.
pub fn run_task(dir: &Path, task: usize) -> Result<usize, DatabaseError> {
    let plan = Plan::load(dir)?;
    if task >= plan.task_count() {
        return Err(DatabaseError::Input(format!(
            "--task {task}: the database in {} has tasks 0 to {}",
            dir.display(),
            plan.task_count() - 1
        )));
    }
    let mut points = 0;
    for line in plan.task_lines(task) {
        point::run_line(&plan, dir, line, &|_, _| {})?;
        points += line.len();
    }
    Ok(points)
}

/// Reads what is complete in the database `dir` and writes `database.csv` and the plots.
pub fn collect(dir: &Path) -> Result<(Plan, Collection), DatabaseError> {
    let plan = Plan::load(dir)?;
    let collection = Collection::read(dir, &plan)?;
    collect::write_csv(dir, &plan, &collection)?;
    collect::write_plots(dir, &plan, &collection)?;
    Ok((plan, collection))
}
