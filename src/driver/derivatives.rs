//! The stability-derivative outputs of a run with sensitivities on: `derivatives.csv`, the
//! derivative loops against alpha over the last cycle, and the summary keys.

use std::path::Path;

use serde_json::{Map, Value, json};

use super::{csv_error, io_error};
use crate::output::OutputError;
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::output::summary::{CycleMeans, DerivativeRecord};
use crate::sensitivity::tangent::TangentFields;
use crate::sensitivity::{
    Coefficient, Parameter, StabilityDerivatives, TangentReport, thin_airfoil_guide,
};
use crate::sensitivity::{TangentSettings, TangentSolver};
use crate::time::SteadySolver;

/// The derivatives at one time step, with what their solve cost.
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeRow {
    /// Time step (0: the steady start).
    pub step: usize,
    /// Time, `c / a_inf`.
    pub t: f64,
    /// Chords travelled, `V t / c`.
    pub s: f64,
    /// Angle of attack, degrees.
    pub alpha_deg: f64,
    /// Cl, Cm at that instant (for the loops).
    pub coefficients: [f64; 2],
    /// The fifteen derivatives, non-dimensional.
    pub derivatives: StabilityDerivatives,
    /// GMRES iterations of the tangent solve.
    pub krylov_iterations: usize,
    /// Largest relative defect of the tangent equations at the end of the solve.
    pub relative_defect: f64,
}

impl DerivativeRow {
    /// A row from a tangent solve at speed `v`.
    pub fn new(
        step: usize,
        t: f64,
        v: f64,
        alpha_deg: f64,
        coefficients: [f64; 2],
        report: &TangentReport,
    ) -> Self {
        Self {
            step,
            t,
            s: v * t,
            alpha_deg,
            coefficients,
            derivatives: report.derivatives(v),
            krylov_iterations: report.krylov_iterations,
            relative_defect: report.relative_defect,
        }
    }
}

/// The steady tangents of the converged start, the initial state of the tangents.
pub fn steady_tangents(
    steady: &SteadySolver,
    settings: TangentSettings,
) -> (TangentReport, TangentFields) {
    let disc = steady.discretisation();
    let mut solver = TangentSolver::new(disc, settings);
    let mut tangents = crate::sensitivity::tangent::zero_tangents(steady.state().len());
    let report = solver.solve(
        steady.linearised(),
        steady.kinematics(),
        None,
        None,
        &mut tangents,
    );
    (report, tangents)
}

/// Column names of `derivatives.csv`.
fn header() -> Vec<String> {
    let mut h: Vec<String> = ["step", "t", "s", "alpha_deg", "cl", "cm"]
        .map(String::from)
        .to_vec();
    h.extend(
        StabilityDerivatives::default()
            .named()
            .into_iter()
            .map(|(n, _)| n),
    );
    h.extend(["tangent_krylov_iterations", "tangent_relative_defect"].map(String::from));
    h
}

/// Writes `derivatives.csv`, one row per time step, as a whole; called after every step, so
/// the file is complete up to the last step whatever stops the run.
pub struct DerivativeWriter {
    writer: csv::Writer<std::fs::File>,
    path: std::path::PathBuf,
}

impl DerivativeWriter {
    /// Creates the file with its header and the rows already known (a resumed run).
    pub fn create(path: &Path, rows: &[DerivativeRow]) -> Result<Self, OutputError> {
        let mut writer = csv::Writer::from_path(path).map_err(|e| csv_error(path, e))?;
        writer
            .write_record(header())
            .map_err(|e| csv_error(path, e))?;
        let mut w = Self {
            writer,
            path: path.to_path_buf(),
        };
        for r in rows {
            w.append(r)?;
        }
        Ok(w)
    }

    /// Appends a row and flushes it to disk.
    pub fn append(&mut self, r: &DerivativeRow) -> Result<(), OutputError> {
        let mut record = vec![
            r.step.to_string(),
            r.t.to_string(),
            r.s.to_string(),
            r.alpha_deg.to_string(),
            r.coefficients[0].to_string(),
            r.coefficients[1].to_string(),
        ];
        record.extend(
            r.derivatives
                .named()
                .into_iter()
                .map(|(_, v)| v.to_string()),
        );
        record.push(r.krylov_iterations.to_string());
        record.push(r.relative_defect.to_string());
        let path = &self.path;
        self.writer
            .write_record(record)
            .map_err(|e| csv_error(path, e))?;
        self.writer.flush().map_err(|e| io_error(path, e))
    }
}

