//! Running a free response (`[dynamics]`): read the rigid-body model, converge the steady flow
//! at the release attitude, then couple the plant to the CFD every time step
//! ([`Coupling`]), writing `history.csv` as it goes, and finally `summary.json` with the
//! frequency and damping ratio identified from the pitch history, and `response.png`.

use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::derivatives::{DerivativeRow, DerivativeWriter};
use super::{DriverError, RunOptions, csv_error, io_error, progress_bar, write_json};
use crate::dynamics::identification::{FittedMode, fit_damped_modes};
use crate::dynamics::motion::SectionMotion;
use crate::dynamics::{
    Backend, CoupledStep, Coupling, CouplingSettings, RigidBodyModel, Section, SectionState,
};
use crate::flow::Discretisation;
use crate::geometry::Grid;
use crate::output::OutputError;
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::scenario::{FreeResponse, PlantBackend, Scenario, TimeSpan};
use crate::time::DualTimeSettings;

/// One row of a free response's `history.csv`.
#[derive(Debug, Clone, Serialize)]
struct ResponseRow {
    step: usize,
    /// Time, `c / a_inf`.
    t: f64,
    /// Chords travelled, `V t / c`.
    s: f64,
    theta_deg: f64,
    /// Pitch rate `q`, rad per `c / a_inf`.
    q: f64,
    /// Plunge, chords, positive up.
    h: f64,
    h_dot: f64,
    alpha_deg: f64,
    cl: f64,
    cd: f64,
    cm: f64,
    /// Structural energy (kinetic plus springs), solver units.
    energy: f64,
    inner_iterations: usize,
    inner_drop_orders: f64,
    sub_iterations: usize,
}

/// One identified mode, as `summary.json` reports it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IdentifiedMode {
    /// Undamped natural angular frequency, rad per `c / a_inf`.
    pub frequency: f64,
    /// Its standard error (one sigma of the fit).
    pub frequency_std: f64,
    /// Reduced frequency `k = omega c / (2 V)`.
    pub reduced_frequency: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Its standard error (one sigma of the fit).
    pub damping_ratio_std: f64,
}

/// What a free response produced (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FreeSummary {
    /// Scenario name.
    pub case: String,
    /// The rigid-body model file.
    pub model: String,
    /// Its kind, `free_pitch` or `pitch_plunge`.
    pub kind: String,
    /// Plant backend.
    pub backend: String,
    /// Flight speed (Mach number).
    pub mach: f64,
    /// Time step, `c / a_inf`.
    pub dt: f64,
    /// Steps run.
    pub steps: usize,
    /// Final time.
    pub t_end: f64,
    /// Undamped wind-off natural frequencies of the model, rad per `c / a_inf`, ascending.
    pub wind_off_frequencies: Vec<f64>,
    /// The modes identified from the pitch history (one for a free-to-pitch rig, two for a
    /// typical section), ascending; empty when the fit failed.
    pub modes: Vec<IdentifiedMode>,
    /// The equilibrium pitch the fitted response decays to, degrees.
    pub equilibrium_theta_deg: Option<f64>,
    /// Root mean square of the fit's residual, degrees.
    pub fit_residual_rms_deg: Option<f64>,
    /// Why the fit failed, if it did.
    pub fit_error: Option<String>,
    /// Structural energy at the end over that at the release.
    pub energy_ratio: f64,
    /// Steady-start iterations.
    pub steady_iterations: usize,
    /// Mean inner (pseudo-time) iterations per flow step.
    pub mean_inner_iterations: f64,
    /// Smallest inner residual drop of any flow step, orders.
    pub min_inner_drop_orders: f64,
    /// Mean repeated flow steps per time step.
    pub mean_sub_iterations: f64,
    /// Wall-clock time, seconds.
    pub wall_seconds: f64,
}

impl FreeSummary {
    /// One line for the terminal.
    pub fn headline(&self) -> String {
        let modes: Vec<String> = self
            .modes
            .iter()
            .map(|m| {
                format!(
                    "omega = {:.5} +- {:.5} (k = {:.4}), zeta = {:.4} +- {:.4}",
                    m.frequency,
                    m.frequency_std,
                    m.reduced_frequency,
                    m.damping_ratio,
                    m.damping_ratio_std
                )
            })
            .collect();
        format!(
            "{}: {} steps to t = {:.2}; {} ({:.1} s)",
            self.case,
            self.steps,
            self.t_end,
            if modes.is_empty() {
                format!(
                    "no fit: {}",
                    self.fit_error.as_deref().unwrap_or("unknown reason")
                )
            } else {
                modes.join("; ")
            },
            self.wall_seconds
        )
    }
}

