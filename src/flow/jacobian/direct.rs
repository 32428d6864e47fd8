//! The first-order block Jacobian, or the local part of the exact second-order one, factored
//! exactly by sparse LU: the preconditioners that measure what limits the V-cycle.
//!
//! The V-cycle of [`multigrid`](super::multigrid) approximates the inverse of the first-order
//! Jacobian `P`, and its GMRES iterations grow with the grid. Here `P` (the five-point block
//! stencil of [`BlockJacobian`], the time term and, for a harmonic time dependence, the
//! complex shift on its diagonal), or the nine-point local part of the exact second-order
//! Jacobian ([`ExactJacobian`] without its rank-one lift coupling) with the same shift, is
//! written as one sparse matrix of `4 ni nj` unknowns, component `c` of cell `k` at index
//! `4 k + c` (the layout of the flat vectors GMRES works on), and factored by faer's
//! supernodal LU with partial pivoting after a COLAMD fill-reducing column ordering. The
//! pattern is that of the grid alone, so the ordering and the symbolic factorisation are
//! computed once and every assembly refactors only the values; one factorisation then solves
//! any number of right-hand sides, several at once.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::LuError;
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};
use nalgebra::Matrix4;

use super::exact::{STENCIL, neighbour};
use super::{BlockJacobian, ExactJacobian, lift};
use crate::linalg::SystemScalar;

/// The index type of the sparse matrix and its factors: a 512 x 512 grid has about a million
/// unknowns, far below `u32::MAX`, and the indices then take half the memory of `usize`.
type Index = u32;

/// The cells a residual depends on in the first-order Jacobian, as offsets `(di, dj)` from
/// its own cell: the nearest five of the exact Jacobian's nine.
const FIRST_ORDER: [(isize, isize); 5] = [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)];

/// Which Jacobian a [`JacobianLu`] factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stencil {
    /// The first-order block Jacobian, five points.
    FirstOrder,
    /// The local part of the exact second-order Jacobian, nine points.
    SecondOrder,
}

impl Stencil {
    fn offsets(self) -> &'static [(isize, isize)] {
        match self {
            Self::FirstOrder => &FIRST_ORDER,
            Self::SecondOrder => &STENCIL,
        }
    }
}

/// One block column: the cells `r` whose residual depends on cell `m`, each with the index
/// `s` of `m` in `r`'s stencil (`m = r + offsets[s]`), in increasing `r` as CSC requires.
fn column_cells(ni: usize, nj: usize, stencil: Stencil, m: usize) -> Vec<(usize, usize)> {
    let (i, j) = (m % ni, m / ni);
    let mut cells: Vec<(usize, usize)> = stencil
        .offsets()
        .iter()
        .enumerate()
        .filter_map(|(s, &(di, dj))| neighbour(ni, nj, i, j, (-di, -dj)).map(|r| (r, s)))
        .collect();
    cells.sort_unstable();
    cells
}

/// The sparse LU factors of a block Jacobian of an `ni x nj` grid.
#[derive(Debug)]
pub struct JacobianLu<S: SystemScalar> {
    ni: usize,
    nj: usize,
    stencil: Stencil,
    /// The matrix in compressed sparse columns, the pattern fixed, the values of the last
    /// assembly.
    matrix: SparseColMat<Index, S>,
    /// The fill-reducing ordering and the supernodal structure of the factors.
    symbolic: SymbolicLu<Index>,
    /// The numeric factors and the row pivoting of the last factorisation.
    numeric: NumericLu<Index, S>,
    /// Right-hand sides as the columns of one column-major matrix, solved together.
    columns: Vec<S>,
}

impl<S: SystemScalar> JacobianLu<S> {
    /// The pattern of the first-order five-point block stencil on `ni x nj` cells (periodic
    /// in `i`) and its symbolic factorisation, for [`factor`](Self::factor).
    pub fn first_order(ni: usize, nj: usize) -> Result<Self, LuError> {
        Self::new(ni, nj, Stencil::FirstOrder)
    }