/// The rows of an earlier run's `derivatives.csv` up to `last_step`, to continue it.
pub fn read_rows(path: &Path, last_step: usize) -> Result<Vec<DerivativeRow>, String> {
    let mut reader =
        csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let names = header();
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("{}: {e}", path.display()))?;
        if record.len() != names.len() {
            return Err(format!(
                "{}: row {} has {} columns, expected {}",
                path.display(),
                line + 2,
                record.len(),
                names.len()
            ));
        }
        let number = |k: usize| -> Result<f64, String> {
            record[k].parse::<f64>().map_err(|_| {
                format!(
                    "{}: row {}, column `{}`: `{}` is not a number",
                    path.display(),
                    line + 2,
                    names[k],
                    &record[k]
                )
            })
        };
        let step = number(0)? as usize;
        if step > last_step {
            continue;
        }
        let d = |offset: usize| -> Result<[f64; 5], String> {
            let mut a = [0.0; 5];
            for (g, x) in a.iter_mut().enumerate() {
                *x = number(6 + offset + g)?;
            }
            Ok(a)
        };
        rows.push(DerivativeRow {
            step,
            t: number(1)?,
            s: number(2)?,
            alpha_deg: number(3)?,
            coefficients: [number(4)?, number(5)?],
            derivatives: StabilityDerivatives {
                cl: d(0)?,
                cd: d(5)?,
                cm: d(10)?,
            },
            krylov_iterations: number(21)? as usize,
            relative_defect: number(22)?,
        });
    }
    let complete = rows.len() == last_step + 1 && rows.iter().enumerate().all(|(n, r)| r.step == n);
    if !complete {
        return Err(format!(
            "{}: the rows do not run from step 0 to the checkpoint's step {last_step} (the file \
             was cut short or is another run's); run without --resume to start over",
            path.display()
        ));
    }
    Ok(rows)
}

/// `derivatives.csv` of a steady run: each derivative beside the thin-airfoil guide.
pub fn write_steady(
    path: &Path,
    derivatives: &StabilityDerivatives,
    mach: f64,
) -> Result<(), OutputError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_error(path, e))?;
    w.write_record(["derivative", "value", "thin_airfoil_guide"])
        .map_err(|e| csv_error(path, e))?;
    for c in Coefficient::ALL {
        for g in Parameter::ALL {
            let guide = thin_airfoil_guide(c, g, mach).map_or(String::new(), |x| x.to_string());
            w.write_record([
                format!("{}_{}", c.name(), g.suffix()),
                derivatives.get(c, g).to_string(),
                guide,
            ])
            .map_err(|e| csv_error(path, e))?;
        }
    }
    w.flush().map_err(|e| io_error(path, e))
}

/// The rows of complete cycle `c` of period `period` (`c T < t <= (c + 1) T`).
fn cycle(rows: &[DerivativeRow], period: f64, c: usize) -> Vec<&DerivativeRow> {
    let (t0, t1) = (c as f64 * period, (c + 1) as f64 * period);
    let slack = 1e-9 * period;
    rows.iter()
        .filter(|r| r.t > t0 + slack && r.t <= t1 + slack)
        .collect()
}

/// Complete cycles of the run.
fn complete_cycles(rows: &[DerivativeRow], period: f64) -> usize {
    rows.last()
        .map_or(0, |r| ((r.t + 1e-9 * period) / period).floor() as usize)
}

