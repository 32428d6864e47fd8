//! Sweep files: a base scenario, the axes of the envelope (lists or ranges of any dotted
//! scenario key) and the reduced frequencies of the frequency-domain derivatives. The points
//! are the cartesian product of the axes, first axis slowest.
//!
//! ```toml
//! [sweep]
//! name = "envelope"
//! base = "naca0012_steady.toml"   # relative to this file; or an inline [base] table
//! k = [0.05, 0.1]
//! continuation = "alpha"          # or "none" (default "alpha")
//! threads_per_point = 1           # default 1
//!
//! [set]                           # fixed overrides of the base, dotted keys
//! "grid.ni" = 64
//!
//! [[axis]]
//! key = "flow.mach"
//! from = 0.3
//! to = 0.7
//! step = 0.1
//!
//! [[axis]]
//! key = "flow.alpha_deg"
//! values = [-2, 0, 2]
//!
//! [slurm]                         # the job array (all optional)
//! lines_per_task = 1
//! time = "01:00:00"
//! ```
//!
//! Every point's scenario is built and validated when the sweep is read, so a key the scenario
//! does not have or a value out of its range is refused before anything runs.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::DatabaseError;
use crate::output::toml_float;
use crate::scenario::limits::{
    MAX_SWEEP_POINTS, SLURM_LINES_PER_TASK, SLURM_MAX_RUNNING, SWEEP_THREADS_PER_POINT,
};
use crate::scenario::{GridConfig, Scenario};

/// The key of the angle of attack, the axis of the steady continuation.
pub const ALPHA_KEY: &str = "flow.alpha_deg";

/// How a point's steady flow starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Continuation {
    /// From the converged flow of the neighbouring angle of attack of the same line (the
    /// points that differ only in `flow.alpha_deg`); the line's angle nearest zero starts
    /// from the free stream.
    #[default]
    Alpha,
    /// Every point from the free stream.
    None,
}

/// The `[slurm]` table: how the job array is cut and what each task asks for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmSettings {
    /// Work units (continuation lines, or single points without continuation) per array
    /// task; default 1.
    #[serde(default = "one")]
    pub lines_per_task: usize,
    /// Wall-clock limit of one task (`--time`): minutes, `MM:SS`, `HH:MM:SS`, `D-HH`,
    /// `D-HH:MM` or `D-HH:MM:SS`, above zero; default `"01:00:00"`.
    #[serde(default = "default_time")]
    pub time: String,
    /// Memory of one task (`--mem`): a positive integer of megabytes, or with the suffix
    /// `K`, `M`, `G` or `T`; default `"2G"`.
    #[serde(default = "default_mem")]
    pub mem: String,
    /// Partition (`--partition`), letters, digits, `_`, `.`, `-` (a list separated by commas);
    /// default none (the cluster's default).
    #[serde(default)]
    pub partition: Option<String>,
    /// Most tasks running at once (`--array=...%N`); default none (no limit).
    #[serde(default)]
    pub max_running: Option<usize>,
}

fn one() -> usize {
    1
}

fn default_time() -> String {
    "01:00:00".to_owned()
}

fn default_mem() -> String {
    "2G".to_owned()
}

impl Default for SlurmSettings {
    fn default() -> Self {
        Self {
            lines_per_task: 1,
            time: default_time(),
            mem: default_mem(),
            partition: None,
            max_running: None,
        }
    }
}

/// One axis of the envelope: a dotted scenario key and its values (TOML values).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted scenario key, such as `flow.mach`.
    pub key: String,
    /// The values, in the order the points take them.
    pub values: Vec<toml::Value>,
}

/// The base scenario of a sweep: its TOML text, where it came from, and the folder its
/// relative paths (`grid.file`) are relative to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaseScenario {
    /// The scenario text.
    pub text: String,
    /// Its file, or `SWEEP [base]` for an inline table (named in errors).
    pub origin: String,
    /// The folder of its file (of the sweep file for an inline table).
    pub folder: PathBuf,
}

