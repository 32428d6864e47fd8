//! Frequency-domain (linear frequency domain, LFD) tangents of the discrete flow, docs/design.md
//! section 5.1.
//!
//! Linearised about a converged steady state `U0` at steady kinematics `p0` (residual
//! convention `area dU/dt = -R(U; p)`, `A = diag(area)`, `J = dR/dU`, `R_g = dR/dp_g`), a
//! harmonic motion `p(t) = p0 + Re(p_hat e^{i w t})` gives `U = U0 + Re(U_hat e^{i w t})` with
//!
//! ```text
//! (s A + J) U_hat_g = -R_g          s = i w  (or the BDF2 symbol of a time step)
//! ```
//!
//! for the four parameters that enter the residual, alpha, alpha_dot, q and q_dot
//! (`alpha_ddot` enters it nowhere). `R_g` is the dual part of the one generic residual and
//! `J` is assembled once from it ([`ExactJacobian`], by colouring), so the linearisation is
//! exact, limiter, wall and far-field states, frame terms and the far-field vortex included.
//! The load tangents are `C_hat_g = dC/dU U_hat_g + dC/dp_g`, one dual evaluation of the force
//! integral.
//!
//! The complex systems are solved by restarted complex GMRES, each cycle on the exact defect
//! `(s A + J) v + R_g` of the current solution, right-preconditioned by a multigrid V-cycle
//! on the first-order block Jacobian shifted by `(1/dtau + s) area` (complex diagonal blocks,
//! real off-diagonal ones; `1/dtau` is the flow's last pseudo-time term, which keeps the
//! preconditioner's pivots well away from singular at `k = 0` but leaves the system solved
//! exact). The preconditioner is built once per frequency; the four equations run in
//! lockstep, their newest Krylov vectors preconditioned two by two on two threads, each pair
//! by its own copy of the V-cycle sweeping the whole ring of lines, each equation stopping
//! at its own tolerance. Each solve starts from the solution of the frequency
//! before. Measured on 300 x 100 at k = 0.0814 (docs/results.md section 1.13): 73 to 82
//! GMRES iterations per right-hand side, 6.6 s for the four.

use nalgebra::{Complex, Const, SVector, U1};
use num_dual::{Derivative, Dual64, DualSVec64};
use rayon::prelude::*;

use crate::flow::jacobian::{
    BlockJacobian, Cell, ExactJacobian, IluOrdering, JacobianIlu, JacobianLu, Relaxation,
};
use crate::flow::residual::Discretisation;
use crate::kinematics::Kinematics;
use crate::linalg::{Gmres, solve_batch};
use crate::loads::ForceCoefficients;
use crate::sensitivity::derivatives::Parameter;
use crate::sensitivity::tangent::{kinematics_with, one_parameter_kinematics, seed_one};

/// A complex number.
pub type C64 = Complex<f64>;

/// The dual of the load tangents: the real and imaginary parts of a complex field.
type Dual2 = DualSVec64<2>;

/// The parameters that force the linearised flow, in the order of [`HarmonicResponse`]'s
/// arrays.
pub const FORCED: [Parameter; 4] = [
    Parameter::Alpha,
    Parameter::AlphaDot,
    Parameter::Q,
    Parameter::QDot,
];

/// How the time derivative of a harmonic `e^{i w t}` is discretised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeSymbol {
    /// The exact derivative, `s = i w`.
    Continuous,
    /// BDF2 with `steps_per_period` steps per period, `s = (3 - 4 z^-1 + z^-2) / (2 dt)`,
    /// `z = e^{i w dt}`: the response is then the small-amplitude limit of the periodic state
    /// of the time-domain solver at that step.
    Bdf2 {
        /// Steps per period of the motion.
        steps_per_period: usize,
    },
}

impl TimeSymbol {
    /// The symbol `s` at angular frequency `omega` (solver units, `a_inf / c`).
    pub fn at(self, omega: f64) -> C64 {
        match self {
            TimeSymbol::Continuous => C64::new(0.0, omega),
            TimeSymbol::Bdf2 { steps_per_period } => {
                if omega == 0.0 {
                    return C64::new(0.0, 0.0);
                }
                let dt = std::f64::consts::TAU / (omega * steps_per_period as f64);
                let z_inv = C64::from_polar(1.0, -omega * dt);
                (3.0 - 4.0 * z_inv + z_inv * z_inv) / (2.0 * dt)
            }
        }
    }
}

