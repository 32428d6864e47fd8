//! The method's own verification after a run with sensitivities (docs/design.md section 8, rungs 6
//! and 7):
//! Cl(t) and Cm(t) rebuilt from the derivative histories with each derivative's contribution
//! (`reconstruction.csv`, `reconstruction.png`), the constant-coefficient linear model of the
//! last cycle's mean derivatives, and the plunge cross-check.

use std::path::Path;

use serde_json::{Map, Value, json};

use super::derivatives::DerivativeRow;
use super::{csv_error, io_error};
use crate::kinematics::Kinematics;
use crate::maneuver::Maneuver;
use crate::output::OutputError;
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::sensitivity::reconstruction::{
    Agreement, Rebuilt, agreement, linear_model, parameter_rates, rebuild,
};
use crate::sensitivity::{
    Coefficient, Parameter, StabilityDerivatives, non_dimensional_parameters as parameters,
};

/// A coefficient history of a run: times, alpha and the CFD Cl, Cm.
pub struct Loads<'a> {
    /// Times, `c / a_inf`.
    pub t: &'a [f64],
    /// Angle of attack, degrees.
    pub alpha_deg: &'a [f64],
    /// Cl.
    pub cl: &'a [f64],
    /// Cm.
    pub cm: &'a [f64],
}

fn put(map: &mut Map<String, Value>, prefix: &str, c: &str, a: &Agreement) {
    map.insert(format!("{prefix}_{c}_rms_pct"), json!(a.rms_pct));
    map.insert(format!("{prefix}_{c}_max_pct"), json!(a.max_pct));
}

/// The mean of the derivatives over `rows`.
fn mean_derivatives(rows: &[&DerivativeRow]) -> StabilityDerivatives {
    let n = rows.len().max(1) as f64;
    let mean = |c: Coefficient| -> [f64; 5] {
        std::array::from_fn(|g| {
            rows.iter()
                .map(|r| r.derivatives.get(c, Parameter::ALL[g]))
                .sum::<f64>()
                / n
        })
    };
    StabilityDerivatives {
        cl: mean(Coefficient::Cl),
        cd: mean(Coefficient::Cd),
        cm: mean(Coefficient::Cm),
    }
}

/// The step of the non-dimensional parameters from the flow a run starts from (`start`) to
/// the motion at `t = 0`.
fn start_jump(maneuver: &dyn Maneuver, start: &Kinematics) -> [f64; 5] {
    let (p0, ps) = (parameters(&maneuver.kinematics(0.0)), parameters(start));
    std::array::from_fn(|g| p0[g] - ps[g])
}