impl BaseScenario {
    /// The validated scenario with `overrides` (`KEY=VALUE`) applied, its relative
    /// `grid.file` resolved against [`BaseScenario::folder`].
    pub fn scenario(
        &self,
        overrides: &[String],
    ) -> Result<Scenario, crate::scenario::ScenarioError> {
        let mut scenario =
            Scenario::from_toml_str_with_overrides(&self.text, &self.origin, overrides)?;
        if let GridConfig::File(file) = &mut scenario.grid {
            *file = self.folder.join(&*file);
        }
        Ok(scenario)
    }
}

/// A sweep file, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The sweep file (named in errors).
    pub origin: String,
    /// `sweep.name`: letters, digits, `_`, `.` and `-`, as it goes into the job script.
    pub name: String,
    /// The base scenario.
    pub base: BaseScenario,
    /// `[set]`: fixed overrides of the base, dotted key and value.
    pub set: Vec<(String, toml::Value)>,
    /// The axes, first slowest.
    pub axes: Vec<Axis>,
    /// `sweep.k`: reduced frequencies of the frequency-domain derivatives, increasing.
    pub k: Vec<f64>,
    /// `sweep.continuation`.
    pub continuation: Continuation,
    /// `sweep.threads_per_point`: solver threads of one point (its `solver.threads`).
    pub threads_per_point: usize,
    /// `[slurm]`.
    pub slurm: SlurmSettings,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    sweep: SweepTable,
    #[serde(default)]
    base: Option<toml::Table>,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    axis: Vec<AxisTable>,
    #[serde(default)]
    slurm: SlurmSettings,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepTable {
    name: String,
    #[serde(default)]
    base: Option<String>,
    k: Vec<f64>,
    #[serde(default)]
    continuation: Continuation,
    #[serde(default = "one")]
    threads_per_point: usize,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisTable {
    key: String,
    #[serde(default)]
    values: Option<Vec<toml::Value>>,
    #[serde(default)]
    from: Option<f64>,
    #[serde(default)]
    to: Option<f64>,
    #[serde(default)]
    step: Option<f64>,
}

impl Sweep {
    /// Reads the sweep file at `path` and checks it, every point's scenario included.
    pub fn from_file(path: &Path) -> Result<Self, DatabaseError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            DatabaseError::Input(format!("{origin}: cannot read the sweep file: {e}"))
        })?;
        let folder = path.parent().unwrap_or(Path::new("")).to_path_buf();
        Self::from_toml_str(&text, &origin, &folder)
    }

    /// Parses sweep `text` (`origin` is named in errors, `folder` resolves a relative
    /// `sweep.base`) and checks it.
    pub fn from_toml_str(text: &str, origin: &str, folder: &Path) -> Result<Self, DatabaseError> {
        let bad = |message: String| DatabaseError::Input(format!("{origin}: {message}"));
        let file: SweepFile = toml::from_str(text).map_err(|e| {
            let at = e.span().map_or(String::new(), |span| {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.len() - before.rfind('\n').map_or(0, |n| n + 1) + 1;
                format!(":{line}:{column}")
            });
            DatabaseError::Input(format!(
                "{origin}{at}: {}",
                e.message().trim().replace('\n', "; ")
            ))
        })?;
        let base = match (&file.sweep.base, file.base) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "sweep.base names a file and a [base] table is given too: keep one".into(),
                ));
            }
            (None, None) => {
                return Err(bad(
                    "no base scenario: set sweep.base to a scenario file or write a [base] table"
                        .into(),
                ));
            }
            (Some(name), None) => {
                let path = folder.join(name);
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    bad(format!(
                        "sweep.base = \"{name}\": cannot read {}: {e}",
                        path.display()
                    ))
                })?;
                BaseScenario {
                    text,
                    origin: path.display().to_string(),
                    folder: path.parent().unwrap_or(Path::new("")).to_path_buf(),
                }
            }
            (None, Some(table)) => BaseScenario {
                text: table.to_string(),
                origin: format!("{origin} [base]"),
                folder: folder.to_path_buf(),
            },
        };
        let mut set = Vec::new();
        flatten("", file.set, &mut set);

        if file.sweep.k.is_empty() {
            return Err(bad(
                "sweep.k: give at least one reduced frequency, such as k = [0.05, 0.1]".into(),
            ));
        }
        let mut k = file.sweep.k.clone();
        k.sort_by(f64::total_cmp);
        if let Some(pair) = k.windows(2).find(|pair| pair[0] == pair[1]) {
            return Err(bad(format!(
                "sweep.k: k = {} is given twice: give each reduced frequency once",
                toml_float(pair[0])
            )));
        }
        let threads = file.sweep.threads_per_point;
        if !SWEEP_THREADS_PER_POINT.contains(threads) {
            return Err(bad(format!(
                "{} = {threads}: {}",
                SWEEP_THREADS_PER_POINT.key,
                SWEEP_THREADS_PER_POINT.allowed()
            )));
        }
        check_job_script_text(&file.sweep.name, &file.slurm).map_err(bad)?;
        let counts = [
            (SLURM_LINES_PER_TASK, Some(file.slurm.lines_per_task)),
            (SLURM_MAX_RUNNING, file.slurm.max_running),
        ];
        for (limit, value) in counts {
            if let Some(n) = value.filter(|&n| !limit.contains(n)) {
                return Err(bad(format!("{} = {n}: {}", limit.key, limit.allowed())));
            }
        }

        let mut axes: Vec<Axis> = Vec::with_capacity(file.axis.len());
        for (n, axis) in file.axis.into_iter().enumerate() {
            let label = format!("axis {} (key = \"{}\")", n + 1, axis.key);
            let values = axis_values(&axis).map_err(|m| bad(format!("{label}: {m}")))?;
            let reserved = ["frequency_response.k", "solver.threads"];
            if reserved.contains(&axis.key.as_str()) {
                return Err(bad(format!(
                    "{label}: `{}` is set by the sweep itself (sweep.k, sweep.threads_per_point)",
                    axis.key
                )));
            }
            if axes.iter().any(|a| a.key == axis.key) || set.iter().any(|(key, _)| *key == axis.key)
            {
                return Err(bad(format!(
                    "{label}: `{}` is given twice (another axis or [set])",
                    axis.key
                )));
            }
            axes.push(Axis {
                key: axis.key,
                values,
            });
        }
        let count = axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
        if count.is_none_or(|n| n > MAX_SWEEP_POINTS) {
            return Err(bad(format!(
                "the axes make more than {MAX_SWEEP_POINTS} points; split the sweep"
            )));
        }

        let sweep = Self {
            origin: origin.to_owned(),
            name: file.sweep.name,
            base,
            set,
            axes,
            k,
            continuation: file.sweep.continuation,
            threads_per_point: file.sweep.threads_per_point,
            slurm: file.slurm,
        };
        sweep.check_points()?;
        Ok(sweep)
    }

    /// The overrides every point shares: `[set]`, the reduced frequencies and the threads.
    pub fn common_overrides(&self) -> Vec<String> {
        let mut overrides: Vec<String> = self
            .set
            .iter()
            .map(|(key, value)| format!("{key}={value}"))
            .collect();
        let k: Vec<String> = self.k.iter().map(|&k| toml_float(k)).collect();
        overrides.push(format!("frequency_response.k=[{}]", k.join(", ")));
        overrides.push(format!("solver.threads={}", self.threads_per_point));
        overrides
    }

    /// The number of points.
    pub fn point_count(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// The axis values of point `index` (first axis slowest), one per axis.
    pub fn point_values(&self, index: usize) -> Vec<&toml::Value> {
        let mut rest = index;
        let mut values: Vec<&toml::Value> = self
            .axes
            .iter()
            .rev()
            .map(|a| {
                let v = &a.values[rest % a.values.len()];
                rest /= a.values.len();
                v
            })
            .collect();
        values.reverse();
        values
    }

    /// The overrides of point `index`: the common ones, then its axis values.
    pub fn point_overrides(&self, index: usize) -> Vec<String> {
        let mut overrides = self.common_overrides();
        for (axis, value) in self.axes.iter().zip(self.point_values(index)) {
            overrides.push(format!("{}={value}", axis.key));
        }
        overrides
    }

    /// Builds every point's scenario: each axis value alone first, so that an error names
    /// the axis, then every point.
    fn check_points(&self) -> Result<(), DatabaseError> {
        let common = self.common_overrides();
        self.base.scenario(&common).map_err(|e| {
            DatabaseError::Input(format!(
                "{}: the base scenario with [set] and sweep.k: {e}",
                self.origin
            ))
        })?;
        for (n, axis) in self.axes.iter().enumerate() {
            for value in &axis.values {
                let mut overrides = common.clone();
                overrides.push(format!("{}={value}", axis.key));
                self.base.scenario(&overrides).map_err(|e| {
                    DatabaseError::Input(format!(
                        "{}: axis {} (key = \"{}\"), value {value}: {}",
                        self.origin,
                        n + 1,
                        axis.key,
                        e.kind
                    ))
                })?;
            }
        }
        for index in 0..self.point_count() {
            self.base
                .scenario(&self.point_overrides(index))
                .map_err(|e| {
                    let values: Vec<String> = self
                        .axes
                        .iter()
                        .zip(self.point_values(index))
                        .map(|(a, v)| format!("{} = {v}", a.key))
                        .collect();
                    DatabaseError::Input(format!(
                        "{}: the point {}: {}",
                        self.origin,
                        values.join(", "),
                        e.kind
                    ))
                })?;
        }
        Ok(())
    }
}

