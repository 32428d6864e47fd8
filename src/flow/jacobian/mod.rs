//! The first-order block Jacobian of the residual, for preconditioning.
//!
//! Each block is the exact derivative, by dual numbers, of the same kernels the residual uses
//! (numerical flux of piecewise-constant states, slip-wall flux with its extrapolated
//! pressure, characteristic far-field flux, frame source terms), so nothing is differentiated
//! by hand. Left out: the second-order reconstruction (its stencil is wider) and the global
//! coupling of the far-field vortex to the lift. Applied as one symmetric block Gauss-Seidel
//! sweep, `(D + L) D^-1 (D + U)`, it preconditions the Newton-GMRES iteration far better than
//! the scalar LU-SGS diagonal; with `D` the block-tridiagonal matrix of each wall-normal grid
//! line (line Gauss-Seidel) it also inverts the stiff coupling across the thin cells at the
//! wall exactly.
//!
//! The blocks are real; the time term on the diagonal and the vectors swept may be complex
//! ([`SystemScalar`]), which makes the same sweep the preconditioner of the frequency-domain
//! tangents, `(i w area + dR/dU) U_hat = -R_g`.

use nalgebra::{Const, Matrix4, U1, Vector4};
use num_dual::DualSVec64;
use rayon::prelude::*;

use crate::flow::boundary::{far_field_state, slip_wall_flux};
use crate::flow::flux::NumericalFlux;
use crate::flow::residual::{Discretisation, FrameTerms, InnerBoundary};
use crate::kinematics::Kinematics;
use crate::linalg::SystemScalar;

mod direct;
mod exact;
mod ilu;
mod multigrid;

pub use direct::JacobianLu;
pub use exact::ExactJacobian;
pub use ilu::{IluOrdering, JacobianIlu};
use multigrid::CoarseLevel;

/// Conservative state seeded as directions `offset .. offset + 4` of an `N`-direction dual.
fn seeded<const N: usize>(u: &[f64; 4], offset: usize) -> [DualSVec64<N>; 4] {
    std::array::from_fn(|c| DualSVec64::from_re(u[c]).derivative(offset + c))
}

/// The derivatives of four dual components, as rows of a `4 x N` array.
fn rows<const N: usize>(f: &[DualSVec64<N>; 4]) -> [[f64; N]; 4] {
    std::array::from_fn(|r| {
        let g = f[r].eps.unwrap_generic(Const::<N>, U1);
        std::array::from_fn(|c| g[c])
    })
}

/// A cell's four components as a vector, for the block products.
fn v<S: SystemScalar>(a: &[S; 4]) -> Vector4<S> {
    Vector4::from_column_slice(a)
}

/// A real block as a block of the system's scalar.
fn lift<S: SystemScalar>(m: &Matrix4<f64>) -> Matrix4<S> {
    m.map(S::from_real)
}

/// `m x` of a real block and a vector of the system's scalar, without lifting the block: the
/// face blocks are real also when the system is complex, so they are stored and multiplied
/// as real, at half the memory traffic and a quarter of the products.
#[inline]
fn real_mul<S: SystemScalar>(m: &Matrix4<f64>, x: Vector4<S>) -> Vector4<S> {
    Vector4::from_fn(|r, _| {
        x[0].scale(m[(r, 0)])
            + x[1].scale(m[(r, 1)])
            + x[2].scale(m[(r, 2)])
            + x[3].scale(m[(r, 3)])
    })
}

/// The four components of each of `B` vectors at one cell: the unknowns of a sweep over a
/// batch of right-hand sides.
pub type Cell<S, const B: usize> = [[S; 4]; B];

/// [`real_mul`] of each vector of a cell, the block held in `f64` or, where it only
/// preconditions, `f32`.
#[inline]
fn real_mul_cell<S: SystemScalar, T: nalgebra::Scalar + Copy + Into<f64>, const B: usize>(
    m: &Matrix4<T>,
    x: &Cell<S, B>,
) -> Cell<S, B> {
    std::array::from_fn(|b| {
        let x = &x[b];
        std::array::from_fn(|r| {
            x[0].scale(m[(r, 0)].into())
                + x[1].scale(m[(r, 1)].into())
                + x[2].scale(m[(r, 2)].into())
                + x[3].scale(m[(r, 3)].into())
        })
    })
}

/// `m x` of each vector of a cell.
#[inline]
fn mul_cell<S: SystemScalar, const B: usize>(m: &Matrix4<S>, x: &Cell<S, B>) -> Cell<S, B> {
    std::array::from_fn(|b| {
        let x = &x[b];
        std::array::from_fn(|r| {
            m[(r, 0)] * x[0] + m[(r, 1)] * x[1] + m[(r, 2)] * x[2] + m[(r, 3)] * x[3]
        })
    })
}

