//! One point of a database: the steady flow (from the free stream, or from the converged flow
//! of its continuation parent), then, if it converged, the frequency-domain derivatives at
//! every k of the sweep. Its `summary.json` is written last and atomically, so a point whose
//! summary exists is complete and a killed run leaves at most a partial `history.csv`.

use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::DatabaseError;
use super::plan::{Plan, PlannedPoint};
use crate::driver::frequency::{FrequencyAnalysis, FrequencyPoint, SteadyBase};
use crate::driver::{build_discretisation, build_grid, steady_settings};
use crate::flow::Discretisation;
use crate::kinematics::Kinematics;
use crate::output::summary::SteadyDerivatives;
use crate::output::toml_float;
use crate::time::{SolverError, StallWatch, SteadySolver};

/// The result file of a point.
pub const SUMMARY_FILE: &str = "summary.json";

/// The converged flow of a point, the start of its continuation children.
pub const STATE_FILE: &str = "state.bin";

/// The steady derivatives `H(0)` of a converged point and its frequency-domain derivatives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointDerivatives {
    /// `H_alpha(0)` and `H_q(0)` of the three coefficients.
    #[serde(flatten)]
    pub steady: SteadyDerivatives,
    /// One entry per k of the sweep, increasing: pitch and plunge in-phase and damping
    /// derivatives and the derivatives separated at that k.
    pub frequency: Vec<FrequencyPoint>,
}

/// What a point produced (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// Index in the plan.
    pub index: usize,
    /// Free-stream Mach number.
    pub mach: f64,
    /// Angle of attack, degrees.
    pub alpha_deg: f64,
    /// The point its steady flow started from, `None` for the free stream.
    pub seeded_from: Option<usize>,
    /// Why the steady iteration stopped on a non-physical state, if it did (then there are
    /// no loads).
    pub diverged: Option<String>,
    /// Steady Cl (absent if diverged).
    pub cl: Option<f64>,
    /// Steady Cd.
    pub cd: Option<f64>,
    /// Steady Cm about the pivot.
    pub cm: Option<f64>,
    /// Orders of magnitude the density residual dropped from the first iteration.
    pub residual_drop_orders: f64,
    /// Steady iterations.
    pub iterations: usize,
    /// Whether the steady flow reached the scenario's residual drop; only then are the
    /// derivatives computed.
    pub converged: bool,
    /// The derivatives of a converged point.
    pub derivatives: Option<PointDerivatives>,
    /// Wall-clock seconds of the steady flow.
    pub steady_seconds: f64,
    /// Wall-clock seconds of the whole point.
    pub wall_seconds: f64,
}

impl PointResult {
    /// The point's result, if it is complete. A file that does not parse, is not UTF-8, or
    /// holds a converged point without its loads or derivatives is
    /// [`DatabaseError::Corrupt`], naming the file.
    pub fn load(point_dir: &Path) -> Result<Option<Self>, DatabaseError> {
        let path = point_dir.join(SUMMARY_FILE);
        let damaged = |what: String| {
            DatabaseError::Corrupt(format!(
                "{}: {what}; remove it to rerun the point",
                path.display()
            ))
        };
        let bytes = match std::fs::read(&path) {
            Ok(bytes) => bytes,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(DatabaseError::io(&path, e)),
        };
        let result: Self = serde_json::from_slice(&bytes).map_err(|e| damaged(e.to_string()))?;
        let loads = [result.cl, result.cd, result.cm];
        if result.converged && (loads.contains(&None) || result.derivatives.is_none()) {
            return Err(damaged(
                "a converged point without its loads (cl, cd, cm) or derivatives".to_owned(),
            ));
        }
        Ok(Some(result))
    }
}

