//! The plan of a database folder (`database.json`): every point with its overrides, the work
//! units (continuation lines) in run order, and the Slurm tasks that cut them. Written once
//! when the database is created; every executor, the array tasks and `collect` read it, so a
//! task runs exactly the points the local executor would, in the same order, from the same
//! starting flows.
//!
//! Folder layout:
//!
//! ```text
//! DIR/database.json         this plan
//! DIR/points/<id>/          one folder per point: summary.json (written last, atomically),
//!                           state.bin (the converged flow, for the continuation), history.csv
//! DIR/database.sbatch       the job-array script (Slurm executor)
//! DIR/slurm/                the tasks' logs and the submitted job ids
//! DIR/database.csv, DIR/database_*.png   written by `collect` (and by the local executor)
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::DatabaseError;
use super::sweep::{ALPHA_KEY, BaseScenario, Continuation, SlurmSettings, Sweep};
use crate::output::lock::LOCK_FILE;
use crate::scenario::Scenario;

/// The plan's file name inside a database folder.
pub const PLAN_FILE: &str = "database.json";

/// One point of the envelope.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedPoint {
    /// Position in the cartesian product, first axis slowest.
    pub index: usize,
    /// Folder name under `points/`.
    pub id: String,
    /// The axis values as TOML text, one per axis.
    pub values: Vec<String>,
    /// Every `KEY=VALUE` override of the base scenario.
    pub overrides: Vec<String>,
    /// Free-stream Mach number.
    pub mach: f64,
    /// Angle of attack, degrees.
    pub alpha_deg: f64,
    /// The point whose converged flow this one starts from (continuation), if any.
    pub parent: Option<usize>,
}

/// A database's plan (`database.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// `sweep.name`.
    pub name: String,
    /// The sweep file the plan was made from.
    pub sweep_origin: String,
    /// The base scenario (its text is kept: the database does not change when the file does).
    pub base: BaseScenario,
    /// The axis keys, first slowest.
    pub axis_keys: Vec<String>,
    /// Reduced frequencies, increasing.
    pub k: Vec<f64>,
    /// How steady flows start.
    pub continuation: Continuation,
    /// Solver threads of one point.
    pub threads_per_point: usize,
    /// The points, by index.
    pub points: Vec<PlannedPoint>,
    /// The work units, each a list of point indices in run order (a point after its parent).
    pub lines: Vec<Vec<usize>>,
    /// The job array.
    pub slurm: SlurmSettings,
}

impl Plan {
    /// The plan of `sweep`: its points, and with the alpha continuation the lines of points
    /// that differ only in the angle of attack, each run from the angle nearest zero outward.
    pub fn new(sweep: &Sweep) -> Result<Self, DatabaseError> {
        let count = sweep.point_count();
        let width = count.saturating_sub(1).to_string().len().max(4);
        let mut points = Vec::with_capacity(count);
        for index in 0..count {
            let overrides = sweep.point_overrides(index);
            let scenario = sweep.base.scenario(&overrides).map_err(|e| {
                DatabaseError::Input(format!("{}: point {index}: {e}", sweep.origin))
            })?;
            points.push(PlannedPoint {
                index,
                id: format!("{index:0width$}"),
                values: sweep
                    .point_values(index)
                    .iter()
                    .map(|v| v.to_string())
                    .collect(),
                overrides,
                mach: scenario.flow.mach,
                alpha_deg: scenario.flow.alpha_deg,
                parent: None,
            });
        }
        let alpha_axis = sweep.axes.iter().position(|a| a.key == ALPHA_KEY);
        let lines = match (sweep.continuation, alpha_axis) {
            (Continuation::Alpha, Some(axis)) => {
                let mut lines: Vec<(Vec<String>, Vec<usize>)> = Vec::new();
                for p in &points {
                    let mut others = p.values.clone();
                    others.remove(axis);
                    match lines.iter_mut().find(|(key, _)| *key == others) {
                        Some((_, members)) => members.push(p.index),
                        None => lines.push((others, vec![p.index])),
                    }
                }
                lines
                    .into_iter()
                    .map(|(_, members)| continuation_order(&mut points, members))
                    .collect()
            }
            _ => (0..count).map(|i| vec![i]).collect(),
        };
        Ok(Self {
            name: sweep.name.clone(),
            sweep_origin: sweep.origin.clone(),
            base: sweep.base.clone(),
            axis_keys: sweep.axes.iter().map(|a| a.key.clone()).collect(),
            k: sweep.k.clone(),
            continuation: sweep.continuation,
            threads_per_point: sweep.threads_per_point,
            points,
            lines,
            slurm: sweep.slurm.clone(),
        })
    }

