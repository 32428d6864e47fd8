//! A reduced-order model flown along a recorded CFD history, against that history's loads.
//!
//! The history is a time-accurate run's `history.csv` (forced pitch, plunge, ramp, a
//! tabulated maneuver): its columns `t`, `alpha_deg`, `alpha_dot` and `q` are the motion, and
//! `cl`, `cd`, `cm` the CFD's loads. The model starts at rest at the first row, as the CFD
//! started from the steady flow there, and is stepped row by row with the same kinematics; it
//! never sees the CFD's loads. The difference is the model's simulation error along a motion
//! it was not fitted to, the figure `docs/rom.md` reports. The second rates the history does
//! not hold, `alpha_ddot` and `q_dot`, are central differences of `alpha_dot` and `q`
//! (second order on the runs' constant steps).

use std::fs::File;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::aero_model::AeroModel;
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::output::{OutputError, toml_float};
use crate::rom::RomKind;
use crate::rom::monitor::Statistics;
use crate::rom::{ModelError, ModelFile, MonitorSample, MonitorSummary, ReducedModel};

use super::{csv_error, io_error};

/// Why a replay failed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The model file is unusable (bad input).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The history file cannot be read or lacks what a replay needs (bad input).
    #[error("{}: {message}", path.display())]
    History {
        /// The history file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The model failed along the motion (a speed it cannot fly).
    #[error("{}: row {row}: {message}", path.display())]
    Flight {
        /// The history file.
        path: PathBuf,
        /// The row, from 1 after the header.
        row: usize,
        /// What failed.
        message: String,
    },
    /// Writing the results failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl ReplayError {
    /// Whether the error comes from the user's input (exit status 2).
    pub fn is_input_error(&self) -> bool {
        matches!(self, Self::Model(_) | Self::History { .. })
    }
}

/// One row of a CFD history, the columns a replay reads.
#[derive(Debug, Clone, Copy, Deserialize)]
struct HistoryRow {
    t: f64,
    alpha_deg: f64,
    alpha_dot: f64,
    q: f64,
    cl: f64,
    cd: f64,
    cm: f64,
}

/// One row of `replay.csv`.
#[derive(Debug, Serialize)]
struct ReplayRow {
    t: f64,
    alpha_deg: f64,
    cl_cfd: f64,
    cl_rom: f64,
    cd_cfd: f64,
    cd_rom: f64,
    cm_cfd: f64,
    cm_rom: f64,
}

/// What a replay found (`replay.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplaySummary {
    /// The model file.
    pub model: PathBuf,
    /// `lag` or `taylor`.
    pub rom_kind: String,
    /// The history file.
    pub history: PathBuf,
    /// The model against the CFD over every row after the first: RMS and largest difference,
    /// in the coefficient's units and in percent of the CFD's peak-to-peak.
    pub error: MonitorSummary,
    /// Where the history leaves the model's `[validity]`, in one sentence (the model is
    /// extrapolated there), if it does.
    pub outside_validity: Option<String>,
}