/// Rebuilds Cl and Cm of `loads` (whose flow starts from the kinematics `start`) from
/// `derivatives` along `maneuver`, writes
/// `reconstruction.csv` (and `reconstruction.png`), and returns the agreement keys
/// `recon_cl_rms_pct`, ... and, for a periodic motion of `steps_per_period` steps, over its
/// last complete cycle the linear model's `linear_cl_rms_pct`, ...
#[allow(clippy::too_many_arguments)]
pub fn reconstruct(
    out_dir: &Path,
    maneuver: &dyn Maneuver,
    start: &Kinematics,
    loads: &Loads,
    derivatives: &[DerivativeRow],
    steps_per_period: Option<usize>,
    harmonic: Option<&HarmonicHistory>,
    plots: bool,
) -> Result<Map<String, Value>, OutputError> {
    let d: Vec<StabilityDerivatives> = derivatives.iter().map(|r| r.derivatives).collect();
    let rates: Vec<[f64; 5]> = loads
        .t
        .iter()
        .map(|&t| parameter_rates(maneuver, t))
        .collect();
    let jump = start_jump(maneuver, start);
    let cl = rebuild(Coefficient::Cl, loads.cl[0], loads.t, &d, &rates, jump);
    let cm = rebuild(Coefficient::Cm, loads.cm[0], loads.t, &d, &rates, jump);
    write_csv(&out_dir.join("reconstruction.csv"), loads, &cl, &cm)?;
    let mut map = Map::new();
    put(&mut map, "recon", "cl", &agreement(loads.cl, &cl.value));
    put(&mut map, "recon", "cm", &agreement(loads.cm, &cm.value));

    // The linear model of the last complete cycle, about that cycle's means.
    let steps_per_period = steps_per_period.unwrap_or(usize::MAX);
    let cycles = (loads.t.len() - 1) / steps_per_period;
    if cycles >= 1 {
        let last = (cycles - 1) * steps_per_period + 1..=cycles * steps_per_period;
        let rows: Vec<&DerivativeRow> = derivatives[last.clone()].iter().collect();
        let mean_d = mean_derivatives(&rows);
        let p: Vec<[f64; 5]> = last
            .clone()
            .map(|n| parameters(&maneuver.kinematics(loads.t[n])))
            .collect();
        let n = p.len() as f64;
        let p_ref: [f64; 5] = std::array::from_fn(|g| p.iter().map(|x| x[g]).sum::<f64>() / n);
        for (c, cfd) in [(Coefficient::Cl, loads.cl), (Coefficient::Cm, loads.cm)] {
            let reference = &cfd[last.clone()];
            let c_ref = reference.iter().sum::<f64>() / n;
            let model: Vec<f64> = p
                .iter()
                .map(|p| linear_model(c, c_ref, &p_ref, &mean_d, p))
                .collect();
            put(&mut map, "linear", c.name(), &agreement(reference, &model));
        }
    }
    if plots {
        plot(out_dir, loads, &cl, &cm, harmonic)?;
    }
    Ok(map)
}

/// The plunge cross-check: the plunge run's Cl(t) and Cm(t) (`plunge`, same time steps as
/// the pitching run) predicted by the path integral with the pitching run's derivatives at the
/// same phase of its last complete cycle; writes `plunge_prediction.csv` and returns
/// `plunge_cl_rms_pct`, ... `harmonic` is the frequency-domain model of the plunge, drawn
/// beside it.
#[allow(clippy::too_many_arguments)]
pub fn plunge_cross_check(
    out_dir: &Path,
    plunge_maneuver: &dyn Maneuver,
    plunge_start: &Kinematics,
    plunge: &Loads,
    pitching_derivatives: &[DerivativeRow],
    steps_per_period: usize,
    harmonic: Option<&HarmonicHistory>,
    plots: bool,
) -> Result<Map<String, Value>, OutputError> {
    let cycles = (pitching_derivatives.len() - 1) / steps_per_period;
    let first = (cycles.max(1) - 1) * steps_per_period;
    let d: Vec<StabilityDerivatives> = (0..plunge.t.len())
        .map(|n| pitching_derivatives[first + n % steps_per_period].derivatives)
        .collect();
    let rates: Vec<[f64; 5]> = plunge
        .t
        .iter()
        .map(|&t| parameter_rates(plunge_maneuver, t))
        .collect();
    let jump = start_jump(plunge_maneuver, plunge_start);
    let cl = rebuild(Coefficient::Cl, plunge.cl[0], plunge.t, &d, &rates, jump);
    let cm = rebuild(Coefficient::Cm, plunge.cm[0], plunge.t, &d, &rates, jump);
    write_csv(&out_dir.join("plunge_prediction.csv"), plunge, &cl, &cm)?;
    let mut map = Map::new();
    put(&mut map, "plunge", "cl", &agreement(plunge.cl, &cl.value));
    put(&mut map, "plunge", "cm", &agreement(plunge.cm, &cm.value));
    if plots {
        let charts = [
            history_chart(
                "Plunge: Cl",
                plunge,
                plunge.cl,
                &models(&cl, harmonic, 0),
                "Cl",
            ),
            history_chart(
                "Plunge: Cm",
                plunge,
                plunge.cm,
                &models(&cm, harmonic, 1),
                "Cm",
            ),
        ];
        save_png(&out_dir.join("plunge_prediction.png"), &charts, 2)?;
    }
    Ok(map)
}

