//! Steady convergence: implicit LU-SGS with local time stepping.
//!
//! Each iteration solves `(D + L) D^-1 (D + U) dU = -R(U)` (Yoon and Jameson 1988), the
//! symmetric Gauss-Seidel factorisation of the implicit operator
//! `area/dt + dR/dU` linearised with a first-order Rusanov flux: off-diagonal blocks act as
//! `(A(U_nb) dU_nb - omega lambda dU_nb) / 2` with `A` the Euler flux Jacobian (applied by a
//! dual-number evaluation, no stored Jacobians) and the diagonal is the scalar `D = (sum_f lambda_f) (1/CFL + omega) / 2` with
//! `lambda_f = |u . n| + c |n|` the spectral radius of face f. It needs no matrix storage,
//! stays stable at any CFL, and its steady solution is that of the second-order residual.
//!
//! With `krylov_dimension > 0` each iteration is instead an inexact Newton step of pseudo-time
//! continuation, `(area/dt + dR/dU) dU = -R(U)`, solved by GMRES with the exact Jacobian-vector
//! product `dR/dU v = (R(U + e v) - R(U)) / e` (finite difference of the one residual), right
//! preconditioned by a symmetric Gauss-Seidel sweep of the first-order block Jacobian, line by
//! wall-normal line ([`Preconditioner::LineGaussSeidel`], the default) or cell by cell
//! ([`Preconditioner::BlockGaussSeidel`]), or by the LU-SGS sweeps above (Luo, Baum and Lohner
//! 1998).
//!
//! The same iteration converges the inner problems of dual time stepping: with a physical-time
//! term `area (c U + h)` added to the residual (BDF2: `c = 3/(2 dt)`,
//! `h = (-4 U^n + U^(n-1)) / (2 dt)`), see [`SteadySolver::set_physical_time`].
//!
//! Both cores: the grid is split into one block per thread (arcs of grid lines for the line
//! sweep, bands of grid rows otherwise); each block is swept on its own and the faces between
//! blocks are treated explicitly (block Jacobi between the blocks).

use std::convert::Infallible;

use num_dual::Dual64;
use rayon::prelude::*;

use crate::flow::flux::{euler_flux, face_length};
use crate::flow::jacobian::{BlockJacobian, Relaxation};
use crate::flow::reconstruction::Reconstruction;
use crate::flow::residual::{Discretisation, Workspace};
use crate::kinematics::Kinematics;
use crate::linalg::Gmres;
use crate::loads::ForceCoefficients;
use crate::sensitivity::tangent::LinearisedFlow;

/// Largest relative drop of density or pressure in any cell in one iteration; a larger one
/// damps the whole increment ([`SteadySolver::iterate`]). Measured on NACA 0012 at M = 0.8,
/// alpha = 1.25 deg (128 x 40, 150 x 50, 300 x 100) and M = 0.7, alpha = 2 deg (300 x 100),
/// where the undamped Newton step diverges: all converge with 0.2, 0.35 and 0.5, the last in
/// the fewest iterations or within three of them (docs/numerics.md).
const MAX_DROP: f64 = 0.5;

/// The CFL number a damped iteration cuts the CFL to at least.
const MIN_CFL: f64 = 0.1;

/// Iterations taken back in a row after which the iteration is given up as diverged: an
/// update that leaves a state that is not physical or a non-finite residual returns the
/// state to the one before it, and the step is solved again at a tenth of its CFL number.
const MAX_REJECTIONS: usize = 8;

/// Iterations of a steady solve at the largest CFL number that one assembly of the block
/// Jacobian preconditions. There the state moves little per iteration; on the steady
/// reference case, then preconditioned by the sweep alone, the iterations and GMRES
/// iterations stay the same (26 and 358) and the run takes 2.64 to 2.71 s against 2.80 to
/// 2.89 s reassembling every iteration (docs/results.md section 4.3).
const STEADY_ITERATIONS_PER_JACOBIAN: usize = 4;

/// Settings of the steady iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadySettings {
    /// CFL number of the first iteration; default 10.
    pub cfl: f64,
    /// Largest CFL number; default 5000.
    pub cfl_max: f64,
    /// Factor the CFL grows by per iteration; default 3 (with the V-cycle of
    /// `coarse_levels`, on the steady reference case 16 iterations to 10 orders against 22
    /// with 1.5, docs/results.md section 4.7).
    pub cfl_growth: f64,
    /// Iteration limit; default 5000.
    pub max_iterations: usize,
    /// Orders of magnitude the density residual must drop; default 10.
    pub residual_drop_orders: f64,
    /// Iterations at the largest CFL number without a further drop of
    /// [`STALL_PROGRESS_ORDERS`] after which the iteration counts as stalled: the first
    /// [`CFL_BACK_OFFS`] stalls lower the largest CFL number tenfold, the next stops; 0 never
    /// stops for a stall. Default 50.
    pub stall_iterations: usize,
    /// Iterations with first-order reconstruction before switching to MUSCL; default 0.
    pub first_order_iterations: usize,
    /// LU-SGS over-relaxation of the spectral radius, >= 1; default 1.
    pub omega: f64,
    /// Krylov vectors of the Newton-GMRES step; 0 makes each iteration one plain LU-SGS
    /// step. Default 20.
    pub krylov_dimension: usize,
    /// Relative residual (of `R / area`) the GMRES solve stops at (inexact Newton forcing
    /// term); default 0.1.
    pub krylov_tolerance: f64,
    /// The preconditioner (and, without Krylov vectors, the stationary iteration); default
    /// [`Preconditioner::LineGaussSeidel`].
    pub preconditioner: Preconditioner,
    /// Coarse levels of the multigrid V-cycle of the block Jacobian that preconditions a
    /// steady solve's GMRES, at most (0: the Gauss-Seidel sweep alone); default 2. Time steps,
    /// conditioned by their physical-time term, and iterations without GMRES take the sweep
    /// alone.
    pub coarse_levels: usize,
}