/// Settings of the frequency-domain solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencySettings {
    /// The defect of each equation must fall below this fraction of the norm of its forcing
    /// `R_g`; default 1e-8, as the steady tangents.
    pub tolerance: f64,
    /// Krylov vectors per GMRES cycle; default 30. With the multigrid preconditioner a
    /// restart costs few iterations, and a shorter basis costs fewer reads of it per
    /// iteration, which is what bounds the orthogonalisation (results.md section 1.15).
    pub krylov_dimension: usize,
    /// Largest number of GMRES cycles (restarts) per equation; default 200.
    pub max_cycles: usize,
    /// The sweep that preconditions GMRES; default line by line.
    pub relaxation: Relaxation,
    /// Coarse levels of the preconditioner's multigrid cycle, at most (0: one line sweep);
    /// default 8, as many as the grid allows.
    pub coarse_levels: usize,
    /// How the first-order Jacobian preconditions GMRES; default
    /// [`FrequencyPreconditioner::Multigrid`].
    pub preconditioner: FrequencyPreconditioner,
}

/// How the shifted first-order block Jacobian `(1/dtau + s) area + P` preconditions the
/// frequency-domain solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrequencyPreconditioner {
    /// One multigrid V-cycle of line sweeps ([`FrequencySettings::relaxation`],
    /// [`FrequencySettings::coarse_levels`]) per Krylov vector.
    #[default]
    Multigrid,
    /// Its exact inverse: the sparse LU factors ([`JacobianLu::first_order`]), factored once
    /// per frequency and solving the four newest Krylov vectors together. It bounds what any
    /// preconditioner built on the first-order Jacobian can do; measured on the square family
    /// it takes 0.83 to 0.97 of the V-cycle's GMRES iterations, growing with the grid as
    /// they do, at 0.8 to 3.7 times the time and 4.9 to 6.3 times the memory
    /// (docs/numerics.md section 6).
    FirstOrderLu,
    /// The sparse LU of the local part of the exact second-order Jacobian with the same shift
    /// ([`JacobianLu::second_order`]): it differs from the operator only by the rank-one lift
    /// coupling it leaves out and the pseudo-time term it adds, and GMRES needs 4 to 5
    /// iterations per right-hand side, but its fill makes it far too large beyond small
    /// grids (docs/numerics.md section 6).
    SecondOrderLu,
    /// The block incomplete LU with zero fill of the same shifted local second-order
    /// Jacobian ([`JacobianIlu`]), the cells eliminated in the given order: factored once
    /// per frequency on the matrix's own nine-point pattern, at about the memory of the
    /// matrix (docs/results.md section 5.10).
    SecondOrderIlu(IluOrdering),
}

impl Default for FrequencySettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-8,
            krylov_dimension: 30,
            max_cycles: 200,
            relaxation: Relaxation::Line,
            coarse_levels: 8,
            preconditioner: FrequencyPreconditioner::Multigrid,
        }
    }
}

/// The linear response of the loads at one frequency, per unit amplitude of each forced
/// parameter, in solver units (per radian, per `a_inf / c` for the rates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicResponse {
    /// Angular frequency `w`, solver units.
    pub omega: f64,
    /// The time symbol `s` the system was solved with.
    pub symbol: C64,
    /// `C_hat_g` of Cl, Cd and Cm for the parameters of [`FORCED`].
    pub coefficients: ForceCoefficients<[C64; 4]>,
    /// GMRES iterations of each parameter's solve.
    pub krylov_iterations: [usize; 4],
    /// GMRES cycles of each parameter's solve.
    pub cycles: [usize; 4],
    /// Largest final defect relative to its forcing.
    pub relative_defect: f64,
}

impl HarmonicResponse {
    /// All GMRES iterations of the four solves.
    pub fn total_krylov_iterations(&self) -> usize {
        self.krylov_iterations.iter().sum()
    }
}

/// The dual parts of a two-direction dual.
#[inline]
fn parts(x: &Dual2) -> [f64; 2] {
    let e: SVector<f64, 2> = x.eps.unwrap_generic(Const::<2>, U1);
    [e[0], e[1]]
}

/// Fills `out` with `U + eps_0 Re(v) + eps_1 Im(v)`.
fn seed_complex(state: &[[f64; 4]], v: &[[C64; 4]], out: &mut [[Dual2; 4]]) {
    out.par_iter_mut()
        .zip(state.par_iter().zip(v.par_iter()))
        .for_each(|(d, (u, v))| {
            *d = std::array::from_fn(|c| {
                Dual2::new(u[c], Derivative::some(SVector::from([v[c].re, v[c].im])))
            })
        });
}