#[inline]
fn add<S: SystemScalar, const B: usize>(x: &mut Cell<S, B>, y: &Cell<S, B>) {
    for (x, y) in x.iter_mut().zip(y) {
        for c in 0..4 {
            x[c] += y[c];
        }
    }
}

#[inline]
fn subtract<S: SystemScalar, const B: usize>(x: &mut Cell<S, B>, y: &Cell<S, B>) {
    for (x, y) in x.iter_mut().zip(y) {
        for c in 0..4 {
            x[c] -= y[c];
        }
    }
}

/// `count` cells of `B` vectors in the flat work space `v`, grown on its first use with
/// this batch size.
fn cells<S: SystemScalar, const B: usize>(v: &mut Vec<S>, count: usize) -> &mut [Cell<S, B>] {
    let len = 4 * B * count;
    if v.len() < len {
        v.resize(len, S::zero());
    }
    v[..len].as_chunks_mut::<4>().0.as_chunks_mut::<B>().0
}

fn block<S: SystemScalar, const N: usize>(rows: &[[f64; N]; 4], offset: usize) -> Matrix4<S> {
    Matrix4::from_fn(|r, c| S::from_real(rows[r][offset + c]))
}

/// How the Gauss-Seidel sweep groups the unknowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Relaxation {
    /// Cell by cell: each 4 x 4 diagonal block inverted on its own.
    Point,
    /// Grid line by grid line outward from the wall: the block-tridiagonal system of each
    /// wall-normal line solved exactly (Thomas algorithm), the lines swept around the body.
    /// The strong coupling of the thin cells near the wall, which a point sweep leaves to
    /// the Krylov iteration, is inverted directly.
    #[default]
    Line,
}

/// The face blocks a line sweep reads at one cell to couple it to the neighbouring lines,
/// stored line by line so that the sweep reads them in order instead of a grid row apart.
/// They are held in `f32`: they only precondition, and the sweep then reads a quarter less,
/// with the same GMRES iterations (docs/results.md section 4.3). The coupling within the
/// line is in the line's `f64` factors, so that each line is solved exactly.
#[derive(Debug, Clone, Copy)]
struct LineFaces {
    /// `dF/dU_left` of the cell's i-face: the coupling to the west line.
    west: Matrix4<f32>,
    /// `dF/dU_right` of the next i-face: the coupling to the east line.
    east: Matrix4<f32>,
}

/// The lines one thread sweeps: positions `p0 ..` of the order turned by `shift`
/// (`i = (p + shift) mod ni`); `closed` couples its first and last line (one arc around the
/// whole body).
#[derive(Debug, Clone, Copy)]
struct Arc {
    p0: usize,
    shift: usize,
    closed: bool,
}

/// The first-order block Jacobian `area/dt + dR/dU` of a state, factored for its
/// Gauss-Seidel sweep.
#[derive(Debug, Clone)]
pub struct BlockJacobian<S = f64> {
    ni: usize,
    nj: usize,
    relaxation: Relaxation,
    /// The diagonal block of each cell.
    diagonal: Vec<Matrix4<S>>,
    /// Point: the inverse diagonal. Line: the inverse pivots `P_j^-1` of the line's block LU
    /// factors, stored line by line (`i nj + j`).
    pivot_inverse: Vec<Matrix4<S>>,
    /// Line: `P_j^-1 U_j`, with `U_j` the block of the outer neighbour (`i nj + j`).
    pivot_upper: Vec<Matrix4<S>>,
    /// Line: `-P_j^-1 L_j`, with `L_j` the block of the inner neighbour (zero at the wall).
    pivot_lower: Vec<Matrix4<S>>,
    /// `[dF/dU_left, dF/dU_right]` of each i-face.
    i_faces: Vec<[Matrix4<f64>; 2]>,
    /// The same for each j-face (`ni (nj + 1)`; the boundary rows are not used).
    j_faces: Vec<[Matrix4<f64>; 2]>,
    /// `dR/dU` of the second cell row in the first, through the extrapolated wall pressure.
    wall_north: Vec<Matrix4<f64>>,
    /// Line: the face blocks the sweep reads at each cell, line by line (`i nj + j`) like the
    /// factors.
    line_faces: Vec<LineFaces>,
    /// Line-ordered work space of the line sweep: the solution, and the coupling to the
    /// next line in the backward sweep.
    line_scratch: Vec<S>,
    line_coupling: Vec<S>,
    /// The coarser levels of the multigrid cycle, if any.
    coarse: Option<Box<CoarseLevel<S>>>,
    /// Whether [`apply`](Self::apply) cycles through the coarse levels.
    cycling: bool,
    /// Whether each sweep runs around the whole ring of lines on one thread (for a caller
    /// that keeps the threads busy with other vectors) instead of one arc per thread.
    whole_ring: bool,
    /// Whether the V-cycle sweeps before its coarse-level correction as well as after it.
    pre_smoothing: bool,
}