/// How the implicit operator is approximately inverted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Preconditioner {
    /// Symmetric line Gauss-Seidel with the exact first-order block Jacobian
    /// ([`BlockJacobian`]), assembled every iteration: each wall-normal grid line solved
    /// exactly.
    #[default]
    LineGaussSeidel,
    /// Symmetric point Gauss-Seidel with the same Jacobian.
    BlockGaussSeidel,
    /// LU-SGS: scalar diagonal, Rusanov off-diagonal blocks, no storage.
    LuSgs,
}

impl Preconditioner {
    /// The relaxation of the block Jacobian's sweep, if the preconditioner has one.
    pub fn relaxation(self) -> Option<Relaxation> {
        match self {
            Self::LineGaussSeidel => Some(Relaxation::Line),
            Self::BlockGaussSeidel => Some(Relaxation::Point),
            Self::LuSgs => None,
        }
    }
}

impl Default for SteadySettings {
    fn default() -> Self {
        Self {
            cfl: 10.0,
            cfl_max: 5000.0,
            cfl_growth: 3.0,
            max_iterations: 5000,
            residual_drop_orders: 10.0,
            stall_iterations: 50,
            first_order_iterations: 0,
            omega: 1.0,
            krylov_dimension: 20,
            krylov_tolerance: 0.1,
            preconditioner: Preconditioner::default(),
            coarse_levels: 2,
        }
    }
}

/// Failure of the steady iteration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// The update produced a non-physical or non-finite state.
    #[error(
        "diverged at iteration {iteration}: {what} in cell (i = {i}, j = {j}), also after \
         {MAX_REJECTIONS} retries at a tenth of the CFL number each; start gentler with a \
         smaller solver.cfl or solver.cfl_growth, or with solver.first_order_iterations"
    )]
    Diverged {
        /// The iteration.
        iteration: usize,
        /// Cell index around the body.
        i: usize,
        /// Cell index outward.
        j: usize,
        /// What went wrong (negative density, ...).
        what: &'static str,
    },
}

/// Why [`SteadySolver::try_converge`] stopped before convergence or the iteration limit.
#[derive(Debug)]
pub enum ConvergeError<E> {
    /// An iteration diverged.
    Solver(SolverError),
    /// The observer failed.
    Observer(E),
}

/// The residual drop, in orders, an iteration must add within
/// [`SteadySettings::stall_iterations`] iterations to count as progress.
pub const STALL_PROGRESS_ORDERS: f64 = 0.1;

/// Stalls that lower the largest CFL number tenfold before one stops a steady solve. A
/// Newton iteration can limit-cycle at the largest CFL number: at M 0.2, alpha 0 on 300 x 100
/// the density residual bounces at 4.7 orders at CFL 5000 and converges at 500 (docs/results.md
/// 5.8); a smaller pseudo-time step damps the cycle.
const CFL_BACK_OFFS: usize = 2;

/// Why [`SteadySolver::try_converge`] stopped iterating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// The residual dropped by the required orders.
    Converged,
    /// The residual stopped falling: no gain of [`STALL_PROGRESS_ORDERS`] over its best drop
    /// for [`SteadySettings::stall_iterations`] iterations at the largest CFL number (a limit
    /// cycle, or a floor of the linearisation).
    Stalled {
        /// The last iteration that made progress.
        since: usize,
        /// The best drop reached, orders.
        best_drop_orders: f64,
        /// Whether every iteration since used all the Newton step's Krylov vectors: the
        /// linear solve, not the flow, is what stalled.
        krylov_capped: bool,
    },
    /// The iteration limit came first.
    IterationLimit,
}

/// The stall rule of [`SteadySettings::stall_iterations`], told of one iteration at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallWatch {
    cfl_max: f64,
    window: usize,
    krylov_dimension: usize,
    best: f64,
    /// The iteration and best drop of the last progress; the CFL ramp counts as progress.
    mark: (usize, f64),
    krylov_capped: bool,
}

impl StallWatch {
    /// A watch for an iteration with `settings`.
    pub fn new(settings: &SteadySettings) -> Self {
        Self {
            cfl_max: settings.cfl_max,
            window: settings.stall_iterations,
            krylov_dimension: settings.krylov_dimension,
            best: f64::NEG_INFINITY,
            mark: (0, f64::NEG_INFINITY),
            krylov_capped: true,
        }
    }

    /// Watches on from `iteration` with the largest CFL number lowered to `cfl_max`.
    pub fn restart(&mut self, cfl_max: f64, iteration: usize) {
        self.cfl_max = cfl_max;
        self.mark = (iteration, self.best);
        self.krylov_capped = true;
    }

    /// Takes the iteration `report` with its residual drop `drop_orders` (measured against
    /// whatever reference the caller uses); returns [`Stop::Stalled`] once the iteration has
    /// stalled.
    pub fn observe(&mut self, report: &IterationReport, drop_orders: f64) -> Option<Stop> {
        self.best = self.best.max(drop_orders);
        if report.cfl < self.cfl_max || self.best >= self.mark.1 + STALL_PROGRESS_ORDERS {
            self.mark = (report.iteration, self.best);
            self.krylov_capped = true;
        } else {
            self.krylov_capped &=
                self.krylov_dimension > 0 && report.krylov_iterations >= self.krylov_dimension;
        }
        (self.window > 0 && report.iteration - self.mark.0 >= self.window).then_some(
            Stop::Stalled {
                since: self.mark.0,
                best_drop_orders: self.best,
                krylov_capped: self.krylov_capped,
            },
        )
    }
}

