//! The tangent (sensitivity) equations of the discrete flow for the five motion parameters,
//! docs/design.md section 5, in the residual's sign convention `area dU/dt = -R(U; p)`:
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
//! are the exact derivatives of the discrete solution. Two such evaluations, at zero and at
//! the start tangents, give every equation's forcing and start defect; the defect after a
//! GMRES cycle is one evaluation with a one-direction dual (`U + eps U_g`, `p_g + eps`),
//! which takes its background correction from them. The equations are solved in turn, a
//! lagging tangent after the one it lags, each started from the corrections of the equations
//! before it (a steady solve runs two such chains side by side), by restarted GMRES
//! (Jacobian-vector products by the assembled Jacobian in a steady solve, by differences of
//! the real residual in a time step) preconditioned by the block Gauss-Seidel sweep of the
//! first-order block Jacobian; a steady solve adds the
//! flow's last pseudo-time term to the operator GMRES inverts (pseudo-transient continuation,
//! as the flow itself converges), which leaves its solution unchanged. The force-coefficient
//! derivatives come from one five-direction evaluation of the force integral.

use std::time::Instant;

use nalgebra::{Const, SVector, U1};
use num_dual::{Derivative, Dual64, DualSVec64};
use rayon::prelude::*;

use crate::flow::jacobian::{BlockJacobian, ExactJacobian, Relaxation};
use crate::flow::residual::{Discretisation, Workspace};
use crate::kinematics::Kinematics;
use crate::linalg::Gmres;
use crate::loads::ForceCoefficients;
use crate::scalar::Real;
use crate::sensitivity::derivatives::{Parameter, StabilityDerivatives};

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
    /// The defect of every tangent equation of a time step, per unit area like the flow's
    /// residual, must fall below this fraction of the norm of its forcing (`dR/dp_g` and the
    /// lag term); default 1e-3. Over the first half period of `scenarios/paper_k0814.toml`
    /// (64 steps), every derivative at 1e-3 stayed within 1.1e-4 of a solve to 1e-6 (relative
    /// to its largest value); at 3e-3 the `q_dot` derivatives drifted to 4.3e-4, and the
    /// solver before the deflation of [`TangentSolver::solve`] was 3.0e-4 off at its 1e-2
    /// (docs/results.md section 4.4).
    pub tolerance: f64,
    /// The same for the steady tangents (d/dt = 0) that start a maneuver or are the result
    /// of a steady run, with the defect not scaled per unit area; default 1e-8. These start
    /// from zero and, without a physical-time term, are far worse conditioned.
    pub steady_tolerance: f64,
    /// Krylov vectors per GMRES cycle; default 60 (with 30 the steady tangents of the
    /// reference grid reached only 1.2e-4 in 1200 iterations each, with 60 1e-8 in about 1600).
    pub krylov_dimension: usize,
    /// Largest number of GMRES cycles; default 50.
    pub max_cycles: usize,
    /// The sweep of the block Jacobian that preconditions GMRES; default line by line.
    pub relaxation: Relaxation,
    /// Coarse levels of the preconditioner's multigrid cycle for the steady tangents, at
    /// most (0: one line sweep); default 8, as many as the grid allows. The time steps'
    /// tangents, well conditioned by their physical-time term, always take the sweep alone.
    pub coarse_levels: usize,
}

impl Default for TangentSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-3,
            steady_tolerance: 1e-8,
            krylov_dimension: 60,
            max_cycles: 50,
            relaxation: Relaxation::default(),
            coarse_levels: 8,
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
    /// GMRES iterations, each one Jacobian-vector product.
    pub krylov_iterations: usize,
    /// Largest defect of the five equations relative to its forcing, at the end.
    pub relative_defect: f64,
    /// Derivatives of Cl, Cd, Cm in solver units (per radian, per `a_inf / c` for rates).
    pub coefficient_tangents: ForceCoefficients<[f64; 5]>,
    /// Where the solve's time went.
    pub seconds: TangentSeconds,
}

/// Wall time of the parts of one tangent solve, seconds; in a steady solve, whose two chains
/// of equations run side by side, the parts of both add up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TangentSeconds {
    /// The forcings and start defects of the five equations: two five-direction evaluations,
    /// the first of which computes the seeded background correction.
    pub forcing: f64,
    /// The exact dual defects after each GMRES cycle.
    pub defects: f64,
    /// GMRES's Jacobian-vector products.
    pub products: f64,
    /// GMRES's preconditioner applications.
    pub preconditioner: f64,
    /// The rest of GMRES: orthogonalisation and updates.
    pub krylov: f64,
    /// The whole solve.
    pub total: f64,
}

