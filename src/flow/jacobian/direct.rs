//! The first-order block Jacobian factored exactly, by sparse LU: a preconditioner whose
//! quality does not depend on the grid.
//!
//! The V-cycle of [`multigrid`](super::multigrid) approximates the inverse of the first-order
//! Jacobian `P`; its GMRES iterations still grow with the grid. Here `P` (the five-point block
//! stencil of [`BlockJacobian`], the time term and, for a harmonic time dependence, the
//! complex shift on its diagonal) is written as one sparse matrix of `4 ni nj` unknowns,
//! component `c` of cell `k` at index `4 k + c` (the layout of the flat vectors GMRES works
//! on), and factored by faer's supernodal LU with partial pivoting after a COLAMD fill-reducing
//! column ordering. The pattern is that of the grid alone, so the ordering and the symbolic
//! factorisation are computed once and every assembly refactors only the values; one
//! factorisation then solves any number of right-hand sides, several at once.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::LuError;
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};
use nalgebra::Matrix4;

use super::{BlockJacobian, lift};
use crate::linalg::SystemScalar;

/// The index type of the sparse matrix and its factors: a 512 x 512 grid has about a million
/// unknowns, far below `u32::MAX`, and the indices then take half the memory of `usize`.
type Index = u32;

/// One block column of `P`: the cells whose residual depends on cell `m` (`m` and its four
/// neighbours, fewer at the wall and the far field), in increasing order as CSC requires.
fn block_rows(ni: usize, nj: usize, m: usize) -> Vec<usize> {
    let (i, j) = (m % ni, m / ni);
    let mut rows = vec![m, j * ni + (i + ni - 1) % ni, j * ni + (i + 1) % ni];
    if j > 0 {
        rows.push(m - ni);
    }
    if j + 1 < nj {
        rows.push(m + ni);
    }
    rows.sort_unstable();
    rows
}

/// The sparse LU factors of the first-order block Jacobian of an `ni x nj` grid.
#[derive(Debug)]
pub struct JacobianLu<S: SystemScalar> {
    ni: usize,
    nj: usize,
    /// `P` in compressed sparse columns, the pattern fixed, the values of the last assembly.
    matrix: SparseColMat<Index, S>,
    /// The fill-reducing ordering and the supernodal structure of the factors.
    symbolic: SymbolicLu<Index>,
    /// The numeric factors and the row pivoting of the last [`factor`](Self::factor).
    numeric: NumericLu<Index, S>,
    /// Right-hand sides as the columns of one column-major matrix, solved together.
    columns: Vec<S>,
}

impl<S: SystemScalar> JacobianLu<S> {
    /// The pattern of the five-point block stencil on `ni x nj` cells (periodic in `i`) and its
    /// symbolic factorisation.
    pub fn new(ni: usize, nj: usize) -> Result<Self, LuError> {
        let n = 4 * ni * nj;
        let mut col_ptr: Vec<Index> = Vec::with_capacity(n + 1);
        let mut row_idx: Vec<Index> = Vec::with_capacity(n * 20);
        col_ptr.push(0);
        for m in 0..ni * nj {
            let rows = block_rows(ni, nj, m);
            for _ in 0..4 {
                for &r in &rows {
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

    /// Copies the blocks of `jacobian` (assembled on the same grid) into the sparse matrix
    /// and factors it.
    pub fn factor(&mut self, jacobian: &BlockJacobian<S>) -> Result<(), LuError> {
        let (ni, nj) = (self.ni, self.nj);
        assert_eq!(
            (jacobian.ni, jacobian.nj),
            (ni, nj),
            "a Jacobian of another grid"
        );
        let values = self.matrix.val_mut();
        let mut at = 0;
        for m in 0..ni * nj {
            let rows = block_rows(ni, nj, m);
            let blocks: Vec<Matrix4<S>> = rows.iter().map(|&r| block(jacobian, r, m)).collect();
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

    /// `out = P^-1 v` for each pair `(v, out)` of flat vectors (component `c` of cell `k` at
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

    /// `x = P^-1 b` of one vector held cell by cell.
    pub fn apply(&mut self, b: &[[S; 4]], x: &mut [[S; 4]]) {
        self.solve([(b.as_flattened(), x.as_flattened_mut())]);
    }
}

/// The block of `P` coupling row cell `r` to column cell `m` (a neighbour or `m` itself): the
/// products of [`BlockJacobian::multiply`] written as matrix entries.
fn block<S: SystemScalar>(jacobian: &BlockJacobian<S>, r: usize, m: usize) -> Matrix4<S> {
    let ni = jacobian.ni;
    let (i, j) = (m % ni, m / ni);
    let east = j * ni + (i + 1) % ni;
    let west = j * ni + (i + ni - 1) % ni;
    if r == m {
        jacobian.diagonal[m]
    } else if r == east {
        // `m` is the west neighbour of `r`, across `r`'s own i-face.
        -lift(&jacobian.i_faces[r][0])
    } else if r == west {
        // `m` is the east neighbour of `r`, across `m`'s i-face.
        lift(&jacobian.i_faces[m][1])
    } else if r == m + ni {
        // `m` is the south neighbour of `r`.
        -lift(&jacobian.j_faces[r][0])
    } else {
        // `m` is the north neighbour of `r`; the wall row also reaches it through the
        // extrapolated wall pressure.
        let mut north = jacobian.j_faces[m][1];
        if j == 1 {
            north += jacobian.wall_north[i];
        }
        lift(&north)
    }
}

#[cfg(test)]
mod tests {
    use super::super::Relaxation;
    use super::super::tests::fixture_of;
    use super::*;
    use nalgebra::Complex;

    /// The factors are those of the assembled first-order Jacobian itself: for a known `x`,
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
            let mut lu = JacobianLu::new(ni, nj).unwrap();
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

    /// Solved together, each right-hand side gets what it gets solved alone.
    #[test]
    fn a_batch_is_solved_as_its_vectors_one_by_one() {
        let (ni, nj) = (16, 6);
        let f = fixture_of(ni, nj);
        let time_term = Complex::new(0.3, 0.2);
        let mut jacobian = BlockJacobian::new(ni, nj, Relaxation::Point);
        jacobian.assemble(&f.disc, &f.state, &f.kin, &vec![time_term; ni * nj]);
        let mut lu = JacobianLu::new(ni, nj).unwrap();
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