/// The end of a steady iteration: its last report and why it stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convergence {
    /// The last iteration.
    pub last: IterationReport,
    /// Why the iteration stopped.
    pub stop: Stop,
}

impl Convergence {
    /// Whether the required drop was reached.
    pub fn converged(&self) -> bool {
        self.stop == Stop::Converged
    }

    /// One phrase for a terminal line: empty when converged, else why not.
    pub fn shortfall(&self) -> String {
        match self.stop {
            Stop::Converged => String::new(),
            Stop::Stalled {
                since,
                best_drop_orders,
                krylov_capped,
            } => {
                let hint = if krylov_capped {
                    format!(
                        "; every Newton step since used all {} Krylov vectors: raise \
                         solver.krylov_dimension",
                        self.last.krylov_iterations
                    )
                } else {
                    String::new()
                };
                format!(
                    "NOT converged: stalled at {best_drop_orders:.2} orders, no gain of \
                     {STALL_PROGRESS_ORDERS} orders since iteration {since}{hint}"
                )
            }
            Stop::IterationLimit => format!(
                "NOT converged: iteration limit {} at {:.2} orders",
                self.last.iteration, self.last.drop_orders
            ),
        }
    }
}

/// What one iteration did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationReport {
    /// Iteration number, from 1.
    pub iteration: usize,
    /// RMS of `R / area` per equation (density, x and y momentum, energy) before the update.
    pub residual: [f64; 4],
    /// Orders of magnitude the density residual has dropped since the first iteration.
    pub drop_orders: f64,
    /// Force coefficients of the state before the update.
    pub coefficients: ForceCoefficients<f64>,
    /// CFL number used.
    pub cfl: f64,
    /// GMRES iterations of this step (0 for plain LU-SGS).
    pub krylov_iterations: usize,
}

/// LU-SGS pseudo-time iteration of one steady flow.
#[derive(Clone)]
pub struct SteadySolver {
    disc: Discretisation,
    target: Reconstruction,
    settings: SteadySettings,
    kinematics: Kinematics<f64>,
    physical_time: Option<PhysicalTime>,
    state: Vec<[f64; 4]>,
    res: Vec<[f64; 4]>,
    delta: Vec<[f64; 4]>,
    workspace: Workspace<f64>,
    newton: Option<NewtonKrylov>,
    jacobian: Option<BlockJacobian>,
    /// Whether the block Jacobian preconditions the current physical time step as it is:
    /// assembled within the step, or kept from an earlier one.
    jacobian_current: bool,
    /// Assemblies of the block Jacobian so far.
    jacobian_assemblies: usize,
    /// In a steady solve, the iterations the block Jacobian, assembled at the largest CFL
    /// number, has preconditioned; `None` when it was assembled otherwise.
    steady_jacobian_uses: Option<usize>,
    lambda_i: Vec<f64>,
    lambda_j: Vec<f64>,
    diagonal: Vec<f64>,
    time_term: Vec<f64>,
    iteration: usize,
    first_residual: Option<f64>,
    cfl: f64,
    /// The iteration before the last update, to return to if the update is taken back.
    accepted: Option<Accepted>,
    /// Iterations taken back since the last step that was kept.
    rejections: usize,
    /// How often a stall has lowered the largest CFL number ([`SteadySolver::back_off_cfl`]).
    cfl_back_offs: usize,
    /// Whether the last update was kept: it becomes a kept step once its residual is finite.
    updated: bool,
}

/// What [`SteadySolver`] keeps of the iteration before an update: its state and the CFL
/// number its step used.
#[derive(Debug, Clone)]
struct Accepted {
    state: Vec<[f64; 4]>,
    cfl: f64,
}

impl SteadySolver {
    /// A solver started from the undisturbed flow of the kinematics.
    pub fn new(
        disc: Discretisation,
        kinematics: Kinematics<f64>,
        settings: SteadySettings,
    ) -> Self {
        let n = disc.metrics.area.len();
        let (ni, nj) = (disc.ni(), disc.nj());
        let state = disc.free_stream(&kinematics);
        let workspace = disc.workspace();
        let target = disc.reconstruction;
        let newton = (settings.krylov_dimension > 0).then(|| NewtonKrylov {
            gmres: Gmres::new(4 * n, settings.krylov_dimension),
            perturbed: vec![[0.0; 4]; n],
            perturbed_res: vec![[0.0; 4]; n],
            workspace: disc.workspace(),
            rhs: vec![[0.0; 4]; n],
            pseudo_time: vec![0.0; n],
            area_weighted: vec![[0.0; 4]; n],
        });
        let jacobian = settings.preconditioner.relaxation().map(|r| {
            let mut jacobian =
                BlockJacobian::new(ni, nj, r).with_coarse_levels(settings.coarse_levels);
            // A Newton step's GMRES needs only a tenth of the defect gone: a cycle half as
            // costly pays for the few more iterations (docs/results.md section 4.8).
            jacobian.pre_smooth(false);
            jacobian
        });
        Self {
            newton,
            jacobian,
            disc,
            target,
            settings,
            kinematics,
            physical_time: None,
            jacobian_current: false,
            jacobian_assemblies: 0,
            steady_jacobian_uses: None,
            state,
            res: vec![[0.0; 4]; n],
            delta: vec![[0.0; 4]; n],
            workspace,
            lambda_i: vec![0.0; ni * nj],
            lambda_j: vec![0.0; ni * (nj + 1)],
            diagonal: vec![0.0; n],
            time_term: vec![0.0; n],
            iteration: 0,
            first_residual: None,
            cfl: settings.cfl,
            accepted: None,
            rejections: 0,
            cfl_back_offs: 0,
            updated: false,
        }
    }