/// A converged flow, as written to [`STATE_FILE`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlowState {
    /// The point it is the flow of (its index in the plan), its Mach number and angle of
    /// attack, degrees: read back, a state of another point or database is refused.
    pub point: (usize, f64, f64),
    /// The CFL number its last iteration was stable at: a point continued from it starts
    /// there instead of at `solver.cfl` (measured: 11 to 12 iterations instead of 26 on the
    /// coarse grid, docs/database.md).
    pub cfl: f64,
    /// The conservative state per cell.
    pub state: Vec<[f64; 4]>,
}

/// Reads the converged flow the complete point `planned` left for its children in its folder
/// `point_dir`. A missing file, one that does not parse, the flow of another point, or a
/// non-finite state is [`DatabaseError::Corrupt`], naming the file: the children would
/// otherwise start cold, or from a flow that is not their parent's, without a word.
pub fn load_state(point_dir: &Path, planned: &PlannedPoint) -> Result<FlowState, DatabaseError> {
    let path = point_dir.join(STATE_FILE);
    let damaged = |what: String| {
        DatabaseError::Corrupt(format!(
            "{}: {what}; the points continued from it start there: remove the point's folder \
             to rerun it",
            path.display()
        ))
    };
    let bytes = std::fs::read(&path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => damaged("missing beside a converged summary.json".into()),
        _ => DatabaseError::io(&path, e),
    })?;
    let state: FlowState = postcard::from_bytes(&bytes).map_err(|e| damaged(e.to_string()))?;
    let (index, mach, alpha_deg) = state.point;
    if (index, mach, alpha_deg) != (planned.index, planned.mach, planned.alpha_deg) {
        return Err(damaged(format!(
            "the flow of point {index} (M = {}, alpha = {} deg), not of this point {} (M = {}, \
             alpha = {} deg)",
            toml_float(mach),
            toml_float(alpha_deg),
            planned.index,
            toml_float(planned.mach),
            toml_float(planned.alpha_deg)
        )));
    }
    let finite = state.cfl.is_finite() && state.cfl > 0.0;
    if !finite || state.state.iter().flatten().any(|x| !x.is_finite()) {
        return Err(damaged(
            "a CFL number or a state that is not a finite number".into(),
        ));
    }
    Ok(state)
}