    /// The pattern of the exact Jacobian's nine-point stencil and its symbolic
    /// factorisation, for [`factor_exact`](Self::factor_exact).
    pub fn second_order(ni: usize, nj: usize) -> Result<Self, LuError> {
        Self::new(ni, nj, Stencil::SecondOrder)
    }

    fn new(ni: usize, nj: usize, stencil: Stencil) -> Result<Self, LuError> {
        let n = 4 * ni * nj;
        let mut col_ptr: Vec<Index> = Vec::with_capacity(n + 1);
        let mut row_idx: Vec<Index> = Vec::with_capacity(n * 4 * stencil.offsets().len());
        col_ptr.push(0);
        for m in 0..ni * nj {
            let cells = column_cells(ni, nj, stencil, m);
            for _ in 0..4 {
                for &(r, _) in &cells {
                    row_idx.extend((0..4).map(|a| (4 * r + a) as Index));
                }
                col_ptr.push(row_idx.len() as Index);
            }
        }
        let values = vec![S::zero(); row_idx.len()];
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_lu(pattern.as_ref(), Default::default())?;
        Ok(Self {
            ni,
            nj,
            stencil,
            matrix: SparseColMat::new(pattern, values),
            symbolic,
            numeric: NumericLu::new(),
            columns: Vec::new(),
        })
    }

    /// Unknowns of the system, `4 ni nj`.
    pub fn dimension(&self) -> usize {
        4 * self.ni * self.nj
    }

    /// Copies the blocks of the first-order `jacobian` (assembled on the same grid) into the
    /// sparse matrix and factors it.
    pub fn factor(&mut self, jacobian: &BlockJacobian<S>) -> Result<(), LuError> {
        assert_eq!(self.stencil, Stencil::FirstOrder, "a first-order pattern");
        assert_eq!(
            (jacobian.ni, jacobian.nj),
            (self.ni, self.nj),
            "the same grid"
        );
        self.fill_and_factor(|r, m, s| first_order_block(jacobian, r, m, FIRST_ORDER[s]))
    }

    /// Copies the local blocks of the exact Jacobian `exact` (on the same grid), with
    /// `shift[k] I` added to the diagonal block of each cell `k`, into the sparse matrix and
    /// factors it.
    pub fn factor_exact(&mut self, exact: &ExactJacobian, shift: &[S]) -> Result<(), LuError> {
        assert_eq!(self.stencil, Stencil::SecondOrder, "a second-order pattern");
        assert_eq!((exact.ni, exact.nj), (self.ni, self.nj), "the same grid");
        self.fill_and_factor(|r, _, s| {
            let block = lift(&exact.blocks[r][s]);
            if s == 0 {
                block + Matrix4::identity() * shift[r]
            } else {
                block
            }
        })
    }

    /// Fills the values with `block(r, m, s)`, the block of row cell `r` and column cell
    /// `m = r + offsets[s]` of the stencil, and factors them.
    fn fill_and_factor(
        &mut self,
        block: impl Fn(usize, usize, usize) -> Matrix4<S>,
    ) -> Result<(), LuError> {
        let (ni, nj, stencil) = (self.ni, self.nj, self.stencil);
        let values = self.matrix.val_mut();
        let mut at = 0;
        for m in 0..ni * nj {
            let blocks: Vec<Matrix4<S>> = column_cells(ni, nj, stencil, m)
                .into_iter()
                .map(|(r, s)| block(r, m, s))
                .collect();
            for c in 0..4 {
                for b in &blocks {
                    for a in 0..4 {
                        values[at] = b[(a, c)];
                        at += 1;
                    }
                }
            }
        }
        let par = Par::rayon(0);
        let mut scratch = MemBuffer::try_new(
            self.symbolic
                .factorize_numeric_lu_scratch::<S>(par, Default::default()),
        )
        .map_err(|_| LuError::Generic(faer::sparse::FaerError::OutOfMemory))?;
        self.symbolic.factorize_numeric_lu(
            &mut self.numeric,
            self.matrix.as_ref(),
            par,
            MemStack::new(&mut scratch),
            Default::default(),
        )?;
        Ok(())
    }