/// The 2-norm of a complex field, in chunks summed in order (independent of scheduling).
fn norm(v: &[[C64; 4]]) -> f64 {
    let chunks: Vec<f64> = v
        .par_chunks(1024)
        .map(|c| c.iter().flatten().map(|z| z.norm_sqr()).sum::<f64>())
        .collect();
    chunks.iter().sum::<f64>().sqrt()
}

/// `out = M^-1 z` for two vectors `(z, out)` through one preconditioner's `apply`, cell by
/// cell in `batch` and `images`.
fn precondition_pair(
    pairs: [(&[C64], &mut [C64]); 2],
    apply: impl FnOnce(&[Cell<C64, 2>], &mut [Cell<C64, 2>]),
    batch: &mut [Cell<C64, 2>],
    images: &mut [Cell<C64, 2>],
) {
    let [(z0, out0), (z1, out1)] = pairs;
    batch.par_iter_mut().enumerate().for_each(|(k, cell)| {
        cell[0].copy_from_slice(&z0[4 * k..4 * k + 4]);
        cell[1].copy_from_slice(&z1[4 * k..4 * k + 4]);
    });
    apply(batch, images);
    for (b, out) in [out0, out1].into_iter().enumerate() {
        out.par_chunks_mut(4)
            .zip(images.par_iter())
            .for_each(|(o, cell)| o.copy_from_slice(&cell[b]));
    }
}

/// The preconditioner of [`FrequencySolver`] and its work space.
enum Preconditioning {
    /// The V-cycle, twice: each copy serves two of the four equations on its own thread,
    /// sweeping the whole ring of lines, with the vectors of a preconditioning, two per copy,
    /// cell by cell, and their images.
    Multigrid {
        copies: Box<[BlockJacobian<C64>; 2]>,
        batch_in: [Vec<Cell<C64, 2>>; 2],
        batch_out: [Vec<Cell<C64, 2>>; 2],
    },
    /// The first-order block Jacobian (point storage: no line factors) and its sparse LU
    /// factors.
    FirstOrderLu {
        jacobian: Box<BlockJacobian<C64>>,
        lu: Box<JacobianLu<C64>>,
    },
    /// The sparse LU factors of the exact Jacobian's local part.
    SecondOrderLu(Box<JacobianLu<C64>>),
    /// Its ILU(0) factors; the substitutions are sequential, so two of the four equations
    /// are swept on each thread, with their vectors cell by cell and their images.
    SecondOrderIlu {
        ilu: Box<JacobianIlu<C64>>,
        batch_in: [Vec<Cell<C64, 2>>; 2],
        batch_out: [Vec<Cell<C64, 2>>; 2],
    },
}

impl Preconditioning {
    fn new(disc: &Discretisation, settings: &FrequencySettings) -> Self {
        let (ni, nj, n) = (disc.ni(), disc.nj(), disc.ni() * disc.nj());
        match settings.preconditioner {
            FrequencyPreconditioner::Multigrid => Self::Multigrid {
                copies: Box::new(std::array::from_fn(|_| {
                    let mut p = BlockJacobian::new(ni, nj, settings.relaxation)
                        .with_coarse_levels(settings.coarse_levels);
                    p.sweep_whole_ring(true);
                    p
                })),
                batch_in: std::array::from_fn(|_| vec![[[C64::new(0.0, 0.0); 4]; 2]; n]),
                batch_out: std::array::from_fn(|_| vec![[[C64::new(0.0, 0.0); 4]; 2]; n]),
            },
            // The patterns hold every diagonal block, so they are never structurally singular.
            FrequencyPreconditioner::FirstOrderLu => Self::FirstOrderLu {
                jacobian: Box::new(BlockJacobian::new(ni, nj, Relaxation::Point)),
                lu: Box::new(
                    JacobianLu::first_order(ni, nj).expect("the five-point block pattern factors"),
                ),
            },
            FrequencyPreconditioner::SecondOrderLu => Self::SecondOrderLu(Box::new(
                JacobianLu::second_order(ni, nj).expect("the nine-point block pattern factors"),
            )),
            FrequencyPreconditioner::SecondOrderIlu(ordering) => Self::SecondOrderIlu {
                ilu: Box::new(JacobianIlu::new(ni, nj, ordering)),
                batch_in: std::array::from_fn(|_| vec![[[C64::new(0.0, 0.0); 4]; 2]; n]),
                batch_out: std::array::from_fn(|_| vec![[[C64::new(0.0, 0.0); 4]; 2]; n]),
            },
        }
    }