/// The flat summary keys of an unsteady run, for each derivative over the last complete
/// cycle of a periodic motion: `_mean`, `_min`, `_max`, and `_cycle_change` (the change of
/// the mean from the cycle before) with `_cycle_change_pct` (that change relative to the
/// mean, percent). Without a period (or a complete cycle) the statistics are over the whole
/// run and no change is given.
pub fn unsteady_keys(rows: &[DerivativeRow], period: Option<f64>) -> Map<String, Value> {
    let stepped: Vec<&DerivativeRow> = rows.iter().filter(|r| r.step > 0).collect();
    let cycles = period.map_or(0, |p| complete_cycles(rows, p));
    let (last, before) = match period {
        Some(p) if cycles >= 1 => (
            cycle(rows, p, cycles - 1),
            (cycles >= 2).then(|| cycle(rows, p, cycles - 2)),
        ),
        _ => (stepped.clone(), None),
    };
    let mut map = Map::new();
    map.insert("derivative_cycles".into(), json!(cycles));
    let n = stepped.len().max(1) as f64;
    map.insert(
        "tangent_mean_krylov_iterations".into(),
        json!(
            stepped
                .iter()
                .map(|r| r.krylov_iterations as f64)
                .sum::<f64>()
                / n
        ),
    );
    map.insert(
        "tangent_max_relative_defect".into(),
        json!(
            stepped
                .iter()
                .map(|r| r.relative_defect)
                .fold(0.0, f64::max)
        ),
    );
    if last.is_empty() {
        return map;
    }
    let mean = |rows: &[&DerivativeRow], c, g| {
        rows.iter().map(|r| r.derivatives.get(c, g)).sum::<f64>() / rows.len() as f64
    };
    let mut means = StabilityDerivatives::default();
    for c in Coefficient::ALL {
        for g in Parameter::ALL {
            let name = format!("{}_{}", c.name(), g.suffix());
            let values = last.iter().map(|r| r.derivatives.get(c, g));
            let m = mean(&last, c, g);
            means.set(c, g, m);
            map.insert(
                format!("{name}_min"),
                json!(values.clone().fold(f64::INFINITY, f64::min)),
            );
            map.insert(
                format!("{name}_max"),
                json!(values.fold(f64::NEG_INFINITY, f64::max)),
            );
            let change = before
                .as_ref()
                .filter(|b| !b.is_empty())
                .map(|b| m - mean(b, c, g));
            map.insert(format!("{name}_cycle_change"), json!(change));
            map.insert(
                format!("{name}_cycle_change_pct"),
                json!(change.map(|d| 100.0 * d / m.abs())),
            );
        }
    }
    if let Ok(Value::Object(keys)) =
        serde_json::to_value(DerivativeRecord::<CycleMeans>::new(means))
    {
        map.extend(keys);
    }
    map
}

/// `derivatives_cl.png` and `derivatives_cm.png`: the coefficient and its five derivatives
/// against alpha over the last complete cycle (the whole run if none), the loops of the
/// source paper's Figs. 1 and 2.
pub fn plot_loops(
    out_dir: &Path,
    rows: &[DerivativeRow],
    period: Option<f64>,
) -> Result<(), OutputError> {
    let cycles = period.map_or(0, |p| complete_cycles(rows, p));
    // The last cycle with the sample at its start, so the loop closes.
    let shown: Vec<&DerivativeRow> = match period {
        Some(p) if cycles >= 1 => {
            let start = (cycles - 1) as f64 * p * (1.0 - 1e-9);
            rows.iter().filter(|r| r.t >= start).collect()
        }
        _ => rows.iter().collect(),
    };
    let units = |g: Parameter| match g {
        Parameter::Alpha => "per rad",
        Parameter::AlphaDot => "per alpha_dot c/(2V)",
        Parameter::AlphaDdot => "per alpha_ddot (c/(2V))^2",
        Parameter::Q => "per q c/(2V)",
        Parameter::QDot => "per q_dot (c/(2V))^2",
    };
    for (c, index, title) in [
        (Coefficient::Cl, 0, "Cl"),
        (Coefficient::Cm, 1, "Cm (about the pivot, nose up positive)"),
    ] {
        let name = c.name().replace('c', "C");
        let mut charts = vec![Chart {
            title: title.into(),
            x_label: "alpha [deg]".into(),
            y_label: name.clone(),
            series: vec![Series::new(
                &name,
                shown
                    .iter()
                    .map(|r| (r.alpha_deg, r.coefficients[index]))
                    .collect(),
                SeriesStyle::Line,
            )],
            ..Chart::default()
        }];
        for g in Parameter::ALL {
            let label = format!("{name}_{}", g.suffix());
            charts.push(Chart {
                title: format!("{label} [{}]", units(g)),
                x_label: "alpha [deg]".into(),
                y_label: label.clone(),
                series: vec![Series::new(
                    &label,
                    shown
                        .iter()
                        .map(|r| (r.alpha_deg, r.derivatives.get(c, g)))
                        .collect(),
                    SeriesStyle::Line,
                )],
                ..Chart::default()
            });
        }
        save_png(
            &out_dir.join(format!("derivatives_{}.png", c.name())),
            &charts,
            3,
        )?;
    }
    Ok(())
}