impl std::ops::AddAssign for TangentSeconds {
    fn add_assign(&mut self, other: Self) {
        self.forcing += other.forcing;
        self.defects += other.defects;
        self.products += other.products;
        self.preconditioner += other.preconditioner;
        self.krylov += other.krylov;
        self.total += other.total;
    }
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

/// Kinematics whose five parameters are the scalars `seed(g, value)`: duals seeded as the
/// caller chooses, the speed left as it is.
pub fn kinematics_with<T: Real>(
    kin: &Kinematics,
    seed: impl Fn(Parameter, f64) -> T,
) -> Kinematics<T> {
    Kinematics {
        v: kin.v,
        v_dot: kin.v_dot,
        alpha: seed(Parameter::Alpha, kin.alpha),
        alpha_dot: seed(Parameter::AlphaDot, kin.alpha_dot),
        alpha_ddot: seed(Parameter::AlphaDdot, kin.alpha_ddot),
        q: seed(Parameter::Q, kin.q),
        q_dot: seed(Parameter::QDot, kin.q_dot),
    }
}

/// Kinematics with each parameter seeded as its own dual direction.
pub fn seeded_kinematics(kin: &Kinematics) -> Kinematics<Dual5> {
    kinematics_with(kin, |g, x| Dual5::from_re(x).derivative(g.index()))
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

/// The dual parts of `res`, one field per direction.
fn split_parts(res: &[[Dual5; 4]], out: &mut TangentFields) {
    for (g, field) in out.iter_mut().enumerate() {
        field
            .par_iter_mut()
            .zip(res.par_iter())
            .for_each(|(o, r)| *o = r.map(|x| parts(&x)[g]));
    }
}

/// The 2-norm.
fn norm(v: &[[f64; 4]]) -> f64 {
    dot(v, v).sqrt()
}

/// The largest absolute component.
fn max_norm(v: &[[f64; 4]]) -> f64 {
    v.par_iter()
        .map(|x| x.iter().fold(0.0f64, |m, y| m.max(y.abs())))
        .reduce(|| 0.0, f64::max)
}

/// The flow a tangent solve linearises about.
#[derive(Clone, Copy)]
pub struct LinearisedFlow<'a> {
    /// The discretisation.
    pub disc: &'a Discretisation,
    /// The converged conservative state.
    pub state: &'a [[f64; 4]],
    /// The diagonal added to the preconditioner's block Jacobian: the flow solver's pseudo-
    /// and physical-time term of each cell.
    pub time_term: &'a [f64],
}

/// Solves the tangent equations of one flow state; owns its scratch space.
pub struct TangentSolver {
    settings: TangentSettings,
    /// The scratch space of the equations solved one after the other.
    chain: Chain,
    /// The real residual at the flow state and its scratch space, for the difference
    /// products of a time step's GMRES.
    differences: Differences,
    /// The five-direction evaluations of a solve's start: its background correction serves
    /// every one-direction evaluation of the solve.
    batch: Workspace<Dual5>,
    batch_state: Vec<[Dual5; 4]>,
    batch_res: Vec<[Dual5; 4]>,
    /// `dR/dp_g` at the flow state, and `dR/dU v_g + dR/dp_g` at each start tangent `v_g`.
    forcing_parts: TangentFields,
    start_parts: TangentFields,
    /// The block Jacobian of a solve that is handed none, made on first use: a time step's
    /// tangents are preconditioned by the flow's.
    jacobian: Option<BlockJacobian>,
}

/// The scratch space of tangent equations solved one after the other.
struct Chain {
    /// The workspace of the one-direction dual evaluations; its cached background correction
    /// is that of the parameter being solved.
    seeded: Workspace<Dual64>,
    dual_state: Vec<[Dual64; 4]>,
    dual_res: Vec<[Dual64; 4]>,
    /// The dual part of a one-direction evaluation.
    dual_part: Vec<[f64; 4]>,
    gmres: Gmres,
    defect: Vec<[f64; 4]>,
    rhs: Vec<[f64; 4]>,
    correction: Vec<[f64; 4]>,
    /// The vector the preconditioner sweeps: `area z` for a vector `z` of a system scaled per
    /// unit area, `z` itself otherwise.
    area_weighted: Vec<[f64; 4]>,
    /// The corrections of the tangents already solved in this chain, and what they did to
    /// their defects.
    recycled: Recycled,
}

/// The real residual at the flow state and the scratch space of difference products.
struct Differences {
    real: Workspace<f64>,
    base_res: Vec<[f64; 4]>,
    perturbed: Vec<[f64; 4]>,
    perturbed_res: Vec<[f64; 4]>,
}

/// How GMRES multiplies by the tangent operator's Jacobian part.
enum Products<'a> {
    /// By the assembled Jacobian.
    Assembled(&'a ExactJacobian),
    /// By differences of the real residual about the flow state.
    Differences {
        scratch: &'a mut Differences,
        /// The largest component of the flow state, which sets the difference step.
        state_norm: f64,
    },
}

/// What the equations of one solve share: the linearised flow, the time term, the
/// tolerance, and the forcings and start defects of the five-direction evaluations.
struct Problem<'a> {
    disc: &'a Discretisation,
    state: &'a [[f64; 4]],
    kin: &'a Kinematics,
    time: Option<&'a TangentTime>,
    per_area: bool,
    tolerance: f64,
    max_cycles: usize,
    batch: &'a Workspace<Dual5>,
    forcing_parts: &'a TangentFields,
    start_parts: &'a TangentFields,
}

