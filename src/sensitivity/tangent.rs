//! The tangent (sensitivity) equations of the discrete flow for the five motion parameters,
//! DESIGN.md section 5, in the residual's sign convention `area dU/dt = -R(U; p)`:
//!
//! ```text
//! area (dU_g/dt + U_lag(g)) + dR/dU U_g + dR/dp_g = 0
//! ```
//!
//! with the lag terms `U_lag(alpha_dot) = U_alpha`, `U_lag(alpha_ddot) = U_alpha_dot`,
//! `U_lag(q_dot) = U_q` ([`Parameter::lag`]) and the same time discretisation as the flow
//! (`dU_g/dt = c U_g + h_g`; `c = h = 0` for steady tangents).
//!
//! `dR/dU U_g + dR/dp_g` for all five parameters at once is the dual part of one evaluation
//! of the generic residual with the five-direction dual number `DualSVec64<5>`, seeded with
//! `U + sum_g eps_g U_g` and `p_g + eps_g`: nothing is differentiated by hand, so the tangents
//! are the exact derivatives of the discrete solution. The linear system is solved by
//! restarted GMRES on all five tangents stacked, with the exact Jacobian-vector product (the
//! same dual evaluation with unseeded parameters) and a block lower-triangular
//! preconditioner: the first-order block Jacobian's Gauss-Seidel sweep on each tangent, and
//! the exact lag coupling between them.

use nalgebra::{Const, SVector, U1};
use num_dual::{Derivative, DualSVec64};
use rayon::prelude::*;

use crate::flow::jacobian::BlockJacobian;
use crate::flow::residual::{Discretisation, Workspace};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::sensitivity::derivatives::{Parameter, StabilityDerivatives};
use crate::time::krylov::Gmres;

/// The dual number of the sensitivities: one direction per [`Parameter`].
pub type Dual5 = DualSVec64<5>;

/// Tangents of the conservative state, one field per parameter ([`Parameter::index`]).
pub type TangentFields = [Vec<[f64; 4]>; 5];

/// Zero tangents for `n` cells.
pub fn zero_tangents(n: usize) -> TangentFields {
    std::array::from_fn(|_| vec![[0.0; 4]; n])
}

/// Settings of the tangent solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentSettings {
    /// The defect of every tangent equation must fall below this fraction of the norm of its
    /// forcing (`dR/dp_g`, lag and history terms); default 1e-9.
    pub tolerance: f64,
    /// Krylov vectors per GMRES cycle; default 30.
    pub krylov_dimension: usize,
    /// Largest number of GMRES cycles; default 40.
    pub max_cycles: usize,
}

impl Default for TangentSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            krylov_dimension: 30,
            max_cycles: 40,
        }
    }
}

/// The physical-time part of the tangent equations, `dU_g/dt = coefficient U_g + history_g`.
#[derive(Debug, Clone)]
pub struct TangentTime {
    /// Coefficient of the unknown tangent, e.g. `3 / (2 dt)` for BDF2.
    pub coefficient: f64,
    /// The part from earlier time levels of each tangent.
    pub history: TangentFields,
}

/// What one tangent solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentReport {
    /// GMRES cycles (restarts) used.
    pub cycles: usize,
    /// GMRES iterations, each one dual residual evaluation.
    pub krylov_iterations: usize,
    /// Largest defect of the five equations relative to its forcing, at the end.
    pub relative_defect: f64,
    /// Derivatives of Cl, Cd, Cm in solver units (per radian, per `a_inf / c` for rates).
    pub coefficient_tangents: ForceCoefficients<[f64; 5]>,
}

impl TangentReport {
    /// The stability derivatives, non-dimensional, at flight speed `v`.
    pub fn derivatives(&self, v: f64) -> StabilityDerivatives {
        let c = &self.coefficient_tangents;
        StabilityDerivatives::from_solver_units(c.cl, c.cd, c.cm, v)
    }
}

