//! Running an unsteady scenario: steady start, then physical time steps along the prescribed
//! maneuver, with the history written as it goes, checkpoints, VTK snapshots, loops and the
//! per-cycle summary.
//!
//! The start is the converged steady flow at the initial speed, angle of attack and pitch
//! rate with `alpha_dot = 0`: a steady pull-up, the one steady state with a pitch rate whose
//! undisturbed air is at rest. Starting at rest instead, the sudden pitch rate of the first
//! step sets the far field rotating at `q r` while the interior lags, and the lift of a
//! 0.2-degree pitching case drifted by 15 % in the first cycle on a far field at 50 chords;
//! from the pull-up the loops are periodic from the first cycle (64 x 24 grid, far field at 20
//! and 50 chords within 0.3 %).

use std::path::Path;
use std::time::Instant;

use indicatif::ProgressBar;
use serde::Serialize;

use super::derivatives::{self, DerivativeRow, DerivativeWriter};
use super::setup::{self, SteadyStart, build_maneuver, steady_start, step_plan};
use super::{DriverError, RunOptions, csv_error, io_error, progress_bar, write_json};
use super::{frequency, verification};
use crate::checkpoint::Checkpoint;
use crate::flow::Discretisation;
use crate::geometry::Grid;
use crate::kinematics::Kinematics;
use crate::maneuver::Maneuver;
use crate::output::OutputError;
use crate::output::cycles::{CycleChange, CycleStats, cycle_changes, cycle_statistics};
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::scenario::{MotionConfig, Scenario, TimeScheme, TimeSpan, Unsteady};
use crate::sensitivity::tangent::TangentFields;
use crate::sensitivity::{HarmonicKind, TangentReport, TangentSolver, TimeDomainPoint};
use crate::time::{Bdf2, DualTimeSettings, Sensitivities, SolverError, SspRk3, SteadySolver};

/// CFL number of the explicit scheme's sub-steps.
const SSPRK3_CFL: f64 = 0.8;

/// One row of the unsteady `history.csv`.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
struct StepRow {
    step: usize,
    t: f64,
    s: f64,
    alpha_deg: f64,
    alpha_dot: f64,
    q: f64,
    cl: f64,
    cd: f64,
    cm: f64,
    inner_iterations: usize,
    inner_drop_orders: f64,
}

/// What an unsteady run produced (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnsteadySummary {
    /// Scenario name.
    pub case: String,
    /// The motion, in words.
    pub motion: String,
    /// Flight speed (Mach number).
    pub mach: f64,
    /// Physical time step, `c / a_inf`.
    pub dt: f64,
    /// Time steps run in total (including those before a resume).
    pub steps: usize,
    /// Final time.
    pub t_end: f64,
    /// Lift coefficient at the final time.
    pub cl: f64,
    /// Drag coefficient at the final time.
    pub cd: f64,
    /// Pitching-moment coefficient at the final time.
    pub cm: f64,
    /// How the steady start ended (none on resume or without CFD).
    #[serde(flatten)]
    pub steady_start: Option<SteadyStart>,
    /// Mean inner iterations per step (BDF2).
    pub mean_inner_iterations: f64,
    /// Smallest inner residual drop of any step (BDF2).
    pub min_inner_drop_orders: f64,
    /// Wall-clock time of this invocation, seconds.
    pub wall_seconds: f64,
    /// Cl of the last complete cycle: mean, first-harmonic amplitude and phase against
    /// `sin(omega t)` (periodic motions only), and their changes from the cycle before;
    /// written flat with keys `cl_mean`, `cl_amplitude`, ... by [`UnsteadySummary::to_json`].
    #[serde(skip)]
    pub cl_cycle: Option<CycleSummary>,
    /// The same for Cm (`cm_mean`, ...).
    #[serde(skip)]
    pub cm_cycle: Option<CycleSummary>,
    /// The same for Cd (`cd_mean`, ...).
    #[serde(skip)]
    pub cd_cycle: Option<CycleSummary>,
    /// A forced pitch or plunge: the first harmonics of Cl and Cm of the last complete cycle
    /// as in-phase and damping derivatives, the point `[frequency_response] time_domain`
    /// marks beside the frequency-domain curves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_harmonic: Option<TimeDomainPoint>,
    /// Every complete cycle of Cl.
    pub cl_cycles: Vec<CycleStats>,
    /// Every complete cycle of Cm.
    pub cm_cycles: Vec<CycleStats>,
    /// Cycle-to-cycle changes of Cl.
    pub cl_cycle_changes: Vec<CycleChange>,
    /// Cycle-to-cycle changes of Cm.
    pub cm_cycle_changes: Vec<CycleChange>,
    /// With sensitivities on: each derivative's last-cycle statistics, flat keys
    /// `cl_alpha_mean`, `cl_alpha_min`, `cl_alpha_max`, `cl_alpha_cycle_change`, ...
    #[serde(skip)]
    pub derivatives: Option<serde_json::Map<String, serde_json::Value>>,
}