/// What the equations of one chain did.
#[derive(Default)]
struct ChainReport {
    cycles: usize,
    krylov_iterations: usize,
    relative_defect: f64,
    seconds: TangentSeconds,
}

/// Corrections `z_j` of tangents already solved about the same flow, with their images
/// `q_j = A z_j` under the tangent operator `A` (the change each made to its exact defect),
/// kept with the `q_j` orthonormal. The operator is the same for all five equations, and in a
/// time step their start defects nearly share one shape: on the reference case, in the steps
/// inspected, 90 % or more of each one's squared norm lay in the same four cells at the
/// leading edge, split alike between the four conservation equations. The corrections already
/// found then
/// remove most of the next equation's defect before its GMRES starts.
struct Recycled {
    z: Vec<Vec<[f64; 4]>>,
    q: Vec<Vec<[f64; 4]>>,
    count: usize,
    start_tangent: Vec<[f64; 4]>,
    start_defect: Vec<[f64; 4]>,
}

impl Recycled {
    /// Room for `pairs` corrections of `n` cells.
    fn new(n: usize, pairs: usize) -> Self {
        Self {
            z: vec![vec![[0.0; 4]; n]; pairs],
            q: vec![vec![[0.0; 4]; n]; pairs],
            count: 0,
            start_tangent: vec![[0.0; 4]; n],
            start_defect: vec![[0.0; 4]; n],
        }
    }

    /// Forgets the corrections (a new operator).
    fn clear(&mut self) {
        self.count = 0;
    }

    /// Notes the tangent and its exact defect before the solve.
    fn start(&mut self, v: &[[f64; 4]], defect: &[[f64; 4]]) {
        self.start_tangent.copy_from_slice(v);
        self.start_defect.copy_from_slice(defect);
    }

    /// Removes from `defect` its part in the span of the `q_j`, moving `v` by the same
    /// combination of the `z_j`: the defect stays exact, as the defect is linear in `v`.
    fn deflate(&self, v: &mut [[f64; 4]], defect: &mut [[f64; 4]]) {
        for (z, q) in self.z.iter().zip(&self.q).take(self.count) {
            let c = -dot(q, defect);
            add_scaled(v, c, z);
            add_scaled(defect, c, q);
        }
    }

    /// Keeps the solve's whole correction `v - v_start` and its image `defect - defect_start`,
    /// orthonormalised against those kept, when there is room and it adds a direction.
    fn add(&mut self, v: &[[f64; 4]], defect: &[[f64; 4]]) {
        let k = self.count;
        if k == self.z.len() {
            return;
        }
        let (kept_z, new_z) = self.z.split_at_mut(k);
        let (kept_q, new_q) = self.q.split_at_mut(k);
        let (z, q) = (&mut new_z[0], &mut new_q[0]);
        for (out, end, start) in [
            (z.as_mut_slice(), v, &self.start_tangent),
            (q.as_mut_slice(), defect, &self.start_defect),
        ] {
            out.par_iter_mut()
                .zip(end.par_iter().zip(start.par_iter()))
                .for_each(|(o, (e, s))| *o = std::array::from_fn(|c| e[c] - s[c]));
        }
        let size = norm(q);
        for (zj, qj) in kept_z.iter().zip(kept_q.iter()) {
            let h = dot(qj, q);
            add_scaled(q, -h, qj);
            add_scaled(z, -h, zj);
        }
        let left = norm(q);
        // A correction already in the span (the solve only applied the kept ones) adds
        // nothing but round-off.
        if left > 1e-8 * size {
            for x in z.iter_mut().chain(q.iter_mut()) {
                *x = x.map(|y| y / left);
            }
            self.count += 1;
        }
    }
}