    /// The discretisation.
    pub fn discretisation(&self) -> &Discretisation {
        &self.disc
    }

    /// The conservative state.
    pub fn state(&self) -> &[[f64; 4]] {
        &self.state
    }

    /// Replaces the conservative state (a restart).
    pub fn set_state(&mut self, state: &[[f64; 4]]) {
        self.state.copy_from_slice(state);
        self.steady_jacobian_uses = None;
        self.accepted = None;
    }

    /// The kinematics the residual is evaluated with.
    pub fn kinematics(&self) -> &Kinematics<f64> {
        &self.kinematics
    }

    /// Sets the kinematics of the next iterations.
    pub fn set_kinematics(&mut self, kinematics: Kinematics<f64>) {
        self.kinematics = kinematics;
        self.steady_jacobian_uses = None;
        self.accepted = None;
    }

    /// Adds the physical-time term `area (coefficient U + history)` to the residual of the
    /// next iterations (`None` for a steady problem), and restarts the residual-drop count.
    pub fn set_physical_time(&mut self, term: Option<PhysicalTime>) {
        self.physical_time = term;
        self.first_residual = None;
        self.jacobian_current = false;
        self.accepted = None;
    }

    /// Frees the coarse levels of the steady preconditioner's V-cycle: a solver that goes on
    /// to time steps, which sweep alone, does not use them.
    pub fn drop_coarse_levels(&mut self) {
        if let Some(jacobian) = &mut self.jacobian {
            jacobian.drop_coarse_levels();
        }
    }

    /// Lets the current physical time step keep the block Jacobian assembled in an earlier
    /// one, if there is one, instead of assembling its own at its first inner iteration.
    pub fn keep_block_jacobian(&mut self) {
        self.jacobian_current = self.jacobian_assemblies > 0;
    }

    /// Assemblies of the block Jacobian so far.
    pub fn jacobian_assemblies(&self) -> usize {
        self.jacobian_assemblies
    }

    /// The physical-time term in use.
    pub fn physical_time(&self) -> Option<&PhysicalTime> {
        self.physical_time.as_ref()
    }

    /// Force coefficients of the state last evaluated by the residual (the state before the
    /// last update).
    pub fn coefficients(&self) -> ForceCoefficients<f64> {
        self.workspace.coefficients
    }

    /// Force coefficients of the current state.
    pub fn current_coefficients(&self) -> ForceCoefficients<f64> {
        self.disc.coefficients(&self.state, &self.kinematics)
    }

    /// Wall pressures of the state last evaluated.
    pub fn wall_pressure(&self) -> &[f64] {
        &self.workspace.wall_pressure
    }

    /// Sets the CFL number of the next iteration (it then grows as the settings say).
    pub fn set_cfl(&mut self, cfl: f64) {
        self.cfl = cfl;
    }

    /// The pseudo- and physical-time term `area / dtau + c area` of each cell in the last
    /// iteration (the diagonal added to the block Jacobian).
    pub fn time_term(&self) -> &[f64] {
        &self.time_term
    }

    /// The discretisation, the state and the time term, borrowed together with the block
    /// Jacobian that preconditions the iteration, when it has one (within a time step, the one
    /// assembled at the step's first inner iteration).
    pub fn with_block_jacobian(&mut self) -> (LinearisedFlow<'_>, Option<&mut BlockJacobian>) {
        let flow = LinearisedFlow {
            disc: &self.disc,
            state: &self.state,
            time_term: &self.time_term,
        };
        (flow, self.jacobian.as_mut())
    }