    /// Assembles the preconditioner of the shifted Jacobian `shift I + P`, or of
    /// `shift I + J` with `J` the local part of `exact`.
    fn assemble(
        &mut self,
        disc: &Discretisation,
        state: &[[f64; 4]],
        kin: &Kinematics,
        shift: &[C64],
        exact: &ExactJacobian,
    ) {
        match self {
            Self::Multigrid { copies, .. } => {
                let [first, second] = &mut **copies;
                first.assemble(disc, state, kin, shift);
                second.clone_from(first);
            }
            // The pseudo-time term keeps every pivot away from zero (at k = 0 too).
            Self::FirstOrderLu { jacobian, lu } => {
                jacobian.assemble(disc, state, kin, shift);
                lu.factor(jacobian)
                    .expect("the shifted first-order Jacobian is not singular");
            }
            Self::SecondOrderLu(lu) => lu
                .factor_exact(exact, shift)
                .expect("the shifted second-order Jacobian is not singular"),
            Self::SecondOrderIlu { ilu, .. } => {
                if let Err(cell) = ilu.factor(exact, shift) {
                    panic!("the ILU(0) pivot block of cell {cell} is singular");
                }
            }
        }
    }

    /// `out = M^-1 z` of the four newest Krylov vectors.
    fn apply(&mut self, pairs: [(&[C64], &mut [C64]); 4]) {
        match self {
            Self::Multigrid {
                copies,
                batch_in,
                batch_out,
            } => {
                let [a, b, c, d] = pairs;
                let [p0, p1] = &mut **copies;
                let ([in0, in1], [out0, out1]) = (batch_in, batch_out);
                rayon::join(
                    || precondition_pair([a, b], |z, x| p0.apply_batch(z, x), in0, out0),
                    || precondition_pair([c, d], |z, x| p1.apply_batch(z, x), in1, out1),
                );
            }
            Self::FirstOrderLu { lu, .. } | Self::SecondOrderLu(lu) => lu.solve(pairs),
            Self::SecondOrderIlu {
                ilu,
                batch_in,
                batch_out,
            } => {
                let [a, b, c, d] = pairs;
                let ([in0, in1], [out0, out1]) = (batch_in, batch_out);
                let ilu = &**ilu;
                rayon::join(
                    || precondition_pair([a, b], |z, x| ilu.apply_batch(z, x), in0, out0),
                    || precondition_pair([c, d], |z, x| ilu.apply_batch(z, x), in1, out1),
                );
            }
        }
    }
}

/// Solves the frequency-domain tangent equations about one steady flow; owns its scratch
/// space and the last solution of each equation (the start of the next frequency's solve).
pub struct FrequencySolver {
    settings: FrequencySettings,
    /// `R_g = dR/dp_g` at the steady state, for the parameters of [`FORCED`].
    forcing: [Vec<[f64; 4]>; 4],
    /// The flow's pseudo-time term `area / dtau` of each cell.
    pseudo_time: Vec<f64>,
    /// The last solution `U_hat_g` of each equation.
    solutions: [Vec<[C64; 4]>; 4],
    /// `J`, assembled once about the steady state.
    exact: ExactJacobian,
    /// The preconditioner, assembled per frequency.
    preconditioner: Preconditioning,
    gmres: [Gmres<C64>; 4],
    /// Each equation's right-hand side (the negative defect) and correction of a cycle.
    rhs: [Vec<[C64; 4]>; 4],
    correction: [Vec<[C64; 4]>; 4],
    /// `J z` of the four newest Krylov vectors, cell by cell.
    products: Vec<Cell<C64, 4>>,
    shift: Vec<C64>,
}