/// `sum a b` over all components, summed in chunks in parallel and the chunks in order, so
/// the result (and every convergence decision) does not depend on thread scheduling: a
/// resumed run repeats an uninterrupted one exactly.
fn dot(a: &[[f64; 4]], b: &[[f64; 4]]) -> f64 {
    let chunks: Vec<f64> = a
        .par_chunks(1024)
        .zip(b.par_chunks(1024))
        .map(|(a, b)| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3])
                .sum::<f64>()
        })
        .collect();
    chunks.iter().sum()
}

/// `y += a x`.
fn add_scaled(y: &mut [[f64; 4]], a: f64, x: &[[f64; 4]]) {
    y.par_iter_mut().zip(x.par_iter()).for_each(|(y, x)| {
        for c in 0..4 {
            y[c] += a * x[c];
        }
    });
}

impl TangentSolver {
    /// Scratch space for `disc`.
    pub fn new(disc: &Discretisation, settings: TangentSettings) -> Self {
        let n = disc.metrics.area.len();
        Self {
            settings,
            chain: Chain::new(disc, &settings, 5),
            differences: Differences {
                real: disc.workspace(),
                base_res: vec![[0.0; 4]; n],
                perturbed: vec![[0.0; 4]; n],
                perturbed_res: vec![[0.0; 4]; n],
            },
            batch: disc.workspace(),
            batch_state: vec![[Dual5::from(0.0); 4]; n],
            batch_res: vec![[Dual5::from(0.0); 4]; n],
            forcing_parts: zero_tangents(n),
            start_parts: zero_tangents(n),
            jacobian: None,
        }
    }

    /// The settings.
    pub fn settings(&self) -> &TangentSettings {
        &self.settings
    }

