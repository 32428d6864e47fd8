//! Aerodynamic loads as results: force and moment coefficients and surface pressure points.
//! The force integral that computes them from a flow state is [`crate::flow::forces`].

use crate::scalar::Real;

/// Lift, drag and pitching-moment coefficients.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForceCoefficients<T> {
    /// Lift coefficient.
    pub cl: T,
    /// Drag coefficient (pressure drag; spurious entropy drag in inviscid flow).
    pub cd: T,
    /// Pitching-moment coefficient about the pivot, positive nose up.
    pub cm: T,
}

impl<T: Real> ForceCoefficients<T> {
    /// The real parts.
    pub fn value(&self) -> ForceCoefficients<f64> {
        ForceCoefficients {
            cl: self.cl.value(),
            cd: self.cd.value(),
            cm: self.cm.value(),
        }
    }
}

/// One wall face's pressure coefficient.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SurfacePoint {
    /// Face centre x, chords.
    pub x: f64,
    /// Face centre y, chords.
    pub y: f64,
    /// Pressure coefficient `(p - p_inf) / q_inf`.
    pub cp: f64,
}