/// Checks the text a sweep writes into the Slurm batch script (`database.sbatch`, run by a
/// shell): the name and partition as plain words, the time and memory in Slurm's formats.
fn check_job_script_text(name: &str, slurm: &SlurmSettings) -> Result<(), String> {
    let word = |text: &str, extra: &[char]| {
        !text.is_empty()
            && text
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_.-".contains(c) || extra.contains(&c))
    };
    if !word(name, &[]) {
        return Err(format!(
            "sweep.name = {name:?}: the name goes into the Slurm job script and job name: use \
             letters, digits, '_', '.' and '-' only"
        ));
    }
    if let Some(partition) = slurm.partition.as_deref().filter(|p| !word(p, &[','])) {
        return Err(format!(
            "slurm.partition = {partition:?}: a partition name (or a comma-separated list of \
             them) of letters, digits, '_', '.' and '-' only"
        ));
    }
    if !is_slurm_time(&slurm.time) {
        return Err(format!(
            "slurm.time = {:?}: a Slurm time limit above zero as minutes, MM:SS, HH:MM:SS, \
             D-HH, D-HH:MM or D-HH:MM:SS, such as \"01:00:00\"",
            slurm.time
        ));
    }
    if !is_slurm_memory(&slurm.mem) {
        return Err(format!(
            "slurm.mem = {:?}: a memory size as a positive integer of megabytes, or with the \
             suffix K, M, G or T, such as \"2G\"",
            slurm.mem
        ));
    }
    Ok(())
}

