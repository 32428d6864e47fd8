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
use crate::time::steady::{PhysicalTime, SolverError, SteadySolver};

/// Settings of the inner iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualTimeSettings {
    /// Largest number of pseudo-time iterations per physical step; default 30.
    pub inner_iterations: usize,
    /// Orders of magnitude the inner residual must drop per step; default 4.
    pub inner_drop_orders: f64,
}

impl Default for DualTimeSettings {
    fn default() -> Self {
        Self {
            inner_iterations: 30,
            inner_drop_orders: 4.0,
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
}

/// BDF2 dual time stepping of the flow.
pub struct Bdf2 {
    solver: SteadySolver,
    /// The state one step earlier; empty before the first step.
    previous: Vec<[f64; 4]>,
    settings: DualTimeSettings,
}

impl Bdf2 {
    /// Starts from the current state of `solver` (normally a converged steady flow); the
    /// first step is an implicit Euler step, which keeps the scheme second order whatever
    /// `dU/dt` is at the start.
    pub fn new(solver: SteadySolver, settings: DualTimeSettings) -> Self {
        Self {
            solver,
            previous: Vec::new(),
            settings,
        }
    }

    /// Starts from a saved pair of time levels (a restart).
    pub fn resume(
        mut solver: SteadySolver,
        state: &[[f64; 4]],
        previous: &[[f64; 4]],
        settings: DualTimeSettings,
    ) -> Self {
        solver.set_state(state);
        Self {
            solver,
            previous: previous.to_vec(),
            settings,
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
        let mut report = StepReport {
            coefficients: self.solver.coefficients(),
            inner_iterations: 0,
            inner_drop_orders: 0.0,
            krylov_iterations: 0,
        };
        // The inner convergence is measured on all four equations together: a change of
        // the kinematics first unbalances the momentum, not the mass.
        let mut first = None;
        for _ in 0..self.settings.inner_iterations {
            let it = self.solver.iterate()?;
            let norm = it.residual.iter().map(|r| r * r).sum::<f64>().sqrt();
            let first = *first.get_or_insert(norm);
            report.inner_iterations += 1;
            report.krylov_iterations += it.krylov_iterations;
            report.inner_drop_orders = (first / norm).log10();
            if report.inner_drop_orders >= self.settings.inner_drop_orders {
                break;
            }
        }
        self.previous = current;
        report.coefficients = self.solver.current_coefficients();
        Ok(report)
    }
}
