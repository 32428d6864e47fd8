//! The interface from motion back to aerodynamics (docs/design.md section 2): given the kinematics
//! at the end of a step, advance and return the loads. The CFD and the reduced-order model
//! both implement it, so a driver does not know which one it flies with.

use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::sensitivity::StabilityDerivatives;
use crate::time::SolverError;

/// Why an aerodynamic model could not take or undo a step.
#[derive(Debug, thiserror::Error)]
pub enum AeroError {
    /// The flow solver failed.
    #[error(transparent)]
    Flow(#[from] SolverError),
    /// The kinematics or the step are outside what the model accepts.
    #[error("{0}")]
    Input(String),
    /// A monitor needs the live derivatives, and the model it watches returned none.
    #[error(
        "the reduced-order monitor needs the live derivatives: this aerodynamic model returned \
         none (turn the sensitivities on)"
    )]
    NoDerivatives,
    /// A saved lag state does not fit the model (an FMU state restored into another model).
    #[error("the lag states saved ({saved}) do not match the model's roots ({roots})")]
    StateMismatch {
        /// States per function saved.
        saved: usize,
        /// Roots per function of the model.
        roots: usize,
    },
    /// There is no step to undo, or the model cannot undo one.
    #[error("{0}: no step to undo")]
    NoStepToUndo(&'static str),
}

/// Loads at one instant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AeroLoads {
    /// Cl, Cd, Cm about the pivot.
    pub coefficients: ForceCoefficients<f64>,
    /// The stability derivatives at that instant, where the model computes them.
    pub derivatives: Option<StabilityDerivatives>,
}

/// An aerodynamic model advanced one time step at a time by a driver that owns the loop.
pub trait AeroModel {
    /// Advances by `dt` to the instant at which the body has the kinematics `kin`, and returns
    /// the loads there.
    fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<AeroLoads, AeroError>;

    /// Returns the model to its state before the last [`step`](AeroModel::step), so that a
    /// coupled driver can take the step again with corrected kinematics (sub-iterations). One
    /// level only. Models that cannot return an error, the default.
    fn undo_step(&mut self) -> Result<(), AeroError> {
        Err(AeroError::NoStepToUndo(
            "this aerodynamic model cannot repeat a step",
        ))
    }
}