impl FrequencySolver {
    /// A solver about the converged steady `state` at the steady kinematics `kin`;
    /// `pseudo_time` is the flow solver's last pseudo-time term `area / dtau`
    /// ([`SteadySolver::time_term`](crate::time::SteadySolver::time_term)).
    pub fn new(
        disc: &Discretisation,
        state: &[[f64; 4]],
        kin: &Kinematics,
        pseudo_time: &[f64],
        settings: FrequencySettings,
    ) -> Self {
        let n = state.len();
        let zero = vec![[C64::new(0.0, 0.0); 4]; n];
        let forcing = FORCED.map(|g| {
            let mut ws = disc.workspace::<Dual64>();
            let mut seeded = vec![[Dual64::from(0.0); 4]; n];
            let mut res = seeded.clone();
            seed_one(state, &vec![[0.0; 4]; n], &mut seeded);
            disc.residual(
                &seeded,
                &one_parameter_kinematics(kin, g),
                &mut ws,
                &mut res,
            );
            res.iter().map(|r| r.map(|x| x.eps)).collect()
        });
        Self {
            settings,
            forcing,
            pseudo_time: pseudo_time.to_vec(),
            solutions: std::array::from_fn(|_| zero.clone()),
            exact: ExactJacobian::new(disc, state, kin),
            preconditioner: Preconditioning::new(disc, &settings),
            gmres: std::array::from_fn(|_| Gmres::new(4 * n, settings.krylov_dimension)),
            rhs: std::array::from_fn(|_| zero.clone()),
            correction: std::array::from_fn(|_| zero.clone()),
            products: vec![[[C64::new(0.0, 0.0); 4]; 4]; n],
            shift: vec![C64::new(0.0, 0.0); n],
        }
    }

    /// The settings.
    pub fn settings(&self) -> &FrequencySettings {
        &self.settings
    }

    /// The last solution `U_hat_g` of parameter `FORCED[index]`.
    pub fn solution(&self, index: usize) -> &[[C64; 4]] {
        &self.solutions[index]
    }

    /// Solves `(s A + J) U_hat_g = -R_g` for the four forced parameters at angular frequency
    /// `omega` (solver units) with the time symbol `symbol`, about the steady flow `state`,
    /// `kin` the solver was built for, and integrates the load tangents.
    pub fn solve(
        &mut self,
        disc: &Discretisation,
        state: &[[f64; 4]],
        kin: &Kinematics,
        omega: f64,
        symbol: TimeSymbol,
    ) -> HarmonicResponse {
        let s = symbol.at(omega);
        let area = &disc.metrics.area;
        for ((shift, t), a) in self.shift.iter_mut().zip(&self.pseudo_time).zip(area) {
            *shift = C64::new(*t, 0.0) + s * *a;
        }
        self.preconditioner
            .assemble(disc, state, kin, &self.shift, &self.exact);
        let tolerance = self.settings.tolerance;
        let mut response = HarmonicResponse {
            omega,
            symbol: s,
            coefficients: ForceCoefficients::default(),
            krylov_iterations: [0; 4],
            cycles: [0; 4],
            relative_defect: 0.0,
        };
        let reference = self.forcing.each_ref().map(|f| {
            f.iter()
                .flatten()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt()
                .max(f64::MIN_POSITIVE)
        });
        let mut converged = [false; 4];
        loop {
            // rhs = -((s A + J) v + R_g), zero for the equations already solved.
            let mut relative = [0.0; 4];
            for index in 0..FORCED.len() {
                if converged[index] {
                    self.rhs[index].fill([C64::new(0.0, 0.0); 4]);
                    continue;
                }
                let (v, forcing, rhs) = (
                    &self.solutions[index],
                    &self.forcing[index],
                    &mut self.rhs[index],
                );
                self.exact.multiply(v, rhs);
                rhs.par_iter_mut().enumerate().for_each(|(k, d)| {
                    for c in 0..4 {
                        d[c] = -(d[c] + s * area[k] * v[k][c] + forcing[k][c]);
                    }
                });
                relative[index] = norm(rhs) / reference[index];
                if relative[index] <= tolerance
                    || response.cycles[index] >= self.settings.max_cycles
                {
                    converged[index] = true;
                    response.relative_defect = response.relative_defect.max(relative[index]);
                    rhs.fill([C64::new(0.0, 0.0); 4]);
                }
            }
            if converged.iter().all(|c| *c) {
                break;
            }
            let Self {
                exact,
                preconditioner,
                gmres,
                rhs,
                correction,
                products,
                ..
            } = self;
            let apply = |pairs: [(&[C64], &mut [C64]); 4]| {
                let [p0, p1, p2, p3] = pairs;
                let z = [&p0, &p1, &p2, &p3].map(|(z, _)| z.as_chunks::<4>().0);
                exact.multiply_batch(z, products);
                for (b, (z, out)) in [p0, p1, p2, p3].into_iter().enumerate() {
                    let (z, out) = (z.as_chunks::<4>().0, out.as_chunks_mut::<4>().0);
                    out.par_iter_mut().enumerate().for_each(|(k, o)| {
                        for c in 0..4 {
                            o[c] = products[k][b][c] + s * area[k] * z[k][c];
                        }
                    });
                }
            };
            let precondition = |pairs: [(&[C64], &mut [C64]); 4]| preconditioner.apply(pairs);
            let [c0, c1, c2, c3] = correction;
            let reports = solve_batch(
                gmres.each_mut(),
                rhs.each_ref().map(|r| r.as_flattened()),
                [c0, c1, c2, c3].map(|c| c.as_flattened_mut()),
                relative.map(|r| if r > 0.0 { tolerance / r } else { 1.0 }),
                apply,
                precondition,
            );
            for index in 0..FORCED.len() {
                if converged[index] {
                    continue;
                }
                response.cycles[index] += 1;
                response.krylov_iterations[index] += reports[index].iterations;
                for (x, d) in self.solutions[index]
                    .iter_mut()
                    .zip(&self.correction[index])
                {
                    for c in 0..4 {
                        x[c] += d[c];
                    }
                }
            }
        }
        response.coefficients = self.load_tangents(disc, state, kin);
        response
    }