/// Flies the model of `model_path` (of kind `kind`, default the lag model where the file has
/// one) along the history `history_path`, writing `replay.csv`, `replay.json` and, with
/// `plot`, `replay.png` into `out_dir`.
pub fn replay(
    model_path: &Path,
    kind: Option<RomKind>,
    history_path: &Path,
    out_dir: &Path,
    plot: bool,
) -> Result<ReplaySummary, ReplayError> {
    let file = ModelFile::load(model_path)?;
    let rows = read_history(history_path)?;
    let v = file.validity.mach;
    let kinematics = kinematics_of(&rows, v);
    let origin = model_path.display().to_string();
    let mut model = ReducedModel::from_model_file(&file, kind, &kinematics[0], &origin)?;
    let actual = |r: &HistoryRow| ForceCoefficients {
        cl: r.cl,
        cd: r.cd,
        cm: r.cm,
    };
    let mut statistics = Statistics::new(&actual(&rows[0]));
    let mut predicted = Vec::with_capacity(rows.len());
    predicted.push(model_coefficients(
        &mut model,
        &kinematics[0],
        0.0,
        history_path,
        1,
    )?);
    for k in 1..rows.len() {
        let dt = rows[k].t - rows[k - 1].t;
        let c = model_coefficients(&mut model, &kinematics[k], dt, history_path, k + 1)?;
        statistics.record(&MonitorSample {
            predicted: c,
            actual: actual(&rows[k]),
        });
        predicted.push(c);
    }

    std::fs::create_dir_all(out_dir).map_err(|e| io_error(out_dir, e))?;
    let csv_path = out_dir.join("replay.csv");
    let mut writer = csv::Writer::from_path(&csv_path).map_err(|e| csv_error(&csv_path, e))?;
    for (r, p) in rows.iter().zip(&predicted) {
        writer
            .serialize(ReplayRow {
                t: r.t,
                alpha_deg: r.alpha_deg,
                cl_cfd: r.cl,
                cl_rom: p.cl,
                cd_cfd: r.cd,
                cd_rom: p.cd,
                cm_cfd: r.cm,
                cm_rom: p.cm,
            })
            .map_err(|e| csv_error(&csv_path, e))?;
    }
    writer.flush().map_err(|e| io_error(&csv_path, e))?;

    let summary = ReplaySummary {
        model: model_path.to_path_buf(),
        rom_kind: model.kind().to_owned(),
        history: history_path.to_path_buf(),
        error: statistics.summary(),
        outside_validity: outside_validity(&file, &rows),
    };
    let json_path = out_dir.join("replay.json");
    let text = serde_json::to_string_pretty(&summary).expect("the summary serialises");
    std::fs::write(&json_path, text + "\n").map_err(|e| io_error(&json_path, e))?;
    if plot {
        plot_replay(&out_dir.join("replay.png"), &rows, &predicted, model.kind())?;
    }
    Ok(summary)
}

/// The history's angle of attack farthest outside the model's `validity.alpha_deg_range`, in
/// a sentence, if any row lies outside it.
fn outside_validity(file: &ModelFile, rows: &[HistoryRow]) -> Option<String> {
    let [lo, hi] = file.validity.alpha_deg_range;
    let beyond = |alpha: f64| (lo - alpha).max(alpha - hi);
    let farthest = rows
        .iter()
        .map(|r| r.alpha_deg)
        .max_by(|a, b| beyond(*a).total_cmp(&beyond(*b)))?;
    (beyond(farthest) > 0.0).then(|| {
        format!(
            "the history's angle of attack reaches {} deg, outside the model's \
             validity.alpha_deg_range [{}, {}]: the model is extrapolated there",
            toml_float(farthest),
            toml_float(lo),
            toml_float(hi)
        )
    })
}

fn model_coefficients(
    model: &mut ReducedModel,
    kin: &Kinematics,
    dt: f64,
    path: &Path,
    row: usize,
) -> Result<ForceCoefficients<f64>, ReplayError> {
    model
        .step(kin, dt)
        .map(|loads| loads.coefficients)
        .map_err(|e| ReplayError::Flight {
            path: path.to_path_buf(),
            row,
            message: format!("{e:#}"),
        })
}