    /// Solves the tangent equations at the (converged) `flow` and kinematics `kin`, starting
    /// from the guess in `tangents`, which it overwrites with the solution. The flow's time
    /// term ([`SteadySolver::time_term`]) holds the same physical-time coefficient as `time`.
    /// A time step may hand over the flow's block Jacobian of the step as `preconditioner`;
    /// otherwise the solver assembles its own at `flow`.
    ///
    /// The five equations are solved one after the other, each lagging tangent after the one
    /// it lags (whose term is then known); a steady solve runs its two chains, alpha,
    /// alpha_dot, alpha_ddot and q, q_dot, one per thread, since its multigrid cycle sweeps
    /// the whole ring of lines on one thread. Each starts by removing from its exact defect the
    /// part the earlier equations' corrections can remove (`Recycled`: their images under
    /// the common operator are the changes they made to their own exact defects, so this
    /// costs no evaluation; on the reference case, at the same tolerance, it halves the time
    /// step's GMRES iterations). Then restarted GMRES with the Jacobian-vector product of the
    /// assembled [`ExactJacobian`] in a steady solve and a difference of the real residual in
    /// a time step, each cycle started from the exact (dual) defect, preconditioned by the
    /// block Gauss-Seidel sweep of the first-order Jacobian in a time step and by a
    /// multigrid V-cycle of it in a steady solve (on 300 x 100, 700 GMRES iterations for the
    /// five steady tangents against 2224 with the sweep; in a time step the physical-time
    /// term leaves the coarse levels nothing to gain). Solving them stacked instead couples
    /// forcings of very different sizes (`dR/dq_dot` grows with the far-field radius) and
    /// stalls GMRES.
    ///
    /// [`SteadySolver::time_term`]: crate::time::SteadySolver::time_term
    pub fn solve(
        &mut self,
        flow: LinearisedFlow,
        kin: &Kinematics,
        time: Option<&TangentTime>,
        preconditioner: Option<&mut BlockJacobian>,
        tangents: &mut TangentFields,
    ) -> TangentReport {
        let LinearisedFlow {
            disc,
            state,
            time_term,
        } = flow;
        let steady = time.is_none();
        let started = Instant::now();
        // A time step's tangents may be preconditioned by the flow's Jacobian of the step,
        // assembled at the step's predicted state: one assembly saved per step.
        let jacobian = match preconditioner {
            Some(shared) => shared,
            None => {
                let settings = &self.settings;
                let jacobian = self.jacobian.get_or_insert_with(|| {
                    BlockJacobian::new(disc.ni(), disc.nj(), settings.relaxation)
                        .with_coarse_levels(settings.coarse_levels)
                });
                jacobian.use_coarse_levels(steady);
                // A steady solve sweeps the whole ring of lines: split into one arc per
                // thread, the sweep leaves out the arcs' coupling, and the five steady tangents
                // on 300 x 100 then need 700 GMRES iterations instead of 359. A time step's
                // sweep loses nothing by it.
                jacobian.sweep_whole_ring(steady);
                jacobian.assemble(disc, state, kin, time_term);
                jacobian
            }
        };
        // Every equation's forcing and start defect from two five-direction evaluations, one
        // at zero tangents and one at the start tangents, at the cost of four one-direction
        // ones; each equation's evaluations after its GMRES cycles take their background
        // correction from them.
        let clock = Instant::now();
        let batch_kin = seeded_kinematics(kin);
        self.batch_state
            .par_iter_mut()
            .zip(state.par_iter())
            .for_each(|(b, u)| *b = u.map(Dual5::from));
        disc.residual(
            &self.batch_state,
            &batch_kin,
            &mut self.batch,
            &mut self.batch_res,
        );
        split_parts(&self.batch_res, &mut self.forcing_parts);
        let starts: [&[[f64; 4]]; 5] = std::array::from_fn(|g| &tangents[g][..]);
        seed_state(state, starts, &mut self.batch_state);
        disc.residual(
            &self.batch_state,
            &batch_kin,
            &mut self.batch,
            &mut self.batch_res,
        );
        split_parts(&self.batch_res, &mut self.start_parts);
        let start_seconds = clock.elapsed().as_secs_f64();
        let problem = Problem {
            disc,
            state,
            kin,
            time,
            // Time steps measure their defects per unit area, like the flow's residual, so
            // that the thin wall cells that carry the loads count as much as the far-field
            // cells (the same accuracy for fewer iterations than unscaled). Steady solves do
            // not: on the 600 x 200 grid the alpha tangent then stalled at 0.9 of its
            // forcing, while unscaled it converges.
            per_area: !steady,
            tolerance: if steady {
                self.settings.steady_tolerance
            } else {
                self.settings.tolerance
            },
            max_cycles: self.settings.max_cycles,
            batch: &self.batch,
            forcing_parts: &self.forcing_parts,
            start_parts: &self.start_parts,
        };
        let [alpha, alpha_dot, alpha_ddot, q, q_dot] = tangents.each_mut();
        let mut chain_report = if steady {
            // A steady solve makes hundreds of products with one Jacobian: assembled, each
            // costs a sixth of a dual evaluation; a time step makes a few dozen, fewer than
            // assembling it would cost.
            let exact = ExactJacobian::new(disc, state, kin);
            let mut second = Chain::new(disc, &self.settings, 2);
            let mut second_jacobian = jacobian.clone();
            let (a, b) = rayon::join(
                || {
                    self.chain.solve(
                        &problem,
                        &mut [
                            (Parameter::Alpha, alpha),
                            (Parameter::AlphaDot, alpha_dot),
                            (Parameter::AlphaDdot, alpha_ddot),
                        ],
                        Products::Assembled(&exact),
                        jacobian,
                    )
                },
                || {
                    second.solve(
                        &problem,
                        &mut [(Parameter::Q, q), (Parameter::QDot, q_dot)],
                        Products::Assembled(&exact),
                        &mut second_jacobian,
                    )
                },
            );
            a.merge(b)
        } else {
            // A time step's GMRES products are differences of the real residual, half the
            // cost of a dual evaluation; every cycle starts from and is judged by the exact
            // dual defect, so only the Krylov iterates are inexact. With the step below, on
            // the reference grid, the exact defect after a cycle was within 11 % of GMRES's
            // estimate (1e-10: 55 %, round-off; 1e-6: 48 times, truncation).
            let differences = &mut self.differences;
            disc.residual(state, kin, &mut differences.real, &mut differences.base_res);
            // One chain of all five, so that each equation starts from the corrections of
            // all those before it.
            self.chain.solve(
                &problem,
                &mut [
                    (Parameter::Alpha, alpha),
                    (Parameter::Q, q),
                    (Parameter::AlphaDot, alpha_dot),
                    (Parameter::QDot, q_dot),
                    (Parameter::AlphaDdot, alpha_ddot),
                ],
                Products::Differences {
                    scratch: differences,
                    state_norm: max_norm(state),
                },
                jacobian,
            )
        };
        chain_report.seconds.forcing += start_seconds;
        let mut dual5 = vec![[Dual5::from(0.0); 4]; 2 * disc.ni()];
        let fields: [&[[f64; 4]]; 5] = std::array::from_fn(|g| &tangents[g][..2 * disc.ni()]);
        seed_state(&state[..2 * disc.ni()], fields, &mut dual5);
        let dual = disc.coefficients(&dual5, &seeded_kinematics(kin));
        let mut seconds = chain_report.seconds;
        seconds.total = started.elapsed().as_secs_f64();
        TangentReport {
            cycles: chain_report.cycles,
            krylov_iterations: chain_report.krylov_iterations,
            relative_defect: chain_report.relative_defect,
            coefficient_tangents: ForceCoefficients {
                cl: parts(&dual.cl),
                cd: parts(&dual.cd),
                cm: parts(&dual.cm),
            },
            seconds,
        }
    }
}

