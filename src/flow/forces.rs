//! The force integral: force and moment coefficients and surface pressure from the wall
//! pressure, in the conventions of docs/design.md section 3, written once for any [`Real`] scalar.
//!
//! `F = -sum (p_w - p_inf) n ds` over the wall faces (n out of the body), `Cl = F . n_L / q_inf`,
//! `Cd = F . w / q_inf` with `w = (cos a, sin a)`, `n_L = (-sin a, cos a)`, and
//! `Cm = -M_z / q_inf` about the pivot, positive nose up (x points aft). Chord 1, `q_inf = M^2/2`.

use crate::geometry::Metrics;
use crate::kinematics::Kinematics;
use crate::loads::{ForceCoefficients, SurfacePoint};
use crate::scalar::Real;

/// Force coefficients from the wall pressures of the wall faces.
pub fn force_coefficients<T: Real>(
    m: &Metrics,
    p_inf: f64,
    pivot: [f64; 2],
    wall_pressure: &[T],
    kin: &Kinematics<T>,
) -> ForceCoefficients<T> {
    let mut fx = T::cst(0.0);
    let mut fy = T::cst(0.0);
    let mut mz = T::cst(0.0);
    for ((n, c), p) in m.j_normal.iter().zip(&m.j_face_centre).zip(wall_pressure) {
        let dp = *p - p_inf;
        let (dfx, dfy) = (-dp * n[0], -dp * n[1]);
        fx += dfx;
        fy += dfy;
        mz += dfy * (c[0] - pivot[0]) - dfx * (c[1] - pivot[1]);
    }
    let q_inf = 0.5 * kin.v * kin.v;
    let (s, c) = kin.alpha.sin_cos();
    ForceCoefficients {
        cl: (fy * c - fx * s) / q_inf,
        cd: (fx * c + fy * s) / q_inf,
        cm: -mz / q_inf,
    }
}

/// Surface pressure coefficients at the wall-face centres, in grid order (trailing edge,
/// lower surface, leading edge, upper surface).
pub fn surface_pressure(
    m: &Metrics,
    p_inf: f64,
    wall_pressure: &[f64],
    mach: f64,
) -> Vec<SurfacePoint> {
    let q_inf = 0.5 * mach * mach;
    (0..m.ni)
        .map(|i| {
            let c = m.j_face_centre[i];
            SurfacePoint {
                x: c[0],
                y: c[1],
                cp: (wall_pressure[i] - p_inf) / q_inf,
            }
        })
        .collect()
}