    /// The discretisation, the state and the time term, for a tangent solve about them.
    pub fn linearised(&self) -> LinearisedFlow<'_> {
        LinearisedFlow {
            disc: &self.disc,
            state: &self.state,
            time_term: &self.time_term,
        }
    }

    /// The settings.
    pub fn settings(&self) -> &SteadySettings {
        &self.settings
    }

    /// Whether the residual has dropped by the required orders.
    pub fn converged(&self, report: &IterationReport) -> bool {
        report.drop_orders >= self.settings.residual_drop_orders
    }

    /// Iterates until the residual has dropped by `residual_drop_orders`, has stalled (see
    /// [`Stop::Stalled`]) or `max_iterations` iterations have run in all, telling `observe` of
    /// each iteration. A diverging iteration stops the loop with its error.
    pub fn converge(
        &mut self,
        mut observe: impl FnMut(&IterationReport),
    ) -> Result<Convergence, SolverError> {
        self.try_converge(|report| {
            observe(report);
            Ok::<(), Infallible>(())
        })
        .map_err(|error| match error {
            ConvergeError::Solver(error) => error,
            ConvergeError::Observer(never) => match never {},
        })
    }

    /// [`converge`](Self::converge) with an observer that can fail (one writing a history
    /// file): its error stops the loop after that iteration.
    pub fn try_converge<E>(
        &mut self,
        mut observe: impl FnMut(&IterationReport) -> Result<(), E>,
    ) -> Result<Convergence, ConvergeError<E>> {
        let mut watch = StallWatch::new(&self.settings);
        let target = self.settings.residual_drop_orders;
        loop {
            let (last, converged) = self
                .iterate_unless(|report| report.drop_orders >= target)
                .map_err(ConvergeError::Solver)?;
            observe(&last).map_err(ConvergeError::Observer)?;
            let stalled = watch.observe(&last, last.drop_orders);
            let stop = if converged {
                Stop::Converged
            } else if let Some(stall) = stalled {
                if self.back_off_cfl(&mut watch) {
                    continue;
                }
                stall
            } else if last.iteration >= self.settings.max_iterations {
                Stop::IterationLimit
            } else {
                continue;
            };
            return Ok(Convergence { last, stop });
        }
    }

    /// After a stall at the largest CFL number, lowers it tenfold, at most [`CFL_BACK_OFFS`]
    /// times in a solve, and restarts `watch` there; whether it did. Converging solves never
    /// come here.
    pub fn back_off_cfl(&mut self, watch: &mut StallWatch) -> bool {
        let lowered = self.settings.cfl_max / 10.0;
        if self.cfl_back_offs == CFL_BACK_OFFS || lowered < MIN_CFL {
            return false;
        }
        self.cfl_back_offs += 1;
        self.settings.cfl_max = lowered;
        self.cfl = self.cfl.min(lowered);
        watch.restart(lowered, self.iteration);
        true
    }

    /// Runs one iteration (LU-SGS, or Newton-GMRES with Krylov vectors). An increment that
    /// would drop a cell's density or pressure by more than `MAX_DROP` is scaled down to that,
    /// and the next CFL number cut by the same factor (at least tenfold less, not below
    /// `MIN_CFL`); an undamped one lets the CFL grow. An update that leaves a state that is
    /// not physical or a non-finite residual is taken back: the next iteration starts again
    /// from the state before it, at a tenth of its CFL number. `MAX_REJECTIONS` in a row
    /// are a divergence.
    pub fn iterate(&mut self) -> Result<IterationReport, SolverError> {
        self.iterate_unless(|_| false).map(|(report, _)| report)
    }

    /// Evaluates the residual and, unless `done` finds its report good enough, runs the rest
    /// of the iteration as [`SteadySolver::iterate`] does. Returns the report and whether
    /// `done` held; the state is then the one the report measured, and no linear solve is
    /// spent on a state already converged. An iteration of the first-order phase
    /// ([`SteadySettings::first_order_iterations`]) is never done: the first-order flow is
    /// not the solution asked for.
    pub fn iterate_unless(
        &mut self,
        done: impl FnOnce(&IterationReport) -> bool,
    ) -> Result<(IterationReport, bool), SolverError> {
        self.iteration += 1;
        let first_order = self.iteration <= self.settings.first_order_iterations;
        self.disc.reconstruction = if first_order {
            Reconstruction::FirstOrder
        } else {
            self.target
        };
        self.evaluate_residual();
        let mut residual = self.rms_residual();
        let finite = residual.iter().all(|r| r.is_finite());
        if finite && self.updated {
            self.rejections = 0;
        }
        if !finite {
            let k = self
                .res
                .iter()
                .position(|r| !r.iter().all(|x| x.is_finite()))
                .unwrap_or(0);
            self.reject(k, "non-finite residual")?;
            residual = self.rms_residual();
        }
        let first = *self.first_residual.get_or_insert(residual[0]);
        let mut report = IterationReport {
            iteration: self.iteration,
            residual,
            drop_orders: (first / residual[0]).log10(),
            coefficients: self.workspace.coefficients,
            cfl: self.cfl,
            krylov_iterations: 0,
        };
        if !first_order && done(&report) {
            return Ok((report, true));
        }
        match &mut self.accepted {
            Some(accepted) => {
                accepted.state.copy_from_slice(&self.state);
                accepted.cfl = self.cfl;
            }
            None => {
                self.accepted = Some(Accepted {
                    state: self.state.clone(),
                    cfl: self.cfl,
                })
            }
        }
        self.spectral_radii();
        if let Some(jacobian) = &mut self.jacobian {
            // Within a physical time step the preconditioner keeps the Jacobian of the step's
            // first inner iteration: the state moves little over the step's few inner
            // iterations and the physical-time term dominates the diagonal. On the reference
            // pitching case (cargo bench --bench unsteady -- 128) that takes a period from
            // 58.9 and 55.9 s to 47.6 and 43.7 s with the same 4.1 inner and 39.9 GMRES
            // iterations per step. A time step may also keep one from an earlier step
            // ([`SteadySolver::keep_block_jacobian`]). A steady solve reassembles every
            // iteration until the CFL number reaches its largest value, and then every few.
            let at_cfl_max = self.cfl == self.settings.cfl_max;
            let frozen = match self.physical_time {
                Some(_) => self.jacobian_current,
                None => {
                    at_cfl_max
                        && self
                            .steady_jacobian_uses
                            .is_some_and(|n| n < STEADY_ITERATIONS_PER_JACOBIAN)
                }
            };
            if frozen {
                if let Some(n) = &mut self.steady_jacobian_uses {
                    *n += 1;
                }
            } else {
                // At a CFL number of thousands a steady solve's system is nearly the steady
                // Newton system, whose smooth error the sweep alone damps slowly. With the
                // V-cycle over the whole ring of lines the steady reference case takes 16
                // Newton steps and 139 GMRES iterations (CFL growing by 3) against 26 and 358
                // (by 1.5) with the sweep (docs/results.md sections 4.7 and 4.8).
                let cycle = self.physical_time.is_none() && self.newton.is_some();
                jacobian.use_coarse_levels(cycle);
                jacobian.sweep_whole_ring(cycle && self.settings.coarse_levels > 0);
                jacobian.assemble(&self.disc, &self.state, &self.kinematics, &self.time_term);
                self.jacobian_current = true;
                self.jacobian_assemblies += 1;
                self.steady_jacobian_uses =
                    (self.physical_time.is_none() && at_cfl_max).then_some(1);
            }
        }
        report.krylov_iterations = self.solve_increment();
        match self.update() {
            // A damped step means the CFL outran what the linearisation holds: cut it by the
            // damping, else let it grow.
            Ok(relaxation) => {
                self.updated = true;
                self.cfl = if relaxation < 1.0 {
                    (self.cfl * relaxation.max(0.1)).max(MIN_CFL)
                } else {
                    (self.cfl * self.settings.cfl_growth).min(self.settings.cfl_max)
                };
            }
            Err((k, what)) => self.reject(k, what)?,
        }
        Ok((report, false))
    }

    /// The residual of the current state into `self.res` (with the physical-time term), and
    /// its wall pressure and loads into the workspace.
    fn evaluate_residual(&mut self) {
        self.disc.residual(
            &self.state,
            &self.kinematics,
            &mut self.workspace,
            &mut self.res,
        );
        if let Some(term) = &self.physical_time {
            term.add_to(&self.disc.metrics.area, &self.state, &mut self.res);
        }
    }

    /// Takes the last update back (the failure `what` in cell `k`): the state returns to the
    /// one before it, its residual is evaluated again and the CFL number falls to a tenth of
    /// the one that step used. A divergence once that has happened `MAX_REJECTIONS` times
    /// without a kept step between, when that step already used the smallest CFL number, or
    /// when there is no earlier state to return to.
    fn reject(&mut self, k: usize, what: &'static str) -> Result<(), SolverError> {
        self.rejections += 1;
        self.updated = false;
        let Some(accepted) = self
            .accepted
            .as_ref()
            .filter(|a| self.rejections <= MAX_REJECTIONS && a.cfl > MIN_CFL)
        else {
            return Err(self.diverged(k, what));
        };
        self.cfl = (accepted.cfl * 0.1).max(MIN_CFL);
        self.state.copy_from_slice(&accepted.state);
        self.steady_jacobian_uses = None;
        self.jacobian_current = false;
        self.evaluate_residual();
        Ok(())
    }

    fn diverged(&self, k: usize, what: &'static str) -> SolverError {
        let ni = self.disc.ni();
        SolverError::Diverged {
            iteration: self.iteration,
            i: k % ni,
            j: k / ni,
            what,
        }
    }

    /// RMS of `R / area` per equation. Row sums in parallel, added in row order, so the
    /// result (and with it every convergence decision) does not depend on thread scheduling:
    /// a resumed run repeats an uninterrupted one exactly.
    fn rms_residual(&self) -> [f64; 4] {
        let area = &self.disc.metrics.area;
        let ni = self.disc.ni();
        let rows: Vec<[f64; 4]> = self
            .res
            .par_chunks(ni)
            .zip(area.par_chunks(ni))
            .map(|(r, a)| {
                r.iter().zip(a).fold([0.0; 4], |s, (r, a)| {
                    std::array::from_fn(|k| s[k] + (r[k] / a) * (r[k] / a))
                })
            })
            .collect();
        let sum = rows
            .iter()
            .fold([0.0; 4], |s, r| std::array::from_fn(|k| s[k] + r[k]));
        let n = self.res.len() as f64;
        sum.map(|s| (s / n).sqrt())
    }

    /// Face spectral radii `|u . n| + c |n|` of the face-averaged state, and the diagonal.
    fn spectral_radii(&mut self) {
        let (ni, nj) = (self.disc.ni(), self.disc.nj());
        let gas = self.disc.gas;
        let m = &self.disc.metrics;
        let state = &self.state;
        let radius = |a: &[f64; 4], b: &[f64; 4], n: [f64; 2]| {
            let w: [f64; 4] = std::array::from_fn(|k| 0.5 * (a[k] + b[k]));
            let p = gas.primitive(&w);
            (p[1] * n[0] + p[2] * n[1]).abs() + gas.sound_speed(p[0], p[3]) * face_length(n)
        };
        self.lambda_i
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, lam)| {
                for i in 0..ni {
                    let a = &state[j * ni + (i + ni - 1) % ni];
                    let b = &state[j * ni + i];
                    lam[i] = radius(a, b, m.i_normal[j * ni + i]);
                }
            });
        self.lambda_j
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, lam)| {
                for i in 0..ni {
                    let below = &state[j.saturating_sub(1) * ni + i];
                    let above = &state[j.min(nj - 1) * ni + i];
                    lam[i] = radius(below, above, m.j_normal[j * ni + i]);
                }
            });
        // Pseudo-time term area/dtau = sum(lambda) / (2 CFL), plus the physical-time term.
        let (cfl, omega) = (self.cfl, self.settings.omega);
        let physical = self.physical_time.as_ref().map_or(0.0, |t| t.coefficient);
        let (lam_i, lam_j, area) = (&self.lambda_i, &self.lambda_j, &m.area);
        self.diagonal
            .par_chunks_mut(ni)
            .zip(self.time_term.par_chunks_mut(ni))
            .enumerate()
            .for_each(|(j, (d, t))| {
                for i in 0..ni {
                    let ip1 = (i + 1) % ni;
                    let k = j * ni + i;
                    let sum = lam_i[k] + lam_i[j * ni + ip1] + lam_j[k] + lam_j[k + ni];
                    t[i] = 0.5 * sum / cfl + physical * area[k];
                    d[i] = 0.5 * omega * sum + t[i];
                }
            });
    }

    /// The increment `dU` of this iteration, into `self.delta`; returns the GMRES iterations.
    fn solve_increment(&mut self) -> usize {
        let sweep = Sweep {
            disc: &self.disc,
            lambda_i: &self.lambda_i,
            lambda_j: &self.lambda_j,
            diagonal: &self.diagonal,
            omega: self.settings.omega,
        };
        let state = &self.state;
        let mut jacobian = self.jacobian.as_mut();
        let mut precondition_cells = |v: &[[f64; 4]], out: &mut [[f64; 4]]| match &mut jacobian {
            Some(j) => j.apply(v, out),
            None => sweep.apply(state, v, out),
        };
        let Some(nk) = self.newton.as_mut() else {
            let rhs: Vec<[f64; 4]> = self.res.iter().map(|r| r.map(|x| -x)).collect();
            precondition_cells(&rhs, &mut self.delta);
            return 0;
        };
        // GMRES minimises the 2-norm of `R / area`, the norm the iteration's convergence is
        // judged by: unscaled, the large far-field cells dominate, and a solve that meets its
        // tolerance can leave the residual of the thin wall cells as it was.
        let area = &self.disc.metrics.area;
        for ((b, r), a) in nk.rhs.iter_mut().zip(&self.res).zip(area) {
            *b = r.map(|x| -x / a);
        }
        let res = &self.res;
        let disc = &self.disc;
        let kinematics = &self.kinematics;
        let physical_time = self.physical_time.as_ref();
        // The residual difference below carries the physical-time term; add only the
        // pseudo-time part of the diagonal.
        let NewtonKrylov {
            gmres,
            perturbed,
            perturbed_res,
            workspace,
            rhs,
            pseudo_time,
            area_weighted,
        } = nk;
        let physical = physical_time.map_or(0.0, |t| t.coefficient);
        for ((p, t), a) in pseudo_time.iter_mut().zip(&self.time_term).zip(area) {
            *p = t - physical * a;
        }
        let pseudo_time = &*pseudo_time;
        let state_norm = state
            .as_flattened()
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        let apply = |v: &[f64], out: &mut [f64]| {
            let v = v.as_chunks::<4>().0;
            let v_norm = v.as_flattened().iter().map(|x| x * x).sum::<f64>().sqrt();
            let eps = if v_norm > 0.0 {
                1e-7 * (1.0 + state_norm) / v_norm
            } else {
                1.0
            };
            for ((p, u), dv) in perturbed.iter_mut().zip(state).zip(v) {
                *p = std::array::from_fn(|c| u[c] + eps * dv[c]);
            }
            disc.residual(perturbed, kinematics, workspace, perturbed_res);
            if let Some(term) = physical_time {
                term.add_to(area, perturbed, perturbed_res);
            }
            let out = out.as_chunks_mut::<4>().0;
            for k in 0..out.len() {
                for c in 0..4 {
                    let product = (perturbed_res[k][c] - res[k][c]) / eps;
                    out[k][c] = pseudo_time[k] / area[k] * v[k][c] + product / area[k];
                }
            }
        };
        let precondition = |v: &[f64], out: &mut [f64]| {
            for ((s, v), a) in area_weighted.iter_mut().zip(v.as_chunks::<4>().0).zip(area) {
                *s = v.map(|x| x * a);
            }
            precondition_cells(area_weighted, out.as_chunks_mut::<4>().0);
        };
        let report = gmres.solve(
            rhs.as_flattened(),
            self.delta.as_flattened_mut(),
            self.settings.krylov_tolerance,
            apply,
            precondition,
        );
        report.iterations
    }

    /// Adds the increment to the state, scaled by the largest factor in (0, 1] that keeps
    /// every cell's density and pressure above `1 - MAX_DROP` of their values, and returns
    /// the factor. Density is linear along the increment: its factor `r_rho` comes first.
    /// Along the step scaled by `r_rho` the density stays positive, so the pressure is concave
    /// there (the kinetic energy `|m|^2 / (2 rho)` is convex) and the chord from the old value
    /// to its value at `r_rho` bounds it from below. (The chord to the full step, used before,
    /// bounds nothing where the full step's density is negative: its pressure can then be any
    /// number, and at M = 0.8 the damped state came out with a negative pressure.) A
    /// non-finite increment, or a state that is not physical after all, fails with the first
    /// cell concerned; the state is then partly updated and the caller takes it back.
    fn update(&mut self) -> Result<f64, (usize, &'static str)> {
        let gas = self.disc.gas;
        if let Some(k) = self
            .delta
            .iter()
            .position(|du| !du.iter().all(|x| x.is_finite()))
        {
            return Err((k, "non-finite state"));
        }
        let relaxation = self
            .state
            .par_iter()
            .zip(self.delta.par_iter())
            .map(|(u, du)| {
                let old = gas.primitive(u);
                let density_floor = (1.0 - MAX_DROP) * old[0];
                let new_density = u[0] + du[0];
                let r = if new_density < density_floor {
                    MAX_DROP * old[0] / (old[0] - new_density)
                } else {
                    1.0
                };
                let p = gas.primitive(&std::array::from_fn(|c| u[c] + r * du[c]))[3];
                let pressure_floor = (1.0 - MAX_DROP) * old[3];
                if p < pressure_floor {
                    r * MAX_DROP * old[3] / (old[3] - p)
                } else {
                    r
                }
            })
            .reduce(|| 1.0, f64::min);
        let bad = self
            .state
            .par_iter_mut()
            .zip(self.delta.par_iter())
            .enumerate()
            .filter_map(|(k, (u, du))| {
                let new: [f64; 4] = std::array::from_fn(|c| u[c] + relaxation * du[c]);
                let w = gas.primitive(&new);
                if w[0] <= 0.0 {
                    Some((k, "negative density"))
                } else if w[3] <= 0.0 {
                    Some((k, "negative pressure"))
                } else {
                    *u = new;
                    None
                }
            })
            .min_by_key(|(k, _)| *k);
        match bad {
            Some(failure) => Err(failure),
            None => Ok(relaxation),
        }
    }
}