/// Whether `text` is a Slurm time limit above zero: minutes, `MM:SS` or `HH:MM:SS`, each
/// optionally after `D-` days (`D-HH`, `D-HH:MM`, `D-HH:MM:SS`).
fn is_slurm_time(text: &str) -> bool {
    let (days, clock) = match text.split_once('-') {
        Some((days, clock)) => (Some(days), clock),
        None => (None, text),
    };
    let clock: Vec<&str> = clock.split(':').collect();
    let numbers: Option<Vec<u64>> = days
        .into_iter()
        .chain(clock.iter().copied())
        .map(|part| {
            part.bytes()
                .all(|b| b.is_ascii_digit())
                .then(|| part.parse().ok())
                .flatten()
        })
        .collect();
    clock.len() <= 3 && numbers.is_some_and(|numbers| numbers.iter().any(|&n| n > 0))
}

/// Whether `text` is a Slurm memory size: a positive integer, megabytes unless it ends in
/// `K`, `M`, `G` or `T`.
fn is_slurm_memory(text: &str) -> bool {
    let digits = text
        .strip_suffix(['K', 'M', 'G', 'T', 'k', 'm', 'g', 't'])
        .unwrap_or(text);
    digits.bytes().all(|b| b.is_ascii_digit()) && digits.parse::<u64>().is_ok_and(|n| n > 0)
}

