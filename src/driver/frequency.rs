//! A frequency-response run (`[frequency_response]`): the steady flow of `[flow]`, then the
//! frequency-domain tangents at every requested reduced frequency (docs/design.md section 5.1),
//! the transfer functions of Cl, Cd and Cm for pitching and plunging, their in-phase and
//! damping derivatives and the derivatives separated at each k, beside the Taylor model of the
//! steady tangents. Writes `frequency_response.csv`, `frequency_response.png`,
//! `summary.json` and the steady run's `history.csv`.

use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::setup;
use super::verification::HarmonicHistory;
use super::{
    DriverError, RunOptions, build_discretisation, converge_steady, csv_error, io_error,
    progress_bar, steady_settings, write_json, write_rows,
};
use crate::flow::Discretisation;
use crate::flow::forces::surface_pressure;
use crate::geometry::Grid;
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::output::OutputError;
use crate::output::plots::{Chart, Series, SeriesStyle, save_png};
use crate::output::summary::{SteadyDerivatives, SteadyRecord};
use crate::rom::StaticPoint;
use crate::rom::fit::{fit_static_remainders, static_remainder};
use crate::scenario::{FarFieldLift, FrequencyResponseConfig, Scenario};
use crate::sensitivity::frequency::C64;
use crate::sensitivity::tangent::zero_tangents;
use crate::sensitivity::{
    Coefficient, FrequencySettings, FrequencySolver, HarmonicKind, MotionDerivatives, Motions,
    Parameter, SeparatedDerivatives, StabilityDerivatives, TangentSolver, TimeDomainPoint,
    TimeSymbol, TransferFunctions,
};
use crate::time::SteadySolver;

/// One wall face of `surface_response.csv`: the steady pressure coefficient and the first
/// harmonic `Re + i Im` of the pressure coefficient per radian of plunge and of pitch (the
/// surface distributions of the transfer functions `h_alpha` and `h_pitch`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfaceResponsePoint {
    /// Reduced frequency.
    pub k: f64,
    /// Face centre x, chords.
    pub x: f64,
    /// Face centre y, chords.
    pub y: f64,
    /// Outward unit normal of the face (out of the body), x.
    pub nx: f64,
    /// The same, y.
    pub ny: f64,
    /// Face length, chords: the loads are `sum cp n ds` over the faces.
    pub ds: f64,
    /// Steady pressure coefficient.
    pub cp: f64,
    /// `Re` of the pressure coefficient per radian of plunge.
    pub plunge_cp_re: f64,
    /// `Im` of the same.
    pub plunge_cp_im: f64,
    /// `Re` of the pressure coefficient per radian of pitch.
    pub pitch_cp_re: f64,
    /// `Im` of the same.
    pub pitch_cp_im: f64,
}

/// The results at one reduced frequency (an entry of `summary.json`'s `frequency_response`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrequencyPoint {
    /// Reduced frequency `k = omega c / (2V)`.
    pub k: f64,
    /// First harmonic of pitching about the pivot (`q = alpha_dot`), per radian.
    pub pitch: MotionDerivatives,
    /// First harmonic of plunging (`q = 0`), per radian.
    pub plunge: MotionDerivatives,
    /// The derivatives separated at this k.
    pub separated: SeparatedDerivatives,
    /// GMRES iterations of the four linear solves.
    pub krylov_iterations: usize,
    /// Largest final defect of the four solves relative to their forcing.
    pub relative_defect: f64,
    /// Wall-clock seconds of this frequency.
    pub seconds: f64,
}