impl UnsteadySummary {
    /// The summary as written to `summary.json`: the fields, and the last cycles' statistics
    /// of Cl, Cd and Cm as flat keys `cl_mean`, `cl_amplitude`, `cl_phase_deg`,
    /// `cl_mean_cycle_change`, `cl_amplitude_cycle_change_pct`, `cl_phase_cycle_change_deg`
    /// (and `cm_...`).
    pub fn to_json(&self) -> serde_json::Value {
        let mut value = serde_json::to_value(self).unwrap_or_default();
        if let Some(map) = value.as_object_mut() {
            for (prefix, cycle) in [
                ("cl", &self.cl_cycle),
                ("cd", &self.cd_cycle),
                ("cm", &self.cm_cycle),
            ] {
                if let Some(c) = cycle {
                    let mut put = |key: &str, v: Option<f64>| {
                        map.insert(format!("{prefix}_{key}"), serde_json::json!(v));
                    };
                    put("mean", Some(c.mean));
                    put("amplitude", Some(c.amplitude));
                    put("phase_deg", Some(c.phase_deg));
                    put("mean_cycle_change", c.mean_cycle_change);
                    put("amplitude_cycle_change_pct", c.amplitude_cycle_change_pct);
                    put("phase_cycle_change_deg", c.phase_cycle_change_deg);
                }
            }
            if let Some(d) = &self.derivatives {
                map.extend(d.clone());
            }
        }
        value
    }
}

/// The last complete cycle of a coefficient, flat for `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleSummary {
    /// Cycle mean.
    pub mean: f64,
    /// First-harmonic amplitude.
    pub amplitude: f64,
    /// First-harmonic phase against `sin(omega t)`, degrees.
    pub phase_deg: f64,
    /// Change of the mean from the cycle before.
    pub mean_cycle_change: Option<f64>,
    /// Relative change of the amplitude from the cycle before, percent.
    pub amplitude_cycle_change_pct: Option<f64>,
    /// Change of the phase from the cycle before, degrees.
    pub phase_cycle_change_deg: Option<f64>,
}

/// The time integrator of a run, behind one stepping call.
enum Integrator {
    Bdf2(Box<Bdf2>),
    SspRk3(Box<SspRk3>),
}

impl Integrator {
    fn state(&self) -> &[[f64; 4]] {
        match self {
            Integrator::Bdf2(b) => b.solver().state(),
            Integrator::SspRk3(r) => r.state(),
        }
    }

    fn previous_state(&self) -> &[[f64; 4]] {
        match self {
            Integrator::Bdf2(b) => b.previous_state(),
            Integrator::SspRk3(_) => &[],
        }
    }

