//! Implicit dual time stepping: BDF2 in physical time, the Newton-GMRES / LU-SGS pseudo-time
//! iteration of [`SteadySolver`] for the inner problems.
//!
//! Each physical step solves `area (3 U^(n+1) - 4 U^n + U^(n-1)) / (2 dt) + R(U^(n+1)) = 0`
//! with the kinematics of `t^(n+1)`, iterating in pseudo time until the inner residual (the
//! norm over all four equations) has
//! dropped by the requested orders or the iteration limit is reached, always from the largest
//! pseudo-time CFL number and from the predictor `2 U^n - U^(n-1)`. The first step is an
//! implicit Euler step: its one local error of order `dt^2` keeps the run second order.

use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::sensitivity::tangent::{TangentFields, TangentReport, TangentSolver, TangentTime};
use crate::time::steady::{PhysicalTime, SolverError, SteadySolver};

/// Settings of the inner iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualTimeSettings {
    /// Largest number of pseudo-time iterations per physical step, counting the last one, which
    /// only evaluates the residual that meets the drop; default 30.
    pub inner_iterations: usize,
    /// Orders of magnitude the inner residual must drop per step; default 3. On a 150 x 50
    /// forced-pitching run, stopping at 3 instead of 4 orders moved Cl by 3e-7 and Cm by 1.5e-5
    /// of their amplitudes, far below the time-step error, for a fifth fewer inner iterations.
    pub inner_drop_orders: f64,
}

impl Default for DualTimeSettings {
    fn default() -> Self {
        Self {
            inner_iterations: 30,
            inner_drop_orders: 3.0,
        }
    }
}

/// What one physical time step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Force coefficients at the end of the step.
    pub coefficients: ForceCoefficients<f64>,
    /// Pseudo-time iterations used.
    pub inner_iterations: usize,
    /// Orders of magnitude the inner residual dropped.
    pub inner_drop_orders: f64,
    /// GMRES iterations summed over the inner iterations.
    pub krylov_iterations: usize,
    /// The tangent solve at the end of the step, when sensitivities are on.
    pub tangents: Option<TangentReport>,
}

/// The tangents carried along with the flow: the same BDF2 (BDF1 first step) applied to the
/// tangent equations, solved once the flow of the step has converged.
pub struct Sensitivities {
    solver: TangentSolver,
    current: TangentFields,
    previous: Option<TangentFields>,
}

impl Sensitivities {
    /// Tangents starting from `initial` (normally the steady tangents of the start).
    pub fn new(solver: TangentSolver, initial: TangentFields) -> Self {
        Self {
            solver,
            current: initial,
            previous: None,
        }
    }

    /// Tangents resumed from two saved time levels.
    pub fn resume(solver: TangentSolver, current: TangentFields, previous: TangentFields) -> Self {
        Self {
            solver,
            current,
            previous: Some(previous),
        }
    }

    /// The tangents at the current time level.
    pub fn current(&self) -> &TangentFields {
        &self.current
    }

    /// The tangents one step earlier (`None` before the first step).
    pub fn previous(&self) -> Option<&TangentFields> {
        self.previous.as_ref()
    }

    /// Puts back two saved time levels (to take a step again).
    pub fn restore(&mut self, current: TangentFields, previous: Option<TangentFields>) {
        self.current = current;
        self.previous = previous;
    }

    /// Advances the tangents to the converged flow of `flow` at `kin`, preconditioned by the
    /// flow's block Jacobian of the step where it sweeps as the tangents' settings ask.
    fn step(&mut self, flow: &mut SteadySolver, kin: &Kinematics, dt: f64) -> TangentReport {
        let (coefficient, history, mut guess) = match &self.previous {
            None => (
                1.0 / dt,
                self.current.clone().map(|v| scaled(&v, -1.0 / dt)),
                self.current.clone(),
            ),
            Some(previous) => (
                1.5 / dt,
                std::array::from_fn(|g| {
                    combine(&self.current[g], -2.0 / dt, &previous[g], 0.5 / dt)
                }),
                std::array::from_fn(|g| combine(&self.current[g], 2.0, &previous[g], -1.0)),
            ),
        };
        let time = TangentTime {
            coefficient,
            history,
        };
        let relaxation = self.solver.settings().relaxation;
        let (flow, jacobian) = flow.with_block_jacobian();
        let report = self.solver.solve(
            flow,
            kin,
            Some(&time),
            jacobian.filter(|j| j.relaxation() == relaxation),
            &mut guess,
        );
        self.previous = Some(std::mem::replace(&mut self.current, guess));
        report
    }
}

fn scaled(v: &[[f64; 4]], s: f64) -> Vec<[f64; 4]> {
    v.iter().map(|x| x.map(|y| s * y)).collect()
}

/// `a x + b y`.
fn combine(x: &[[f64; 4]], a: f64, y: &[[f64; 4]], b: f64) -> Vec<[f64; 4]> {
    x.iter()
        .zip(y)
        .map(|(x, y)| std::array::from_fn(|c| a * x[c] + b * y[c]))
        .collect()
}

/// Time steps one assembly of the flow's block Jacobian preconditions, counting the step that
/// assembles it. The state moves little over a few steps, and an assembly costs as much as
/// five GMRES iterations: on the reference pitching case (`cargo bench --bench unsteady --
/// 128`) 4 steps took a period from 26.6 and 24.4 s to 23.0 and 22.7 s, with 27.1 GMRES
/// iterations per step against 27.0 (docs/results.md section 4.3).
const STEPS_PER_JACOBIAN: usize = 4;