fn write_csv(path: &Path, loads: &Loads, cl: &Rebuilt, cm: &Rebuilt) -> Result<(), OutputError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_error(path, e))?;
    let mut header: Vec<String> = ["t", "alpha_deg", "cl", "cl_rebuilt", "cm", "cm_rebuilt"]
        .map(String::from)
        .to_vec();
    for c in ["cl", "cm"] {
        for g in Parameter::ALL {
            header.push(format!("{c}_contribution_{}", g.suffix()));
        }
    }
    w.write_record(&header).map_err(|e| csv_error(path, e))?;
    for n in 0..loads.t.len() {
        let mut record = vec![
            loads.t[n],
            loads.alpha_deg[n],
            loads.cl[n],
            cl.value[n],
            loads.cm[n],
            cm.value[n],
        ];
        record.extend(cl.contributions[n]);
        record.extend(cm.contributions[n]);
        w.write_record(record.iter().map(|x| x.to_string()))
            .map_err(|e| csv_error(path, e))?;
    }
    w.flush().map_err(|e| io_error(path, e))
}

/// The CFD history of a coefficient beside the models of it, each `(label, values)`.
fn history_chart(
    title: &str,
    loads: &Loads,
    cfd: &[f64],
    models: &[(&str, &[f64])],
    name: &str,
) -> Chart {
    let s = |y: &[f64]| loads.t.iter().copied().zip(y.iter().copied()).collect();
    let mut series = vec![Series::new("CFD", s(cfd), SeriesStyle::Line)];
    series.extend(
        models
            .iter()
            .map(|(label, y)| Series::new(*label, s(y), SeriesStyle::Line)),
    );
    Chart {
        title: title.into(),
        x_label: "t [c / a_inf]".into(),
        y_label: name.into(),
        series,
        ..Chart::default()
    }
}

/// The label of the Taylor reconstruction in the history charts.
const REBUILT: &str = "rebuilt from the derivatives (Taylor)";

/// The label of the frequency-domain model in the history charts.
const HARMONIC: &str = "frequency-domain model at the motion's k";

/// The label of the frequency-domain model with the static curve.
const HARMONIC_STATIC_CURVE: &str = "the same with the static curve";

/// The frequency-domain model's Cl and Cm at every step of a run
/// ([`HarmonicModel`](super::frequency::HarmonicModel)).
pub struct HarmonicHistory {
    /// The linear model.
    pub linear: [Vec<f64>; 2],
    /// The linear model plus the static curve.
    pub with_static_curve: [Vec<f64>; 2],
}

/// The models drawn beside the CFD history of coefficient `i` (0 Cl, 1 Cm): the Taylor
/// reconstruction and, where given, the frequency-domain model without and with the static
/// curve.
fn models<'a>(
    taylor: &'a Rebuilt,
    harmonic: Option<&'a HarmonicHistory>,
    i: usize,
) -> Vec<(&'static str, &'a [f64])> {
    let mut m: Vec<(&'static str, &'a [f64])> = vec![(REBUILT, &taylor.value)];
    if let Some(h) = harmonic {
        m.push((HARMONIC, &h.linear[i]));
        m.push((HARMONIC_STATIC_CURVE, &h.with_static_curve[i]));
    }
    m
}

/// The samples of the last complete cycle of `steps_per_period` steps in a history of `len`
/// samples from `t = 0` (the first cycle's start left out, its end in).
fn last_cycle(len: usize, steps_per_period: usize) -> std::ops::RangeInclusive<usize> {
    let cycles = ((len - 1) / steps_per_period).max(1);
    let last = (cycles - 1) * steps_per_period + 1..=cycles * steps_per_period;
    *last.start()..=(*last.end()).min(len - 1)
}

