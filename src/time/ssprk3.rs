//! The explicit reference integrator: the three-stage, third-order strong-stability-preserving
//! Runge-Kutta method of Shu and Osher (1988) with one global time step,
//!
//! ```text
//! U1 = U + dt L(U, t)
//! U2 = 3/4 U + 1/4 (U1 + dt L(U1, t + dt))
//! U3 = 1/3 U + 2/3 (U2 + dt L(U2, t + dt/2)),   L = -R / area
//! ```
//!
//! The kinematics are evaluated at each stage time, so the motion is integrated to third order
//! too. Stable for `dt` below the explicit limit, [`SspRk3::stable_time_step`].

use rayon::prelude::*;

use crate::flow::flux::face_length;
use crate::flow::residual::{Discretisation, Workspace};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;

/// SSP-RK3 time stepping of the flow.
pub struct SspRk3 {
    disc: Discretisation,
    state: Vec<[f64; 4]>,
    stage: Vec<[f64; 4]>,
    res: Vec<[f64; 4]>,
    workspace: Workspace<f64>,
}

impl SspRk3 {
    /// Starts from a conservative state.
    pub fn new(disc: Discretisation, state: Vec<[f64; 4]>) -> Self {
        let n = state.len();
        let workspace = disc.workspace();
        Self {
            disc,
            stage: state.clone(),
            state,
            res: vec![[0.0; 4]; n],
            workspace,
        }
    }

    /// The conservative state.
    pub fn state(&self) -> &[[f64; 4]] {
        &self.state
    }

    /// The largest stable global time step at CFL number `cfl` for the current state:
    /// `min over cells of 2 cfl area / sum_f (|u . n| + c |n|)`.
    pub fn stable_time_step(&self, cfl: f64) -> f64 {
        let gas = self.disc.gas;
        let m = &self.disc.metrics;
        let (ni, nj) = (self.disc.ni(), self.disc.nj());
        (0..ni * nj)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % ni, k / ni);
                let w = gas.primitive(&self.state[k]);
                let c = gas.sound_speed(w[0], w[3]);
                let radius = |n: [f64; 2]| (w[1] * n[0] + w[2] * n[1]).abs() + c * face_length(n);
                let sum = radius(m.i_normal[k])
                    + radius(m.i_normal[j * ni + (i + 1) % ni])
                    + radius(m.j_normal[k])
                    + radius(m.j_normal[k + ni]);
                2.0 * cfl * m.area[k] / sum
            })
            .reduce(|| f64::INFINITY, f64::min)
    }

    /// `stage <- a U + b (stage + dt L(stage, kin))`.
    fn stage_update(&mut self, kin: &Kinematics, dt: f64, a: f64, b: f64) {
        self.disc
            .residual(&self.stage, kin, &mut self.workspace, &mut self.res);
        let area = &self.disc.metrics.area;
        self.stage
            .par_iter_mut()
            .zip(self.state.par_iter())
            .zip(self.res.par_iter())
            .zip(area.par_iter())
            .for_each(|(((s, u), r), ar)| {
                for q in 0..4 {
                    s[q] = a * u[q] + b * (s[q] - dt * r[q] / ar);
                }
            });
    }

    /// Advances from `t` to `t + dt`, with `motion` giving the kinematics at any time; returns
    /// the force coefficients at `t + dt`.
    pub fn step(
        &mut self,
        motion: impl Fn(f64) -> Kinematics,
        t: f64,
        dt: f64,
    ) -> ForceCoefficients<f64> {
        self.stage.copy_from_slice(&self.state);
        self.stage_update(&motion(t), dt, 0.0, 1.0);
        self.stage_update(&motion(t + dt), dt, 0.75, 0.25);
        self.stage_update(&motion(t + 0.5 * dt), dt, 1.0 / 3.0, 2.0 / 3.0);
        std::mem::swap(&mut self.state, &mut self.stage);
        self.disc.coefficients(&self.state, &motion(t + dt))
    }
}