impl ChainReport {
    /// The report of two chains run side by side: their parts' times add up.
    fn merge(self, other: Self) -> Self {
        let mut seconds = self.seconds;
        seconds += other.seconds;
        Self {
            cycles: self.cycles + other.cycles,
            krylov_iterations: self.krylov_iterations + other.krylov_iterations,
            relative_defect: self.relative_defect.max(other.relative_defect),
            seconds,
        }
    }
}

impl Chain {
    /// Scratch space for `disc`, for chains of at most `equations` equations.
    fn new(disc: &Discretisation, settings: &TangentSettings, equations: usize) -> Self {
        let n = disc.metrics.area.len();
        let zero = [Dual64::from(0.0); 4];
        Self {
            seeded: disc.workspace(),
            dual_state: vec![zero; n],
            dual_res: vec![zero; n],
            dual_part: vec![[0.0; 4]; n],
            gmres: Gmres::new(4 * n, settings.krylov_dimension),
            defect: vec![[0.0; 4]; n],
            rhs: vec![[0.0; 4]; n],
            correction: vec![[0.0; 4]; n],
            area_weighted: vec![[0.0; 4]; n],
            recycled: Recycled::new(n, equations - 1),
        }
    }

    /// Solves `equations` in their order, each started from the tangent it holds, which
    /// it overwrites with the solution; a lagging tangent comes after the one it lags.
    fn solve(
        &mut self,
        problem: &Problem,
        equations: &mut [(Parameter, &mut Vec<[f64; 4]>)],
        mut products: Products,
        jacobian: &mut BlockJacobian,
    ) -> ChainReport {
        let Problem {
            disc,
            state,
            kin,
            time,
            per_area,
            tolerance,
            max_cycles,
            batch,
            forcing_parts,
            start_parts,
        } = *problem;
        let area = &disc.metrics.area;
        let c_time = time.map_or(0.0, |t| t.coefficient);
        let mut report = ChainReport::default();
        let seconds = &mut report.seconds;
        self.recycled.clear();
        for e in 0..equations.len() {
            let (done, rest) = equations.split_at_mut(e);
            let (g, tangent) = &mut rest[0];
            let g = *g;
            let i = g.index();
            let seeded_kin = one_parameter_kinematics(kin, g);
            self.seeded.adopt_background(batch, i);
            let history = time.map(|t| &t.history[i][..]);
            let v: &mut Vec<[f64; 4]> = tangent;
            let lag = g.lag().map(|l| {
                let (_, lagged) = done
                    .iter()
                    .find(|(p, _)| *p == l)
                    .expect("a lagging tangent comes after the one it lags");
                &lagged[..]
            });
            // The forcing the defect is measured against: `dR/dp_g + area v_lag`, the
            // defect of the steady equation at a zero tangent. The history term is left
            // out: it is of the size of the tangent over the step and would let the part that
            // changes within a step go unconverged.
            let clock = Instant::now();
            self.correction.fill([0.0; 4]);
            defect(
                area,
                0.0,
                &self.correction,
                None,
                lag,
                &forcing_parts[i],
                per_area,
                &mut self.defect,
            );
            let forcing = norm(&self.defect);
            seconds.forcing += clock.elapsed().as_secs_f64();
            let reference = if forcing > 0.0 { forcing } else { 1.0 };
            let mut cycles = 0;
            loop {
                let clock = Instant::now();
                let residual_part = if cycles == 0 {
                    &start_parts[i]
                } else {
                    seed_one(state, v, &mut self.dual_state);
                    disc.residual(
                        &self.dual_state,
                        &seeded_kin,
                        &mut self.seeded,
                        &mut self.dual_res,
                    );
                    self.dual_part
                        .par_iter_mut()
                        .zip(self.dual_res.par_iter())
                        .for_each(|(p, r)| *p = r.map(|x| x.eps));
                    &self.dual_part
                };
                defect(
                    area,
                    c_time,
                    v,
                    history,
                    lag,
                    residual_part,
                    per_area,
                    &mut self.defect,
                );
                if cycles == 0 {
                    self.recycled.start(v, &self.defect);
                    self.recycled.deflate(v, &mut self.defect);
                }
                let relative = norm(&self.defect) / reference;
                seconds.defects += clock.elapsed().as_secs_f64();
                if relative <= tolerance || cycles >= max_cycles {
                    report.relative_defect = report.relative_defect.max(relative);
                    break;
                }
                for (r, d) in self.rhs.iter_mut().zip(&self.defect) {
                    *r = d.map(|x| -x);
                }
                let target = (tolerance / relative).min(0.5);
                let Self {
                    gmres,
                    correction,
                    area_weighted,
                    ..
                } = self;
                let (mut product_seconds, mut preconditioner_seconds) = (0.0, 0.0);
                let apply = |z: &[f64], out: &mut [f64]| {
                    let clock = Instant::now();
                    let z = z.as_chunks::<4>().0;
                    let out = out.as_chunks_mut::<4>().0;
                    match &mut products {
                        Products::Assembled(jacobian) => jacobian.multiply(z, out),
                        Products::Differences {
                            scratch: d,
                            state_norm,
                        } => {
                            let z_norm = max_norm(z);
                            let eps = if z_norm > 0.0 {
                                1e-9 * (1.0 + *state_norm) / z_norm
                            } else {
                                1.0
                            };
                            d.perturbed
                                .par_iter_mut()
                                .zip(state.par_iter().zip(z.par_iter()))
                                .for_each(|(p, (u, z))| {
                                    *p = std::array::from_fn(|c| u[c] + eps * z[c]);
                                });
                            disc.residual(&d.perturbed, kin, &mut d.real, &mut d.perturbed_res);
                            out.par_iter_mut()
                                .zip(d.perturbed_res.par_iter().zip(d.base_res.par_iter()))
                                .for_each(|(o, (r, b))| {
                                    *o = std::array::from_fn(|c| (r[c] - b[c]) / eps);
                                });
                        }
                    }
                    out.par_iter_mut().enumerate().for_each(|(k, o)| {
                        for c in 0..4 {
                            let d = area[k] * c_time * z[k][c] + o[c];
                            o[c] = if per_area { d / area[k] } else { d };
                        }
                    });
                    product_seconds += clock.elapsed().as_secs_f64();
                };
                let precondition = |z: &[f64], out: &mut [f64]| {
                    let clock = Instant::now();
                    for ((w, z), a) in area_weighted.iter_mut().zip(z.as_chunks::<4>().0).zip(area)
                    {
                        *w = if per_area { z.map(|x| x * a) } else { *z };
                    }
                    jacobian.apply(area_weighted, out.as_chunks_mut::<4>().0);
                    preconditioner_seconds += clock.elapsed().as_secs_f64();
                };
                let clock = Instant::now();
                let k = gmres.solve(
                    self.rhs.as_flattened(),
                    correction.as_flattened_mut(),
                    target,
                    apply,
                    precondition,
                );
                seconds.krylov +=
                    clock.elapsed().as_secs_f64() - product_seconds - preconditioner_seconds;
                seconds.products += product_seconds;
                seconds.preconditioner += preconditioner_seconds;
                cycles += 1;
                report.krylov_iterations += k.iterations;
                for (x, d) in v.iter_mut().zip(correction.iter()) {
                    for c in 0..4 {
                        x[c] += d[c];
                    }
                }
            }
            report.cycles += cycles;
            self.recycled.add(v, &self.defect);
        }
        report
    }
}

