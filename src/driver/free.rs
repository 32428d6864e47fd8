//! Running a free response (`[dynamics]`): read the rigid-body model, converge the steady flow
//! at the release attitude, then couple the plant to the CFD every time step
//! ([`Coupling`]), writing `history.csv` as it goes, and finally `summary.json` with the
//! frequency and damping ratio identified from the pitch history, and `response.png`.
//!
//! With the sensitivities on, a reduced-order model updated from the live derivatives predicts
//! every step's loads before the CFD computes them ([`Monitored`], `rom_monitor.csv`), and
//! `dynamics.swap_to_rom_after_periods` continues with that model alone after a CFD window.
//! With `aero = "rom"` the section flies with a model file's reduced-order model alone (no grid,
//! no flow). Runs that fly a reduced-order model report the eigenvalues of the linearised
//! coupled system beside the identified modes (and a typical section's flutter speed).

use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::derivatives::{DerivativeRow, DerivativeWriter};
use super::setup::{self, SteadyStart, load_observer, load_section, release_step_plan};
use super::stability::{FLUTTER_SWEEP, flutter_of, mean_of_last_period};
use super::{DriverError, RunOptions, csv_error, io_error, progress_bar, write_json};
use crate::aero_model::{AeroError, AeroLoads, AeroModel};
use crate::cfd_model::CfdModel;
use crate::dynamics::identification::{FittedMode, fit_damped_modes};
use crate::dynamics::{
    Backend, CoupledStep, Coupling, CouplingError, CouplingSettings, Section, SectionState,
};
use crate::flow::Discretisation;
use crate::geometry::Grid;
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::output::OutputError;
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::rom::{
    FlutterSweep, FreePitchLagOde, LinearStability, MonitorSample, MonitorSummary, Monitored,
    Observed, ReducedModel, Rom, RomMonitor,
};
use crate::scenario::{FreeResponse, PlantBackend, Scenario, TimeSpan};
use crate::sensitivity::StabilityDerivatives;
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
    /// How the section and the aerodynamics advanced together: `coupled steps` (the flow or
    /// model stepped, the structure integrated under its loads) or `one ODE` (a lag model and
    /// a free-to-pitch rig in one Dop853 system).
    pub integration: String,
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
    /// How the steady start ended (none on resume or without CFD).
    #[serde(flatten)]
    pub steady_start: Option<SteadyStart>,
    /// Mean inner (pseudo-time) iterations per flow step.
    pub mean_inner_iterations: f64,
    /// Smallest inner residual drop of any flow step, orders.
    pub min_inner_drop_orders: f64,
    /// Mean repeated flow steps per time step.
    pub mean_sub_iterations: f64,
    /// Wall-clock time, seconds.
    pub wall_seconds: f64,
    /// The aerodynamics flown: `cfd`, `rom`, or `cfd, then rom` (the swap).
    pub aero: String,
    /// The reduced-order model file flown (`aero = "rom"`), or observing the CFD.
    pub rom_model: Option<String>,
    /// Which of its models flew: `taylor` or `lag` (`None` without a reduced-order model
    /// flown).
    pub rom_kind: Option<String>,
    /// The live reduced-order monitor's error over the CFD steps (sensitivities on): RMS and
    /// largest difference of the one-step prediction from the CFD, absolute and in percent of
    /// the CFD's peak-to-peak.
    pub rom_monitor: Option<MonitorSummary>,
    /// Time of the swap from the CFD to the reduced-order model.
    pub swap_time: Option<f64>,
    /// Eigenvalues of the linearised coupled system (reduced-order model and structure).
    pub linear_stability: Option<LinearStability>,
    /// Which derivatives the linear analysis used.
    pub linear_stability_source: Option<String>,
    /// Why the linear analysis failed, if it did.
    pub linear_stability_error: Option<String>,
    /// What a sweep of the typical section's reduced velocity over
    /// `flutter_sweep_reduced_velocity` finds with the model flown (`aero = "rom"`): `stable`,
    /// `unstable_throughout`, or the `crossing` (the flutter point).
    pub flutter: Option<FlutterSweep>,
    /// The range of reduced velocities swept for `flutter`.
    pub flutter_sweep_reduced_velocity: Option<[f64; 2]>,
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
        let mut line = format!(
            "{}: {} steps to t = {:.2} ({}); {} ({:.3} s)",
            self.case,
            self.steps,
            self.t_end,
            self.aero,
            if modes.is_empty() {
                format!(
                    "no fit: {}",
                    self.fit_error.as_deref().unwrap_or("unknown reason")
                )
            } else {
                modes.join("; ")
            },
            self.wall_seconds
        );
        if let Some(s) = &self.linear_stability {
            let predicted: Vec<String> = s
                .modes
                .iter()
                .map(|m| format!("omega = {:.5}, zeta = {:.4}", m.frequency, m.damping_ratio))
                .collect();
            line.push_str(&format!("; linear model: {}", predicted.join("; ")));
        }
        match &self.flutter {
            Some(FlutterSweep::Crossing(f)) => line.push_str(&format!(
                "; flutter at U* = {:.4} (k = {:.4})",
                f.reduced_velocity, f.reduced_frequency
            )),
            Some(FlutterSweep::UnstableThroughout) => {
                line.push_str("; unstable over the whole reduced-velocity sweep")
            }
            Some(FlutterSweep::Stable) => line.push_str("; no flutter in the sweep"),
            None => {}
        }
        if let Some(m) = &self.rom_monitor {
            let pct = |x: Option<f64>| x.map_or("-".to_owned(), |p| format!("{p:.3} %"));
            line.push_str(&format!(
                "; ROM monitor RMS Cl {}, Cm {} of peak-to-peak",
                pct(m.cl.rms_pct),
                pct(m.cm.rms_pct)
            ));
        }
        line
    }
}

