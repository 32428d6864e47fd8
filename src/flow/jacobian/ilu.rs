//! A block incomplete LU with zero fill, ILU(0), of the local part of the exact second-order
//! Jacobian: a preconditioner of the second-order stencil at the memory of the matrix itself.
//!
//! The sparse LU of that local part ([`JacobianLu::second_order`](super::JacobianLu)) leaves
//! GMRES four or five iterations on any grid, but its fill grows faster than the grid. Here
//! the same matrix, `shift I + J` with `J` the nine-point blocks of [`ExactJacobian`] (no
//! rank-one lift coupling), is factored as `L U` with `L` unit block lower and `U` block upper
//! triangular, both kept on the nine-point pattern of `J` itself: every update that would
//! fall outside the pattern is dropped. The factors reproduce the matrix on its pattern. The
//! cells are taken in the order [`IluOrdering`] says; what is "lower" is decided by that order,
//! so the cells across the periodic wake cut are handled as any other.

use nalgebra::{Matrix4, Vector4};

use super::exact::{STENCIL, neighbour};
use super::{Cell, ExactJacobian, lift};
use crate::linalg::SystemScalar;

/// The order in which the factorisation eliminates the cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IluOrdering {
    /// The cells' own order, `j ni + i`: around the body, ring after ring outward. The
    /// line sweep's order, wall-normal line after line, gives the same factors: each cell's
    /// earlier neighbours of the cross stencil (west and south, across the wake cut too)
    /// are the same in both.
    Natural,
    /// The reverse, from the far field in: each cell's later neighbours are the earlier ones.
    Reverse,
}

/// A slot of the nine-point stencil with no cell (beyond the far field or the wall).
const NONE: u32 = u32::MAX;

/// The ILU(0) factors of the shifted local second-order Jacobian of an `ni x nj` grid.
#[derive(Debug, Clone)]
pub struct JacobianIlu<S: SystemScalar> {
    /// The cell at each position of the elimination order.
    cells: Vec<u32>,
    /// For each position, the position of the cell of each stencil slot ([`STENCIL`]), or
    /// [`NONE`].
    columns: Vec<[u32; 9]>,
    /// For each position, its present slots other than the diagonal in increasing column
    /// position, and how many of them are lower (the rest are upper).
    sorted: Vec<([u8; 8], u8, u8)>,
    /// For each position, the blocks of its slots: `L` below the diagonal, `U` above, and in
    /// slot 0 the inverse of `U`'s diagonal block.
    blocks: Vec<[Matrix4<S>; 9]>,
}

impl<S: SystemScalar> JacobianIlu<S> {
    /// The nine-point pattern on `ni x nj` cells (periodic in `i`) in `ordering`, for
    /// [`factor`](Self::factor). Needs `ni >= 5`, so that no two slots of a cell are the same
    /// cell across the wake cut.
    pub fn new(ni: usize, nj: usize, ordering: IluOrdering) -> Self {
        assert!(
            ni >= 5,
            "ni = {ni}: the periodic stencil needs five cells around"
        );
        let n = ni * nj;
        let cells: Vec<u32> = match ordering {
            IluOrdering::Natural => (0..n as u32).collect(),
            IluOrdering::Reverse => (0..n as u32).rev().collect(),
        };
        let mut position = vec![0_u32; n];
        for (p, &k) in cells.iter().enumerate() {
            position[k as usize] = p as u32;
        }
        let columns: Vec<[u32; 9]> = cells
            .iter()
            .map(|&k| {
                let (i, j) = (k as usize % ni, k as usize / ni);
                STENCIL.map(|offset| neighbour(ni, nj, i, j, offset).map_or(NONE, |m| position[m]))
            })
            .collect();
        let sorted = columns
            .iter()
            .enumerate()
            .map(|(p, c)| {
                let mut slots: Vec<u8> =
                    (1..9).filter(|&s| c[s] != NONE).map(|s| s as u8).collect();
                slots.sort_unstable_by_key(|&s| c[s as usize]);
                let lower = slots
                    .iter()
                    .filter(|&&s| (c[s as usize] as usize) < p)
                    .count();
                let mut row = [0; 8];
                row[..slots.len()].copy_from_slice(&slots);
                (row, lower as u8, slots.len() as u8)
            })
            .collect();
        Self {
            cells,
            columns,
            sorted,
            blocks: vec![[Matrix4::zeros(); 9]; n],
        }
    }