/// The section of the scenario's model, checked against the scenario: the pivot must be the
/// scenario's moment reference, a release plunge needs a plunge degree of freedom, the release
/// must lie within the stops. Errors are input errors naming the model file.
pub fn load_section(scenario: &Scenario, free: &FreeResponse) -> Result<Section, DriverError> {
    let path = &free.dynamics.model;
    let model = RigidBodyModel::from_file(path).map_err(DriverError::Model)?;
    let section = model.section(scenario.flow.mach);
    let input = |message: String| DriverError::DynamicsInput {
        origin: format!("scenario `{}` [dynamics]", scenario.case.name),
        message,
    };
    let pivot = scenario.geometry.pivot;
    if (0..2).any(|i| (pivot[i] - section.pivot[i]).abs() > 1e-12) {
        return Err(input(format!(
            "the model {} has its pivot at [{}, {}] chords but geometry.pivot = [{}, {}]: the \
             moment reference of the flow must be the model's pivot",
            path.display(),
            section.pivot[0],
            section.pivot[1],
            pivot[0],
            pivot[1]
        )));
    }
    if section.plunge.is_none() && free.dynamics.release_plunge != 0.0 {
        return Err(input(format!(
            "dynamics.release_plunge = {}: the {} model {} has no plunge degree of freedom",
            free.dynamics.release_plunge,
            model.kind(),
            path.display()
        )));
    }
    let theta = section.rest_angle + free.dynamics.release_pitch_deg.to_radians();
    if !section.within_stops(theta) {
        return Err(input(format!(
            "dynamics.release_pitch_deg = {}: the release at {:.3} deg lies beyond the stops of {}",
            free.dynamics.release_pitch_deg,
            theta.to_degrees(),
            path.display()
        )));
    }
    Ok(section)
}

/// The time step and the number of steps of a free response: `time.steps_per_period` steps
/// per period of the fastest wind-off mode of `section`, for `time.periods` periods.
pub fn step_plan(section: &Section, free: &FreeResponse) -> (f64, usize) {
    let fastest = section
        .wind_off_frequencies()
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let TimeSpan::Periodic {
        periods,
        steps_per_period,
    } = free.time.span
    else {
        unreachable!("a free response's time span is periodic (scenario::free_response)");
    };
    let dt = 2.0 * PI / fastest / steps_per_period as f64;
    (dt, (periods * steps_per_period as f64).round() as usize)
}