/// What a frequency-response run produced (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrequencySummary {
    /// Case, conditions, grid and the steady loads.
    #[serde(flatten)]
    pub steady: SteadyRecord,
    /// Orders of magnitude the steady residual dropped.
    pub residual_drop_orders: f64,
    /// Steady iterations.
    pub iterations: usize,
    /// Whether the steady flow reached its residual drop.
    pub converged: bool,
    /// The steady derivatives `H(0)`.
    #[serde(flatten)]
    pub derivatives: SteadyDerivatives,
    /// The time symbol: `"exact"` or `"bdf2 N"` (N steps per period).
    pub time_symbol: String,
    /// The lift of the far-field vortex at `k > 0`: `"current"` or `"steady"`.
    pub far_field_lift: FarFieldLift,
    /// One entry per reduced frequency, in increasing k.
    pub frequency_response: Vec<FrequencyPoint>,
    /// With `taylor = true`: the five steady Taylor tangents of the time-domain method, as
    /// `cl_alpha`, ..., `cm_qdot`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub taylor: Option<std::collections::BTreeMap<String, f64>>,
    /// The first harmonics of the time-domain runs of `[frequency_response] time_domain`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub time_domain: Vec<TimeDomainPoint>,
    /// The steady flow at the angles of `[frequency_response] static_alpha_deg`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub static_curve: Vec<StaticPoint>,
    /// Wall-clock seconds of the steady flow.
    pub steady_seconds: f64,
    /// Wall-clock seconds of the frequency-domain solves, the k = 0 solve included.
    pub frequency_seconds: f64,
    /// Wall-clock seconds of the whole run.
    pub wall_seconds: f64,
}

impl FrequencySummary {
    /// One line per frequency for the terminal.
    pub fn headline(&self) -> String {
        let mut text = format!(
            "{}: steady Cl = {:.6} Cm = {:.6}, Cl_alpha = {:.4}, Cm_alpha = {:.4}, Cl_q = {:.4}, \
             Cm_q = {:.4} ({} frequencies, {:.1} s)",
            self.steady.case,
            self.steady.cl,
            self.steady.cm,
            self.derivatives.cl_alpha,
            self.derivatives.cm_alpha,
            self.derivatives.cl_q,
            self.derivatives.cm_q,
            self.frequency_response.len(),
            self.wall_seconds
        );
        for p in &self.frequency_response {
            text += &format!(
                "\n  k = {:<8} pitch: Cl {:+.4} + i k {:+.4}, Cm {:+.5} + i k {:+.5}; plunge: Cl \
                 damping {:+.4}, Cm damping {:+.5} ({} GMRES iterations, {:.1} s)",
                p.k,
                p.pitch.cl_in_phase,
                p.pitch.cl_damping,
                p.pitch.cm_in_phase,
                p.pitch.cm_damping,
                p.plunge.cl_damping,
                p.plunge.cm_damping,
                p.krylov_iterations,
                p.seconds
            );
        }
        for p in &self.static_curve {
            text += &format!(
                "\n  steady at alpha = {} deg: Cl = {:.6}, Cm = {:.6}{}",
                p.alpha_deg,
                p.cl,
                p.cm,
                if p.converged { "" } else { " (NOT converged)" }
            );
        }
        text
    }
}

/// The steady flow about which a frequency response is taken, converged.
pub struct SteadyBase {
    /// The converged solver (state, kinematics, pseudo-time term).
    pub solver: SteadySolver,
    /// Steady iterations.
    pub iterations: usize,
    /// Orders the residual dropped.
    pub drop_orders: f64,
    /// Whether it reached the scenario's drop.
    pub converged: bool,
}

/// The frequency-domain solver about a steady base, with the steady derivatives `H(0)`.
pub struct FrequencyAnalysis {
    solver: FrequencySolver,
    /// With the far-field lift held: the discretisation holding it, for `k > 0`.
    held: Option<Discretisation>,
    /// `C_hat_alpha` at k = 0: the steady alpha derivatives.
    pub steady_alpha: ForceCoefficients<f64>,
    /// The steady q derivatives per `q c/(2V)`.
    pub steady_q: ForceCoefficients<f64>,
    mach: f64,
}

impl FrequencyAnalysis {
    /// Builds the solver about `base` and solves k = 0 (the steady alpha and q tangents, with
    /// the vortex of the current lift, as steady flow has it); with `lift` steady the solves
    /// at `k > 0` hold the far-field vortex at the steady state's lift.
    pub fn new(base: &SteadyBase, settings: FrequencySettings, lift: FarFieldLift) -> Self {
        let flow = &base.solver;
        let (disc, state, kin) = (flow.discretisation(), flow.state(), flow.kinematics());
        let mut solver = FrequencySolver::new(disc, state, kin, flow.time_term(), settings);
        let zero = solver.solve(disc, state, kin, 0.0, TimeSymbol::Continuous);
        let held = match lift {
            FarFieldLift::Current => None,
            FarFieldLift::Steady => {
                let mut held = disc.clone();
                held.held_lift = Some(flow.current_coefficients().cl);
                solver = FrequencySolver::new(&held, state, kin, flow.time_term(), settings);
                Some(held)
            }
        };
        let re = |c: &[C64; 4], i: usize| c[i].re;
        let mach = kin.v;
        let q_scale = Parameter::Q.scale(mach);
        let c = &zero.coefficients;
        Self {
            solver,
            held,
            steady_alpha: ForceCoefficients {
                cl: re(&c.cl, 0),
                cd: re(&c.cd, 0),
                cm: re(&c.cm, 0),
            },
            steady_q: ForceCoefficients {
                cl: re(&c.cl, 2) * q_scale,
                cd: re(&c.cd, 2) * q_scale,
                cm: re(&c.cm, 2) * q_scale,
            },
            mach,
        }
    }