    /// Factors `shift I + J`, `J` the local blocks of `exact` (on the same grid) and
    /// `shift[k]` added to the diagonal of cell `k`. Fails, naming the cell, if a pivot block
    /// is singular.
    pub fn factor(&mut self, exact: &ExactJacobian, shift: &[S]) -> Result<(), usize> {
        assert_eq!(exact.blocks.len(), self.cells.len(), "the same grid");
        for (row, &k) in self.blocks.iter_mut().zip(&self.cells) {
            let k = k as usize;
            *row = std::array::from_fn(|s| lift(&exact.blocks[k][s]));
            row[0] += Matrix4::identity() * shift[k];
        }
        for p in 0..self.blocks.len() {
            let (done, rest) = self.blocks.split_at_mut(p);
            let row = &mut rest[0];
            let (slots, lower, _) = self.sorted[p];
            let columns = &self.columns[p];
            for &s in &slots[..lower as usize] {
                let s = s as usize;
                let k = columns[s] as usize;
                // `L_pk = A_pk U_kk^-1`, then `A_pj -= L_pk U_kj` wherever `j` is in row `p`.
                let l = row[s] * done[k][0];
                row[s] = l;
                let (k_slots, k_lower, k_count) = self.sorted[k];
                for &t in &k_slots[k_lower as usize..k_count as usize] {
                    let j = self.columns[k][t as usize];
                    if let Some(u) = (0..9).find(|&u| columns[u] == j) {
                        row[u] -= l * done[k][t as usize];
                    }
                }
            }
            row[0] = row[0].try_inverse().ok_or(self.cells[p] as usize)?;
        }
        Ok(())
    }