    /// `out = A^-1 v` for each pair `(v, out)` of flat vectors (component `c` of cell `k` at
    /// `4 k + c`), solved together as the columns of one matrix.
    pub fn solve<const B: usize>(&mut self, pairs: [(&[S], &mut [S]); B]) {
        let n = self.dimension();
        self.columns.resize(n * B, S::zero());
        for ((v, _), column) in pairs.iter().zip(self.columns.chunks_mut(n)) {
            column.copy_from_slice(v);
        }
        let par = Par::rayon(0);
        let mut scratch = MemBuffer::new(self.symbolic.solve_in_place_scratch::<S>(B, par));
        LuRef::new_unchecked(&self.symbolic, &self.numeric).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut self.columns, n, B),
            par,
            MemStack::new(&mut scratch),
        );
        for ((_, out), column) in pairs.into_iter().zip(self.columns.chunks(n)) {
            out.copy_from_slice(column);
        }
    }

    /// `x = A^-1 b` of one vector held cell by cell.
    pub fn apply(&mut self, b: &[[S; 4]], x: &mut [[S; 4]]) {
        self.solve([(b.as_flattened(), x.as_flattened_mut())]);
    }
}

/// The block of the first-order Jacobian coupling row cell `r` to column cell `m`, `offset`
/// from it: the products of [`BlockJacobian::multiply`] written as matrix entries.
fn first_order_block<S: SystemScalar>(
    jacobian: &BlockJacobian<S>,
    r: usize,
    m: usize,
    offset: (isize, isize),
) -> Matrix4<S> {
    match offset {
        (0, 0) => jacobian.diagonal[m],
        // `m` is the west neighbour of `r`, across `r`'s own i-face.
        (-1, 0) => -lift(&jacobian.i_faces[r][0]),
        // `m` is the east neighbour of `r`, across `m`'s i-face.
        (1, 0) => lift(&jacobian.i_faces[m][1]),
        // `m` is the south neighbour of `r`.
        (0, -1) => -lift(&jacobian.j_faces[r][0]),
        // `m` is the north neighbour of `r`; the wall row also reaches it through the
        // extrapolated wall pressure.
        (0, 1) => {
            let mut north = jacobian.j_faces[m][1];
            if r < jacobian.ni {
                north += jacobian.wall_north[r];
            }
            lift(&north)
        }
        _ => unreachable!("{offset:?} is not in the first-order stencil"),
    }
}

#[cfg(test)]
mod tests {
    use super::super::Relaxation;
    use super::super::tests::fixture_of;
    use super::*;
    use nalgebra::Complex;

    /// The first-order factors are those of the assembled first-order Jacobian itself: for a known `x`,
    /// solving `P y = P x` gives back `x` to round-off, for the real system of a steady
    /// step and the complex one of a harmonic time dependence, on a grid with wall, far
    /// field and the periodic wake cut (a wrong sign or a block in the wrong place leaves an
    /// error of order one).
    #[test]
    fn the_factors_invert_the_first_order_jacobian() {
        fn round_trip<S: SystemScalar>(time_term: S) -> f64 {
            let (ni, nj) = (24, 10);
            let f = fixture_of(ni, nj);
            let mut jacobian = BlockJacobian::new(ni, nj, Relaxation::Point);
            jacobian.assemble(&f.disc, &f.state, &f.kin, &vec![time_term; ni * nj]);
            let x: Vec<[S; 4]> =
                f.x.iter()
                    .enumerate()
                    .map(|(k, x)| x.map(|x| S::from_real(x) + time_term.scale(0.1 * k as f64)))
                    .collect();
            let mut b = vec![[S::zero(); 4]; x.len()];
            jacobian.multiply(&x, &mut b);
            let mut lu = JacobianLu::first_order(ni, nj).unwrap();
            lu.factor(&jacobian).unwrap();
            let mut y = vec![[S::zero(); 4]; x.len()];
            lu.apply(&b, &mut y);
            let scale = x.iter().flatten().fold(0.0_f64, |m, z| m.max(z.modulus()));
            x.iter()
                .flatten()
                .zip(y.iter().flatten())
                .fold(0.0_f64, |m, (a, b)| m.max((*a - *b).modulus()))
                / scale
        }
        let real = round_trip(1e-3);
        let complex = round_trip(Complex::new(1e-3, 0.05));
        assert!(real < 1e-10, "real: {real:e}");
        assert!(complex < 1e-10, "complex: {complex:e}");
    }