    /// The tangents at the current and the previous time level, when carried (empty lists
    /// otherwise), as a checkpoint stores them.
    fn tangents(&self) -> [Vec<Vec<[f64; 4]>>; 2] {
        match self {
            Integrator::Bdf2(b) => b.sensitivities().map_or([vec![], vec![]], |s| {
                [
                    s.current().to_vec(),
                    s.previous().map_or(vec![], |p| p.to_vec()),
                ]
            }),
            Integrator::SspRk3(_) => [vec![], vec![]],
        }
    }

    /// Has the next step start as a run resumed from the current state would
    /// ([`Bdf2::renew_jacobian`]); the explicit scheme keeps nothing across steps.
    fn renew_jacobian(&mut self) {
        if let Integrator::Bdf2(b) = self {
            b.renew_jacobian();
        }
    }

    /// One physical step from `t` to `t + dt`.
    fn step(&mut self, maneuver: &dyn Maneuver, t: f64, dt: f64) -> Result<Step, SolverError> {
        match self {
            Integrator::Bdf2(b) => {
                let r = b.step(&maneuver.kinematics(t + dt), dt)?;
                let c = r.coefficients;
                Ok(Step {
                    coefficients: [c.cl, c.cd, c.cm],
                    inner_iterations: r.inner_iterations,
                    inner_drop_orders: r.inner_drop_orders,
                    tangents: r.tangents,
                })
            }
            Integrator::SspRk3(r) => {
                let substeps = (dt / r.stable_time_step(SSPRK3_CFL)).ceil().max(1.0) as usize;
                let h = dt / substeps as f64;
                let mut c = Default::default();
                for k in 0..substeps {
                    c = r.step(|time| maneuver.kinematics(time), t + k as f64 * h, h);
                }
                let c: crate::loads::ForceCoefficients<f64> = c;
                if ![c.cl, c.cd, c.cm].iter().all(|x| x.is_finite()) {
                    return Err(SolverError::Diverged {
                        iteration: substeps,
                        i: 0,
                        j: 0,
                        what: "non-finite force coefficients",
                    });
                }
                Ok(Step {
                    coefficients: [c.cl, c.cd, c.cm],
                    inner_iterations: 0,
                    inner_drop_orders: 0.0,
                    tangents: None,
                })
            }
        }
    }
}

/// What one physical step produced.
struct Step {
    coefficients: [f64; 3],
    inner_iterations: usize,
    inner_drop_orders: f64,
    tangents: Option<TangentReport>,
}

/// Five tangent fields from a checkpoint's list.
fn tangent_fields(list: &[Vec<[f64; 4]>], path: &Path) -> Result<TangentFields, DriverError> {
    <[Vec<[f64; 4]>; 5]>::try_from(list.to_vec()).map_err(|_| DriverError::Resume {
        message: format!(
            "{}: holds no tangents (written with the sensitivities off); run without --resume \
             to start over",
            path.display()
        ),
    })
}