/// Runs a free response into `out_dir`.
pub(super) fn run_free(
    scenario: &Scenario,
    free: &FreeResponse,
    grid: &Grid,
    disc: Discretisation,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<FreeSummary, DriverError> {
    let start_clock = Instant::now();
    if options.resume {
        return Err(DriverError::Resume {
            message: "free-response runs write no checkpoints and cannot be resumed; run \
                      without --resume"
                .to_owned(),
        });
    }
    let section = load_section(scenario, free)?;
    let v = scenario.flow.mach;
    let release = SectionState {
        h: free.dynamics.release_plunge,
        theta: section.rest_angle + free.dynamics.release_pitch_deg.to_radians(),
        ..SectionState::default()
    };
    let wind_off = section.wind_off_frequencies();
    let (dt, steps) = step_plan(&section, free);

    // Steady flow at the release attitude, at rest.
    let start_kinematics = SectionMotion {
        state: release,
        ..SectionMotion::default()
    }
    .kinematics(v);
    let bar = progress_bar(options, scenario.solver.max_iterations, "steady start");
    let start = super::start_cfd(
        scenario,
        disc,
        start_kinematics,
        DualTimeSettings {
            inner_iterations: free.time.inner_iterations,
            inner_drop_orders: free.time.inner_drop_orders,
        },
        scenario.sensitivities.settings(),
        |report| bar.set_position(report.iteration as u64),
    )
    .map_err(|error| DriverError::Diverged {
        error,
        out_dir: out_dir.to_path_buf(),
    })?;
    bar.finish_and_clear();
    let (aero, steady_iterations, c0) = (start.model, start.steady_iterations, start.coefficients);
    let disc_for_output = aero.bdf2().solver().discretisation().clone();
    let derivatives_path = out_dir.join("derivatives.csv");
    let mut derivative_rows = Vec::new();
    let mut derivative_writer = None;
    if let Some(report) = start.tangents {
        derivative_rows.push(DerivativeRow::new(
            0,
            0.0,
            v,
            start_kinematics.alpha.to_degrees(),
            [c0.cl, c0.cm],
            &report,
        ));
        derivative_writer = Some(DerivativeWriter::create(
            &derivatives_path,
            &derivative_rows,
        )?);
    }
    let backend = match free.dynamics.backend {
        PlantBackend::Ode => Backend::Ode,
        PlantBackend::Rapier => Backend::Rapier,
    };
    let mut coupling = Coupling::new(
        backend.plant(section, release),
        aero,
        v,
        c0,
        CouplingSettings {
            sub_iterations: free.dynamics.sub_iterations,
            tolerance: free.dynamics.sub_iteration_tolerance,
        },
    );

    let history_path = out_dir.join("history.csv");
    let mut history =
        csv::Writer::from_path(&history_path).map_err(|e| csv_error(&history_path, e))?;
    let first = ResponseRow {
        step: 0,
        t: 0.0,
        s: 0.0,
        theta_deg: release.theta.to_degrees(),
        q: 0.0,
        h: release.h,
        h_dot: 0.0,
        alpha_deg: start_kinematics.alpha.to_degrees(),
        cl: c0.cl,
        cd: c0.cd,
        cm: c0.cm,
        energy: section.energy(&release),
        inner_iterations: 0,
        inner_drop_orders: 0.0,
        sub_iterations: 0,
    };
    let mut rows = vec![first];
    history
        .serialize(&rows[0])
        .map_err(|e| csv_error(&history_path, e))?;
    let bar = progress_bar(options, steps, "coupled steps");
    for n in 0..steps {
        let step = coupling
            .step(dt)
            .map_err(|error| DriverError::CoupledStep {
                step: n + 1,
                time: (n + 1) as f64 * dt,
                error,
                out_dir: out_dir.to_path_buf(),
            })?;
        let report = coupling.aero().last_report().copied();
        let r = response_row(
            n + 1,
            v,
            &step,
            report.map_or((0, 0.0), |r| (r.inner_iterations, r.inner_drop_orders)),
        );
        history
            .serialize(&r)
            .map_err(|e| csv_error(&history_path, e))?;
        history.flush().map_err(|e| io_error(&history_path, e))?;
        if let (Some(w), Some(tangents)) = (&mut derivative_writer, report.and_then(|r| r.tangents))
        {
            let d = DerivativeRow::new(n + 1, r.t, v, r.alpha_deg, [r.cl, r.cm], &tangents);
            w.append(&d)?;
            derivative_rows.push(d);
        }
        bar.set_position((n + 1) as u64);
        bar.set_message(format!("theta {:.4} deg  Cm {:.6}", r.theta_deg, r.cm));
        rows.push(r);
        let vtk = free.time.vtk_every;
        if scenario.output.vtk && vtk > 0 && (n + 1).is_multiple_of(vtk) {
            super::write_field(
                &out_dir.join(format!("field_{:06}.vts", n + 1)),
                grid,
                &disc_for_output,
                coupling.aero().bdf2().solver().state(),
                v,
            )?;
        }
    }
    bar.finish_and_clear();

    let summary = summarise(
        scenario,
        free,
        backend,
        &wind_off,
        dt,
        &rows,
        steady_iterations,
        start_clock,
        section.plunge.is_some(),
    );
    if scenario.output.plots {
        plot_response(out_dir, &rows, section.plunge.is_some())?;
    }
    write_json(&out_dir.join("summary.json"), &summary)?;
    Ok(summary)
}

fn response_row(
    n: usize,
    v: f64,
    step: &CoupledStep,
    (inner_iterations, inner_drop_orders): (usize, f64),
) -> ResponseRow {
    let s = step.motion.state;
    ResponseRow {
        step: n,
        t: step.t,
        s: v * step.t,
        theta_deg: s.theta.to_degrees(),
        q: s.theta_dot,
        h: s.h,
        h_dot: s.h_dot,
        alpha_deg: step.motion.kinematics(v).alpha.to_degrees(),
        cl: step.coefficients.cl,
        cd: step.coefficients.cd,
        cm: step.coefficients.cm,
        energy: step.energy,
        inner_iterations,
        inner_drop_orders,
        sub_iterations: step.sub_iterations,
    }
}

#[allow(clippy::too_many_arguments)]
fn summarise(
    scenario: &Scenario,
    free: &FreeResponse,
    backend: Backend,
    wind_off: &[f64],
    dt: f64,
    rows: &[ResponseRow],
    steady_iterations: usize,
    start: Instant,
    plunging: bool,
) -> FreeSummary {
    let v = scenario.flow.mach;
    let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
    let theta: Vec<f64> = rows.iter().map(|r| r.theta_deg).collect();
    let fit = fit_damped_modes(&t, &theta, if plunging { 2 } else { 1 });
    let identified = |m: &FittedMode| IdentifiedMode {
        frequency: m.frequency,
        frequency_std: m.frequency_std,
        reduced_frequency: m.frequency / (2.0 * v),
        damping_ratio: m.damping_ratio,
        damping_ratio_std: m.damping_ratio_std,
    };
    let stepped = &rows[1..];
    let mean = |f: &dyn Fn(&ResponseRow) -> f64| {
        if stepped.is_empty() {
            0.0
        } else {
            stepped.iter().map(f).sum::<f64>() / stepped.len() as f64
        }
    };
    let last = rows.last().expect("the history holds the release");
    let min_drop = stepped
        .iter()
        .map(|r| r.inner_drop_orders)
        .fold(f64::INFINITY, f64::min);
    FreeSummary {
        case: scenario.case.name.clone(),
        model: free.dynamics.model.display().to_string(),
        kind: if plunging {
            "pitch_plunge"
        } else {
            "free_pitch"
        }
        .to_owned(),
        backend: format!("{:?}", backend).to_lowercase(),
        mach: v,
        dt,
        steps: last.step,
        t_end: last.t,
        wind_off_frequencies: wind_off.to_vec(),
        modes: fit
            .as_ref()
            .map(|f| f.modes.iter().map(identified).collect())
            .unwrap_or_default(),
        equilibrium_theta_deg: fit.as_ref().ok().map(|f| f.offset),
        fit_residual_rms_deg: fit.as_ref().ok().map(|f| f.residual_rms),
        fit_error: fit.as_ref().err().map(|e| e.to_string()),
        energy_ratio: last.energy / rows[0].energy,
        steady_iterations,
        mean_inner_iterations: mean(&|r| r.inner_iterations as f64),
        min_inner_drop_orders: if min_drop.is_finite() { min_drop } else { 0.0 },
        mean_sub_iterations: mean(&|r| r.sub_iterations as f64),
        wall_seconds: start.elapsed().as_secs_f64(),
    }
}

/// `response.png`: pitch (and plunge), Cm, Cl and the structural energy against chords
/// travelled.
fn plot_response(out_dir: &Path, rows: &[ResponseRow], plunging: bool) -> Result<(), OutputError> {
    let series = |label: &str, f: &dyn Fn(&ResponseRow) -> f64| {
        Series::new(
            label,
            rows.iter().map(|r| (r.s, f(r))).collect(),
            SeriesStyle::Line,
        )
    };
    let x_label = "s = V t / c [chords travelled]".to_owned();
    let chart = |title: &str, y_label: &str, s: Series| Chart {
        title: title.into(),
        x_label: x_label.clone(),
        y_label: y_label.into(),
        series: vec![s],
        ..Chart::default()
    };
    let mut charts = vec![chart(
        "Pitch angle (nose up)",
        "theta [deg]",
        series("theta", &|r| r.theta_deg),
    )];
    if plunging {
        charts.push(chart("Plunge (up)", "h [chords]", series("h", &|r| r.h)));
    }
    charts.push(chart(
        "Moment about the pivot (nose up)",
        "Cm",
        series("Cm", &|r| r.cm),
    ));
    charts.push(chart("Lift", "Cl", series("Cl", &|r| r.cl)));
    charts.push(chart(
        "Structural energy",
        "kinetic + springs",
        series("energy", &|r| r.energy),
    ));
    save_png(&out_dir.join("response.png"), &charts, 2)
}
