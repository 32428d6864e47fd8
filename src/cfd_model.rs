//! The CFD behind the [`AeroModel`] interface: BDF2 dual time stepping of the Euler equations
//! in the body frame ([`Bdf2`]), started from a converged steady flow.

use crate::aero_model::{AeroLoads, AeroModel};
use crate::kinematics::Kinematics;
use crate::time::{Bdf2, DualTimeSettings, SteadySolver, StepReport};

/// A conservative state, one `[rho, rho u, rho v, rho E]` per cell.
type State = Vec<[f64; 4]>;

/// The flow solver as an aerodynamic model.
pub struct CfdModel {
    bdf2: Bdf2,
    settings: DualTimeSettings,
    /// The two time levels before the last step, to take it again.
    before_last_step: Option<(State, State)>,
    last_report: Option<StepReport>,
}

impl CfdModel {
    /// Starts from the current state of `solver` (normally the converged steady flow at the
    /// initial kinematics).
    pub fn new(solver: SteadySolver, settings: DualTimeSettings) -> Self {
        Self {
            bdf2: Bdf2::new(solver, settings),
            settings,
            before_last_step: None,
            last_report: None,
        }
    }

    /// The time integrator, holding the flow.
    pub fn bdf2(&self) -> &Bdf2 {
        &self.bdf2
    }

    /// What the last step did (inner iterations and convergence).
    pub fn last_report(&self) -> Option<&StepReport> {
        self.last_report.as_ref()
    }
}

impl AeroModel for CfdModel {
    fn step(&mut self, kin: &Kinematics, dt: f64) -> anyhow::Result<AeroLoads> {
        let before = (
            self.bdf2.solver().state().to_vec(),
            self.bdf2.previous_state().to_vec(),
        );
        let report = self.bdf2.step(kin, dt)?;
        self.before_last_step = Some(before);
        self.last_report = Some(report);
        Ok(AeroLoads {
            coefficients: report.coefficients,
            derivatives: None,
        })
    }

    /// Restores the two time levels from before the last step (the solver is rebuilt from a
    /// copy, as a restart would, so the repeated step is the step a fresh run would take).
    fn undo_step(&mut self) -> anyhow::Result<()> {
        let Some((state, previous)) = self.before_last_step.take() else {
            anyhow::bail!("no step to undo");
        };
        let solver = self.bdf2.solver().clone();
        self.bdf2 = Bdf2::resume(solver, &state, &previous, self.settings);
        Ok(())
    }
}