/// BDF2 dual time stepping of the flow.
pub struct Bdf2 {
    solver: SteadySolver,
    /// The state one step earlier; empty before the first step.
    previous: Vec<[f64; 4]>,
    settings: DualTimeSettings,
    sensitivities: Option<Sensitivities>,
    /// The steps preconditioned by the flow's block Jacobian so far and the physical-time
    /// coefficient it was assembled with; `None` until the next step assembles one. A
    /// restart starts with `None`, and so does the step after [`Bdf2::renew_jacobian`]: a run
    /// renewed where it saves its state repeats exactly when resumed from that state.
    jacobian_age: Option<(usize, f64)>,
}

impl Bdf2 {
    /// Starts from the current state of `solver` (normally a converged steady flow); the
    /// first step is an implicit Euler step, which keeps the scheme second order whatever
    /// `dU/dt` is at the start.
    pub fn new(mut solver: SteadySolver, settings: DualTimeSettings) -> Self {
        solver.drop_coarse_levels();
        Self {
            solver,
            previous: Vec::new(),
            settings,
            sensitivities: None,
            jacobian_age: None,
        }
    }

    /// Has the next step assemble the flow's block Jacobian afresh, as a run resumed from the
    /// current time levels would: called where the state is saved (a checkpoint, an FMU
    /// state), so that the resumed run repeats the uninterrupted one.
    pub fn renew_jacobian(&mut self) {
        self.jacobian_age = None;
    }

    /// Carries the tangents along with the flow from now on.
    pub fn with_sensitivities(mut self, sensitivities: Sensitivities) -> Self {
        self.sensitivities = Some(sensitivities);
        self
    }

    /// The tangents, when carried.
    pub fn sensitivities(&self) -> Option<&Sensitivities> {
        self.sensitivities.as_ref()
    }

    /// The tangents, when carried, to restore them.
    pub fn sensitivities_mut(&mut self) -> Option<&mut Sensitivities> {
        self.sensitivities.as_mut()
    }

    /// Takes the carried tangents out (to move them to another integrator).
    pub fn take_sensitivities(&mut self) -> Option<Sensitivities> {
        self.sensitivities.take()
    }

    /// Starts from a saved pair of time levels (a restart).
    pub fn resume(
        mut solver: SteadySolver,
        state: &[[f64; 4]],
        previous: &[[f64; 4]],
        settings: DualTimeSettings,
    ) -> Self {
        solver.drop_coarse_levels();
        solver.set_state(state);
        Self {
            solver,
            previous: previous.to_vec(),
            settings,
            sensitivities: None,
            jacobian_age: None,
        }
    }

    /// The pseudo-time solver, holding the current state.
    pub fn solver(&self) -> &SteadySolver {
        &self.solver
    }

    /// The state one step before the current one (empty before the first step).
    pub fn previous_state(&self) -> &[[f64; 4]] {
        &self.previous
    }

    /// Advances the flow by `dt` to the time at which the body has the kinematics `kin`.
    pub fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<StepReport, SolverError> {
        let current = self.solver.state().to_vec();
        let (coefficient, history) = if self.previous.is_empty() {
            let history = current.iter().map(|u| u.map(|x| -x / dt)).collect();
            (1.0 / dt, history)
        } else {
            let history = current
                .iter()
                .zip(&self.previous)
                .map(|(u, p)| std::array::from_fn(|q| (-4.0 * u[q] + p[q]) / (2.0 * dt)))
                .collect();
            // Second-order predictor: the inner iteration starts from 2 U^n - U^(n-1).
            let predicted: Vec<[f64; 4]> = current
                .iter()
                .zip(&self.previous)
                .map(|(u, p)| std::array::from_fn(|q| 2.0 * u[q] - p[q]))
                .collect();
            self.solver.set_state(&predicted);
            (1.5 / dt, history)
        };
        self.solver.set_kinematics(*kin);
        // Every step starts its pseudo-time iteration alike, so a run resumed from a
        // checkpoint repeats the uninterrupted one.
        self.solver.set_cfl(self.solver.settings().cfl_max);
        self.solver.set_physical_time(Some(PhysicalTime {
            coefficient,
            history,
        }));
        if self
            .jacobian_age
            .is_some_and(|(steps, c)| steps < STEPS_PER_JACOBIAN && c == coefficient)
        {
            self.solver.keep_block_jacobian();
        }
        let assemblies = self.solver.jacobian_assemblies();
        let mut report = StepReport {
            coefficients: self.solver.coefficients(),
            inner_iterations: 0,
            inner_drop_orders: 0.0,
            krylov_iterations: 0,
            tangents: None,
        };
        // The inner convergence is measured on all four equations together: a change of
        // the kinematics first unbalances the momentum, not the mass.
        // The step ends on the first state whose residual meets the drop, without a linear
        // solve for it.
        let mut first = None;
        let target = self.settings.inner_drop_orders;
        for _ in 0..self.settings.inner_iterations {
            let mut drop = 0.0;
            let (it, converged) = self.solver.iterate_unless(|it| {
                let norm = it.residual.iter().map(|r| r * r).sum::<f64>().sqrt();
                drop = (*first.get_or_insert(norm) / norm).log10();
                drop >= target
            })?;
            report.inner_iterations += 1;
            report.krylov_iterations += it.krylov_iterations;
            report.inner_drop_orders = drop;
            if converged {
                break;
            }
        }
        self.jacobian_age = if self.solver.jacobian_assemblies() > assemblies {
            Some((1, coefficient))
        } else {
            self.jacobian_age.map(|(steps, c)| (steps + 1, c))
        };
        self.previous = current;
        report.coefficients = self.solver.current_coefficients();
        if let Some(s) = &mut self.sensitivities {
            report.tangents = Some(s.step(&mut self.solver, kin, dt));
        }
        Ok(report)
    }
}