/// Runs point `index` of `plan` in its folder under `dir`, starting from `seed` (the
/// parent's converged flow) if given; writes its state (if converged and some point continues
/// from it) and then its summary. Returns the result and the converged flow.
pub fn run_point(
    plan: &Plan,
    dir: &Path,
    index: usize,
    seed: Option<&FlowState>,
) -> Result<(PointResult, Option<FlowState>), DatabaseError> {
    let start = Instant::now();
    let point_dir = plan.point_dir(dir, index);
    std::fs::create_dir_all(&point_dir).map_err(|e| DatabaseError::io(&point_dir, e))?;
    let scenario = plan.scenario(index)?;
    let config = scenario
        .frequency_response
        .clone()
        .expect("a database point has sweep.k as its [frequency_response]");
    let grid = build_grid(&scenario)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(scenario.solver.threads)
        .build()
        .map_err(|e| DatabaseError::io(&point_dir, std::io::Error::other(e)))?;
    let planned = &plan.points[index];
    let mut result = PointResult {
        index,
        mach: planned.mach,
        alpha_deg: planned.alpha_deg,
        seeded_from: seed.and(planned.parent),
        diverged: None,
        cl: None,
        cd: None,
        cm: None,
        residual_drop_orders: 0.0,
        iterations: 0,
        converged: false,
        derivatives: None,
        steady_seconds: 0.0,
        wall_seconds: 0.0,
    };
    let state = pool.install(|| -> Result<Option<FlowState>, DatabaseError> {
        let disc = build_discretisation(&scenario, &grid);
        let disc_copy = disc.clone();
        let kin = Kinematics::steady(scenario.flow.mach, scenario.flow.alpha_deg.to_radians());
        let mut solver = SteadySolver::new(disc, kin, steady_settings(&scenario));
        // A continued point measures its drop from the free-stream residual of its own
        // conditions, as a cold start does, so that both stop at the same residual.
        if let Some(seed) = seed.filter(|seed| seed.state.len() != solver.state().len()) {
            let parent = plan.point_dir(dir, seed.point.0).join(STATE_FILE);
            return Err(DatabaseError::Corrupt(format!(
                "{}: a flow of {} cells, the grid of point {index} has {}: a state of another \
                 database; remove the point's folder to rerun it",
                parent.display(),
                seed.state.len(),
                solver.state().len()
            )));
        }
        let reference = seed.map(|seed| {
            let reference = free_stream_residual(solver.discretisation(), &kin);
            solver.set_state(&seed.state);
            solver.set_cfl(seed.cfl);
            reference
        });
        let mut steady = converge(&mut solver, &point_dir, reference)?;
        if !steady.converged && seed.is_some() {
            // The continued start failed where the free stream may not: start over cold. On
            // 300 x 100 a start from the neighbour 2 deg away at its CFL stalled at 4.4 to
            // 4.8 orders in every continued point of the reference sweep (docs/database.md).
            solver = SteadySolver::new(disc_copy, kin, steady_settings(&scenario));
            result.seeded_from = None;
            steady = converge(&mut solver, &point_dir, None)?;
        }
        result.iterations = steady.iterations;
        result.residual_drop_orders = steady.drop_orders;
        if let Some(error) = steady.diverged {
            result.diverged = Some(error);
            return Ok(None);
        }
        let coefficients = solver.current_coefficients();
        result.cl = Some(coefficients.cl);
        result.cd = Some(coefficients.cd);
        result.cm = Some(coefficients.cm);
        result.converged = steady.converged;
        result.steady_seconds = start.elapsed().as_secs_f64();
        if !result.converged {
            return Ok(None);
        }
        let base = SteadyBase {
            iterations: steady.iterations,
            drop_orders: steady.drop_orders,
            converged: true,
            solver,
        };
        let mut analysis = FrequencyAnalysis::new(&base, config.settings(), config.far_field_lift);
        let mut frequency = Vec::with_capacity(plan.k.len());
        for &k in &plan.k {
            frequency.push(analysis.point(&base, k, config.symbol()).0);
        }
        let (a, q) = (analysis.steady_alpha, analysis.steady_q);
        result.derivatives = Some(PointDerivatives {
            steady: SteadyDerivatives::new(a, q),
            frequency,
        });
        Ok(Some(FlowState {
            point: (index, planned.mach, planned.alpha_deg),
            cfl: steady.cfl,
            state: base.solver.state().to_vec(),
        }))
    })?;
    let has_children = plan.points.iter().any(|p| p.parent == Some(index));
    if let Some(state) = state.as_ref().filter(|_| has_children) {
        let bytes = postcard::to_allocvec(state).expect("a flow state serializes");
        super::write_atomically(&point_dir.join(STATE_FILE), &bytes)?;
    }
    result.wall_seconds = start.elapsed().as_secs_f64();
    let text = serde_json::to_string_pretty(&result).expect("a point result serializes");
    super::write_atomically(&point_dir.join(SUMMARY_FILE), text.as_bytes())?;
    Ok((result, state))
}

/// Runs the points of one line in order, skipping those already complete (their flow, read
/// back, starts their children). A parent that did not converge gives its children the free
/// stream. `done` is told of every point, skipped or run.
pub fn run_line(
    plan: &Plan,
    dir: &Path,
    line: &[usize],
    done: &(dyn Fn(&PointResult, bool) + Sync),
) -> Result<(), DatabaseError> {
    let mut states: Vec<(usize, FlowState)> = Vec::new();
    for &index in line {
        let seed = plan.points[index]
            .parent
            .and_then(|parent| states.iter().find(|(i, _)| *i == parent))
            .map(|(_, state)| state);
        let point_dir = plan.point_dir(dir, index);
        let (result, state, skipped) = match PointResult::load(&point_dir)? {
            Some(result) => {
                let needed =
                    result.converged && plan.points.iter().any(|p| p.parent == Some(index));
                let state = if needed {
                    Some(load_state(&point_dir, &plan.points[index])?)
                } else {
                    None
                };
                (result, state, true)
            }
            None => {
                let (result, state) = run_point(plan, dir, index, seed)?;
                (result, state, false)
            }
        };
        if let Some(state) = state {
            states.push((index, state));
        }
        done(&result, skipped);
    }
    Ok(())
}