    /// The second-order factors are those of the exact Jacobian's local part with its shift:
    /// with the lift held (no rank-one coupling, so the product is that local part), solving
    /// `(shift I + J) y = (shift I + J) x` for a known complex `x` gives back `x` to
    /// round-off, on a grid with MUSCL faces (blocks two cells away), wall, far field and
    /// wake cut.
    #[test]
    fn the_second_order_factors_invert_the_exact_jacobian() {
        use crate::flow::Reconstruction;
        use crate::flow::reconstruction::DEFAULT_LIMITER_THRESHOLD;
        let (ni, nj) = (20, 10);
        let mut f = fixture_of(ni, nj);
        f.disc.reconstruction = Reconstruction::VanAlbada {
            threshold: DEFAULT_LIMITER_THRESHOLD,
        };
        f.disc.held_lift = Some(0.3);
        let exact = ExactJacobian::new(&f.disc, &f.state, &f.kin);
        let shift: Vec<Complex<f64>> = (0..ni * nj)
            .map(|k| Complex::new(1e-3, 0.05 * (1.0 + 0.01 * k as f64)))
            .collect();
        let x: Vec<[Complex<f64>; 4]> =
            f.x.iter()
                .enumerate()
                .map(|(k, x)| x.map(|x| Complex::new(x, 0.1 * (k as f64 * 0.7).cos())))
                .collect();
        let mut b = vec![[Complex::new(0.0, 0.0); 4]; x.len()];
        exact.multiply(&x, &mut b);
        for ((b, x), s) in b.iter_mut().zip(&x).zip(&shift) {
            for c in 0..4 {
                b[c] += s * x[c];
            }
        }
        let mut lu = JacobianLu::second_order(ni, nj).unwrap();
        lu.factor_exact(&exact, &shift).unwrap();
        let mut y = vec![[Complex::new(0.0, 0.0); 4]; x.len()];
        lu.apply(&b, &mut y);
        let scale = x.iter().flatten().fold(0.0_f64, |m, z| m.max(z.norm()));
        let error = x
            .iter()
            .flatten()
            .zip(y.iter().flatten())
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).norm()));
        assert!(error < 1e-10 * scale, "{error:e} of {scale:e}");
    }

    /// Solved together, each right-hand side gets what it gets solved alone.
    #[test]
    fn a_batch_is_solved_as_its_vectors_one_by_one() {
        let (ni, nj) = (16, 6);
        let f = fixture_of(ni, nj);
        let time_term = Complex::new(0.3, 0.2);
        let mut jacobian = BlockJacobian::new(ni, nj, Relaxation::Point);
        jacobian.assemble(&f.disc, &f.state, &f.kin, &vec![time_term; ni * nj]);
        let mut lu = JacobianLu::first_order(ni, nj).unwrap();
        lu.factor(&jacobian).unwrap();
        let vectors: [Vec<Complex<f64>>; 2] = std::array::from_fn(|b| {
            f.x.as_flattened()
                .iter()
                .enumerate()
                .map(|(k, x)| Complex::new(*x, (b * k) as f64 * 0.01))
                .collect()
        });
        let mut together = [vec![Complex::new(0.0, 0.0); lu.dimension()], vec![]];
        together[1] = together[0].clone();
        let [t0, t1] = &mut together;
        lu.solve([
            (&vectors[0][..], &mut t0[..]),
            (&vectors[1][..], &mut t1[..]),
        ]);
        for (v, t) in vectors.iter().zip(&together) {
            let mut alone = vec![Complex::new(0.0, 0.0); lu.dimension()];
            lu.solve([(&v[..], &mut alone[..])]);
            for (a, t) in alone.iter().zip(t) {
                assert!(
                    (a - t).norm() <= 1e-13 * (1.0 + a.norm()),
                    "{a} against {t}"
                );
            }
        }
    }
}