/// The rows of a history, checked: at least 3, finite, times strictly increasing.
fn read_history(path: &Path) -> Result<Vec<HistoryRow>, ReplayError> {
    let bad = |message: String| ReplayError::History {
        path: path.to_path_buf(),
        message,
    };
    let file = File::open(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let mut reader = csv::Reader::from_reader(file);
    let mut rows: Vec<HistoryRow> = Vec::new();
    for (k, row) in reader.deserialize().enumerate() {
        let row: HistoryRow = row.map_err(|e| {
            bad(format!(
                "row {}: {e} (a replay needs the columns t, alpha_deg, alpha_dot, q, cl, cd, cm \
                 of a time-accurate run's history.csv)",
                k + 1
            ))
        })?;
        let values = [
            row.t,
            row.alpha_deg,
            row.alpha_dot,
            row.q,
            row.cl,
            row.cd,
            row.cm,
        ];
        if !values.iter().all(|x| x.is_finite()) {
            return Err(bad(format!("row {}: a value is not finite", k + 1)));
        }
        if let Some(last) = rows.last()
            && row.t <= last.t
        {
            return Err(bad(format!(
                "row {}: t = {} does not increase (previous {})",
                k + 1,
                row.t,
                last.t
            )));
        }
        rows.push(row);
    }
    if rows.len() < 3 {
        return Err(bad(format!(
            "{} rows: a replay needs at least 3",
            rows.len()
        )));
    }
    Ok(rows)
}

/// The kinematics of every row at speed `v`, with `alpha_ddot` and `q_dot` from central
/// differences (one-sided at the end). The first row is at rest: the CFD started from the
/// steady flow there, and the rates its row records are those of the motion, which the flow
/// feels from the first step on.
fn kinematics_of(rows: &[HistoryRow], v: f64) -> Vec<Kinematics> {
    let n = rows.len();
    let rate = |k: usize, f: fn(&HistoryRow) -> f64| {
        let (a, b) = (k - 1, (k + 1).min(n - 1));
        (f(&rows[b]) - f(&rows[a])) / (rows[b].t - rows[a].t)
    };
    let rest = Kinematics::steady(v, rows[0].alpha_deg.to_radians());
    std::iter::once(rest)
        .chain((1..n).map(|k| Kinematics {
            v,
            v_dot: 0.0,
            alpha: rows[k].alpha_deg.to_radians(),
            alpha_dot: rows[k].alpha_dot,
            alpha_ddot: rate(k, |r| r.alpha_dot),
            q: rows[k].q,
            q_dot: rate(k, |r| r.q),
        }))
        .collect()
}

fn plot_replay(
    path: &Path,
    rows: &[HistoryRow],
    predicted: &[ForceCoefficients<f64>],
    kind: &str,
) -> Result<(), OutputError> {
    let chart =
        |name: &str, cfd: fn(&HistoryRow) -> f64, rom: fn(&ForceCoefficients<f64>) -> f64| Chart {
            title: format!("{name}: CFD and the {kind} model flown along its motion"),
            x_label: "t (c / a_inf)".to_owned(),
            y_label: name.to_owned(),
            series: vec![
                Series::new(
                    "CFD",
                    rows.iter().map(|r| (r.t, cfd(r))).collect(),
                    SeriesStyle::Line,
                ),
                Series::new(
                    format!("{kind} model"),
                    rows.iter()
                        .zip(predicted)
                        .map(|(r, p)| (r.t, rom(p)))
                        .collect(),
                    SeriesStyle::Line,
                ),
            ],
            ..Chart::default()
        };
    save_png(
        path,
        &[
            chart("Cl", |r| r.cl, |p| p.cl),
            chart("Cm", |r| r.cm, |p| p.cm),
        ],
        1,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The second rates of a sampled sine are its derivatives to second order in the step.
    #[test]
    fn second_rates_are_central_differences() {
        let w = 0.3;
        let rows: Vec<HistoryRow> = (0..200)
            .map(|k| {
                let t = 0.05 * k as f64;
                HistoryRow {
                    t,
                    alpha_deg: 0.0,
                    alpha_dot: (w * t).sin(),
                    q: (w * t).cos(),
                    cl: 0.0,
                    cd: 0.0,
                    cm: 0.0,
                }
            })
            .collect();
        let kin = kinematics_of(&rows, 0.5);
        let k = 100;
        let t = rows[k].t;
        let exact = [w * (w * t).cos(), -w * (w * t).sin()];
        let bound = 0.05f64.powi(2) * w.powi(3) / 6.0 * 1.01;
        assert!((kin[k].alpha_ddot - exact[0]).abs() < bound);
        assert!((kin[k].q_dot - exact[1]).abs() < bound);
    }
}