/// The dual parts of a five-direction dual.
#[inline]
fn parts(x: &Dual5) -> [f64; 5] {
    let e: SVector<f64, 5> = x.eps.unwrap_generic(Const::<5>, U1);
    std::array::from_fn(|g| e[g])
}

/// Kinematics with each parameter seeded as its own dual direction.
pub fn seeded_kinematics(kin: &Kinematics) -> Kinematics<Dual5> {
    let seed = |x: f64, g: Parameter| Dual5::from_re(x).derivative(g.index());
    Kinematics {
        v: kin.v,
        v_dot: kin.v_dot,
        alpha: seed(kin.alpha, Parameter::Alpha),
        alpha_dot: seed(kin.alpha_dot, Parameter::AlphaDot),
        alpha_ddot: seed(kin.alpha_ddot, Parameter::AlphaDdot),
        q: seed(kin.q, Parameter::Q),
        q_dot: seed(kin.q_dot, Parameter::QDot),
    }
}

/// Kinematics as duals with no tangent.
fn constant_kinematics(kin: &Kinematics) -> Kinematics<Dual5> {
    Kinematics {
        v: kin.v,
        v_dot: kin.v_dot,
        alpha: kin.alpha.into(),
        alpha_dot: kin.alpha_dot.into(),
        alpha_ddot: kin.alpha_ddot.into(),
        q: kin.q.into(),
        q_dot: kin.q_dot.into(),
    }
}

/// Fills `out` with `U + sum_g eps_g V_g` (cell-major `V[g][k]`).
fn seed_state(state: &[[f64; 4]], fields: [&[[f64; 4]]; 5], out: &mut [[Dual5; 4]]) {
    out.par_iter_mut().enumerate().for_each(|(k, d)| {
        *d = std::array::from_fn(|c| {
            let e = SVector::<f64, 5>::from_fn(|g, _| fields[g][k][c]);
            Dual5::new(state[k][c], Derivative::some(e))
        });
    });
}

/// Views a flat stacked vector (five blocks of `4 n`) as five cell fields.
fn blocks(v: &[f64]) -> [&[[f64; 4]]; 5] {
    let n4 = v.len() / 5;
    std::array::from_fn(|g| v[g * n4..(g + 1) * n4].as_chunks::<4>().0)
}

fn norm(v: &[[f64; 4]]) -> f64 {
    v.par_iter()
        .map(|x| x.iter().map(|y| y * y).sum::<f64>())
        .sum::<f64>()
        .sqrt()
}

/// Solves the tangent equations of one flow state; owns its scratch space.
pub struct TangentSolver {
    settings: TangentSettings,
    seeded: Workspace<Dual5>,
    plain: Workspace<Dual5>,
    dual_state: Vec<[Dual5; 4]>,
    dual_res: Vec<[Dual5; 4]>,
    jacobian: BlockJacobian,
    gmres: Gmres,
    scratch: Vec<[f64; 4]>,
}

impl TangentSolver {
    /// Scratch space for `disc`.
    pub fn new(disc: &Discretisation, settings: TangentSettings) -> Self {
        let n = disc.metrics.area.len();
        let zero = [Dual5::from(0.0); 4];
        Self {
            settings,
            seeded: disc.workspace(),
            plain: disc.workspace(),
            dual_state: vec![zero; n],
            dual_res: vec![zero; n],
            jacobian: BlockJacobian::new(disc.ni(), disc.nj()),
            gmres: Gmres::new(20 * n, settings.krylov_dimension),
            scratch: vec![[0.0; 4]; n],
        }
    }

    /// The settings.
    pub fn settings(&self) -> &TangentSettings {
        &self.settings
    }