/// `[set]` as dotted keys: nested tables (`grid.ni = 64` unquoted) are walked down.
fn flatten(prefix: &str, table: toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (key, value) in table {
        let key = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(inner) => flatten(&key, inner, out),
            value => out.push((key, value)),
        }
    }
}

/// The values of an axis: its `values`, or the range `from`, `to`, `step` (both ends
/// included, rounded to twelve significant digits of the step so that 0.3 + 2 x 0.1 is 0.5).
fn axis_values(axis: &AxisTable) -> Result<Vec<toml::Value>, String> {
    let range = (axis.from, axis.to, axis.step);
    match (&axis.values, range) {
        (Some(_), (None, None, None)) => {}
        (Some(_), _) => return Err("give either `values` or `from`, `to`, `step`, not both".into()),
        (None, (Some(from), Some(to), Some(step))) => {
            if !(from.is_finite() && to.is_finite() && step.is_finite()) {
                return Err("from, to and step must be finite numbers".into());
            }
            if step <= 0.0 {
                return Err(format!("step = {}: the step must be > 0", toml_float(step)));
            }
            if to < from {
                return Err(format!(
                    "the range from {} to {} is empty (to < from)",
                    toml_float(from),
                    toml_float(to)
                ));
            }
            let intervals = ((to - from) / step * (1.0 + 1e-12)).floor() as usize;
            if intervals >= MAX_SWEEP_POINTS {
                return Err(format!("the range has more than {MAX_SWEEP_POINTS} values"));
            }
            // Multiplying by the quantum 1e-13 is inexact (0.7 came out 0.7000000000000001);
            // dividing by the exact integer 1e13 rounds correctly.
            let decimals = 12 - step.log10().floor() as i32;
            let scale = 10f64.powi(decimals.abs());
            let snap = |x: f64| match decimals >= 0 {
                true => (x * scale).round() / scale,
                false => (x / scale).round() * scale,
            };
            return Ok((0..=intervals)
                .map(|i| toml::Value::Float(snap(from + i as f64 * step)))
                .collect());
        }
        (None, _) => {
            return Err("give `values = [...]` or all of `from`, `to` and `step`".into());
        }
    }
    let values = axis.values.clone().unwrap_or_default();
    if values.is_empty() {
        return Err("values = []: an axis needs at least one value".into());
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn range(from: f64, to: f64, step: f64) -> Result<Vec<f64>, String> {
        let axis = AxisTable {
            key: "flow.mach".into(),
            values: None,
            from: Some(from),
            to: Some(to),
            step: Some(step),
        };
        axis_values(&axis).map(|v| v.iter().map(|v| v.as_float().unwrap()).collect())
    }

    #[test]
    fn ranges_include_both_ends_without_rounding_noise() {
        assert_eq!(range(0.3, 0.7, 0.1).unwrap(), [0.3, 0.4, 0.5, 0.6, 0.7]);
        assert_eq!(
            range(-2.0, 8.0, 2.0).unwrap(),
            [-2.0, 0.0, 2.0, 4.0, 6.0, 8.0]
        );
        assert_eq!(range(1.0, 1.0, 0.5).unwrap(), [1.0]);
    }

    #[test]
    fn slurm_times_and_memory_sizes_follow_slurms_formats() {
        for time in ["60", "30:00", "01:00:00", "2-0", "1-12:30", "1-00:00:30"] {
            assert!(is_slurm_time(time), "{time}");
        }
        for time in [
            "forever", "", "0", "00:00:00", "1:2:3:4", "-5", "1-", "1h", "1-2-3",
        ] {
            assert!(!is_slurm_time(time), "{time}");
        }
        for mem in ["500", "500M", "2G", "1T", "64k"] {
            assert!(is_slurm_memory(mem), "{mem}");
        }
        for mem in ["-5G", "", "G", "0", "0G", "2.5G", "2GB", " 2G"] {
            assert!(!is_slurm_memory(mem), "{mem}");
        }
    }

    #[test]
    fn empty_and_bad_ranges_are_refused() {
        assert!(range(0.7, 0.3, 0.1).unwrap_err().contains("empty"));
        assert!(range(0.3, 0.7, 0.0).unwrap_err().contains("step"));
    }
}
