//! The smooth-ODE plant: the equations of [`section`](super::section) integrated by
//! `ode_solvers`' Dormand-Prince 8(5,3) (Dop853), one adaptive integration per macro step with
//! the load ramp of that step held in the system.
//!
//! `ode_solvers` has no single-step interface and brings its own `nalgebra`, so each step
//! builds a solver over `ode_solvers::Vector4` and integrates in local time from 0 to `dt`
//! (integrating from `t` to `t + dt` in global time invites an extra step from rounding),
//! reading the state at the end from the sparse output (the accepted steps).
//!
//! The system is made autonomous, with the local time as a fifth state `tau' = 1`: Dop853 of
//! `ode_solvers` 0.6.2 evaluates its twelfth stage at `t` instead of `t + h` (its `c_12` is 0,
//! Hairer's is 1), which is harmless when the right-hand side does not depend on `t` but
//! wrong when it does (`y' = cos t` stalls in steps of 1e-4 and stops as "stiff"), and the
//! load ramp makes it depend on time.
//! With the tolerances below the wind-off spring-mass-damper is reproduced to about 1e-11 at
//! any step size, so with aerodynamics the accuracy is that of the loads, not of the plant.
//!
//! Stops are perfectly inelastic, resolved at the macro step: a step that ends beyond a stop
//! ends on it, with the pitch rate into the stop removed.

use ode_solvers::{Dop853, OutputType, System, Vector5};

use super::section::{Section, SectionLoads, SectionState};
use super::{Plant, PlantError, check_finite};

/// Relative tolerance of each Dop853 integration.
const RTOL: f64 = 1e-12;
/// Absolute tolerance of each Dop853 integration (radians, chords and their rates).
const ATOL: f64 = 1e-14;

/// The ODE backend: a [`Section`] and its state.
#[derive(Debug, Clone)]
pub struct OdePlant {
    section: Section,
    state: SectionState,
}

impl OdePlant {
    /// Starts `section` at `state`.
    pub fn new(section: Section, state: SectionState) -> Self {
        Self { section, state }
    }
}

/// The first-order system `y = (h, theta, h_dot, theta_dot, tau)` over one step of length
/// `dt`, `tau` the local time.
struct StepEquations<'a> {
    section: &'a Section,
    start: SectionLoads,
    end: SectionLoads,
    dt: f64,
}

impl System<f64, Vector5<f64>> for StepEquations<'_> {
    fn system(&self, _t: f64, y: &Vector5<f64>, dy: &mut Vector5<f64>) {
        let loads = self.start.lerp(&self.end, y[4] / self.dt);
        let [h_ddot, theta_ddot] = self.section.acceleration(&from_vector(y), &loads);
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = h_ddot;
        dy[3] = theta_ddot;
        dy[4] = 1.0;
    }
}

/// The state at local time 0.
fn to_vector(s: &SectionState) -> Vector5<f64> {
    Vector5::new(s.h, s.theta, s.h_dot, s.theta_dot, 0.0)
}

fn from_vector(y: &Vector5<f64>) -> SectionState {
    SectionState {
        h: y[0],
        theta: y[1],
        h_dot: y[2],
        theta_dot: y[3],
    }
}

impl Plant for OdePlant {
    fn section(&self) -> &Section {
        &self.section
    }

    fn state(&self) -> SectionState {
        self.state
    }

    fn set_state(&mut self, state: &SectionState) {
        self.state = *state;
    }

    fn step(
        &mut self,
        start: &SectionLoads,
        end: &SectionLoads,
        dt: f64,
    ) -> Result<(), PlantError> {
        let equations = StepEquations {
            section: &self.section,
            start: *start,
            end: *end,
            dt,
        };
        let mut solver = Dop853::new(equations, 0.0, dt, dt, to_vector(&self.state), RTOL, ATOL);
        // Sparse output records each accepted step, the last one at `dt` exactly; the dense
        // output interpolates and may leave the end point out.
        solver.set_output(OutputType::Sparse);
        let failure = |time: f64, message: String| PlantError::Integration { time, message };
        solver
            .integrate()
            .map_err(|e| failure(0.0, e.to_string()))?;
        let reached = solver.x_out().last().copied().unwrap_or(0.0);
        let y = match solver.y_out().last() {
            Some(y) if (reached - dt).abs() <= 1e-12 * dt => *y,
            _ => {
                return Err(failure(
                    reached,
                    "the integration stopped short of the step's end".into(),
                ));
            }
        };
        let mut state = check_finite(from_vector(&y))?;
        if let Some([low, high]) = self.section.stops {
            if state.theta < low {
                state.theta = low;
                state.theta_dot = state.theta_dot.max(0.0);
            } else if state.theta > high {
                state.theta = high;
                state.theta_dot = state.theta_dot.min(0.0);
            }
        }
        self.state = state;
        Ok(())
    }
}