/// How a point's steady iteration ended.
struct SteadyOutcome {
    iterations: usize,
    cfl: f64,
    drop_orders: f64,
    converged: bool,
    diverged: Option<String>,
}

/// One row of a point's `history.csv`.
#[derive(Serialize)]
struct HistoryRow {
    iteration: usize,
    res_density: f64,
    drop_orders: f64,
    cfl: f64,
    krylov_iterations: usize,
    cl: f64,
    cd: f64,
    cm: f64,
}

/// Iterates the steady flow until its density residual has dropped the scenario's orders
/// below `reference` (without one, below the first iteration's: the solver's own measure)
/// or the iteration limit, writing `history.csv` into `point_dir`.
fn converge(
    solver: &mut SteadySolver,
    point_dir: &Path,
    reference: Option<f64>,
) -> Result<SteadyOutcome, DatabaseError> {
    let path = point_dir.join("history.csv");
    let csv_error = |e: csv::Error| DatabaseError::io(&path, std::io::Error::other(e));
    let mut history = csv::Writer::from_path(&path).map_err(csv_error)?;
    let settings = *solver.settings();
    let mut outcome = SteadyOutcome {
        iterations: 0,
        cfl: 0.0,
        drop_orders: 0.0,
        converged: false,
        diverged: None,
    };
    // A point that stalls (a shock's limit cycle, a linear solve too weak for the grid) stops
    // as the steady runs do, flagged not converged, instead of running to the limit.
    let mut stall = StallWatch::new(&settings);
    loop {
        let report = match solver.iterate() {
            Ok(report) => report,
            Err(error @ SolverError::Diverged { iteration, .. }) => {
                outcome.iterations = iteration;
                outcome.diverged = Some(error.to_string());
                break;
            }
        };
        outcome.iterations = report.iteration;
        outcome.cfl = report.cfl;
        outcome.drop_orders =
            reference.map_or(report.drop_orders, |r| (r / report.residual[0]).log10());
        history
            .serialize(HistoryRow {
                iteration: report.iteration,
                res_density: report.residual[0],
                drop_orders: outcome.drop_orders,
                cfl: report.cfl,
                krylov_iterations: report.krylov_iterations,
                cl: report.coefficients.cl,
                cd: report.coefficients.cd,
                cm: report.coefficients.cm,
            })
            .map_err(csv_error)?;
        outcome.converged = outcome.drop_orders >= settings.residual_drop_orders;
        let stalled = stall.observe(&report, outcome.drop_orders).is_some()
            && !solver.back_off_cfl(&mut stall);
        if outcome.converged || stalled || report.iteration >= settings.max_iterations {
            break;
        }
    }
    history.flush().map_err(|e| DatabaseError::io(&path, e))?;
    Ok(outcome)
}

/// RMS of the density residual per unit area of the free stream of `kin`: what a cold
/// start's first iteration measures its drop from.
fn free_stream_residual(disc: &Discretisation, kin: &Kinematics<f64>) -> f64 {
    let state = disc.free_stream(kin);
    let mut workspace = disc.workspace();
    let mut res = vec![[0.0; 4]; state.len()];
    disc.residual(&state, kin, &mut workspace, &mut res);
    let area = &disc.metrics.area;
    let sum: f64 = res
        .iter()
        .zip(area)
        .map(|(r, a)| (r[0] / a) * (r[0] / a))
        .sum();
    (sum / res.len() as f64).sqrt()
}