    /// `p_hat_g` at each wall face (grid order) of each forced parameter: the wall pressure
    /// of `U0 + eps_0 Re(U_hat_g) + eps_1 Im(U_hat_g)`, from the last [`Self::solve`].
    pub fn wall_pressure_tangents(
        &self,
        disc: &Discretisation,
        state: &[[f64; 4]],
    ) -> [Vec<C64>; 4] {
        let ni = disc.ni();
        let mut dual = vec![[Dual2::from(0.0); 4]; 2 * ni];
        let mut p = vec![Dual2::from(0.0); ni];
        std::array::from_fn(|index| {
            seed_complex(
                &state[..2 * ni],
                &self.solutions[index][..2 * ni],
                &mut dual,
            );
            let rows: Vec<[Dual2; 4]> = dual.iter().map(|u| disc.gas.primitive(u)).collect();
            disc.wall_pressures(&rows, &mut p);
            p.iter()
                .map(|x| {
                    let [re, im] = parts(x);
                    C64::new(re, im)
                })
                .collect()
        })
    }

    /// `C_hat_g = dC/dU U_hat_g + dC/dp_g` of each forced parameter: the force integral of
    /// `U0 + eps_0 Re(U_hat_g) + eps_1 Im(U_hat_g)` with `p_g + eps_0`.
    fn load_tangents(
        &self,
        disc: &Discretisation,
        state: &[[f64; 4]],
        kin: &Kinematics,
    ) -> ForceCoefficients<[C64; 4]> {
        let rows = 2 * disc.ni();
        let mut dual = vec![[Dual2::from(0.0); 4]; rows];
        let mut out = ForceCoefficients {
            cl: [C64::new(0.0, 0.0); 4],
            cd: [C64::new(0.0, 0.0); 4],
            cm: [C64::new(0.0, 0.0); 4],
        };
        for (index, g) in FORCED.into_iter().enumerate() {
            seed_complex(&state[..rows], &self.solutions[index][..rows], &mut dual);
            let seeded = kinematics_with(kin, |p, x| {
                if p == g {
                    Dual2::from_re(x).derivative(0)
                } else {
                    Dual2::from(x)
                }
            });
            let c = disc.coefficients(&dual, &seeded);
            let complex = |x: &Dual2| {
                let [re, im] = parts(x);
                C64::new(re, im)
            };
            out.cl[index] = complex(&c.cl);
            out.cd[index] = complex(&c.cd);
            out.cm[index] = complex(&c.cm);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The BDF2 symbol tends to `i w` at second order in the step: its error falls four times
    /// per halving of the step, and its leading term is `-(i w)^3 dt^2 / 3`.
    #[test]
    fn bdf2_symbol_is_second_order_in_the_step() {
        let omega = 0.0814;
        let error = |n: usize| {
            (TimeSymbol::Bdf2 {
                steps_per_period: n,
            }
            .at(omega)
                - TimeSymbol::Continuous.at(omega))
            .norm()
        };
        for n in [16, 32, 64, 128] {
            let ratio = error(n) / error(2 * n);
            assert!((ratio - 4.0).abs() < 0.05, "N = {n}: ratio {ratio}");
        }
        let n = 256;
        let dt = std::f64::consts::TAU / (omega * n as f64);
        let leading = omega.powi(3) * dt * dt / 3.0;
        assert!((error(n) / leading - 1.0).abs() < 1e-2);
    }
}
