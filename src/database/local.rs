//! The local executor: the lines of a plan in parallel on `workers` threads, each point on
//! its own `threads_per_point` solver threads (one by default: measured faster than one point
//! at a time on all cores, docs/database.md), with a progress bar over points. Complete points
//! are skipped, so a killed run resumes where it stopped.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressStyle};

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
    // Plain threads, each taking the next line when its last is done. Not a rayon pool: a
    // rayon worker waiting for a point in the point's own solver pool steals further lines
    // meanwhile, so every line of a sweep ran at once (measured: 28 points on 2 cores).
    // A line that fails (a file that cannot be written) stops; the others go on, and the
    // first failure is reported at the end.
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..options.workers.max(1) {
            scope.spawn(|| {
                while let Some(line) = plan.lines.get(next.fetch_add(1, Ordering::Relaxed)) {
                    if let Err(error) = run_line(plan, dir, line, &done) {
                        failures.lock().expect("no worker panicked").push(error);
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    if let Some(error) = failures
        .into_inner()
        .expect("no worker panicked")
        .into_iter()
        .next()
    {
        return Err(error);
    }
    Ok(LocalReport {
        run: run.into_inner(),
        skipped: skipped.into_inner(),
    })
}
