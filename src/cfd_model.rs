//! The CFD behind the [`AeroModel`] interface: BDF2 dual time stepping of the Euler equations
//! in the body frame ([`Bdf2`]), started from a converged steady flow.

use crate::aero_model::{AeroError, AeroLoads, AeroModel};
use crate::kinematics::Kinematics;
use crate::sensitivity::tangent::TangentFields;
use crate::time::{Bdf2, DualTimeSettings, Sensitivities, SteadySolver, StepReport};

/// A conservative state, one `[rho, rho u, rho v, rho E]` per cell.
type State = Vec<[f64; 4]>;

/// The time levels a step starts from: flow now and before, and the tangents likewise. All
/// the state of the CFD between steps: restoring them repeats the steps that followed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimeLevels {
    state: State,
    previous: State,
    tangents: Option<(TangentFields, Option<TangentFields>)>,
}

/// The flow solver as an aerodynamic model.
pub struct CfdModel {
    bdf2: Bdf2,
    settings: DualTimeSettings,
    /// The time levels before the last step, to take it again.
    before_last_step: Option<TimeLevels>,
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

    /// Carries the tangents along (sensitivities on): each step's loads then hold the
    /// stability derivatives.
    pub fn with_sensitivities(mut self, sensitivities: Sensitivities) -> Self {
        self.bdf2 = self.bdf2.with_sensitivities(sensitivities);
        self
    }

    /// The time integrator, holding the flow.
    pub fn bdf2(&self) -> &Bdf2 {
        &self.bdf2
    }

    /// What the last step did (inner iterations and convergence).
    pub fn last_report(&self) -> Option<&StepReport> {
        self.last_report.as_ref()
    }

    /// Has the next step start as one restored to the current time levels would
    /// ([`Bdf2::renew_jacobian`]): called where the levels are saved.
    pub fn renew_jacobian(&mut self) {
        self.bdf2.renew_jacobian();
    }

    /// The time levels the next step starts from.
    pub fn time_levels(&self) -> TimeLevels {
        TimeLevels {
            state: self.bdf2.solver().state().to_vec(),
            previous: self.bdf2.previous_state().to_vec(),
            tangents: self
                .bdf2
                .sensitivities()
                .map(|s| (s.current().clone(), s.previous().cloned())),
        }
    }

    /// Puts back saved time levels (the solver is rebuilt from a copy, as a restart would, so
    /// the next step is the step a fresh run from those levels would take). Nothing is left
    /// to undo.
    pub fn restore(&mut self, levels: TimeLevels) {
        let solver = self.bdf2.solver().clone();
        let sensitivities = self.bdf2.take_sensitivities();
        let mut bdf2 = Bdf2::resume(solver, &levels.state, &levels.previous, self.settings);
        if let (Some(mut s), Some((current, previous))) = (sensitivities, levels.tangents) {
            s.restore(current, previous);
            bdf2 = bdf2.with_sensitivities(s);
        }
        self.bdf2 = bdf2;
        self.before_last_step = None;
    }
}

impl AeroModel for CfdModel {
    fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<AeroLoads, AeroError> {
        let before = self.time_levels();
        let report = self.bdf2.step(kin, dt)?;
        self.before_last_step = Some(before);
        self.last_report = Some(report);
        Ok(AeroLoads {
            coefficients: report.coefficients,
            derivatives: report.tangents.map(|t| t.derivatives(kin.v)),
        })
    }

    /// Restores the two time levels from before the last step ([`CfdModel::restore`]).
    fn undo_step(&mut self) -> Result<(), AeroError> {
        let Some(levels) = self.before_last_step.take() else {
            return Err(AeroError::NoStepToUndo("the CFD"));
        };
        self.restore(levels);
        Ok(())
    }
}