    /// `x = (L U)^-1 b` of a batch of vectors held cell by cell, by forward and backward
    /// block substitution in place in `x`.
    pub fn apply_batch<const B: usize>(&self, b: &[Cell<S, B>], x: &mut [Cell<S, B>]) {
        x.copy_from_slice(b);
        let vector = |x: &[Cell<S, B>], k: u32| -> [Vector4<S>; B] {
            x[self.cells[k as usize] as usize].map(Vector4::from)
        };
        for p in 0..self.cells.len() {
            let (slots, lower, _) = self.sorted[p];
            let mut y = vector(x, p as u32);
            for &s in &slots[..lower as usize] {
                let m = vector(x, self.columns[p][s as usize]);
                for (y, m) in y.iter_mut().zip(&m) {
                    *y -= self.blocks[p][s as usize] * m;
                }
            }
            x[self.cells[p] as usize] = y.map(Into::into);
        }
        for p in (0..self.cells.len()).rev() {
            let (slots, lower, count) = self.sorted[p];
            let mut y = vector(x, p as u32);
            for &s in &slots[lower as usize..count as usize] {
                let m = vector(x, self.columns[p][s as usize]);
                for (y, m) in y.iter_mut().zip(&m) {
                    *y -= self.blocks[p][s as usize] * m;
                }
            }
            x[self.cells[p] as usize] = y.map(|y| (self.blocks[p][0] * y).into());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::fixture_of;
    use super::*;
    use crate::flow::Reconstruction;
    use crate::flow::reconstruction::DEFAULT_LIMITER_THRESHOLD;
    use nalgebra::Complex;

    /// The exact Jacobian's local part on a grid with MUSCL faces (blocks two cells away),
    /// wall, far field and wake cut, and a shift varying from cell to cell.
    fn fixture<S: SystemScalar>(
        ni: usize,
        nj: usize,
        shift: impl Fn(usize) -> S,
    ) -> (ExactJacobian, Vec<S>) {
        let mut f = fixture_of(ni, nj);
        f.disc.reconstruction = Reconstruction::VanAlbada {
            threshold: DEFAULT_LIMITER_THRESHOLD,
        };
        f.disc.held_lift = Some(0.3);
        let exact = ExactJacobian::new(&f.disc, &f.state, &f.kin);
        (exact, (0..ni * nj).map(shift).collect())
    }

    /// `U_pc` of the factors, `c` a position in row `p`'s pattern at or after `p`.
    fn upper<S: SystemScalar>(ilu: &JacobianIlu<S>, p: usize, c: u32) -> Matrix4<S> {
        if c as usize == p {
            ilu.blocks[p][0].try_inverse().unwrap()
        } else {
            let s = (1..9).find(|&s| ilu.columns[p][s] == c).unwrap();
            ilu.blocks[p][s]
        }
    }

    /// The largest difference between `(L U)_pc` and `A_pc` over the pattern of `A`, relative
    /// to the largest block of `A`.
    fn pattern_defect<S: SystemScalar>(ordering: IluOrdering, shift: impl Fn(usize) -> S) -> f64 {
        let (ni, nj) = (20, 10);
        let (exact, shift) = fixture(ni, nj, shift);
        let mut ilu = JacobianIlu::new(ni, nj, ordering);
        ilu.factor(&exact, &shift).unwrap();
        let (mut defect, mut scale) = (0.0_f64, 0.0_f64);
        for p in 0..ni * nj {
            let k = ilu.cells[p] as usize;
            let (slots, lower, _) = ilu.sorted[p];
            for s in (0..9).filter(|&s| ilu.columns[p][s] != NONE) {
                let c = ilu.columns[p][s];
                let mut a: Matrix4<S> = lift(&exact.blocks[k][s]);
                if s == 0 {
                    a += Matrix4::identity() * shift[k];
                }
                let mut product = if c as usize >= p {
                    upper(&ilu, p, c)
                } else {
                    Matrix4::zeros()
                };
                for &t in &slots[..lower as usize] {
                    let m = ilu.columns[p][t as usize];
                    if m <= c && ilu.columns[m as usize].contains(&c) {
                        product += ilu.blocks[p][t as usize] * upper(&ilu, m as usize, c);
                    }
                }
                scale = scale.max(a.iter().fold(0.0, |x, z| x.max(z.modulus())));
                defect = defect.max((product - a).iter().fold(0.0, |x, z| x.max(z.modulus())));
            }
        }
        defect / scale
    }

    /// The factors are an incomplete LU of the matrix: `L U` equals `shift I + J` on the
    /// nine-point pattern to round-off, for the real shift of a steady step and the complex
    /// one of a harmonic time dependence, in both orderings (a block misplaced, a sign wrong
    /// or an update dropped inside the pattern leaves an error of order one).
    #[test]
    fn the_factors_reproduce_the_matrix_on_its_pattern() {
        for ordering in [IluOrdering::Natural, IluOrdering::Reverse] {
            let real = pattern_defect(ordering, |k| 0.05 * (1.0 + 0.01 * k as f64));
            let complex = pattern_defect(ordering, |k| {
                Complex::new(1e-3, 0.05 * (1.0 + 0.01 * k as f64))
            });
            assert!(real < 1e-12, "{ordering:?}, real: {real:e}");
            assert!(complex < 1e-12, "{ordering:?}, complex: {complex:e}");
        }
    }

    /// The substitutions invert the factors: for a known `x`, applying to `L U x` (the
    /// product of the factors, fill and all) gives back `x` to round-off, each vector of a
    /// batch.
    #[test]
    fn the_substitutions_invert_the_factors() {
        let (ni, nj) = (20, 10);
        let (exact, shift) = fixture(ni, nj, |k| {
            Complex::new(1e-3, 0.05 * (1.0 + 0.01 * k as f64))
        });
        for ordering in [IluOrdering::Natural, IluOrdering::Reverse] {
            let mut ilu = JacobianIlu::new(ni, nj, ordering);
            ilu.factor(&exact, &shift).unwrap();
            let x: Vec<Cell<Complex<f64>, 2>> = (0..ni * nj)
                .map(|k| {
                    std::array::from_fn(|b| {
                        std::array::from_fn(|c| {
                            Complex::new((k as f64 * 0.3 + c as f64).sin(), (b * k) as f64 * 0.01)
                        })
                    })
                })
                .collect();
            // `z = U x`, then `L z`, position by position.
            let at = |v: &[Cell<Complex<f64>, 2>], p: u32| v[ilu.cells[p as usize] as usize];
            let mut z = x.clone();
            let mut product = x.clone();
            for (p, row) in ilu.sorted.iter().enumerate() {
                let (slots, lower, count) = *row;
                let k = ilu.cells[p] as usize;
                for b in 0..2 {
                    let mut y = upper(&ilu, p, p as u32) * Vector4::from(x[k][b]);
                    for &s in &slots[lower as usize..count as usize] {
                        let c = ilu.columns[p][s as usize];
                        y += ilu.blocks[p][s as usize] * Vector4::from(at(&x, c)[b]);
                    }
                    z[k][b] = y.into();
                }
            }
            for (p, row) in ilu.sorted.iter().enumerate() {
                let (slots, lower, _) = *row;
                let k = ilu.cells[p] as usize;
                for b in 0..2 {
                    let mut y = Vector4::from(z[k][b]);
                    for &s in &slots[..lower as usize] {
                        let c = ilu.columns[p][s as usize];
                        y += ilu.blocks[p][s as usize] * Vector4::from(at(&z, c)[b]);
                    }
                    product[k][b] = y.into();
                }
            }
            let mut back = vec![[[Complex::new(0.0, 0.0); 4]; 2]; x.len()];
            ilu.apply_batch(&product, &mut back);
            let error = x
                .iter()
                .flatten()
                .flatten()
                .zip(back.iter().flatten().flatten())
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).norm()));
            assert!(error < 1e-10, "{ordering:?}: {error:e}");
        }
    }
}