/// The aerodynamics a free response flies with.
enum FreeAero {
    /// The CFD alone (sensitivities off).
    Cfd(Box<CfdModel>),
    /// The CFD, each step predicted first by the reduced-order model of the live derivatives.
    Monitored(Box<Monitored<CfdModel>>),
    /// The CFD, with a lag model of a model file beside it, stepped along the same motion.
    Observed(Box<Observed<CfdModel>>),
    /// A reduced-order model alone: from a model file, or after the swap.
    Rom(ReducedModel),
}

impl FreeAero {
    fn cfd(&self) -> Option<&CfdModel> {
        match self {
            Self::Cfd(cfd) => Some(cfd),
            Self::Monitored(m) => Some(m.inner()),
            Self::Observed(o) => Some(o.inner()),
            Self::Rom(_) => None,
        }
    }

    fn monitor_sample(&self) -> Option<&MonitorSample> {
        match self {
            Self::Monitored(m) => m.last_sample(),
            Self::Observed(o) => o.last_sample(),
            _ => None,
        }
    }

    fn monitor_summary(&self) -> Option<MonitorSummary> {
        match self {
            Self::Monitored(m) => Some(m.monitor().summary()),
            Self::Observed(o) => Some(o.summary()),
            _ => None,
        }
    }

    /// Continues with the monitor's model (about the last step's state, with its
    /// derivatives), or with the observer and its warm lag states.
    fn swap_to_rom(&mut self) {
        match self {
            Self::Monitored(m) => *self = Self::Rom(ReducedModel::Taylor(*m.monitor().rom())),
            Self::Observed(o) => {
                *self = Self::Rom(ReducedModel::Lag(Box::new(o.observer().clone())));
            }
            _ => {}
        }
    }
}

impl AeroModel for FreeAero {
    fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<AeroLoads, AeroError> {
        match self {
            Self::Cfd(cfd) => cfd.step(kin, dt),
            Self::Monitored(m) => m.step(kin, dt),
            Self::Observed(o) => o.step(kin, dt),
            Self::Rom(rom) => rom.step(kin, dt),
        }
    }

