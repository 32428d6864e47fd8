//! Aerodynamic loads: force and moment coefficients and surface pressure, by integration of
//! the wall pressure, in the conventions of DESIGN.md section 3.
//!
//! `F = -sum (p_w - p_inf) n ds` over the wall faces (n out of the body), `Cl = F . n_L / q_inf`,
//! `Cd = F . w / q_inf` with `w = (cos a, sin a)`, `n_L = (-sin a, cos a)`, and
//! `Cm = -M_z / q_inf` about the pivot, positive nose up (x points aft). Chord 1, `q_inf = M^2/2`.

use crate::flow::residual::Discretisation;
use crate::kinematics::Kinematics;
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

/// Force coefficients from the wall pressures of the wall faces.
pub fn force_coefficients<T: Real>(
    disc: &Discretisation,
    wall_pressure: &[T],
    kin: &Kinematics<T>,
) -> ForceCoefficients<T> {
    let p_inf = disc.gas.p_inf();
    let m = &disc.metrics;
    let mut fx = T::cst(0.0);
    let mut fy = T::cst(0.0);
    let mut mz = T::cst(0.0);
    for ((n, c), p) in m.j_normal.iter().zip(&m.j_face_centre).zip(wall_pressure) {
        let dp = *p - p_inf;
        let (dfx, dfy) = (-dp * n[0], -dp * n[1]);
        fx += dfx;
        fy += dfy;
        mz += dfy * (c[0] - disc.pivot[0]) - dfx * (c[1] - disc.pivot[1]);
    }
    let q_inf = 0.5 * kin.v * kin.v;
    let (s, c) = kin.alpha.sin_cos();
    ForceCoefficients {
        cl: (fy * c - fx * s) / q_inf,
        cd: (fx * c + fy * s) / q_inf,
        cm: -mz / q_inf,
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

/// Surface pressure coefficients at the wall-face centres, in grid order (trailing edge,
/// lower surface, leading edge, upper surface).
pub fn surface_pressure(
    disc: &Discretisation,
    wall_pressure: &[f64],
    mach: f64,
) -> Vec<SurfacePoint> {
    let q_inf = 0.5 * mach * mach;
    let p_inf = disc.gas.p_inf();
    (0..disc.ni())
        .map(|i| {
            let c = disc.metrics.j_face_centre[i];
            SurfacePoint {
                x: c[0],
                y: c[1],
                cp: (wall_pressure[i] - p_inf) / q_inf,
            }
        })
        .collect()
}