    /// Solves the tangent equations at the (converged) flow `state` and kinematics `kin`,
    /// starting from the guess in `tangents`, which it overwrites with the solution.
    /// `time_term[k]` is the diagonal added to the preconditioner's block Jacobian: the flow
    /// solver's pseudo- and physical-time term ([`SteadySolver::time_term`]), which holds the
    /// same physical-time coefficient as `time`.
    ///
    /// [`SteadySolver::time_term`]: crate::time::SteadySolver::time_term
    pub fn solve(
        &mut self,
        disc: &Discretisation,
        state: &[[f64; 4]],
        kin: &Kinematics,
        time: Option<&TangentTime>,
        time_term: &[f64],
        tangents: &mut TangentFields,
    ) -> TangentReport {
        let n = state.len();
        let area = &disc.metrics.area;
        let c_time = time.map_or(0.0, |t| t.coefficient);
        self.jacobian.assemble(disc, state, kin, time_term);
        let seeded_kin = seeded_kinematics(kin);
        let plain_kin = constant_kinematics(kin);

        // Norm of each forcing dR/dp_g: the residual with seeded parameters only.
        let zeros = vec![[0.0; 4]; n];
        seed_state(state, [&zeros[..]; 5], &mut self.dual_state);
        disc.residual(
            &self.dual_state,
            &seeded_kin,
            &mut self.seeded,
            &mut self.dual_res,
        );
        let parameter_forcing: [f64; 5] = std::array::from_fn(|g| {
            self.dual_res
                .par_iter()
                .map(|r| r.iter().map(|x| parts(x)[g].powi(2)).sum::<f64>())
                .sum::<f64>()
                .sqrt()
        });

        let mut x = vec![0.0; 20 * n];
        let mut defect = vec![0.0; 20 * n];
        let mut rhs = vec![0.0; 20 * n];
        let mut correction = vec![0.0; 20 * n];
        let mut report = TangentReport {
            cycles: 0,
            krylov_iterations: 0,
            relative_defect: f64::INFINITY,
            coefficient_tangents: ForceCoefficients::default(),
        };
        loop {
            for (g, t) in tangents.iter().enumerate() {
                x[g * 4 * n..(g + 1) * 4 * n].copy_from_slice(t.as_flattened());
            }
            // Defect of every equation at the current tangents, and the size of its forcing.
            seed_state(state, blocks(&x), &mut self.dual_state);
            disc.residual(
                &self.dual_state,
                &seeded_kin,
                &mut self.seeded,
                &mut self.dual_res,
            );
            let mut reference = [0.0; 5];
            for g in Parameter::ALL {
                let i = g.index();
                let lag = g.lag().map(|l| &tangents[l.index()]);
                let history = time.map(|t| &t.history[i]);
                let out = defect[i * 4 * n..(i + 1) * 4 * n].as_chunks_mut::<4>().0;
                let (res, v) = (&self.dual_res, &tangents[i]);
                out.par_iter_mut().enumerate().for_each(|(k, d)| {
                    *d = std::array::from_fn(|c| {
                        let mut time_part = c_time * v[k][c];
                        if let Some(h) = history {
                            time_part += h[k][c];
                        }
                        if let Some(l) = lag {
                            time_part += l[k][c];
                        }
                        area[k] * time_part + parts(&res[k][c])[i]
                    });
                });
                let mut forcing = parameter_forcing[i];
                if let Some(l) = lag {
                    forcing += scaled_norm(l, area, &mut self.scratch);
                }
                if let Some(h) = history {
                    forcing += scaled_norm(h, area, &mut self.scratch);
                }
                reference[i] = if forcing > 0.0 { forcing } else { 1.0 };
            }
            let relative: [f64; 5] = std::array::from_fn(|g| {
                norm(defect[g * 4 * n..(g + 1) * 4 * n].as_chunks::<4>().0) / reference[g]
            });
            report.relative_defect = relative.iter().cloned().fold(0.0, f64::max);
            if report.relative_defect <= self.settings.tolerance
                || report.cycles >= self.settings.max_cycles
            {
                break;
            }
            // GMRES on the system scaled so that every tangent's forcing has norm one.
            for g in 0..5 {
                let s = -1.0 / reference[g];
                for (r, d) in rhs[g * 4 * n..(g + 1) * 4 * n]
                    .iter_mut()
                    .zip(&defect[g * 4 * n..(g + 1) * 4 * n])
                {
                    *r = s * d;
                }
            }
            let target = self.settings.tolerance / report.relative_defect;
            let Self {
                plain,
                dual_state,
                dual_res,
                jacobian,
                gmres,
                ..
            } = self;
            let unscaled = |z: &[f64], out: &mut [f64]| {
                for g in 0..5 {
                    for (o, zi) in out[g * 4 * n..(g + 1) * 4 * n]
                        .iter_mut()
                        .zip(&z[g * 4 * n..(g + 1) * 4 * n])
                    {
                        *o = zi * reference[g];
                    }
                }
            };
            let mut delta = vec![0.0; 20 * n];
            let apply = |z: &[f64], out: &mut [f64]| {
                unscaled(z, &mut delta);
                seed_state(state, blocks(&delta), dual_state);
                disc.residual(dual_state, &plain_kin, plain, dual_res);
                let d = blocks(&delta);
                for g in Parameter::ALL {
                    let i = g.index();
                    let lag = g.lag().map(|l| d[l.index()]);
                    let out = out[i * 4 * n..(i + 1) * 4 * n].as_chunks_mut::<4>().0;
                    let s = 1.0 / reference[i];
                    let (res, di) = (&*dual_res, d[i]);
                    out.par_iter_mut().enumerate().for_each(|(k, o)| {
                        *o = std::array::from_fn(|c| {
                            let mut time_part = c_time * di[k][c];
                            if let Some(l) = lag {
                                time_part += l[k][c];
                            }
                            s * (area[k] * time_part + parts(&res[k][c])[i])
                        });
                    });
                }
            };
            let mut unscaled_rhs = vec![0.0; 20 * n];
            let precondition = |z: &[f64], out: &mut [f64]| {
                unscaled(z, &mut unscaled_rhs);
                for g in Parameter::ALL {
                    let i = g.index();
                    let (done, rest) = out.split_at_mut(i * 4 * n);
                    let block = rest[..4 * n].as_chunks_mut::<4>().0;
                    let b = unscaled_rhs[i * 4 * n..(i + 1) * 4 * n]
                        .as_chunks_mut::<4>()
                        .0;
                    if let Some(l) = g.lag() {
                        // The lag block is already solved (and scaled): undo its scale.
                        let j = l.index();
                        let prev = done[j * 4 * n..(j + 1) * 4 * n].as_chunks::<4>().0;
                        for ((b, p), a) in b.iter_mut().zip(prev).zip(area) {
                            for c in 0..4 {
                                b[c] -= a * p[c] * reference[j];
                            }
                        }
                    }
                    jacobian.apply(b, block);
                    let s = 1.0 / reference[i];
                    for x in block.as_flattened_mut() {
                        *x *= s;
                    }
                }
            };
            let k = gmres.solve(&rhs, &mut correction, target.min(0.5), apply, precondition);
            report.cycles += 1;
            report.krylov_iterations += k.iterations;
            for (g, t) in tangents.iter_mut().enumerate() {
                let s = reference[g];
                for (v, dz) in t
                    .as_flattened_mut()
                    .iter_mut()
                    .zip(&correction[g * 4 * n..(g + 1) * 4 * n])
                {
                    *v += s * dz;
                }
            }
        }
        let dual = disc.coefficients(&self.dual_state, &seeded_kin);
        report.coefficient_tangents = ForceCoefficients {
            cl: parts(&dual.cl),
            cd: parts(&dual.cd),
            cm: parts(&dual.cm),
        };
        report
    }
}

/// `|area v|`.
fn scaled_norm(v: &[[f64; 4]], area: &[f64], scratch: &mut [[f64; 4]]) -> f64 {
    for ((s, x), a) in scratch.iter_mut().zip(v).zip(area) {
        *s = x.map(|y| y * a);
    }
    norm(scratch)
}