    fn undo_step(&mut self) -> Result<(), AeroError> {
        match self {
            Self::Cfd(cfd) => cfd.undo_step(),
            Self::Monitored(m) => m.undo_step(),
            Self::Observed(o) => o.undo_step(),
            Self::Rom(rom) => rom.undo_step(),
        }
    }
}

/// How the section and its aerodynamics advance: step by step through the coupling, or, for
/// the lag model flown by a free-to-pitch rig on the ODE backend, as one ODE
/// ([`FreePitchLagOde`]).
enum Flight {
    Coupled(Coupling<FreeAero>),
    OneOde {
        ode: Box<FreePitchLagOde>,
        aero: FreeAero,
    },
}

impl Flight {
    fn step(&mut self, dt: f64) -> Result<CoupledStep, CouplingError> {
        match self {
            Self::Coupled(c) => c.step(dt),
            Self::OneOde { ode, .. } => ode.step(dt),
        }
    }

    fn aero(&self) -> &FreeAero {
        match self {
            Self::Coupled(c) => c.aero(),
            Self::OneOde { aero, .. } => aero,
        }
    }

    fn aero_mut(&mut self) -> &mut FreeAero {
        match self {
            Self::Coupled(c) => c.aero_mut(),
            Self::OneOde { aero, .. } => aero,
        }
    }

    /// `coupled steps` or `one ODE`, for `summary.json`.
    fn integration(&self) -> &'static str {
        match self {
            Self::Coupled(_) => "coupled steps",
            Self::OneOde { .. } => "one ODE",
        }
    }
}

/// What every free response starts from: the section, its release, the step.
struct Release {
    section: Section,
    state: SectionState,
    kinematics: Kinematics,
    wind_off: Vec<f64>,
    dt: f64,
    steps: usize,
}

impl Release {
    fn new(scenario: &Scenario, free: &FreeResponse) -> Result<Self, DriverError> {
        let section = load_section(scenario, free)?;
        let state = setup::release_state(scenario, free)?;
        let wind_off = section.wind_off_frequencies();
        let (dt, steps) = release_step_plan(&section, free);
        let kinematics = setup::release_kinematics(scenario, state);
        Ok(Self {
            section,
            state,
            kinematics,
            wind_off,
            dt,
            steps,
        })
    }

    /// Steps in `periods` periods of the fastest wind-off mode, at least one.
    fn steps_in(&self, free: &FreeResponse, periods: f64) -> usize {
        let TimeSpan::Periodic {
            steps_per_period, ..
        } = free.time.span
        else {
            unreachable!("a free response's time span is periodic (scenario::free_response)");
        };
        ((periods * steps_per_period as f64).round() as usize).max(1)
    }
}