impl<S: SystemScalar> BlockJacobian<S> {
    /// Storage for a grid of `ni x nj` cells.
    pub fn new(ni: usize, nj: usize, relaxation: Relaxation) -> Self {
        let zero = Matrix4::zeros();
        let lines = match relaxation {
            Relaxation::Point => 0,
            Relaxation::Line => ni * nj,
        };
        Self {
            ni,
            nj,
            relaxation,
            diagonal: vec![zero; ni * nj],
            pivot_inverse: vec![zero; ni * nj],
            pivot_upper: vec![zero; lines],
            pivot_lower: vec![zero; lines],
            i_faces: vec![[Matrix4::zeros(); 2]; ni * nj],
            j_faces: vec![[Matrix4::zeros(); 2]; ni * (nj + 1)],
            wall_north: vec![Matrix4::zeros(); ni],
            line_faces: vec![
                LineFaces {
                    west: Matrix4::zeros(),
                    east: Matrix4::zeros(),
                };
                lines
            ],
            line_scratch: Vec::with_capacity(4 * lines),
            line_coupling: Vec::with_capacity(4 * lines),
            coarse: None,
            cycling: false,
            whole_ring: false,
            pre_smoothing: true,
        }
    }

    /// How the sweep groups the unknowns.
    pub fn relaxation(&self) -> Relaxation {
        self.relaxation
    }

    /// The same with up to `levels` coarser levels below it, each merging the cells of the
    /// one above two by two ([`apply`](Self::apply) is then a multigrid V-cycle).
    pub fn with_coarse_levels(mut self, levels: usize) -> Self {
        self.coarse = CoarseLevel::hierarchy(self.ni, self.nj, levels, &self);
        self.cycling = self.coarse.is_some();
        self
    }

    /// Sweeps around the whole ring of lines on one thread (`true`), on this level and the
    /// coarse ones, instead of one arc per thread: the sweep is then the exact Gauss-Seidel
    /// sweep, where the arcs leave out their coupling (on 300 x 100 at k = 0 the frequency
    /// solves need 59 to 74 GMRES iterations with it, 123 to 163 with two arcs).
    pub fn sweep_whole_ring(&mut self, on: bool) {
        self.whole_ring = on;
        if let Some(coarse) = self.coarse.as_deref_mut() {
            coarse.sweep_whole_ring(on);
        }
    }

    /// Makes the V-cycle sweep before its coarse-level correction as well as after it
    /// (`true`, the default), or only after it (`false`: the cycle then starts from the
    /// coarse-level correction of the right-hand side). Without the first sweep and the
    /// defect after it a cycle costs about half as much; the steady reference case then
    /// takes 139 GMRES iterations instead of 119 in less time, the frequency-domain and
    /// steady tangents about 40 % more iterations in about the same time
    /// (docs/results.md section 4.8).
    pub fn pre_smooth(&mut self, on: bool) {
        self.pre_smoothing = on;
        if let Some(coarse) = self.coarse.as_deref_mut() {
            coarse.pre_smooth(on);
        }
    }

    /// The parts of the grid a sweep is split into, one per thread.
    fn parts(&self) -> usize {
        if self.whole_ring {
            1
        } else {
            rayon::current_num_threads()
        }
    }

    /// Turns the coarse levels on or off for the next assemblies and applications (a
    /// well-conditioned system, such as a time step's, is preconditioned as well by the
    /// sweep alone, at a third of the cost).
    pub fn use_coarse_levels(&mut self, on: bool) {
        self.cycling = on && self.coarse.is_some();
    }

    /// Frees the coarse levels, for a solver that will not cycle again.
    pub fn drop_coarse_levels(&mut self) {
        self.coarse = None;
        self.cycling = false;
    }

