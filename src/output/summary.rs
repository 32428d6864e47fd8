//! The records `summary.json` files share, written by the runs and read back by whoever builds
//! on them (a model from a run, a database from its points): one definition each, so a
//! writer and its reader cannot drift apart.

use serde::{Deserialize, Serialize};

use crate::loads::ForceCoefficients;

/// The steady flow a run converged: its case, conditions, grid and loads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyRecord {
    /// Scenario name.
    pub case: String,
    /// Free-stream Mach number.
    pub mach: f64,
    /// Angle of attack of the steady state, degrees.
    pub alpha_deg: f64,
    /// Cells around the body.
    pub ni: usize,
    /// Cells outward.
    pub nj: usize,
    /// Steady lift coefficient.
    pub cl: f64,
    /// Steady drag coefficient (spurious, numerical, in inviscid subsonic flow).
    pub cd: f64,
    /// Steady pitching-moment coefficient about the pivot, positive nose up.
    pub cm: f64,
}

/// The steady derivatives `H(0)` of the frequency-domain tangents: per radian of alpha and
/// per `q c/(2V)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyDerivatives {
    /// `Cl_alpha`.
    pub cl_alpha: f64,
    /// `Cd_alpha`.
    pub cd_alpha: f64,
    /// `Cm_alpha`.
    pub cm_alpha: f64,
    /// `Cl_q`.
    pub cl_q: f64,
    /// `Cd_q`.
    pub cd_q: f64,
    /// `Cm_q`.
    pub cm_q: f64,
}

impl SteadyDerivatives {
    /// The derivatives to alpha and to `q^` of the three coefficients.
    pub fn new(alpha: ForceCoefficients<f64>, q: ForceCoefficients<f64>) -> Self {
        Self {
            cl_alpha: alpha.cl,
            cd_alpha: alpha.cd,
            cm_alpha: alpha.cm,
            cl_q: q.cl,
            cd_q: q.cd,
            cm_q: q.cm,
        }
    }
}
