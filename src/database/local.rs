//! The local executor: the lines of a plan in parallel on `workers` threads, each point on
//! its own `threads_per_point` solver threads (one by default: measured faster than one point
//! at a time on all cores, docs/database.md), with a progress bar over points. Complete points
//! are skipped, so a killed run resumes where it stopped.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::DatabaseError;
use super::plan::Plan;
use super::point::{PointResult, run_line};

/// How the local executor runs.
#[derive(Debug, Clone, Copy)]
pub struct LocalOptions {
    /// Lines run at once.
    pub workers: usize,
    /// Show a progress bar.
    pub progress: bool,
}

impl LocalOptions {
    /// All cores: `available cores / threads_per_point` workers, at least one.
    pub fn all_cores(plan: &Plan, progress: bool) -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        Self {
            workers: (cores / plan.threads_per_point).max(1),
            progress,
        }
    }
}

/// What a local run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LocalReport {
    /// Points run now.
    pub run: usize,
    /// Points complete before (skipped).
    pub skipped: usize,
}

/// Runs every incomplete point of the database in `dir`.
pub fn run_local(
    dir: &Path,
    plan: &Plan,
    options: LocalOptions,
) -> Result<LocalReport, DatabaseError> {
    let bar = if options.progress {
        let bar = ProgressBar::new(plan.points.len() as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} points [{bar:30}] {pos}/{len} (eta {eta})  {msg}",
            )
            .expect("the progress template is valid")
            .progress_chars("=> "),
        );
        bar
    } else {
        ProgressBar::hidden()
    };
    let run = AtomicUsize::new(0);
    let skipped = AtomicUsize::new(0);
    let done = |result: &PointResult, was_skipped: bool| {
        let counter = if was_skipped { &skipped } else { &run };
        counter.fetch_add(1, Ordering::Relaxed);
        bar.set_message(format!(
            "M = {} alpha = {} deg{}",
            result.mach,
            result.alpha_deg,
            if result.converged {
                ""
            } else {
                " NOT converged"
            }
        ));
        bar.inc(1);
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.workers.max(1))
        .build()
        .map_err(|e| DatabaseError::io(dir, std::io::Error::other(e)))?;
    // A line that fails (a file that cannot be written) stops; the others go on, and the
    // first failure is reported at the end.
    let failures: Vec<DatabaseError> = pool.install(|| {
        plan.lines
            .par_iter()
            .with_max_len(1)
            .filter_map(|line| run_line(plan, dir, line, &done).err())
            .collect()
    });
    bar.finish_and_clear();
    if let Some(error) = failures.into_iter().next() {
        return Err(error);
    }
    Ok(LocalReport {
        run: run.into_inner(),
        skipped: skipped.into_inner(),
    })
}