    /// Assembles the Jacobian of `disc` at `state` and `kin`, with `time_term[k] I` (the
    /// pseudo- and physical-time terms, complex for a harmonic time dependence) added to each
    /// diagonal block.
    pub fn assemble(
        &mut self,
        disc: &Discretisation,
        state: &[[f64; 4]],
        kin: &Kinematics,
        time_term: &[S],
    ) {
        let (ni, nj) = (self.ni, self.nj);
        let gas = disc.gas;
        let flux = disc.flux.preconditioning();
        let m = &disc.metrics;
        let face_blocks = |ul: &[f64; 4], ur: &[f64; 4], n: [f64; 2]| {
            let wl = gas.primitive(&seeded::<8>(ul, 0));
            let wr = gas.primitive(&seeded::<8>(ur, 4));
            let r = rows(&flux.flux(&gas, &wl, &wr, n));
            [block::<f64, 8>(&r, 0), block(&r, 4)]
        };
        self.i_faces
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, faces)| {
                for (i, f) in faces.iter_mut().enumerate() {
                    let l = j * ni + (i + ni - 1) % ni;
                    *f = face_blocks(&state[l], &state[j * ni + i], m.i_normal[j * ni + i]);
                }
            });
        self.j_faces[ni..nj * ni]
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(jm1, faces)| {
                let j = jm1 + 1;
                for (i, f) in faces.iter_mut().enumerate() {
                    let k = j * ni + i;
                    *f = face_blocks(&state[k - ni], &state[k], m.j_normal[k]);
                }
            });

        let frame = FrameTerms::new(kin);
        let (i_faces, j_faces) = (&self.i_faces, &self.j_faces);
        let cl = disc
            .held_lift
            .unwrap_or_else(|| disc.coefficients(state, kin).cl);
        let wall_north: Vec<Matrix4<f64>> = (0..ni)
            .map(|i| match disc.inner_boundary {
                InnerBoundary::SlipWall => {
                    // R_k holds -F_wall(p_w), p_w = p0 + w (p0 - p1).
                    let w = disc.wall_extrapolation[i];
                    let u1 = seeded::<4>(&state[ni + i], 0);
                    let p1 = gas.primitive(&u1)[3];
                    let f = slip_wall_flux(p1 * (-w), m.j_normal[i]);
                    -block::<f64, 4>(&rows(&f), 0)
                }
                InnerBoundary::FarField => Matrix4::zeros(),
            })
            .collect();
        self.diagonal
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, diag)| {
                for (i, d) in diag.iter_mut().enumerate() {
                    let k = j * ni + i;
                    let east = j * ni + (i + 1) % ni;
                    let mut a = Matrix4::identity() * time_term[k];
                    let mut faces = i_faces[east][0] - i_faces[k][1];
                    if j + 1 < nj {
                        faces += j_faces[k + ni][0];
                    }
                    if j > 0 {
                        faces -= j_faces[k][1];
                    }
                    a += lift(&faces);
                    let u = seeded::<4>(&state[k], 0);
                    let w = gas.primitive(&u);
                    let c = m.centroid[k];
                    let r = [c[0] - disc.pivot[0], c[1] - disc.pivot[1]];
                    let frame = FrameTerms {
                        a0: frame.a0.map(DualSVec64::from),
                        omega: frame.omega.into(),
                        omega_dot: frame.omega_dot.into(),
                    };
                    a -= block::<S, 4>(&rows(&frame.source(&w, r)), 0).scale(m.area[k]);
                    if j == 0 {
                        let n = m.j_normal[i];
                        let f = match disc.inner_boundary {
                            InnerBoundary::SlipWall => {
                                let p0 = w[3] * (1.0 + disc.wall_extrapolation[i]);
                                slip_wall_flux(p0, n)
                            }
                            InnerBoundary::FarField => {
                                let un = disc.wall_unit_normal[i];
                                let ext = disc
                                    .exterior_state(kin, m.j_face_centre[i], cl, false)
                                    .map(DualSVec64::from);
                                let ghost = far_field_state(&gas, &w, &ext, [-un[0], -un[1]]);
                                flux.flux(&gas, &ghost, &w, n)
                            }
                        };
                        a -= block(&rows(&f), 0);
                    }
                    if j + 1 == nj {
                        let n = m.j_normal[k + ni];
                        let x = m.j_face_centre[k + ni];
                        let ext = disc
                            .exterior_state(kin, x, cl, disc.vortex_correction)
                            .map(DualSVec64::from);
                        let ghost = far_field_state(&gas, &w, &ext, disc.far_normal[i]);
                        a += block(&rows(&flux.flux(&gas, &w, &ghost, n)), 0);
                    }
                    *d = a;
                }
            });
        self.wall_north = wall_north;
        self.factor(time_term);
        if self.cycling
            && let Some(mut coarse) = self.coarse.take()
        {
            coarse.coarsen(self, time_term);
            self.coarse = Some(coarse);
        }
    }

    /// The inverse diagonal (point) or the block LU factors of every wall-normal line (line).
    /// A singular block, possible only far from any physical state, is replaced by the
    /// inverse of its time term.
    fn factor(&mut self, time_term: &[S]) {
        let (ni, nj) = (self.ni, self.nj);
        let invert = |a: &Matrix4<S>, k: usize| {
            a.try_inverse().unwrap_or_else(|| {
                let t = time_term[k];
                Matrix4::identity()
                    * if t.modulus() > 0.0 {
                        t.recip()
                    } else {
                        S::from_real(1.0 / f64::MIN_POSITIVE)
                    }
            })
        };
        match self.relaxation {
            Relaxation::Point => {
                let diagonal = &self.diagonal;
                self.pivot_inverse
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(k, p)| *p = invert(&diagonal[k], k));
            }
            Relaxation::Line => {
                let (diagonal, i_faces, j_faces, wall_north) = (
                    &self.diagonal,
                    &self.i_faces,
                    &self.j_faces,
                    &self.wall_north,
                );
                self.pivot_inverse
                    .par_chunks_mut(nj)
                    .zip(self.pivot_upper.par_chunks_mut(nj))
                    .zip(self.pivot_lower.par_chunks_mut(nj))
                    .zip(self.line_faces.par_chunks_mut(nj))
                    .enumerate()
                    .for_each(
                        |(i, (((pivot_inverse, pivot_upper), pivot_lower), faces))| {
                            for j in 0..nj {
                                let k = j * ni + i;
                                faces[j] = LineFaces {
                                    west: i_faces[k][0].cast(),
                                    east: i_faces[j * ni + (i + 1) % ni][1].cast(),
                                };
                                let mut pivot = diagonal[k];
                                if j > 0 {
                                    pivot += lift::<S>(&j_faces[k][0]) * pivot_upper[j - 1];
                                }
                                pivot_inverse[j] = invert(&pivot, k);
                                if j > 0 {
                                    pivot_lower[j] = pivot_inverse[j] * lift(&j_faces[k][0]);
                                }
                                if j + 1 < nj {
                                    let mut upper = j_faces[k + ni][1];
                                    if j == 0 {
                                        upper += wall_north[i];
                                    }
                                    pivot_upper[j] = pivot_inverse[j] * lift(&upper);
                                }
                            }
                        },
                    );
            }
        }
    }

    /// `x = M^-1 b`: the symmetric sweep, or with coarse levels one V-cycle of them.
    pub fn apply(&mut self, b: &[[S; 4]], x: &mut [[S; 4]]) {
        self.apply_batch::<1>(b.as_chunks().0, x.as_chunks_mut().0);
    }

    /// `x = M^-1 b` for a batch of `B` vectors at once, held cell by cell: each block is read
    /// once for all of them, which is most of the cost of a sweep.
    pub fn apply_batch<const B: usize>(&mut self, b: &[Cell<S, B>], x: &mut [Cell<S, B>]) {
        match self.coarse.take() {
            Some(mut coarse) if self.cycling => {
                coarse.cycle(self, b, x);
                self.coarse = Some(coarse);
            }
            coarse => {
                self.coarse = coarse;
                self.sweep(b, x);
            }
        }
    }

    /// `x = (D + U)^-1 D (D + L)^-1 b`: one symmetric block Gauss-Seidel sweep, point or
    /// line by line, split into one part of the grid per thread (the faces between parts are
    /// left out).
    fn sweep<const B: usize>(&mut self, b: &[Cell<S, B>], x: &mut [Cell<S, B>]) {
        match self.relaxation {
            Relaxation::Point => self.apply_points(b, x),
            Relaxation::Line => self.apply_lines(b, x),
        }
    }

    /// The point sweep, one block of grid rows per thread.
    fn apply_points<const B: usize>(&self, b: &[Cell<S, B>], x: &mut [Cell<S, B>]) {
        let (ni, nj) = (self.ni, self.nj);
        let blocks = self.parts().clamp(1, (nj / 4).max(1));
        let rows_per_block = nj.div_ceil(blocks);
        x.par_chunks_mut(rows_per_block * ni)
            .enumerate()
            .for_each(|(blk, x)| self.sweep_points(b, blk * rows_per_block, x));
    }

    /// The line sweep, one arc of wall-normal lines per thread. The arcs are turned by half
    /// an arc so that none ends at the wake cut (`i = 0`), where the grid lines meet behind
    /// the trailing edge.
    fn apply_lines<const B: usize>(&mut self, b: &[Cell<S, B>], x: &mut [Cell<S, B>]) {
        let (ni, nj) = (self.ni, self.nj);
        let arcs = self.parts().clamp(1, (ni / 8).max(1));
        let per_arc = ni.div_ceil(arcs);
        let shift = if arcs > 1 { ni - per_arc / 2 } else { 0 };
        let mut scratch = std::mem::take(&mut self.line_scratch);
        let mut coupling = std::mem::take(&mut self.line_coupling);
        let this = &*self;
        let lines = cells::<S, B>(&mut scratch, ni * nj);
        cells::<S, B>(&mut coupling, ni * nj)
            .par_chunks_mut(per_arc * nj)
            .zip(lines.par_chunks_mut(per_arc * nj))
            .enumerate()
            .for_each(|(arc, (upper, lines))| {
                let arc = Arc {
                    p0: arc * per_arc,
                    shift,
                    closed: arcs == 1,
                };
                this.sweep_lines(b, arc, lines, &mut upper[..nj]);
            });
        let lines = &*lines;
        x.par_chunks_mut(ni).enumerate().for_each(|(j, row)| {
            for (i, x) in row.iter_mut().enumerate() {
                *x = lines[((i + ni - shift) % ni) * nj + j];
            }
        });
        self.line_scratch = scratch;
        self.line_coupling = coupling;
    }

    /// Solves one line's block-tridiagonal system in place: `line` holds the right-hand
    /// side on entry and the solution on exit.
    fn solve_line<const B: usize>(&self, i: usize, line: &mut [Cell<S, B>]) {
        let nj = self.nj;
        let factors = i * nj..(i + 1) * nj;
        let (pivot_inverse, pivot_upper, pivot_lower) = (
            &self.pivot_inverse[factors.clone()],
            &self.pivot_upper[factors.clone()],
            &self.pivot_lower[factors],
        );
        // `P_j^-1 b_j` does not wait for the cell below: only one product per cell is on the
        // recurrence's chain.
        let mut below = [[S::zero(); 4]; B];
        for (j, y) in line.iter_mut().enumerate() {
            let mut g = mul_cell(&pivot_inverse[j], y);
            if j > 0 {
                add(&mut g, &mul_cell(&pivot_lower[j], &below));
            }
            *y = g;
            below = g;
        }
        for j in (0..nj - 1).rev() {
            let above = mul_cell(&pivot_upper[j], &line[j + 1]);
            subtract(&mut line[j], &above);
        }
    }

    /// Forward and backward line sweeps over the lines of an arc, held line by line in
    /// `lines`; `upper` is one line of work space.
    fn sweep_lines<const B: usize>(
        &self,
        b: &[Cell<S, B>],
        arc: Arc,
        lines: &mut [Cell<S, B>],
        upper: &mut [Cell<S, B>],
    ) {
        let (ni, nj) = (self.ni, self.nj);
        let Arc { p0, shift, closed } = arc;
        let count = lines.len() / nj;
        let line_of = |p: usize| (p0 + p + shift) % ni;
        // (D + L) y = b: the lower neighbours are the west line, and for a closed arc the
        // east neighbour of the last line.
        for p in 0..count {
            let i = line_of(p);
            let faces = &self.line_faces[i * nj..(i + 1) * nj];
            let (done, rest) = lines.split_at_mut(p * nj);
            let line = &mut rest[..nj];
            for (j, r) in line.iter_mut().enumerate() {
                *r = b[j * ni + i];
                if p > 0 {
                    add(r, &real_mul_cell(&faces[j].west, &done[(p - 1) * nj + j]));
                }
                if closed && p + 1 == count && count > 1 {
                    subtract(r, &real_mul_cell(&faces[j].east, &done[j]));
                }
            }
            self.solve_line(i, line);
        }
        // (D + U) x = D y, so x = y - D^-1 U x: the upper neighbours are the east line, and
        // for a closed arc the west neighbour of the first line.
        for p in (0..count).rev() {
            let i = line_of(p);
            let faces = &self.line_faces[i * nj..(i + 1) * nj];
            for (j, s) in upper.iter_mut().enumerate() {
                *s = [[S::zero(); 4]; B];
                if p + 1 < count {
                    let x = &lines[(p + 1) * nj + j];
                    add(s, &real_mul_cell(&faces[j].east, x));
                }
                if closed && p == 0 && count > 1 {
                    let x = &lines[(count - 1) * nj + j];
                    subtract(s, &real_mul_cell(&faces[j].west, x));
                }
            }
            self.solve_line(i, upper);
            for (x, z) in lines[p * nj..(p + 1) * nj].iter_mut().zip(upper.iter()) {
                subtract(x, z);
            }
        }
    }

    fn sweep_points<const B: usize>(&self, b: &[Cell<S, B>], j0: usize, x: &mut [Cell<S, B>]) {
        let ni = self.ni;
        let rows = x.len() / ni;
        let base = j0 * ni;
        // Lower neighbours: west (i > 0), the periodic east neighbour of i = ni - 1, south.
        for jl in 0..rows {
            let j = j0 + jl;
            for i in 0..ni {
                let k = j * ni + i;
                let mut r = b[k];
                if i > 0 {
                    add(
                        &mut r,
                        &real_mul_cell(&self.i_faces[k][0], &x[k - 1 - base]),
                    );
                }
                if i == ni - 1 {
                    subtract(
                        &mut r,
                        &real_mul_cell(&self.i_faces[j * ni][1], &x[j * ni - base]),
                    );
                }
                if jl > 0 {
                    add(
                        &mut r,
                        &real_mul_cell(&self.j_faces[k][0], &x[k - ni - base]),
                    );
                }
                x[k - base] = mul_cell(&self.pivot_inverse[k], &r);
            }
        }
        // Upper neighbours: east (i < ni - 1), the periodic west neighbour of i = 0, north.
        for jl in (0..rows).rev() {
            let j = j0 + jl;
            for i in (0..ni).rev() {
                let k = j * ni + i;
                let mut s = [[S::zero(); 4]; B];
                if i + 1 < ni {
                    add(
                        &mut s,
                        &real_mul_cell(&self.i_faces[k + 1][1], &x[k + 1 - base]),
                    );
                }
                if i == 0 {
                    let west = &x[j * ni + ni - 1 - base];
                    subtract(&mut s, &real_mul_cell(&self.i_faces[k][0], west));
                }
                if jl + 1 < rows {
                    let mut north = self.j_faces[k + ni][1];
                    if j == 0 {
                        north += self.wall_north[i];
                    }
                    add(&mut s, &real_mul_cell(&north, &x[k + ni - base]));
                }
                let correction = mul_cell(&self.pivot_inverse[k], &s);
                subtract(&mut x[k - base], &correction);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::{FluxScheme, Reconstruction};
    use crate::gas::Gas;
    use crate::geometry::Metrics;
    use crate::geometry::naca::{NacaSection, TrailingEdge};
    use crate::geometry::ogrid::{OGridParams, generate};
    use num_dual::Dual64;

    /// `out = A x` with the stored blocks.
    fn multiply(jac: &BlockJacobian, x: &[[f64; 4]]) -> Vec<[f64; 4]> {
        let mut out = vec![[0.0; 4]; x.len()];
        jac.multiply(x, &mut out);
        out
    }

    /// A perturbed free stream on a small O-grid in a pitching and plunging frame, and a
    /// vector to multiply.
    pub(super) struct Fixture {
        pub(super) disc: Discretisation,
        pub(super) kin: Kinematics,
        pub(super) state: Vec<[f64; 4]>,
        pub(super) x: Vec<[f64; 4]>,
    }

    fn fixture(nj: usize) -> Fixture {
        fixture_of(16, nj)
    }

    /// The fixture on `ni x nj` cells.
    pub(super) fn fixture_of(ni: usize, nj: usize) -> Fixture {
        let section = NacaSection::new(0.12, TrailingEdge::Sharp).unwrap();
        let params = OGridParams {
            ni,
            nj,
            far_field_radius: 5.0,
            wall_spacing: 0.02,
            leading_edge_spacing: 0.02,
            trailing_edge_spacing: 0.02,
        };
        let grid = generate(&section, &params).unwrap();
        let disc = Discretisation::new(
            Gas::default(),
            Metrics::new(&grid),
            FluxScheme::Hll,
            Reconstruction::FirstOrder,
            false,
            [0.25, 0.0],
        );
        let kin = Kinematics {
            alpha_dot: 0.02,
            q: 0.03,
            q_dot: 0.01,
            ..Kinematics::steady(0.5, 0.05)
        };
        let state: Vec<[f64; 4]> = disc
            .free_stream(&kin)
            .iter()
            .enumerate()
            .map(|(k, u)| {
                let s = 1.0 + 0.05 * (k as f64 * 0.37).sin();
                [u[0] * s, u[1] * s, u[2] * s * s, u[3] * s]
            })
            .collect();
        let x: Vec<[f64; 4]> = (0..grid.cell_count())
            .map(|k| {
                let t = k as f64;
                [
                    (0.3 * t).sin(),
                    (0.7 * t).cos(),
                    (1.1 * t).sin(),
                    (0.2 * t).cos(),
                ]
            })
            .collect();
        Fixture {
            disc,
            kin,
            state,
            x,
        }
    }

    fn assembled(f: &Fixture, relaxation: Relaxation, time_term: f64) -> BlockJacobian {
        let (ni, nj) = (f.disc.ni(), f.disc.nj());
        let mut jac = BlockJacobian::new(ni, nj, relaxation);
        jac.assemble(&f.disc, &f.state, &f.kin, &vec![time_term; ni * nj]);
        jac
    }

    pub(super) fn largest_difference(a: &[[f64; 4]], b: &[[f64; 4]]) -> f64 {
        a.as_flattened()
            .iter()
            .zip(b.as_flattened())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }

    /// Without the coupling around the body the line sweep is the exact inverse: each
    /// wall-normal line, wall and far-field blocks included, solved by its block LU factors.
    #[test]
    fn line_sweep_inverts_uncoupled_lines_exactly() {
        let f = fixture(12);
        let mut jac = assembled(&f, Relaxation::Line, 50.0);
        for faces in &mut jac.i_faces {
            *faces = [Matrix4::zeros(); 2];
        }
        jac.factor(&vec![50.0; f.x.len()]);
        let mut solution = vec![[0.0; 4]; f.x.len()];
        jac.apply(&f.x, &mut solution);
        let back = multiply(&jac, &solution);
        let error = largest_difference(&back, &f.x);
        assert!(error < 1e-11, "A (line sweep b) - b = {error:e}");
    }

    /// On one thread, with the wall-normal coupling removed, every line is one cell and the
    /// line sweep is the point sweep, the coupling around the body (the periodic wrap at the
    /// wake cut included) in the same order: both give the same vector to the precision of
    /// the line sweep's `f32` couplings ([`LineFaces`]); a wrong order or sign differs by
    /// far more.
    #[test]
    fn line_sweep_of_single_cell_lines_is_the_point_sweep() {
        let f = fixture(2);
        let single = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let swept = |relaxation| {
            let mut jac = assembled(&f, relaxation, 50.0);
            for faces in &mut jac.j_faces {
                *faces = [Matrix4::zeros(); 2];
            }
            jac.wall_north.fill(Matrix4::zeros());
            jac.factor(&vec![50.0; f.x.len()]);
            let mut out = vec![[0.0; 4]; f.x.len()];
            single.install(|| jac.apply(&f.x, &mut out));
            out
        };
        let (point, line) = (swept(Relaxation::Point), swept(Relaxation::Line));
        let scale = point
            .as_flattened()
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max);
        let error = largest_difference(&point, &line);
        assert!(
            error < 1e-6 * scale,
            "point and line sweeps differ by {error:e}"
        );
    }

    /// Swept around the whole ring, the sweep is the same on any number of threads: that of
    /// one thread, where the ring is one arc.
    #[test]
    fn a_whole_ring_sweep_does_not_depend_on_the_threads() {
        let f = fixture_of(32, 8);
        let swept = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut jac = BlockJacobian::new(32, 8, Relaxation::Line).with_coarse_levels(2);
            jac.sweep_whole_ring(true);
            let mut out = vec![[0.0; 4]; f.x.len()];
            pool.install(|| {
                jac.assemble(&f.disc, &f.state, &f.kin, &vec![0.5; f.x.len()]);
                jac.apply(&f.x, &mut out);
            });
            out
        };
        assert_eq!(swept(1), swept(2));
    }

    /// The assembled blocks are the derivative of the first-order residual: their product
    /// with a vector equals the dual part of the residual evaluated on `U + eps v`, in every
    /// cell (interior, wall, far field) of a pitching and plunging frame.
    #[test]
    fn blocks_are_the_derivative_of_the_first_order_residual() {
        let f = fixture(4);
        let jac = assembled(&f, Relaxation::Point, 0.0);
        let Fixture {
            disc,
            kin,
            state,
            x,
        } = f;
        let n = state.len();
        let blocks = multiply(&jac, &x);

        let dual_state: Vec<[Dual64; 4]> = state
            .iter()
            .zip(&x)
            .map(|(u, v)| std::array::from_fn(|c| Dual64::new(u[c], v[c])))
            .collect();
        let dual_kin = Kinematics {
            v: kin.v,
            v_dot: kin.v_dot,
            alpha: Dual64::from(kin.alpha),
            alpha_dot: Dual64::from(kin.alpha_dot),
            alpha_ddot: Dual64::from(kin.alpha_ddot),
            q: Dual64::from(kin.q),
            q_dot: Dual64::from(kin.q_dot),
        };
        let mut ws = disc.workspace();
        let mut res = vec![[Dual64::from(0.0); 4]; n];
        disc.uncorrected_residual(
            &dual_state,
            &dual_kin,
            &mut ws,
            &mut res,
            InnerBoundary::SlipWall,
            false,
        );
        for k in 0..n {
            for c in 0..4 {
                let exact = res[k][c].eps;
                assert!(
                    (blocks[k][c] - exact).abs() < 1e-12 * (1.0 + exact.abs()),
                    "cell {k} component {c}: blocks {} dual {exact}",
                    blocks[k][c]
                );
            }
        }
    }
}