    /// Reads the plan of the database folder `dir`; a folder without one is not a database.
    pub fn load(dir: &Path) -> Result<Self, DatabaseError> {
        let path = dir.join(PLAN_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            DatabaseError::Input(format!(
                "{}: not a database folder ({PLAN_FILE}: {e}); create one with `aerosens \
                 database SWEEP --out {}`",
                dir.display(),
                dir.display()
            ))
        })?;
        serde_json::from_str(&text).map_err(|e| {
            DatabaseError::Input(format!("{}: not a database plan: {e}", path.display()))
        })
    }

    /// Writes the plan into `dir`, or checks that the plan already there is this one (a
    /// resumed database); a folder holding another database is refused.
    pub fn create_or_resume(&self, dir: &Path) -> Result<bool, DatabaseError> {
        let path = dir.join(PLAN_FILE);
        if path.exists() {
            let existing = Self::load(dir)?;
            let same = existing.base == self.base
                && existing.points == self.points
                && existing.lines == self.lines
                && existing.k == self.k
                && existing.threads_per_point == self.threads_per_point;
            if !same {
                return Err(DatabaseError::Input(format!(
                    "{}: holds another database (its {PLAN_FILE} has other points or another \
                     base scenario); choose another --out or remove the folder",
                    dir.display()
                )));
            }
            return Ok(true);
        }
        // The lock this command holds on the folder is no content of it.
        let content = |entry: std::io::Result<std::fs::DirEntry>| {
            entry.is_ok_and(|e| e.file_name() != LOCK_FILE)
        };
        if dir.exists() && std::fs::read_dir(dir).is_ok_and(|mut d| d.any(content)) {
            return Err(DatabaseError::Input(format!(
                "--out {}: the folder is not empty and holds no {PLAN_FILE}; choose an empty or \
                 new folder",
                dir.display()
            )));
        }
        std::fs::create_dir_all(dir.join("points")).map_err(|e| DatabaseError::io(dir, e))?;
        let text = serde_json::to_string_pretty(self).expect("a plan serializes");
        super::write_atomically(&path, text.as_bytes())?;
        Ok(false)
    }

    /// The validated scenario of point `index`.
    pub fn scenario(&self, index: usize) -> Result<Scenario, DatabaseError> {
        self.base
            .scenario(&self.points[index].overrides)
            .map_err(|e| DatabaseError::Input(format!("point {index}: {e}")))
    }

    /// The folder of point `index`.
    pub fn point_dir(&self, dir: &Path, index: usize) -> PathBuf {
        dir.join("points").join(&self.points[index].id)
    }

    /// The number of array tasks: the lines cut into `slurm.lines_per_task`.
    pub fn task_count(&self) -> usize {
        self.lines.len().div_ceil(self.slurm.lines_per_task)
    }

    /// The lines of array task `task`.
    pub fn task_lines(&self, task: usize) -> &[Vec<usize>] {
        let per = self.slurm.lines_per_task;
        let start = (task * per).min(self.lines.len());
        &self.lines[start..(start + per).min(self.lines.len())]
    }

    /// The array task that runs point `index`.
    pub fn task_of(&self, index: usize) -> usize {
        let line = self
            .lines
            .iter()
            .position(|l| l.contains(&index))
            .expect("every point is on a line");
        line / self.slurm.lines_per_task
    }
}

/// Orders a line from its angle nearest zero outward (up, then down) and sets each point's
/// parent to its neighbour towards that angle.
fn continuation_order(points: &mut [PlannedPoint], mut members: Vec<usize>) -> Vec<usize> {
    members.sort_by(|&a, &b| points[a].alpha_deg.total_cmp(&points[b].alpha_deg));
    let seed = (0..members.len())
        .min_by(|&a, &b| {
            let (x, y) = (points[members[a]].alpha_deg, points[members[b]].alpha_deg);
            x.abs().total_cmp(&y.abs()).then(x.total_cmp(&y))
        })
        .expect("a line has a point");
    let mut order = vec![members[seed]];
    for pair in members[seed..].windows(2) {
        points[pair[1]].parent = Some(pair[0]);
        order.push(pair[1]);
    }
    for pair in members[..=seed].windows(2).rev() {
        points[pair[0]].parent = Some(pair[1]);
        order.push(pair[0]);
    }
    order
}
