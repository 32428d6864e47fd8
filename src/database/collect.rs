//! Collecting a database: which points are complete, which did not converge or diverged,
//! which failed (a damaged `summary.json`) and which are missing (with the array tasks that
//! would run them), `database.csv` with one row per point, and the carpet plots of the
//! converged points.

use std::fmt;
use std::path::Path;

use super::DatabaseError;
use super::plan::Plan;
use super::point::{PointResult, SUMMARY_FILE};
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::output::toml_float;

/// The CSV of a database.
pub const CSV_FILE: &str = "database.csv";

/// The state of a database folder.
#[derive(Debug, Clone)]
pub struct Collection {
    /// One entry per planned point: its result, if complete.
    pub results: Vec<Option<PointResult>>,
    /// One entry per planned point: why its `summary.json` cannot be used, naming the file
    /// (the point then has no result).
    pub failures: Vec<Option<String>>,
}

impl Collection {
    /// Reads every point's result; a damaged `summary.json` makes its point failed, not the
    /// collection.
    pub fn read(dir: &Path, plan: &Plan) -> Result<Self, DatabaseError> {
        let mut results = Vec::with_capacity(plan.points.len());
        let mut failures = Vec::with_capacity(plan.points.len());
        for i in 0..plan.points.len() {
            let point_dir = plan.point_dir(dir, i);
            let (result, failure) = match PointResult::load(&point_dir) {
                Ok(Some(r))
                    if r.derivatives
                        .as_ref()
                        .is_some_and(|d| d.frequency.len() != plan.k.len()) =>
                {
                    let why = format!(
                        "{}: derivatives at {} reduced frequencies, the sweep has {}; remove it \
                         to rerun the point",
                        point_dir.join(SUMMARY_FILE).display(),
                        r.derivatives.map_or(0, |d| d.frequency.len()),
                        plan.k.len()
                    );
                    (None, Some(why))
                }
                Ok(result) => (result, None),
                Err(DatabaseError::Corrupt(why)) => (None, Some(why)),
                Err(e) => return Err(e),
            };
            results.push(result);
            failures.push(failure);
        }
        Ok(Self { results, failures })
    }

    /// Indices of the points without a result that are not failed: those a run would run.
    pub fn missing(&self) -> Vec<usize> {
        (0..self.results.len())
            .filter(|&i| self.status(i) == "missing")
            .collect()
    }

    /// The status word of point `index` in the CSV and the report.
    fn status(&self, index: usize) -> &'static str {
        if self.failures[index].is_some() {
            return "failed";
        }
        match &self.results[index] {
            None => "missing",
            Some(r) if r.diverged.is_some() => "diverged",
            Some(r) if !r.converged => "not_converged",
            Some(_) => "converged",
        }
    }

    /// The array tasks that hold a missing point, increasing.
    pub fn missing_tasks(&self, plan: &Plan) -> Vec<usize> {
        let mut tasks: Vec<usize> = self.missing().iter().map(|&i| plan.task_of(i)).collect();
        tasks.sort_unstable();
        tasks.dedup();
        tasks
    }

    /// A report of the collection for the terminal.
    pub fn report<'a>(&'a self, plan: &'a Plan) -> CollectionReport<'a> {
        CollectionReport {
            plan,
            collection: self,
        }
    }
}

/// [`Collection::report`]: counts, then one line per point that is not converged, diverged,
/// missing or failed.
pub struct CollectionReport<'a> {
    plan: &'a Plan,
    collection: &'a Collection,
}

impl fmt::Display for CollectionReport<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let collection = self.collection;
        let results = &collection.results;
        let count = |word| {
            (0..results.len())
                .filter(|&i| collection.status(i) == word)
                .count()
        };
        write!(
            f,
            "{}: {} points: {} converged, {} not converged, {} diverged, {} missing, {} failed",
            self.plan.name,
            results.len(),
            count("converged"),
            count("not_converged"),
            count("diverged"),
            count("missing"),
            count("failed")
        )?;
        for ((point, result), failure) in self
            .plan
            .points
            .iter()
            .zip(results)
            .zip(&collection.failures)
        {
            let what = match (result, failure) {
                (_, Some(why)) => format!("failed: {why}"),
                (None, None) => format!("missing (array task {})", self.plan.task_of(point.index)),
                (Some(r), None) if r.diverged.is_some() => {
                    format!("diverged: {}", r.diverged.as_deref().unwrap_or_default())
                }
                (Some(r), None) if !r.converged => format!(
                    "not converged: residual -{:.2} orders after {} iterations",
                    r.residual_drop_orders, r.iterations
                ),
                (Some(_), None) => continue,
            };
            write!(
                f,
                "\n  point {} (M = {}, alpha = {} deg): {what}",
                point.id, point.mach, point.alpha_deg
            )?;
        }
        Ok(())
    }
}