/// Runs an unsteady scenario into `out_dir`.
pub(super) fn run_unsteady(
    scenario: &Scenario,
    unsteady: &Unsteady,
    grid: &Grid,
    disc: Discretisation,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<UnsteadySummary, DriverError> {
    let start = Instant::now();
    let (maneuver, history_end) = build_maneuver(scenario, unsteady)?;
    let (dt, steps) = step_plan(scenario, unsteady, history_end);
    let checkpoint_path = out_dir.join("checkpoint.bin");
    let history_path = out_dir.join("history.csv");

    // Steady start at the initial kinematics (also on resume: it builds the solver).
    let kin0 = maneuver.kinematics(0.0);
    let start_kinematics = steady_start(&kin0);
    let mut steady = SteadySolver::new(disc, start_kinematics, setup::steady_settings(scenario));
    let (resume, steady_outcome) = if options.resume {
        let checkpoint = setup::load_checkpoint(&checkpoint_path, scenario, grid)?;
        if checkpoint.step > steps {
            return Err(DriverError::Resume {
                message: format!(
                    "{} is at step {}, beyond the {steps} steps the scenario asks for; ask \
                     for at least as many (time.periods or time.duration)",
                    checkpoint_path.display(),
                    checkpoint.step
                ),
            });
        }
        let previous = previous_steady_start(&out_dir.join("summary.json"));
        (Some(checkpoint), previous)
    } else {
        let bar = progress_bar(options, scenario.solver.max_iterations, "steady start");
        let start = SteadyStart::from(steady.converge(setup::show_residual(&bar)).map_err(
            |error| DriverError::Diverged {
                error,
                history: None,
            },
        )?);
        bar.finish_and_clear();
        setup::require_converged_start(
            scenario,
            start.steady_start_converged,
            start.steady_start_drop_orders,
            "forced maneuver",
        )?;
        (None, Some(start))
    };
    let tangent_settings = scenario.sensitivities.settings();
    let start_tangents = match (&tangent_settings, &resume) {
        (Some(settings), None) => Some(derivatives::steady_tangents(&steady, *settings)),
        _ => None,
    };

    let first_step = resume.as_ref().map_or(0, |c| c.step);
    let mut integrator = match unsteady.time.scheme {
        TimeScheme::Bdf2 => {
            let settings = DualTimeSettings {
                inner_iterations: unsteady.time.inner_iterations,
                inner_drop_orders: unsteady.time.inner_drop_orders,
            };
            let sensitivities = match (tangent_settings, &resume, start_tangents.clone()) {
                (Some(t), Some(c), _) => Some(Sensitivities::resume(
                    TangentSolver::new(steady.discretisation(), t),
                    tangent_fields(&c.tangents, &checkpoint_path)?,
                    tangent_fields(&c.previous_tangents, &checkpoint_path)?,
                )),
                (Some(t), None, Some((_, initial))) => Some(Sensitivities::new(
                    TangentSolver::new(steady.discretisation(), t),
                    initial,
                )),
                _ => None,
            };
            let bdf2 = match &resume {
                Some(c) => Bdf2::resume(steady, &c.state, &c.previous_state, settings),
                None => Bdf2::new(steady, settings),
            };
            Integrator::Bdf2(Box::new(match sensitivities {
                Some(s) => bdf2.with_sensitivities(s),
                None => bdf2,
            }))
        }
        TimeScheme::Ssprk3 => {
            let state = resume
                .as_ref()
                .map_or_else(|| steady.state().to_vec(), |c| c.state.clone());
            Integrator::SspRk3(Box::new(SspRk3::new(
                steady.discretisation().clone(),
                state,
            )))
        }
    };
    let disc_for_output = match &integrator {
        Integrator::Bdf2(b) => b.solver().discretisation().clone(),
        Integrator::SspRk3(_) => setup::build_discretisation(scenario, grid),
    };

    let mut rows: Vec<StepRow> = if resume.is_some() {
        resumed_history(&history_path, first_step)?
    } else {
        let c = disc_for_output.coefficients(integrator.state(), &start_kinematics);
        vec![row(0, 0.0, &kin0, [c.cl, c.cd, c.cm], 0, 0.0)]
    };
    let derivatives_path = out_dir.join("derivatives.csv");
    let mut derivative_rows: Vec<DerivativeRow> = match (&tangent_settings, &resume) {
        (Some(_), Some(_)) => derivatives::read_rows(&derivatives_path, first_step)
            .map_err(|message| DriverError::Resume { message })?,
        (Some(_), None) => start_tangents
            .iter()
            .map(|(report, _)| {
                let c = &rows[0];
                DerivativeRow::new(0, 0.0, kin0.v, c.alpha_deg, [c.cl, c.cm], report)
            })
            .collect(),
        _ => vec![],
    };
    let mut derivative_writer = match tangent_settings {
        Some(_) => Some(DerivativeWriter::create(
            &derivatives_path,
            &derivative_rows,
        )?),
        None => None,
    };
    let mut history =
        csv::Writer::from_path(&history_path).map_err(|e| csv_error(&history_path, e))?;
    for r in &rows {
        history
            .serialize(r)
            .map_err(|e| csv_error(&history_path, e))?;
    }
    history.flush().map_err(|e| io_error(&history_path, e))?;

    let bar: ProgressBar = progress_bar(options, steps, "time steps");
    bar.set_position(first_step as u64);
    for n in first_step..steps {
        let t = n as f64 * dt;
        let step = integrator.step(maneuver.as_ref(), t, dt).map_err(|error| {
            DriverError::DivergedStep {
                step: n + 1,
                time: t + dt,
                error,
                history: history_path.clone(),
                checkpoint: checkpoint_path.is_file().then(|| checkpoint_path.clone()),
            }
        })?;
        let (c, inner, drop) = (
            step.coefficients,
            step.inner_iterations,
            step.inner_drop_orders,
        );
        let kin = maneuver.kinematics(t + dt);
        let r = row(n + 1, t + dt, &kin, c, inner, drop);
        if let (Some(w), Some(report)) = (&mut derivative_writer, &step.tangents) {
            let d = DerivativeRow::new(n + 1, t + dt, kin.v, r.alpha_deg, [c[0], c[2]], report);
            w.append(&d)?;
            derivative_rows.push(d);
        }
        history
            .serialize(&r)
            .map_err(|e| csv_error(&history_path, e))?;
        history.flush().map_err(|e| io_error(&history_path, e))?;
        bar.set_position((n + 1) as u64);
        bar.set_message(format!(
            "t = {:.3}  Cl {:.6}  inner {inner} (-{drop:.1})",
            t + dt,
            c[0]
        ));
        rows.push(r);
        let every = unsteady.time.checkpoint_every;
        if every > 0 && (n + 1).is_multiple_of(every) {
            let [tangents, previous_tangents] = integrator.tangents();
            Checkpoint {
                step: n + 1,
                time: t + dt,
                state: integrator.state().to_vec(),
                previous_state: integrator.previous_state().to_vec(),
                tangents,
                previous_tangents,
                scenario_digest: scenario.digest.clone(),
                ni: grid.ni,
                nj: grid.nj,
            }
            .save(&checkpoint_path)
            .map_err(DriverError::Checkpoint)?;
            integrator.renew_jacobian();
        }
        let vtk = unsteady.time.vtk_every;
        if scenario.output.vtk && vtk > 0 && (n + 1).is_multiple_of(vtk) {
            super::write_field(
                &out_dir.join(format!("field_{:06}.vts", n + 1)),
                grid,
                &disc_for_output,
                integrator.state(),
                scenario.flow.mach,
            )?;
        }
    }
    bar.finish_and_clear();

    let mut summary = summarise(
        scenario,
        maneuver.as_ref(),
        dt,
        &rows,
        steady_outcome,
        start,
    )?;
    if tangent_settings.is_some() {
        let mut keys = derivatives::unsteady_keys(&derivative_rows, maneuver.period());
        let steps_per_period = match unsteady.time.span {
            TimeSpan::Periodic {
                steps_per_period, ..
            } => Some(steps_per_period),
            TimeSpan::Stepped { .. } => None,
        };
        let column = |f: fn(&StepRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
        let (t, alpha_deg, cl, cm) = (
            column(|r| r.t),
            column(|r| r.alpha_deg),
            column(|r| r.cl),
            column(|r| r.cm),
        );
        let loads = verification::Loads {
            t: &t,
            alpha_deg: &alpha_deg,
            cl: &cl,
            cm: &cm,
        };
        // The frequency-domain model at the motion's own k, beside the Taylor reconstruction.
        let harmonic = match (unsteady.motion.harmonic(), steps_per_period) {
            (Some(law), Some(_)) => Some(frequency::harmonic_model(
                scenario,
                &disc_for_output,
                law,
                &out_dir.join("harmonic"),
                options,
            )?),
            _ => None,
        };
        let pitching = matches!(unsteady.motion, MotionConfig::Pitch(_));
        let harmonic_history = harmonic.as_ref().map(|h| h.histories(pitching, &t));
        if let (Some(h), Some(history), Some(n)) = (&harmonic, &harmonic_history, steps_per_period)
        {
            keys.extend(verification::harmonic_agreement(
                "harmonic",
                &loads,
                &history.linear,
                n,
            ));
            keys.extend(verification::harmonic_agreement(
                "harmonic_static_curve",
                &loads,
                &history.with_static_curve,
                n,
            ));
            keys.extend(verification::nonlinear_part(
                "harmonic",
                &loads,
                [h.steady.cl, h.steady.cm],
                h.omega,
                n,
            ));
            keys.insert(
                "frequency_domain".to_owned(),
                serde_json::to_value(&h.point).expect("a frequency point serialises"),
            );
            keys.insert(
                "static_curve".to_owned(),
                serde_json::to_value(&h.static_curve).expect("steady points serialise"),
            );
        }
        keys.extend(verification::reconstruct(
            out_dir,
            maneuver.as_ref(),
            &start_kinematics,
            &loads,
            &derivative_rows,
            steps_per_period,
            harmonic_history.as_ref(),
            scenario.output.plots,
        )?);
        if let (true, MotionConfig::Pitch(law), Some(n)) = (
            scenario.sensitivities.plunge_cross_check,
            &unsteady.motion,
            steps_per_period,
        ) {
            keys.extend(plunge_cross_check(
                scenario,
                unsteady,
                law,
                grid,
                &disc_for_output,
                out_dir,
                options,
                &derivative_rows,
                n,
                harmonic.as_ref(),
            )?);
        }
        summary.derivatives = Some(keys);
    }
    if scenario.output.plots {
        plot_loops(out_dir, &rows)?;
        if tangent_settings.is_some() {
            derivatives::plot_loops(out_dir, &derivative_rows, maneuver.period())?;
        }
    }
    write_json(&out_dir.join("summary.json"), &summary.to_json())?;
    Ok(summary)
}

/// Runs the pure plunge with the pitching run's angle-of-attack law (same steps, its own
/// steady start, no sensitivities) into `out_dir/plunge`, and predicts its loads from the
/// pitching run's derivatives.
#[allow(clippy::too_many_arguments)]
fn plunge_cross_check(
    scenario: &Scenario,
    unsteady: &Unsteady,
    law: &crate::scenario::HarmonicMotion,
    grid: &Grid,
    disc: &Discretisation,
    out_dir: &Path,
    options: &RunOptions,
    pitching: &[DerivativeRow],
    steps_per_period: usize,
    harmonic: Option<&frequency::HarmonicModel>,
) -> Result<serde_json::Map<String, serde_json::Value>, DriverError> {
    let mut plunge = scenario.clone();
    plunge.case.name = format!("{}_plunge", scenario.case.name);
    plunge.sensitivities.enabled = false;
    plunge.sensitivities.plunge_cross_check = false;
    let plunge_unsteady = Unsteady {
        motion: MotionConfig::Plunge(*law),
        time: unsteady.time,
    };
    plunge.unsteady = Some(plunge_unsteady.clone());
    let plunge_dir = out_dir.join("plunge");
    std::fs::create_dir_all(&plunge_dir).map_err(|e| io_error(&plunge_dir, e))?;
    let options = RunOptions {
        resume: false,
        ..*options
    };
    run_unsteady(
        &plunge,
        &plunge_unsteady,
        grid,
        disc.clone(),
        &plunge_dir,
        &options,
    )?;
    let rows = read_history(&plunge_dir.join("history.csv"))?;
    let column = |f: fn(&StepRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let (t, alpha_deg, cl, cm) = (
        column(|r| r.t),
        column(|r| r.alpha_deg),
        column(|r| r.cl),
        column(|r| r.cm),
    );
    let (maneuver, _) = build_maneuver(&plunge, &plunge_unsteady)?;
    let k0 = maneuver.kinematics(0.0);
    let start = steady_start(&k0);
    let loads = verification::Loads {
        t: &t,
        alpha_deg: &alpha_deg,
        cl: &cl,
        cm: &cm,
    };
    let harmonic_history = harmonic.map(|h| h.histories(false, &t));
    let mut keys = verification::plunge_cross_check(
        out_dir,
        maneuver.as_ref(),
        &start,
        &loads,
        pitching,
        steps_per_period,
        harmonic_history.as_ref(),
        scenario.output.plots,
    )?;
    if let (Some(h), Some(history)) = (harmonic, &harmonic_history) {
        keys.extend(verification::harmonic_agreement(
            "harmonic_plunge",
            &loads,
            &history.linear,
            steps_per_period,
        ));
        keys.extend(verification::harmonic_agreement(
            "harmonic_plunge_static_curve",
            &loads,
            &history.with_static_curve,
            steps_per_period,
        ));
        keys.extend(verification::nonlinear_part(
            "harmonic_plunge",
            &loads,
            [h.steady.cl, h.steady.cm],
            h.omega,
            steps_per_period,
        ));
    }
    Ok(keys)
}

fn row(step: usize, t: f64, kin: &Kinematics, c: [f64; 3], inner: usize, drop: f64) -> StepRow {
    StepRow {
        step,
        t,
        s: kin.v * t,
        alpha_deg: kin.alpha.to_degrees(),
        alpha_dot: kin.alpha_dot,
        q: kin.q,
        cl: c[0],
        cd: c[1],
        cm: c[2],
        inner_iterations: inner,
        inner_drop_orders: drop,
    }
}

/// The rows of an earlier run's history up to `last_step`, to continue it.
/// Every row of a history file.
fn read_history(path: &Path) -> Result<Vec<StepRow>, DriverError> {
    let resume_error = |e: csv::Error| DriverError::Resume {
        message: format!("{}: {e}", path.display()),
    };
    let mut reader = csv::Reader::from_path(path).map_err(resume_error)?;
    reader
        .deserialize::<StepRow>()
        .collect::<Result<_, _>>()
        .map_err(resume_error)
}

/// The rows of steps `0..=last_step` of a resumed run's history, which must hold every one of
/// them: a history cut short would leave a gap in the steps and in the derivatives' check.
fn resumed_history(path: &Path, last_step: usize) -> Result<Vec<StepRow>, DriverError> {
    let mut rows = read_history(path)?;
    rows.retain(|r| r.step <= last_step);
    let complete = rows.len() == last_step + 1 && rows.iter().enumerate().all(|(n, r)| r.step == n);
    if !complete {
        return Err(DriverError::Resume {
            message: format!(
                "{} does not hold every step from 0 to the checkpoint's step {last_step} (it \
                 was cut short, or is another run's); run without --resume to start over",
                path.display()
            ),
        });
    }
    Ok(rows)
}

/// How the steady start of the run being resumed ended, from the `summary.json` it wrote
/// before (none if there is none: a run killed before its first summary).
fn previous_steady_start(path: &Path) -> Option<SteadyStart> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

fn summarise(
    scenario: &Scenario,
    maneuver: &dyn Maneuver,
    dt: f64,
    rows: &[StepRow],
    steady_start: Option<SteadyStart>,
    start: Instant,
) -> Result<UnsteadySummary, OutputError> {
    let last = rows.last().cloned();
    let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
    let analyse = |y: Vec<f64>| -> (Vec<CycleStats>, Vec<CycleChange>, Option<CycleSummary>) {
        let Some(period) = maneuver.period() else {
            return (vec![], vec![], None);
        };
        let stats = cycle_statistics(&t, &y, period).unwrap_or_default();
        let changes = cycle_changes(&stats);
        let summary = stats.last().map(|s| {
            let change = changes.last().filter(|c| c.cycle == s.cycle);
            CycleSummary {
                mean: s.mean,
                amplitude: s.amplitude,
                phase_deg: s.phase_deg,
                mean_cycle_change: change.map(|c| c.mean_change),
                amplitude_cycle_change_pct: change.and_then(|c| c.amplitude_change_percent),
                phase_cycle_change_deg: change.map(|c| c.phase_change_deg),
            }
        });
        (stats, changes, summary)
    };
    let (cl_cycles, cl_cycle_changes, cl_cycle) = analyse(rows.iter().map(|r| r.cl).collect());
    let (cm_cycles, cm_cycle_changes, cm_cycle) = analyse(rows.iter().map(|r| r.cm).collect());
    let (_, _, cd_cycle) = analyse(rows.iter().map(|r| r.cd).collect());
    let first_harmonic = scenario.unsteady.as_ref().and_then(|u| {
        let (kind, h) = match &u.motion {
            MotionConfig::Pitch(h) => (HarmonicKind::Pitch, h),
            MotionConfig::Plunge(h) => (HarmonicKind::Plunge, h),
            MotionConfig::Ramp(_) | MotionConfig::History(_) => return None,
        };
        let (cl, cm) = (cl_cycle.as_ref()?, cm_cycle.as_ref()?);
        (h.alpha1_deg != 0.0).then(|| {
            TimeDomainPoint::new(
                kind,
                h.k,
                h.alpha1_deg,
                (cl.amplitude, cl.phase_deg),
                (cm.amplitude, cm.phase_deg),
            )
        })
    });
    let stepped: Vec<&StepRow> = rows.iter().filter(|r| r.step > 0).collect();
    let mean_inner = if stepped.is_empty() {
        0.0
    } else {
        stepped
            .iter()
            .map(|r| r.inner_iterations as f64)
            .sum::<f64>()
            / stepped.len() as f64
    };
    let min_drop = stepped
        .iter()
        .map(|r| r.inner_drop_orders)
        .fold(f64::INFINITY, f64::min);
    Ok(UnsteadySummary {
        case: scenario.case.name.clone(),
        motion: maneuver.describe(),
        mach: scenario.flow.mach,
        dt,
        steps: last.as_ref().map_or(0, |r| r.step),
        t_end: last.as_ref().map_or(0.0, |r| r.t),
        cl: last.as_ref().map_or(0.0, |r| r.cl),
        cd: last.as_ref().map_or(0.0, |r| r.cd),
        cm: last.as_ref().map_or(0.0, |r| r.cm),
        steady_start,
        mean_inner_iterations: mean_inner,
        min_inner_drop_orders: if min_drop.is_finite() { min_drop } else { 0.0 },
        wall_seconds: start.elapsed().as_secs_f64(),
        cl_cycle,
        first_harmonic,
        cm_cycle,
        cd_cycle,
        cl_cycles,
        cm_cycles,
        cl_cycle_changes,
        cm_cycle_changes,
        derivatives: None,
    })
}

/// `loops.png`: Cl(alpha) and Cm(alpha) loops, and Cl(t).
fn plot_loops(out_dir: &Path, rows: &[StepRow]) -> Result<(), OutputError> {
    let series = |label: &str, f: &dyn Fn(&StepRow) -> (f64, f64)| {
        Series::new(label, rows.iter().map(f).collect(), SeriesStyle::Line)
    };
    let charts = [
        Chart {
            title: "Lift loop".into(),
            x_label: "alpha [deg]".into(),
            y_label: "Cl".into(),
            series: vec![series("Cl", &|r| (r.alpha_deg, r.cl))],
            ..Chart::default()
        },
        Chart {
            title: "Moment loop (about the pivot, nose up positive)".into(),
            x_label: "alpha [deg]".into(),
            y_label: "Cm".into(),
            series: vec![series("Cm", &|r| (r.alpha_deg, r.cm))],
            ..Chart::default()
        },
        Chart {
            title: "Lift history".into(),
            x_label: "s = V t / c [chords travelled]".into(),
            y_label: "Cl".into(),
            series: vec![series("Cl", &|r| (r.s, r.cl))],
            ..Chart::default()
        },
    ];
    save_png(&out_dir.join("loops.png"), &charts, 3)
}
