//! The grid-convergence study: one scenario run on three or more grids of a family, each
//! refined by the same ratio, and every load and frequency-domain derivative it reports given
//! its observed order, Richardson extrapolate and grid-convergence index
//! ([`crate::grid_convergence`]).
//!
//! Each grid's run goes into its own folder `n<N>/` of the study's folder, as `aerosens run`
//! would write it; the study reads their `summary.json` back and writes `convergence.csv`
//! (one row a quantity), `convergence.png` (the values against `1/N` with the extrapolate at
//! `1/N = 0`) and `summary.json`.

use std::fs;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use super::{DriverError, RunOptions, io_error, run};
use crate::grid_convergence::{Behaviour, Estimate, estimate};
use crate::output::OutputError;
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::scenario::Scenario;

/// One grid of the study: its size (cells around the section) and the scenario run on it.
#[derive(Debug, Clone)]
pub struct Level {
    /// Cells around the section.
    pub n: usize,
    /// The scenario with this grid.
    pub scenario: Scenario,
}

/// One quantity over the grids, with its estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuantityStudy {
    /// The quantity: `cl`, `cd`, `cm`, or `<motion>_<coefficient>_<part>_k<k>` of the
    /// frequency response (`pitch_cl_damping_k0.0814`).
    pub name: String,
    /// Its value on each grid, coarsest first.
    pub values: Vec<f64>,
    /// Order, extrapolate and index from the three finest grids.
    #[serde(flatten)]
    pub estimate: Estimate,
}

/// How one grid's run went.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelRecord {
    /// Cells around the section.
    pub n: usize,
    /// Cells outward.
    pub nj: usize,
    /// The run's folder.
    pub dir: PathBuf,
    /// Whether its steady state reached the residual drop asked for.
    pub converged: bool,
    /// Its steady iterations.
    pub iterations: usize,
}

/// What a study produced (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergenceSummary {
    /// Scenario name.
    pub case: String,
    /// The refinement ratio between neighbouring grids.
    pub ratio: f64,
    /// The grids, coarsest first.
    pub levels: Vec<LevelRecord>,
    /// Every quantity the runs reported.
    pub quantities: Vec<QuantityStudy>,
}

impl ConvergenceSummary {
    /// A terminal line per main quantity: its finest value, order, extrapolate and index.
    pub fn headline(&self) -> String {
        let mut lines = vec![format!(
            "{}: grid convergence over N = {} (ratio {})",
            self.case,
            self.levels
                .iter()
                .map(|l| l.n.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            self.ratio
        )];
        for q in &self.quantities {
            let finest = q.values.last().copied().unwrap_or(f64::NAN);
            lines.push(match (q.estimate.observed_order, q.estimate.extrapolated) {
                (Some(p), Some(ext)) => format!(
                    "  {:<28} {finest:>12.6}  order {p:5.2}  extrapolated {ext:>12.6}  GCI {:.3} %",
                    q.name,
                    100.0 * q.estimate.gci_fine.unwrap_or(f64::NAN)
                ),
                _ => format!(
                    "  {:<28} {finest:>12.6}  {}",
                    q.name,
                    behaviour_name(q.estimate.behaviour)
                ),
            });
        }
        if self.levels.iter().any(|l| !l.converged) {
            lines.push(
                "  WARNING: not every grid's steady state converged (see levels in summary.json)"
                    .into(),
            );
        }
        lines.join("\n")
    }
}

fn behaviour_name(b: Behaviour) -> &'static str {
    match b {
        Behaviour::Monotone => "monotone",
        Behaviour::Diverging => "diverging: no error bar",
        Behaviour::Oscillatory => "oscillatory: no error bar",
        Behaviour::Converged => "converged to round-off",
    }
}

/// Runs `levels` of the case `case` (three or more, coarsest first, each the same ratio
/// times the cells around of the one before) into `out_dir/n<N>/` and writes the study.
pub fn run_convergence(
    case: &str,
    levels: &[Level],
    out_dir: &Path,
    options: &RunOptions,
) -> Result<ConvergenceSummary, DriverError> {
    let ratio = levels[1].n as f64 / levels[0].n as f64;
    let mut records = Vec::new();
    let mut reported: Vec<Vec<(String, f64)>> = Vec::new();
    fs::create_dir_all(out_dir).map_err(|e| io_error(out_dir, e))?;
    for level in levels {
        let dir = out_dir.join(format!("n{}", level.n));
        if options.progress {
            eprintln!(
                "grid {} of {}: N = {}",
                records.len() + 1,
                levels.len(),
                level.n
            );
        }
        run(&level.scenario, &dir, options)?;
        let path = dir.join("summary.json");
        let text = fs::read_to_string(&path).map_err(|e| io_error(&path, e))?;
        let summary: Value =
            serde_json::from_str(&text).map_err(|e| io_error(&path, std::io::Error::other(e)))?;
        let number = |key: &str| summary.get(key).and_then(Value::as_f64);
        records.push(LevelRecord {
            n: level.n,
            nj: number("nj").unwrap_or(0.0) as usize,
            dir,
            converged: summary
                .get("converged")
                .and_then(Value::as_bool)
                .unwrap_or(false),
            iterations: number("iterations").unwrap_or(0.0) as usize,
        });
        reported.push(quantities_of(&summary));
    }
    let quantities = reported[0]
        .iter()
        .enumerate()
        .filter_map(|(index, (name, _))| {
            let values: Option<Vec<f64>> = reported
                .iter()
                .map(|r| r.get(index).filter(|(n, _)| n == name).map(|(_, v)| *v))
                .collect();
            let values = values?;
            Some(QuantityStudy {
                name: name.clone(),
                estimate: estimate(&values, ratio),
                values,
            })
        })
        .collect();
    let summary = ConvergenceSummary {
        case: case.to_string(),
        ratio,
        levels: records,
        quantities,
    };
    write_table(&out_dir.join("convergence.csv"), &summary)?;
    plot(&out_dir.join("convergence.png"), &summary)?;
    let path = out_dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| io_error(&path, std::io::Error::other(e)))?;
    fs::write(&path, text + "\n").map_err(|e| io_error(&path, e))?;
    Ok(summary)
}