/// A number as CSV text that reads back to the same `f64`: exponent form for very small or
/// large magnitudes.
fn number(x: f64) -> String {
    if x == 0.0 || (1e-4..1e7).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// The per-k column names, for `k` written as in the plan.
fn k_columns(k: f64) -> Vec<String> {
    let k = toml_float(k);
    let mut names = Vec::new();
    for motion in ["pitch", "plunge"] {
        for c in ["cl", "cd", "cm"] {
            for what in ["in_phase", "damping"] {
                names.push(format!("k{k}_{motion}_{c}_{what}"));
            }
        }
    }
    for c in ["cl", "cd", "cm"] {
        for g in ["q", "alphadot"] {
            names.push(format!("k{k}_{c}_{g}"));
        }
    }
    names
}

/// The columns of `database.csv`, in order.
pub fn csv_header(plan: &Plan) -> Vec<String> {
    let mut header: Vec<String> = ["index", "id"].map(String::from).to_vec();
    header.extend(
        plan.axis_keys
            .iter()
            .filter(|k| !["flow.mach", "flow.alpha_deg"].contains(&k.as_str()))
            .cloned(),
    );
    header.extend(
        [
            "mach",
            "alpha_deg",
            "status",
            "converged",
            "residual_drop_orders",
            "iterations",
            "seeded_from",
            "cl",
            "cd",
            "cm",
            "cl_alpha",
            "cd_alpha",
            "cm_alpha",
            "cl_q",
            "cd_q",
            "cm_q",
        ]
        .map(String::from),
    );
    for &k in &plan.k {
        header.extend(k_columns(k));
    }
    header.extend(["steady_seconds", "wall_seconds"].map(String::from));
    header
}

/// Writes `database.csv` into `dir`: every planned point, in index order; a point that is
/// missing or diverged has empty loads, one that did not converge its steady loads and
/// residual drop but no derivatives.
pub fn write_csv(dir: &Path, plan: &Plan, collection: &Collection) -> Result<(), DatabaseError> {
    let path = dir.join(CSV_FILE);
    let csv_error = |e: csv::Error| DatabaseError::Corrupt(format!("{}: {e}", path.display()));
    let mut bytes = Vec::new();
    {
        let mut writer = csv::Writer::from_writer(&mut bytes);
        writer.write_record(csv_header(plan)).map_err(csv_error)?;
        let axes_shown: Vec<usize> = (0..plan.axis_keys.len())
            .filter(|&a| !["flow.mach", "flow.alpha_deg"].contains(&plan.axis_keys[a].as_str()))
            .collect();
        for (point, result) in plan.points.iter().zip(&collection.results) {
            let opt = |x: Option<f64>| x.map_or(String::new(), number);
            let mut row = vec![point.index.to_string(), point.id.clone()];
            row.extend(axes_shown.iter().map(|&a| point.values[a].clone()));
            row.push(number(point.mach));
            row.push(number(point.alpha_deg));
            row.push(collection.status(point.index).to_owned());
            match result {
                None => row.extend((0..13).map(|_| String::new())),
                Some(r) => {
                    row.push(r.converged.to_string());
                    row.push(if r.diverged.is_some() {
                        String::new()
                    } else {
                        number(r.residual_drop_orders)
                    });
                    row.push(r.iterations.to_string());
                    row.push(
                        r.seeded_from
                            .map_or(String::new(), |s| plan.points[s].id.clone()),
                    );
                    row.extend([r.cl, r.cd, r.cm].map(opt));
                    let d = r.derivatives.as_ref();
                    row.extend(
                        [
                            d.map(|d| d.steady.cl_alpha),
                            d.map(|d| d.steady.cd_alpha),
                            d.map(|d| d.steady.cm_alpha),
                            d.map(|d| d.steady.cl_q),
                            d.map(|d| d.steady.cd_q),
                            d.map(|d| d.steady.cm_q),
                        ]
                        .map(opt),
                    );
                }
            }
            let frequency = result
                .as_ref()
                .and_then(|r| r.derivatives.as_ref())
                .map(|d| &d.frequency);
            for n in 0..plan.k.len() {
                match frequency.map(|f| &f[n]) {
                    None => row.extend((0..18).map(|_| String::new())),
                    Some(p) => {
                        for m in [&p.pitch, &p.plunge] {
                            row.extend(
                                [
                                    m.cl_in_phase,
                                    m.cl_damping,
                                    m.cd_in_phase,
                                    m.cd_damping,
                                    m.cm_in_phase,
                                    m.cm_damping,
                                ]
                                .map(number),
                            );
                        }
                        let s = &p.separated;
                        row.extend(
                            [
                                s.cl_q,
                                s.cl_alphadot,
                                s.cd_q,
                                s.cd_alphadot,
                                s.cm_q,
                                s.cm_alphadot,
                            ]
                            .map(number),
                        );
                    }
                }
            }
            row.push(opt(result.as_ref().map(|r| r.steady_seconds)));
            row.push(opt(result.as_ref().map(|r| r.wall_seconds)));
            writer.write_record(&row).map_err(csv_error)?;
        }
        writer.flush().map_err(|e| DatabaseError::io(&path, e))?;
    }
    super::write_atomically(&path, &bytes)
}

/// The carpet plots of the converged points against alpha, one curve per Mach number:
/// `database_cl.png`, `database_cm.png` and `database_cm_q.png` (the pitch-rate derivative
/// `Cm_q` separated at each k, one panel per k, with the steady one).
pub fn write_plots(dir: &Path, plan: &Plan, collection: &Collection) -> Result<(), DatabaseError> {
    let converged: Vec<&PointResult> = collection
        .results
        .iter()
        .flatten()
        .filter(|r| r.converged && r.derivatives.is_some())
        .collect();
    if converged.is_empty() {
        return Ok(());
    }
    let mut machs: Vec<f64> = converged.iter().map(|r| r.mach).collect();
    machs.sort_by(f64::total_cmp);
    machs.dedup();
    let carpet = |title: String, y_label: &str, value: &dyn Fn(&PointResult) -> f64| Chart {
        title,
        x_label: "alpha, deg".to_owned(),
        y_label: y_label.to_owned(),
        series: machs
            .iter()
            .map(|&m| {
                let mut points: Vec<(f64, f64)> = converged
                    .iter()
                    .filter(|r| r.mach == m)
                    .map(|r| (r.alpha_deg, value(r)))
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series::new(format!("M = {m}"), points, SeriesStyle::LineMarkers)
            })
            .collect(),
        ..Chart::default()
    };
    let derivatives = |r: &PointResult| r.derivatives.clone().expect("converged points have them");
    let png = |name: &str, charts: Vec<Chart>| {
        let columns = charts.len().min(2);
        save_png(&dir.join(name), &charts, columns).map_err(DatabaseError::from)
    };
    png(
        "database_cl.png",
        vec![carpet(
            format!("{}: Cl (converged points)", plan.name),
            "Cl",
            &|r| r.cl.expect("converged points have loads"),
        )],
    )?;
    png(
        "database_cm.png",
        vec![carpet(
            format!("{}: Cm about the pivot", plan.name),
            "Cm",
            &|r| r.cm.expect("converged points have loads"),
        )],
    )?;
    let mut charts = vec![carpet(
        "steady Cm_q".to_owned(),
        "Cm_q, per q c/(2V)",
        &|r| derivatives(r).steady.cm_q,
    )];
    for (n, &k) in plan.k.iter().enumerate() {
        charts.push(carpet(
            format!("Cm_q at k = {}", toml_float(k)),
            "Cm_q, per q c/(2V)",
            &|r| derivatives(r).frequency[n].separated.cm_q,
        ));
    }
    png("database_cm_q.png", charts)
}