/// The agreement of the frequency-domain model `model` (Cl, Cm at every step) with the CFD
/// over the last complete cycle of `steps_per_period` steps: `{prefix}_cl_rms_pct`,
/// `{prefix}_cl_max_pct`, the same for Cm.
pub fn harmonic_agreement(
    prefix: &str,
    loads: &Loads,
    model: &[Vec<f64>; 2],
    steps_per_period: usize,
) -> Map<String, Value> {
    let last = last_cycle(loads.t.len(), steps_per_period);
    let mut map = Map::new();
    for (c, cfd, m) in [("cl", loads.cl, &model[0]), ("cm", loads.cm, &model[1])] {
        let a = agreement(&cfd[last.clone()], &m[last.clone()]);
        put(&mut map, prefix, c, &a);
    }
    map
}

/// What no linear model about the steady state can hold of the CFD's last complete cycle:
/// its departure from `C0 + ` its own first harmonic at `omega` (the mean's shift and the
/// higher harmonics), the RMS in % of its peak-to-peak, `{prefix}_cl_nonlinear_pct` and the
/// same for Cm; `steady` is `C0` of Cl and Cm. A linear model with the exact first harmonic
/// misses by exactly this much.
pub fn nonlinear_part(
    prefix: &str,
    loads: &Loads,
    steady: [f64; 2],
    omega: f64,
    steps_per_period: usize,
) -> Map<String, Value> {
    let last = last_cycle(loads.t.len(), steps_per_period);
    let t = &loads.t[last.clone()];
    let n = t.len() as f64;
    let mut map = Map::new();
    for ((c, cfd), c0) in [("cl", loads.cl), ("cm", loads.cm)].into_iter().zip(steady) {
        let y = &cfd[last.clone()];
        // On samples spread evenly over one whole cycle the projection is the least-squares
        // first harmonic.
        let project = |f: fn(f64) -> f64| {
            2.0 / n * y.iter().zip(t).map(|(y, t)| y * f(omega * t)).sum::<f64>()
        };
        let (a, b) = (project(f64::cos), project(f64::sin));
        let linear: Vec<f64> = t
            .iter()
            .map(|t| c0 + a * (omega * t).cos() + b * (omega * t).sin())
            .collect();
        map.insert(
            format!("{prefix}_{c}_nonlinear_pct"),
            json!(agreement(y, &linear).rms_pct),
        );
    }
    map
}

/// `reconstruction.png`: CFD against rebuilt Cl(t) and Cm(t), and the contribution of each
/// derivative to the change of Cl and of Cm.
fn plot(
    out_dir: &Path,
    loads: &Loads,
    cl: &Rebuilt,
    cm: &Rebuilt,
    harmonic: Option<&HarmonicHistory>,
) -> Result<(), OutputError> {
    let contributions = |name: &str, r: &Rebuilt| Chart {
        title: format!("Contributions to the change of {name}"),
        x_label: "t [c / a_inf]".into(),
        y_label: format!("delta {name}"),
        series: Parameter::ALL
            .iter()
            .enumerate()
            .map(|(g, p)| {
                Series::new(
                    format!("{name}_{}", p.suffix()),
                    loads
                        .t
                        .iter()
                        .zip(&r.contributions)
                        .map(|(&t, c)| (t, c[g]))
                        .collect(),
                    SeriesStyle::Line,
                )
            })
            .collect(),
        ..Chart::default()
    };
    let charts = [
        history_chart(
            "Cl: CFD and models",
            loads,
            loads.cl,
            &models(cl, harmonic, 0),
            "Cl",
        ),
        history_chart(
            "Cm (about the pivot): CFD and models",
            loads,
            loads.cm,
            &models(cm, harmonic, 1),
            "Cm",
        ),
        contributions("Cl", cl),
        contributions("Cm", cm),
    ];
    save_png(&out_dir.join("reconstruction.png"), &charts, 2)
}