    /// The transfer functions at reduced frequency `k`, with the GMRES iterations and the
    /// largest relative defect of the solves.
    pub fn at(
        &mut self,
        base: &SteadyBase,
        k: f64,
        symbol: TimeSymbol,
    ) -> (TransferFunctions, usize, f64) {
        let flow = &base.solver;
        let omega = 2.0 * self.mach * k;
        let response = self.solver.solve(
            self.held.as_ref().unwrap_or(flow.discretisation()),
            flow.state(),
            flow.kinematics(),
            omega,
            symbol,
        );
        (
            TransferFunctions::new(&response, self.mach),
            response.total_krylov_iterations(),
            response.relative_defect,
        )
    }

    /// The harmonic wall pressure coefficients of plunge and pitch per radian at the `k` of
    /// the last [`Self::at`], with the steady ones, at each wall face.
    pub fn surface_response(&self, base: &SteadyBase, k: f64) -> Vec<SurfaceResponsePoint> {
        let flow = &base.solver;
        let disc = flow.discretisation();
        let p_hat = self.solver.wall_pressure_tangents(disc, flow.state());
        let q_inf = 0.5 * self.mach * self.mach;
        let omega = 2.0 * self.mach * k;
        surface_pressure(
            &disc.metrics,
            disc.gas.p_inf(),
            flow.wall_pressure(),
            self.mach,
        )
        .into_iter()
        .enumerate()
        .map(|(i, steady)| {
            let m = Motions::of(p_hat.each_ref().map(|p| p[i] / q_inf), omega, self.mach);
            let [nx, ny] = disc.metrics.j_normal[i];
            let ds = nx.hypot(ny);
            SurfaceResponsePoint {
                k,
                x: steady.x,
                y: steady.y,
                nx: nx / ds,
                ny: ny / ds,
                ds,
                cp: steady.cp,
                plunge_cp_re: m.plunge.re,
                plunge_cp_im: m.plunge.im,
                pitch_cp_re: m.pitch.re,
                pitch_cp_im: m.pitch.im,
            }
        })
        .collect()
    }

    /// The point of a frequency response at `k` (timed), and its transfer functions.
    pub fn point(
        &mut self,
        base: &SteadyBase,
        k: f64,
        symbol: TimeSymbol,
    ) -> (FrequencyPoint, TransferFunctions) {
        let t0 = Instant::now();
        let (h, krylov_iterations, relative_defect) = self.at(base, k, symbol);
        let point = FrequencyPoint {
            k,
            pitch: h.pitch(),
            plunge: h.plunge(),
            separated: h.separated(self.steady_alpha),
            krylov_iterations,
            relative_defect,
            seconds: t0.elapsed().as_secs_f64(),
        };
        (point, h)
    }
}