/// The steady loads and, for a frequency response, the in-phase and damping derivatives of
/// Cl and Cm for pitch and plunge at every k, in a fixed order.
fn quantities_of(summary: &Value) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = ["cl", "cd", "cm"]
        .iter()
        .filter_map(|&k| {
            summary
                .get(k)
                .and_then(Value::as_f64)
                .map(|v| (k.into(), v))
        })
        .collect();
    let points = summary
        .get("frequency_response")
        .and_then(Value::as_array)
        .map_or(&[][..], Vec::as_slice);
    for point in points {
        let Some(k) = point.get("k").and_then(Value::as_f64) else {
            continue;
        };
        for motion in ["pitch", "plunge"] {
            for part in ["cl_in_phase", "cl_damping", "cm_in_phase", "cm_damping"] {
                if let Some(v) = point
                    .get(motion)
                    .and_then(|m| m.get(part))
                    .and_then(Value::as_f64)
                {
                    out.push((format!("{motion}_{part}_k{k}"), v));
                }
            }
        }
    }
    out
}

fn write_table(path: &Path, summary: &ConvergenceSummary) -> Result<(), OutputError> {
    let mut header = vec!["quantity".to_string()];
    header.extend(summary.levels.iter().map(|l| format!("n{}", l.n)));
    header.extend(
        [
            "observed_order",
            "extrapolated",
            "gci_fine_percent",
            "behaviour",
        ]
        .map(String::from),
    );
    let mut writer = csv::Writer::from_path(path).map_err(|e| super::csv_error(path, e))?;
    writer
        .write_record(&header)
        .map_err(|e| super::csv_error(path, e))?;
    let optional = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:.9e}"));
    for q in &summary.quantities {
        let mut row = vec![q.name.clone()];
        row.extend(q.values.iter().map(|v| format!("{v:.9e}")));
        row.push(optional(q.estimate.observed_order));
        row.push(optional(q.estimate.extrapolated));
        row.push(optional(q.estimate.gci_fine.map(|g| 100.0 * g)));
        row.push(
            serde_json::to_value(q.estimate.behaviour)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
        );
        writer
            .write_record(&row)
            .map_err(|e| super::csv_error(path, e))?;
    }
    writer.flush().map_err(|e| io_error(path, e))
}

/// One panel per steady load and per damping derivative of the first k: the values against
/// `1/N`, and the extrapolate at `1/N = 0` where there is one.
fn plot(path: &Path, summary: &ConvergenceSummary) -> Result<(), OutputError> {
    let first_k = summary
        .quantities
        .iter()
        .find(|q| q.name.starts_with("pitch_cl_damping"))
        .map(|q| q.name.trim_start_matches("pitch_cl_damping").to_string());
    let wanted = |name: &str| {
        ["cl", "cd", "cm"].contains(&name)
            || first_k.as_ref().is_some_and(|k| {
                name.ends_with(k.as_str())
                    && (name.contains("_damping") || name == "pitch_cl_in_phase".to_string() + k)
            })
    };
    let charts: Vec<Chart> = summary
        .quantities
        .iter()
        .filter(|q| wanted(&q.name))
        .map(|q| {
            let grids: Vec<(f64, f64)> = summary
                .levels
                .iter()
                .zip(&q.values)
                .map(|(l, v)| (1.0 / l.n as f64, *v))
                .collect();
            let mut series = vec![Series::new("grids", grids, SeriesStyle::LineMarkers)];
            if let Some(ext) = q.estimate.extrapolated {
                series.push(Series::new(
                    "Richardson extrapolate",
                    vec![(0.0, ext)],
                    SeriesStyle::Markers,
                ));
            }
            Chart {
                title: match q.estimate.observed_order {
                    Some(p) => format!("{} (order {p:.2})", q.name),
                    None => q.name.clone(),
                },
                x_label: "1 / N".into(),
                y_label: q.name.clone(),
                series,
                log_y: false,
                invert_y: false,
            }
        })
        .collect();
    save_png(path, &charts, 3)
}