/// The physical-time term of dual time stepping, `area (coefficient U + history)` per cell.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalTime {
    /// Coefficient of the unknown state, e.g. `3 / (2 dt)` for BDF2.
    pub coefficient: f64,
    /// The part from earlier time levels, per cell, e.g. `(-4 U^n + U^(n-1)) / (2 dt)`.
    pub history: Vec<[f64; 4]>,
}

impl PhysicalTime {
    /// Adds `area (coefficient U + history)` to the residual `res` of `state`.
    fn add_to(&self, area: &[f64], state: &[[f64; 4]], res: &mut [[f64; 4]]) {
        let c = self.coefficient;
        res.par_iter_mut()
            .zip(state.par_iter())
            .zip(self.history.par_iter())
            .zip(area.par_iter())
            .for_each(|(((r, u), h), a)| {
                for q in 0..4 {
                    r[q] += a * (c * u[q] + h[q]);
                }
            });
    }
}

/// Read-only data of one LU-SGS sweep.
struct Sweep<'a> {
    disc: &'a Discretisation,
    lambda_i: &'a [f64],
    lambda_j: &'a [f64],
    diagonal: &'a [f64],
    omega: f64,
}

/// Buffers of the Newton-GMRES step.
#[derive(Clone)]
struct NewtonKrylov {
    gmres: Gmres,
    perturbed: Vec<[f64; 4]>,
    perturbed_res: Vec<[f64; 4]>,
    workspace: Workspace<f64>,
    rhs: Vec<[f64; 4]>,
    pseudo_time: Vec<f64>,
    /// `area v` of a vector `v` of the area-scaled system, for the preconditioner.
    area_weighted: Vec<[f64; 4]>,
}