/// Converges the steady flow at the angle `alpha_deg` (q = 0) of `scenario` on `disc`,
/// writing `history.csv` into `out_dir`.
pub fn steady_base(
    scenario: &Scenario,
    disc: Discretisation,
    alpha_deg: f64,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<SteadyBase, DriverError> {
    let kin = Kinematics::steady(scenario.flow.mach, alpha_deg.to_radians());
    let mut solver = SteadySolver::new(disc, kin, steady_settings(scenario));
    let (reports, convergence, _) = converge_steady(scenario, &mut solver, out_dir, options)?;
    setup::require_converged_start(
        scenario,
        convergence.converged(),
        convergence.last.drop_orders,
        "frequency response",
    )?;
    Ok(SteadyBase {
        iterations: reports.len(),
        drop_orders: convergence.last.drop_orders,
        converged: convergence.converged(),
        solver,
    })
}

/// Runs a `[frequency_response]` scenario and writes its results into `out_dir`.
pub(super) fn run_frequency(
    scenario: &Scenario,
    config: &FrequencyResponseConfig,
    grid: &Grid,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<FrequencySummary, DriverError> {
    let start = Instant::now();
    let time_domain = setup::time_domain_points(&config.time_domain)?;
    let disc = build_discretisation(scenario, grid);
    let base = steady_base(
        scenario,
        disc.clone(),
        scenario.flow.alpha_deg,
        out_dir,
        options,
    )?;
    let steady_seconds = start.elapsed().as_secs_f64();
    let coefficients = base.solver.current_coefficients();

    let frequency_start = Instant::now();
    let mut analysis = FrequencyAnalysis::new(&base, config.settings(), config.far_field_lift);
    let mut ks = config.k.clone();
    ks.sort_by(f64::total_cmp);
    let symbol = config.symbol();
    let bar = progress_bar(options, ks.len(), "frequencies");
    let mut points = Vec::with_capacity(ks.len());
    let mut transfer = Vec::with_capacity(ks.len());
    let mut surface = Vec::new();
    for &k in &ks {
        bar.set_message(format!("k = {k}"));
        let (point, h) = analysis.point(&base, k, symbol);
        points.push(point);
        transfer.push(h);
        surface.extend(analysis.surface_response(&base, k));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let frequency_seconds = frequency_start.elapsed().as_secs_f64();

    let taylor = config.taylor.then(|| {
        let flow = &base.solver;
        let disc = flow.discretisation();
        let settings = scenario.sensitivities.solver_settings();
        let mut fields = zero_tangents(flow.state().len());
        TangentSolver::new(disc, settings)
            .solve(
                flow.linearised(),
                flow.kinematics(),
                None,
                None,
                &mut fields,
            )
            .derivatives(scenario.flow.mach)
    });

    let static_curve = static_curve(scenario, &disc, &config.static_alpha_deg, options)?;

    write_csv(&out_dir.join("frequency_response.csv"), &transfer, &points)?;
    write_rows(&out_dir.join("surface_response.csv"), &surface)?;
    if scenario.output.plots {
        plot(
            &out_dir.join("frequency_response.png"),
            &points,
            taylor.as_ref(),
            &time_domain,
        )?;
    }
    let (a, q) = (analysis.steady_alpha, analysis.steady_q);
    let summary = FrequencySummary {
        steady: setup::steady_record(scenario, grid, &coefficients),
        residual_drop_orders: base.drop_orders,
        iterations: base.iterations,
        converged: base.converged,
        derivatives: SteadyDerivatives::new(a, q),
        time_symbol: match symbol {
            TimeSymbol::Continuous => "exact".to_owned(),
            TimeSymbol::Bdf2 { steps_per_period } => format!("bdf2 {steps_per_period}"),
        },
        far_field_lift: config.far_field_lift,
        frequency_response: points,
        taylor: taylor.map(|d| d.named().into_iter().collect()),
        time_domain,
        static_curve,
        steady_seconds,
        frequency_seconds,
        wall_seconds: start.elapsed().as_secs_f64(),
    };
    write_json(&out_dir.join("summary.json"), &summary)?;
    Ok(summary)
}

/// The steady flow of `scenario` at each angle of `alphas` (degrees), each from the free
/// stream with the steady settings of the run.
fn static_curve(
    scenario: &Scenario,
    disc: &Discretisation,
    alphas: &[f64],
    options: &RunOptions,
) -> Result<Vec<StaticPoint>, DriverError> {
    let bar = progress_bar(options, alphas.len(), "steady points");
    let mut points = Vec::with_capacity(alphas.len());
    for &alpha_deg in alphas {
        bar.set_message(format!("alpha = {alpha_deg} deg"));
        let kin = Kinematics::steady(scenario.flow.mach, alpha_deg.to_radians());
        let mut solver = SteadySolver::new(disc.clone(), kin, steady_settings(scenario));
        let convergence = solver
            .converge(|_| {})
            .map_err(|error| DriverError::Diverged {
                error,
                history: None,
            })?;
        let c = solver.current_coefficients();
        points.push(StaticPoint {
            alpha_deg,
            cl: c.cl,
            cd: c.cd,
            cm: c.cm,
            converged: convergence.converged(),
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(points)
}

/// The coefficients in the order of the CSV columns.
const COEFFICIENTS: [(Coefficient, &str); 3] = [
    (Coefficient::Cl, "cl"),
    (Coefficient::Cd, "cd"),
    (Coefficient::Cm, "cm"),
];

fn pick<T: Copy>(c: &ForceCoefficients<T>, which: Coefficient) -> T {
    match which {
        Coefficient::Cl => c.cl,
        Coefficient::Cd => c.cd,
        Coefficient::Cm => c.cm,
    }
}

/// `frequency_response.csv`: one row per k with the transfer functions `h_alpha` (plunge),
/// `h_q` (per `q c/(2V)`) and `h_pitch` of each coefficient (real and imaginary parts), the
/// load tangents `C_hat_g` per non-dimensional parameter, and the derived derivatives.
fn write_csv(
    path: &Path,
    transfer: &[TransferFunctions],
    points: &[FrequencyPoint],
) -> Result<(), OutputError> {
    let mut header: Vec<String> = ["k", "krylov_iterations", "relative_defect"]
        .map(String::from)
        .to_vec();
    for (_, c) in COEFFICIENTS {
        for h in ["h_alpha", "h_q", "h_pitch"] {
            header.push(format!("{h}_{c}_re"));
            header.push(format!("{h}_{c}_im"));
        }
    }
    for motion in ["pitch", "plunge"] {
        for (_, c) in COEFFICIENTS {
            for what in ["in_phase", "damping", "amplitude", "phase_deg"] {
                header.push(format!("{motion}_{c}_{what}"));
            }
        }
    }
    for (_, c) in COEFFICIENTS {
        for g in ["q", "alphadot", "qdot", "alphaddot"] {
            header.push(format!("{c}_{g}"));
        }
    }
    let mut writer = csv::Writer::from_path(path).map_err(|e| csv_error(path, e))?;
    writer
        .write_record(&header)
        .map_err(|e| csv_error(path, e))?;
    for (h, p) in transfer.iter().zip(points) {
        let mut row = vec![
            p.k.to_string(),
            p.krylov_iterations.to_string(),
            p.relative_defect.to_string(),
        ];
        for (c, _) in COEFFICIENTS {
            for z in [pick(&h.h_alpha, c), pick(&h.h_q, c), pick(&h.h_pitch, c)] {
                row.push(z.re.to_string());
                row.push(z.im.to_string());
            }
        }
        for m in [&p.pitch, &p.plunge] {
            let values = [
                [m.cl_in_phase, m.cl_damping, m.cl_amplitude, m.cl_phase_deg],
                [m.cd_in_phase, m.cd_damping, m.cd_amplitude, m.cd_phase_deg],
                [m.cm_in_phase, m.cm_damping, m.cm_amplitude, m.cm_phase_deg],
            ];
            row.extend(values.iter().flatten().map(f64::to_string));
        }
        let s = &p.separated;
        let values = [
            [s.cl_q, s.cl_alphadot, s.cl_qdot, s.cl_alphaddot],
            [s.cd_q, s.cd_alphadot, s.cd_qdot, s.cd_alphaddot],
            [s.cm_q, s.cm_alphadot, s.cm_qdot, s.cm_alphaddot],
        ];
        row.extend(values.iter().flatten().map(f64::to_string));
        writer.write_record(&row).map_err(|e| csv_error(path, e))?;
    }
    writer.flush().map_err(|e| io_error(path, e))
}

/// Highest k at which the Taylor model is drawn: above it its `k^2` term swamps the chart.
const TAYLOR_PLOT_K_MAX: f64 = 0.1;

/// `frequency_response.png`: in-phase and damping derivatives of Cl and Cm against log10 k,
/// pitch and plunge, with the Taylor model of the steady tangents.
fn plot(
    path: &Path,
    points: &[FrequencyPoint],
    taylor: Option<&StabilityDerivatives>,
    time_domain: &[TimeDomainPoint],
) -> Result<(), OutputError> {
    type Read = fn(&MotionDerivatives) -> f64;
    type Measured = fn(&TimeDomainPoint) -> f64;
    let panels: [(&str, Coefficient, bool, Read, Read, Measured); 4] = [
        (
            "Cl in-phase",
            Coefficient::Cl,
            false,
            |m| m.cl_in_phase,
            |m| m.cl_in_phase,
            |p| p.cl_in_phase,
        ),
        (
            "Cl damping",
            Coefficient::Cl,
            true,
            |m| m.cl_damping,
            |m| m.cl_damping,
            |p| p.cl_damping,
        ),
        (
            "Cm in-phase",
            Coefficient::Cm,
            false,
            |m| m.cm_in_phase,
            |m| m.cm_in_phase,
            |p| p.cm_in_phase,
        ),
        (
            "Cm damping",
            Coefficient::Cm,
            true,
            |m| m.cm_damping,
            |m| m.cm_damping,
            |p| p.cm_damping,
        ),
    ];
    let x = |k: f64| k.log10();
    let charts: Vec<Chart> = panels
        .iter()
        .map(|(title, c, damping, pitch, plunge, measured)| {
            let mut series = vec![
                Series::new(
                    "pitch, frequency domain",
                    points.iter().map(|p| (x(p.k), pitch(&p.pitch))).collect(),
                    SeriesStyle::LineMarkers,
                ),
                Series::new(
                    "plunge, frequency domain",
                    points.iter().map(|p| (x(p.k), plunge(&p.plunge))).collect(),
                    SeriesStyle::LineMarkers,
                ),
            ];
            if let Some(d) = taylor {
                let g = |p| d.get(*c, p);
                let model = |k: f64, pitching: bool| match (damping, pitching) {
                    (true, true) => g(Parameter::AlphaDot) + g(Parameter::Q),
                    (true, false) => g(Parameter::AlphaDot),
                    (false, true) => {
                        g(Parameter::Alpha) - k * k * (g(Parameter::AlphaDdot) + g(Parameter::QDot))
                    }
                    (false, false) => g(Parameter::Alpha) - k * k * g(Parameter::AlphaDdot),
                };
                for (label, pitching) in [("pitch, Taylor", true), ("plunge, Taylor", false)] {
                    series.push(Series::new(
                        format!("{label} (k <= {TAYLOR_PLOT_K_MAX})"),
                        points
                            .iter()
                            .filter(|p| p.k <= TAYLOR_PLOT_K_MAX)
                            .map(|p| (x(p.k), model(p.k, pitching)))
                            .collect(),
                        SeriesStyle::Line,
                    ));
                }
            }
            for (label, kind) in [
                ("pitch, time-domain CFD", HarmonicKind::Pitch),
                ("plunge, time-domain CFD", HarmonicKind::Plunge),
            ] {
                let marked: Vec<(f64, f64)> = time_domain
                    .iter()
                    .filter(|p| p.motion == kind)
                    .map(|p| (x(p.k), measured(p)))
                    .collect();
                if !marked.is_empty() {
                    series.push(Series::new(label, marked, SeriesStyle::Markers));
                }
            }
            Chart {
                title: (*title).to_owned(),
                x_label: "log10 k".to_owned(),
                y_label: if *damping {
                    "Im H / k".to_owned()
                } else {
                    "Re H, per rad".to_owned()
                },
                series,
                ..Chart::default()
            }
        })
        .collect();
    save_png(path, &charts, 2)
}

/// The linear model of a harmonic motion from the frequency-domain response at its own k:
/// `C(t) = C0 + alpha1 Im(H e^{i w t})` for `alpha = alpha0 + alpha1 sin(w t)`, with `C0` the
/// steady loads at `alpha0` and `H` the pitching or plunging transfer function; and the same
/// with the static remainder of the steady points about `alpha0`
/// ([`HarmonicModel::history_with_static_curve`]).
pub struct HarmonicModel {
    /// Steady loads at the mean angle.
    pub steady: ForceCoefficients<f64>,
    /// The steady derivatives of the loads to alpha at the mean angle, per radian.
    pub steady_alpha: ForceCoefficients<f64>,
    /// The transfer functions at the motion's k.
    pub transfer: TransferFunctions,
    /// The derivatives at the motion's k, as a frequency-response run reports them.
    pub point: FrequencyPoint,
    /// The steady flow at `alpha0 +- alpha1` and `alpha0 +- alpha1 / 2`.
    pub static_curve: Vec<StaticPoint>,
    /// The static remainders `[c2, c3]` of Cl, Cd, Cm fitted to `static_curve`.
    pub static_remainder: [[f64; 2]; 3],
    /// Amplitude, radians.
    pub alpha1: f64,
    /// Angular frequency, solver units.
    pub omega: f64,
}

impl HarmonicModel {
    /// The linear parts `alpha1 Im(H e^{i w t})` of Cl and Cm at times `t`, pitching
    /// (`q = alpha_dot`) or plunging (`q = 0`).
    fn linear(&self, pitching: bool, t: &[f64]) -> [Vec<f64>; 2] {
        let h = if pitching {
            self.transfer.h_pitch
        } else {
            self.transfer.h_alpha
        };
        [h.cl, h.cm].map(|h| {
            t.iter()
                .map(|&t| TransferFunctions::harmonic(h, self.alpha1, self.omega, t))
                .collect()
        })
    }

    /// Both histories at times `t`, pitching or plunging.
    pub fn histories(&self, pitching: bool, t: &[f64]) -> HarmonicHistory {
        HarmonicHistory {
            linear: self.history(pitching, t),
            with_static_curve: self.history_with_static_curve(pitching, t),
        }
    }

    /// Cl and Cm of the linear model at times `t`, pitching or plunging.
    pub fn history(&self, pitching: bool, t: &[f64]) -> [Vec<f64>; 2] {
        let [cl, cm] = self.linear(pitching, t);
        let shift = |c0: f64, v: Vec<f64>| v.into_iter().map(|x| c0 + x).collect();
        [shift(self.steady.cl, cl), shift(self.steady.cm, cm)]
    }

    /// Cl and Cm of the linear model plus the static remainder `N(u_e)` of the effective
    /// angle `u_e = L_Cl / Cl_alpha`, `L_Cl` the linear part of the lift, as the lag model
    /// carries it (docs/rom.md, the static curve).
    pub fn history_with_static_curve(&self, pitching: bool, t: &[f64]) -> [Vec<f64>; 2] {
        let [cl, cm] = self.linear(pitching, t);
        let with_remainder = |c0: f64, ci: usize, linear: &[f64]| {
            linear
                .iter()
                .zip(&cl)
                .map(|(x, lift)| {
                    let u_e = lift / self.steady_alpha.cl;
                    c0 + x + static_remainder(self.static_remainder[ci], u_e)
                })
                .collect()
        };
        [
            with_remainder(self.steady.cl, 0, &cl),
            with_remainder(self.steady.cm, 2, &cm),
        ]
    }
}

/// The harmonic model of `law` on `disc`: the steady flow at its mean angle (its history in
/// `out_dir`) and the frequency-domain response at its k.
pub fn harmonic_model(
    scenario: &Scenario,
    disc: &Discretisation,
    law: &crate::scenario::HarmonicMotion,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<HarmonicModel, DriverError> {
    let t0 = Instant::now();
    std::fs::create_dir_all(out_dir).map_err(|e| io_error(out_dir, e))?;
    let base = steady_base(scenario, disc.clone(), law.alpha0_deg, out_dir, options)?;
    let mut analysis =
        FrequencyAnalysis::new(&base, FrequencySettings::default(), FarFieldLift::Current);
    let (transfer, krylov_iterations, relative_defect) =
        analysis.at(&base, law.k, TimeSymbol::Continuous);
    let steady = base.solver.current_coefficients();
    let static_curve = static_curve(
        scenario,
        disc,
        &[-1.0, -0.5, 0.5, 1.0].map(|f| law.alpha0_deg + f * law.alpha1_deg),
        options,
    )?;
    let points: Vec<(f64, [f64; 3])> = static_curve
        .iter()
        .map(|p| (p.alpha_deg, [p.cl, p.cd, p.cm]))
        .collect();
    let a = analysis.steady_alpha;
    let static_remainder = fit_static_remainders(
        law.alpha0_deg,
        [steady.cl, steady.cd, steady.cm],
        [a.cl, a.cd, a.cm],
        &points,
    );
    let point = FrequencyPoint {
        k: law.k,
        pitch: transfer.pitch(),
        plunge: transfer.plunge(),
        separated: transfer.separated(analysis.steady_alpha),
        krylov_iterations,
        relative_defect,
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok(HarmonicModel {
        steady,
        steady_alpha: analysis.steady_alpha,
        transfer,
        point,
        static_curve,
        static_remainder,
        alpha1: law.alpha1_deg.to_radians(),
        omega: law.omega(scenario.flow.mach),
    })
}
