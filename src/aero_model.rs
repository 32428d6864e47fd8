//! The interface from motion back to aerodynamics (docs/design.md section 2): given the kinematics
//! at the end of a step, advance and return the loads. The CFD and the reduced-order model
//! both implement it, so a driver does not know which one it flies with.

use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::sensitivity::StabilityDerivatives;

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
    fn step(&mut self, kin: &Kinematics, dt: f64) -> anyhow::Result<AeroLoads>;

    /// Returns the model to its state before the last [`step`](AeroModel::step), so that a
    /// coupled driver can take the step again with corrected kinematics (sub-iterations). One
    /// level only. Models that cannot return an error, the default.
    fn undo_step(&mut self) -> anyhow::Result<()> {
        anyhow::bail!("this aerodynamic model cannot repeat a step")
    }
}