/// Kinematics with only parameter `g` seeded.
pub(crate) fn one_parameter_kinematics(kin: &Kinematics, g: Parameter) -> Kinematics<Dual64> {
    kinematics_with(kin, |p, x| {
        if p == g {
            Dual64::from(x).derivative()
        } else {
            Dual64::from(x)
        }
    })
}

/// Fills `out` with `U + eps v`.
pub(crate) fn seed_one(state: &[[f64; 4]], v: &[[f64; 4]], out: &mut [[Dual64; 4]]) {
    out.par_iter_mut()
        .zip(state.par_iter().zip(v.par_iter()))
        .for_each(|(d, (u, v))| *d = std::array::from_fn(|c| Dual64::new(u[c], v[c])));
}

/// The defect of one tangent equation, `area (c v + h + v_lag) + r` with `r` the dual part of
/// the residual, into `out`, divided by the cell area when `per_area`.
#[allow(clippy::too_many_arguments)]
fn defect(
    area: &[f64],
    c_time: f64,
    v: &[[f64; 4]],
    history: Option<&[[f64; 4]]>,
    lag: Option<&[[f64; 4]]>,
    residual_part: &[[f64; 4]],
    per_area: bool,
    out: &mut [[f64; 4]],
) {
    out.par_iter_mut().enumerate().for_each(|(k, d)| {
        *d = std::array::from_fn(|c| {
            let mut t = c_time * v[k][c];
            if let Some(h) = history {
                t += h[k][c];
            }
            if let Some(l) = lag {
                t += l[k][c];
            }
            let d = area[k] * t + residual_part[k][c];
            if per_area { d / area[k] } else { d }
        });
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A non-symmetric operator on `n` cells coupling neighbours, and `A v + b`.
    fn operator(v: &[[f64; 4]]) -> Vec<[f64; 4]> {
        let n = v.len();
        (0..n)
            .map(|k| {
                let left = v[(k + n - 1) % n];
                std::array::from_fn(|c| {
                    (2.0 + 0.1 * (k + c) as f64) * v[k][c] - 0.7 * left[c] + 0.2 * v[k][(c + 1) % 4]
                })
            })
            .collect()
    }

    fn defect_of(v: &[[f64; 4]], b: &[[f64; 4]]) -> Vec<[f64; 4]> {
        operator(v)
            .iter()
            .zip(b)
            .map(|(a, b)| std::array::from_fn(|c| a[c] + b[c]))
            .collect()
    }

    fn field(n: usize, seed: f64) -> Vec<[f64; 4]> {
        (0..n)
            .map(|k| std::array::from_fn(|c| (seed * (k * 4 + c + 1) as f64).sin()))
            .collect()
    }

    /// Deflating by the corrections of earlier solves keeps the defect that of the moved
    /// tangent, never raises its norm, and removes a defect that lies in their span entirely.
    #[test]
    fn deflation_keeps_the_defect_exact_and_removes_the_span() {
        let n = 3000;
        let mut recycled = Recycled::new(n, 4);
        let mut directions = Vec::new();
        for s in 0..3 {
            let b = field(n, 0.3 + s as f64);
            let start = field(n, 1.7 + s as f64);
            let start_defect = defect_of(&start, &b);
            recycled.start(&start, &start_defect);
            let end: Vec<[f64; 4]> = start
                .iter()
                .zip(field(n, 2.9 + s as f64))
                .map(|(a, d)| std::array::from_fn(|c| a[c] + 0.1 * d[c]))
                .collect();
            directions.push(operator(
                &end.iter()
                    .zip(&start)
                    .map(|(e, a)| std::array::from_fn(|c| e[c] - a[c]))
                    .collect::<Vec<[f64; 4]>>(),
            ));
            recycled.add(&end, &defect_of(&end, &b));
        }
        assert_eq!(recycled.count, 3);

        let b = field(n, 5.1);
        let mut v = field(n, 6.3);
        let mut defect = defect_of(&v, &b);
        let before = norm(&defect);
        recycled.deflate(&mut v, &mut defect);
        let exact = defect_of(&v, &b);
        let gap = defect
            .iter()
            .zip(&exact)
            .flat_map(|(a, e)| (0..4).map(move |c| (a[c] - e[c]).abs()))
            .fold(0.0, f64::max);
        assert!(gap < 1e-12 * before, "deflated defect off by {gap:e}");
        assert!(norm(&defect) <= before);

        // A defect made of the kept images alone: deflation leaves round-off.
        let mut v = field(n, 7.7);
        let shift: Vec<[f64; 4]> = defect_of(&v, &vec![[0.0; 4]; n])
            .iter()
            .zip(&directions[0])
            .zip(&directions[2])
            .map(|((a, d0), d2)| std::array::from_fn(|c| 0.5 * d0[c] - 2.0 * d2[c] - a[c]))
            .collect();
        let mut defect = defect_of(&v, &shift);
        let size = norm(&defect);
        recycled.deflate(&mut v, &mut defect);
        assert!(norm(&defect) < 1e-12 * size, "{:e}", norm(&defect) / size);
        let exact = defect_of(&v, &shift);
        assert!(norm(&exact) < 1e-11 * size, "{:e}", norm(&exact) / size);
    }
}