/// Runs a free response with the CFD into `out_dir`.
pub(super) fn run_free(
    scenario: &Scenario,
    free: &FreeResponse,
    grid: &Grid,
    disc: Discretisation,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<FreeSummary, DriverError> {
    let start_clock = Instant::now();
    let release = Release::new(scenario, free)?;
    let v = scenario.flow.mach;
    let start_kinematics = release.kinematics;

    // Steady flow at the release attitude, at rest.
    let bar = progress_bar(options, scenario.solver.max_iterations, "steady start");
    let start = setup::start_cfd(
        scenario,
        disc,
        start_kinematics,
        DualTimeSettings {
            inner_iterations: free.time.inner_iterations,
            inner_drop_orders: free.time.inner_drop_orders,
        },
        scenario.sensitivities.settings(),
        setup::show_residual(&bar),
    )
    .map_err(|error| DriverError::Diverged {
        error,
        history: None,
    })?;
    bar.finish_and_clear();
    setup::require_converged_start(
        scenario,
        start.steady.steady_start_converged,
        start.steady.steady_start_drop_orders,
        "free response",
    )?;
    let (cfd, steady_start, c0) = (start.model, Some(start.steady), start.coefficients);
    let disc_for_output = cfd.bdf2().solver().discretisation().clone();
    let observer = load_observer(scenario, free)?;
    let (aero, derivative_writer) = match start.tangents {
        Some(report) => {
            let first = DerivativeRow::new(
                0,
                0.0,
                v,
                start_kinematics.alpha.to_degrees(),
                [c0.cl, c0.cm],
                &report,
            );
            let writer = DerivativeWriter::create(&out_dir.join("derivatives.csv"), &[first])?;
            let aero = match observer {
                Some(lag) => FreeAero::Observed(Box::new(Observed::new(cfd, lag, &c0))),
                None => {
                    let monitor = RomMonitor::new(&start_kinematics, c0, &report.derivatives(v));
                    FreeAero::Monitored(Box::new(Monitored::new(cfd, monitor)))
                }
            };
            (aero, Some(writer))
        }
        None => match observer {
            Some(lag) => (
                FreeAero::Observed(Box::new(Observed::new(cfd, lag, &c0))),
                None,
            ),
            None => (FreeAero::Cfd(Box::new(cfd)), None),
        },
    };
    let flow = FlowOutput {
        grid,
        disc: &disc_for_output,
        derivative_writer,
    };
    fly(
        scenario,
        free,
        &release,
        aero,
        c0,
        steady_start,
        Some(flow),
        out_dir,
        options,
        start_clock,
    )
}

/// Runs a free response with the reduced-order model `rom` alone into `out_dir`.
pub(super) fn run_free_rom(
    scenario: &Scenario,
    free: &FreeResponse,
    rom: ReducedModel,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<FreeSummary, DriverError> {
    let start_clock = Instant::now();
    let release = Release::new(scenario, free)?;
    // A step of length 0 at the release: the loads there, the states unchanged.
    let c0 = rom
        .clone()
        .step(&release.kinematics, 0.0)
        .map(|loads| loads.coefficients)
        .map_err(|error| DriverError::DynamicsInput {
            origin: format!("scenario `{}` [dynamics]", scenario.case.name),
            message: format!("{error:#}"),
        })?;
    fly(
        scenario,
        free,
        &release,
        FreeAero::Rom(rom),
        c0,
        None,
        None,
        out_dir,
        options,
        start_clock,
    )
}

/// The flow's outputs of a CFD free response.
struct FlowOutput<'a> {
    grid: &'a Grid,
    disc: &'a Discretisation,
    derivative_writer: Option<DerivativeWriter>,
}

/// One row of `rom_monitor.csv`.
#[derive(Debug, Clone, Serialize)]
struct MonitorRow {
    step: usize,
    t: f64,
    cl_rom: f64,
    cl_cfd: f64,
    cl_difference: f64,
    cd_rom: f64,
    cd_cfd: f64,
    cd_difference: f64,
    cm_rom: f64,
    cm_cfd: f64,
    cm_difference: f64,
}

impl MonitorRow {
    fn new(step: usize, t: f64, sample: &MonitorSample) -> Self {
        let (p, a) = (&sample.predicted, &sample.actual);
        let [dl, dd, dm] = sample.difference();
        Self {
            step,
            t,
            cl_rom: p.cl,
            cl_cfd: a.cl,
            cl_difference: dl,
            cd_rom: p.cd,
            cd_cfd: a.cd,
            cd_difference: dd,
            cm_rom: p.cm,
            cm_cfd: a.cm,
            cm_difference: dm,
        }
    }
}

/// The coupled loop of a free response, whichever the aerodynamics, and its outputs.
#[allow(clippy::too_many_arguments)]
fn fly(
    scenario: &Scenario,
    free: &FreeResponse,
    release: &Release,
    aero: FreeAero,
    c0: ForceCoefficients<f64>,
    steady_start: Option<SteadyStart>,
    mut flow: Option<FlowOutput>,
    out_dir: &Path,
    options: &RunOptions,
    start_clock: Instant,
) -> Result<FreeSummary, DriverError> {
    let v = scenario.flow.mach;
    let (section, dt, steps) = (release.section, release.dt, release.steps);
    let flies_rom_from_start = matches!(aero, FreeAero::Rom(_));
    let monitoring = matches!(aero, FreeAero::Monitored(_) | FreeAero::Observed(_));
    let backend = match free.dynamics.backend {
        PlantBackend::Ode => Backend::Ode,
        PlantBackend::Rapier => Backend::Rapier,
    };
    let mut coupling = match (&aero, backend, section.plunge) {
        (FreeAero::Rom(ReducedModel::Lag(lag)), Backend::Ode, None) => Flight::OneOde {
            ode: Box::new(
                FreePitchLagOde::new(lag.model().clone(), section, release.state, v).map_err(
                    |error| DriverError::DynamicsInput {
                        origin: format!("scenario `{}` [dynamics]", scenario.case.name),
                        message: error.to_string(),
                    },
                )?,
            ),
            aero,
        },
        _ => Flight::Coupled(Coupling::new(
            backend.plant(section, release.state),
            aero,
            v,
            c0,
            CouplingSettings {
                sub_iterations: free.dynamics.sub_iterations,
                tolerance: free.dynamics.sub_iteration_tolerance,
            },
        )),
    };
    let swap_step = free
        .dynamics
        .swap_to_rom_after_periods
        .map(|periods| release.steps_in(free, periods));

    let history_path = out_dir.join("history.csv");
    let mut history =
        csv::Writer::from_path(&history_path).map_err(|e| csv_error(&history_path, e))?;
    let monitor_path = out_dir.join("rom_monitor.csv");
    let mut monitor_csv = if monitoring {
        Some(csv::Writer::from_path(&monitor_path).map_err(|e| csv_error(&monitor_path, e))?)
    } else {
        None
    };
    let first = ResponseRow {
        step: 0,
        t: 0.0,
        s: 0.0,
        theta_deg: release.state.theta.to_degrees(),
        q: 0.0,
        h: release.state.h,
        h_dot: 0.0,
        alpha_deg: release.kinematics.alpha.to_degrees(),
        cl: c0.cl,
        cd: c0.cd,
        cm: c0.cm,
        energy: section.energy(&release.state),
        inner_iterations: 0,
        inner_drop_orders: 0.0,
        sub_iterations: 0,
    };
    let mut rows = vec![first];
    history
        .serialize(&rows[0])
        .map_err(|e| csv_error(&history_path, e))?;
    let mut live_derivatives: Vec<(f64, StabilityDerivatives)> = Vec::new();
    let mut monitor_summary: Option<MonitorSummary> = None;
    let mut swap_time = None;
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
        let report = coupling
            .aero()
            .cfd()
            .and_then(|cfd| cfd.last_report())
            .copied();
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
        if let Some(tangents) = report.and_then(|r| r.tangents) {
            live_derivatives.push((r.t, tangents.derivatives(v)));
            if let Some(w) = flow.as_mut().and_then(|f| f.derivative_writer.as_mut()) {
                w.append(&DerivativeRow::new(
                    n + 1,
                    r.t,
                    v,
                    r.alpha_deg,
                    [r.cl, r.cm],
                    &tangents,
                ))?;
            }
        }
        if let (Some(w), Some(sample)) = (&mut monitor_csv, coupling.aero().monitor_sample()) {
            w.serialize(MonitorRow::new(n + 1, r.t, sample))
                .map_err(|e| csv_error(&monitor_path, e))?;
            w.flush().map_err(|e| io_error(&monitor_path, e))?;
        }
        if let Some(summary) = coupling.aero().monitor_summary() {
            monitor_summary = Some(summary);
        }
        bar.set_position((n + 1) as u64);
        bar.set_message(format!("theta {:.4} deg  Cm {:.6}", r.theta_deg, r.cm));
        rows.push(r);
        if let (Some(f), Some(cfd)) = (&flow, coupling.aero().cfd()) {
            let vtk = free.time.vtk_every;
            if scenario.output.vtk && vtk > 0 && (n + 1).is_multiple_of(vtk) {
                super::write_field(
                    &out_dir.join(format!("field_{:06}.vts", n + 1)),
                    f.grid,
                    f.disc,
                    cfd.bdf2().solver().state(),
                    v,
                )?;
            }
        }
        if swap_step == Some(n + 1) {
            coupling.aero_mut().swap_to_rom();
            swap_time = Some(step.t);
        }
    }
    bar.finish_and_clear();

    // The linear analysis of the model flown, or of the mean live derivatives of the last
    // wind-off period of a CFD run.
    let fastest = release.wind_off.iter().copied().fold(0.0, f64::max);
    let (stability_rom, stability_source) = match coupling.aero() {
        FreeAero::Rom(rom) if flies_rom_from_start => (Some(rom.clone()), "the model file flown"),
        FreeAero::Rom(rom @ ReducedModel::Lag(_)) => (
            Some(rom.clone()),
            "the lag model flown after the swap (the model file's)",
        ),
        FreeAero::Rom(rom) => (
            Some(rom.clone()),
            "the reduced-order model flown after the swap (the live derivatives at the swap)",
        ),
        _ => (
            mean_of_last_period(&live_derivatives, 2.0 * PI / fastest).map(|d| {
                ReducedModel::Taylor(Rom::new(
                    crate::rom::ReferenceState {
                        parameters: crate::sensitivity::non_dimensional_parameters(
                            &release.kinematics,
                        ),
                        coefficients: c0,
                    },
                    d,
                ))
            }),
            "the mean live derivatives of the last wind-off period",
        ),
    };
    let stability = stability_rom
        .as_ref()
        .map(|rom| rom.linear_stability(&section, v));

    let mut summary = summarise(
        scenario,
        free,
        backend,
        &release.wind_off,
        dt,
        &rows,
        steady_start,
        start_clock,
        section.plunge.is_some(),
    );
    summary.integration = coupling.integration().to_owned();
    summary.aero = match (flies_rom_from_start, swap_time) {
        (true, _) => "rom",
        (false, Some(_)) => "cfd, then rom",
        (false, None) => "cfd",
    }
    .to_owned();
    summary.rom_model = free
        .dynamics
        .rom_model
        .as_ref()
        .map(|p| p.display().to_string());
    summary.rom_monitor = monitor_summary;
    summary.rom_kind = stability_rom
        .as_ref()
        .filter(|_| flies_rom_from_start || swap_time.is_some())
        .map(|rom| rom.kind().to_owned());
    summary.swap_time = swap_time;
    match stability {
        Some(Ok(s)) => {
            summary.linear_stability = Some(s);
            summary.linear_stability_source = Some(stability_source.to_owned());
        }
        Some(Err(e)) => summary.linear_stability_error = Some(e.to_string()),
        None => {}
    }
    if let (true, FreeAero::Rom(rom)) = (flies_rom_from_start, coupling.aero())
        && section.plunge.is_some()
    {
        summary.flutter = flutter_of(free, rom, v);
        summary.flutter_sweep_reduced_velocity = Some(FLUTTER_SWEEP);
    }
    if scenario.output.plots {
        plot_response(out_dir, &rows, section.plunge.is_some())?;
    }
    summary.wall_seconds = start_clock.elapsed().as_secs_f64();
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
    steady_start: Option<SteadyStart>,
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
        integration: String::new(),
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
        steady_start,
        mean_inner_iterations: mean(&|r| r.inner_iterations as f64),
        min_inner_drop_orders: if min_drop.is_finite() { min_drop } else { 0.0 },
        mean_sub_iterations: mean(&|r| r.sub_iterations as f64),
        wall_seconds: start.elapsed().as_secs_f64(),
        aero: "cfd".to_owned(),
        rom_model: None,
        rom_kind: None,
        rom_monitor: None,
        swap_time: None,
        linear_stability: None,
        linear_stability_source: None,
        linear_stability_error: None,
        flutter: None,
        flutter_sweep_reduced_velocity: None,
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