impl Sweep<'_> {
    /// `delta = (D + U)^-1 D (D + L)^-1 rhs`, one block of rows per thread.
    fn apply(&self, state: &[[f64; 4]], rhs: &[[f64; 4]], delta: &mut [[f64; 4]]) {
        let ni = self.disc.ni();
        let nj = self.disc.nj();
        let blocks = rayon::current_num_threads().clamp(1, nj / 4);
        let rows_per_block = nj.div_ceil(blocks);
        delta
            .par_chunks_mut(rows_per_block * ni)
            .enumerate()
            .for_each(|(b, delta)| self.run(state, rhs, b * rows_per_block, delta));
    }

    /// `(A(U_nb) dU_nb - omega lambda dU_nb) / 2` for a neighbour state `u` and its increment,
    /// with `A = d(F . n)/dU` applied exactly by a dual evaluation of the Euler flux (so the
    /// sweep is linear, as a Krylov preconditioner must be).
    #[inline]
    fn off_diagonal(&self, u: &[f64; 4], du: &[f64; 4], n: [f64; 2], lambda: f64) -> [f64; 4] {
        let gas = &self.disc.gas;
        let seeded: [Dual64; 4] = std::array::from_fn(|k| Dual64::new(u[k], du[k]));
        let f = euler_flux(gas, &gas.primitive(&seeded), n);
        std::array::from_fn(|k| 0.5 * (f[k].eps - self.omega * lambda * du[k]))
    }

    /// Forward and backward sweeps over the rows `j0 ..` held in `delta`; neighbours outside
    /// the block contribute nothing.
    fn run(&self, state: &[[f64; 4]], rhs: &[[f64; 4]], j0: usize, delta: &mut [[f64; 4]]) {
        let ni = self.disc.ni();
        let rows = delta.len() / ni;
        let m = &self.disc.metrics;
        let neg = |n: [f64; 2]| [-n[0], -n[1]];
        let base = j0 * ni;
        // Forward sweep: lower neighbours are west (i-1, or none at i = 0), east at i = ni-1
        // (the periodic wrap), south (j-1).
        for jl in 0..rows {
            let j = j0 + jl;
            for i in 0..ni {
                let k = j * ni + i;
                let mut rhs = rhs[k];
                let mut subtract = |nb: usize, n: [f64; 2], lam: f64, delta: &[[f64; 4]]| {
                    let o = self.off_diagonal(&state[nb], &delta[nb - base], n, lam);
                    for c in 0..4 {
                        rhs[c] -= o[c];
                    }
                };
                if i > 0 {
                    subtract(k - 1, neg(m.i_normal[k]), self.lambda_i[k], delta);
                }
                if i == ni - 1 {
                    subtract(j * ni, m.i_normal[j * ni], self.lambda_i[j * ni], delta);
                }
                if jl > 0 {
                    subtract(k - ni, neg(m.j_normal[k]), self.lambda_j[k], delta);
                }
                let d = self.diagonal[k];
                delta[k - base] = rhs.map(|x| x / d);
            }
        }
        // Backward sweep: upper neighbours are east (i+1, not wrapping), west at i = 0 (the
        // wrap), north (j+1).
        for jl in (0..rows).rev() {
            let j = j0 + jl;
            for i in (0..ni).rev() {
                let k = j * ni + i;
                let mut sum = [0.0; 4];
                let mut add = |nb: usize, n: [f64; 2], lam: f64, delta: &[[f64; 4]]| {
                    let o = self.off_diagonal(&state[nb], &delta[nb - base], n, lam);
                    for c in 0..4 {
                        sum[c] += o[c];
                    }
                };
                if i + 1 < ni {
                    add(k + 1, m.i_normal[k + 1], self.lambda_i[k + 1], delta);
                }
                if i == 0 {
                    let w = j * ni + ni - 1;
                    add(w, neg(m.i_normal[k]), self.lambda_i[k], delta);
                }
                if jl + 1 < rows {
                    add(k + ni, m.j_normal[k + ni], self.lambda_j[k + ni], delta);
                }
                let d = self.diagonal[k];
                for c in 0..4 {
                    delta[k - base][c] -= sum[c] / d;
                }
            }
        }
    }
}
