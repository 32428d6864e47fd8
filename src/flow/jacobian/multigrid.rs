//! Agglomeration multigrid on the first-order block Jacobian: a V-cycle that makes the
//! preconditioner nearly the exact inverse of the first-order Jacobian at the cost of a few
//! line sweeps.
//!
//! One Gauss-Seidel sweep removes the error that varies from cell to cell, but the smooth
//! error falls slowly, and the more slowly the finer the grid: with one sweep the GMRES
//! iterations of the frequency-domain tangents grow from about 190 per right-hand side on
//! 150 x 50 to 450 on 300 x 100, while the exact inverse of the first-order Jacobian (its
//! sparse LU, [`JacobianLu`](super::JacobianLu)) needs 56 to 60 there, and the cycle 67 to 75
//! (docs/results.md section 5.7). Each coarse level merges the cells two by two in both grid directions; its
//! blocks are the Galerkin product `R P Pr` of the finer level's (`Pr` copies a coarse value
//! to the cells it merges, `R = Pr^T` adds them up), which for the five-point block stencil is
//! again a five-point block stencil, so every level is a [`BlockJacobian`] with its own line
//! sweep. Merged cells keep the wall-normal lines, so the line sweep stays exact across the
//! thin wall cells on every level.

use nalgebra::Matrix4;
use rayon::prelude::*;

use super::{BlockJacobian, Cell, add, cells, lift, mul_cell, real_mul_cell, subtract};
use crate::linalg::SystemScalar;

/// The next coarser level of a [`BlockJacobian`] and the scratch space of the cycle through
/// it.
#[derive(Debug, Clone)]
pub(super) struct CoarseLevel<S> {
    jacobian: BlockJacobian<S>,
    /// `area/dt` summed over the merged cells: the fallback of a singular pivot.
    time_term: Vec<S>,
    /// Fine-level residual and correction, flat ([`cells`] of a batch).
    residual: Vec<S>,
    correction: Vec<S>,
    /// Coarse-level right-hand side and solution.
    rhs: Vec<S>,
    solution: Vec<S>,
}

/// The smallest coarse level: below this the sweep alone is cheap and exact enough.
const SMALLEST_LINES: usize = 8;
const SMALLEST_LINE_CELLS: usize = 4;

impl<S: SystemScalar> CoarseLevel<S> {
    /// The levels below a fine grid of `ni x nj` cells, at most `levels` of them.
    pub(super) fn hierarchy(
        ni: usize,
        nj: usize,
        levels: usize,
        fine: &BlockJacobian<S>,
    ) -> Option<Box<Self>> {
        let (nic, njc) = (ni.div_ceil(2), nj.div_ceil(2));
        if levels == 0 || nic < SMALLEST_LINES || njc < SMALLEST_LINE_CELLS {
            return None;
        }
        let mut jacobian = BlockJacobian::new(nic, njc, fine.relaxation);
        jacobian.coarse = Self::hierarchy(nic, njc, levels - 1, &jacobian);
        jacobian.cycling = jacobian.coarse.is_some();
        Some(Box::new(Self {
            jacobian,
            time_term: vec![S::zero(); nic * njc],
            residual: Vec::new(),
            correction: Vec::new(),
            rhs: Vec::new(),
            solution: Vec::new(),
        }))
    }

    /// [`BlockJacobian::sweep_whole_ring`] on this level and below.
    pub(super) fn sweep_whole_ring(&mut self, on: bool) {
        self.jacobian.sweep_whole_ring(on);
    }

    /// [`BlockJacobian::pre_smooth`] on this level and below.
    pub(super) fn pre_smooth(&mut self, on: bool) {
        self.jacobian.pre_smooth(on);
    }

    /// Fills this level's blocks from the finer level's and factors them, then the levels
    /// below.
    pub(super) fn coarsen(&mut self, fine: &BlockJacobian<S>, fine_time_term: &[S]) {
        let (ni, nj) = (fine.ni, fine.nj);
        let c = &mut self.jacobian;
        let (nic, njc) = (c.ni, c.nj);
        let merged =
            |jc: usize, ic: usize| (2 * jc..(2 * jc + 2).min(nj), 2 * ic..(2 * ic + 2).min(ni));
        self.time_term
            .par_chunks_mut(nic)
            .enumerate()
            .for_each(|(jc, row)| {
                for (ic, t) in row.iter_mut().enumerate() {
                    let (rows, columns) = merged(jc, ic);
                    *t = rows
                        .flat_map(|j| columns.clone().map(move |i| fine_time_term[j * ni + i]))
                        .fold(S::zero(), |s, x| s + x);
                }
            });
        // The face west of each merged cell: the fine faces west of its first column.
        c.i_faces
            .par_chunks_mut(nic)
            .enumerate()
            .for_each(|(jc, row)| {
                for (ic, face) in row.iter_mut().enumerate() {
                    let (rows, _) = merged(jc, ic);
                    *face = [Matrix4::zeros(); 2];
                    for j in rows {
                        let f = &fine.i_faces[j * ni + 2 * ic];
                        face[0] += f[0];
                        face[1] += f[1];
                    }
                }
            });
        // The face south of each merged cell: the fine faces south of its first row.
        c.j_faces[nic..njc * nic]
            .par_chunks_mut(nic)
            .enumerate()
            .for_each(|(jm1, row)| {
                let jc = jm1 + 1;
                for (ic, face) in row.iter_mut().enumerate() {
                    let (_, columns) = merged(jc, ic);
                    *face = [Matrix4::zeros(); 2];
                    for i in columns {
                        let f = &fine.j_faces[2 * jc * ni + i];
                        face[0] += f[0];
                        face[1] += f[1];
                    }
                }
            });
        // The merged cells' own blocks and the couplings between them.
        c.diagonal
            .par_chunks_mut(nic)
            .enumerate()
            .for_each(|(jc, row)| {
                for (ic, d) in row.iter_mut().enumerate() {
                    let (rows, columns) = merged(jc, ic);
                    let mut a = Matrix4::zeros();
                    for j in rows.clone() {
                        for i in columns.clone() {
                            a += fine.diagonal[j * ni + i];
                        }
                        if columns.len() == 2 {
                            let f = &fine.i_faces[j * ni + columns.start + 1];
                            a += lift(&(f[1] - f[0]));
                        }
                    }
                    if rows.len() == 2 {
                        for i in columns {
                            let f = &fine.j_faces[(rows.start + 1) * ni + i];
                            let mut coupling = f[1] - f[0];
                            if rows.start == 0 {
                                coupling += fine.wall_north[i];
                            }
                            a += lift(&coupling);
                        }
                    }
                    *d = a;
                }
            });
        c.wall_north.fill(Matrix4::zeros());
        c.factor(&self.time_term);
        if let Some(mut below) = c.coarse.take() {
            below.coarsen(c, &self.time_term);
            c.coarse = Some(below);
        }
    }

    /// One V-cycle on `fine` for a batch of `B` vectors: sweep (unless the fine level skips
    /// it), correct from this level, sweep again.
    pub(super) fn cycle<const B: usize>(
        &mut self,
        fine: &mut BlockJacobian<S>,
        b: &[Cell<S, B>],
        x: &mut [Cell<S, B>],
    ) {
        let (ni, nj) = (fine.ni, fine.nj);
        let (nic, njc) = (self.jacobian.ni, self.jacobian.nj);
        let residual = cells::<S, B>(&mut self.residual, ni * nj);
        let correction = cells::<S, B>(&mut self.correction, ni * nj);
        let rhs = cells::<S, B>(&mut self.rhs, nic * njc);
        let solution = cells::<S, B>(&mut self.solution, nic * njc);
        let pre_smoothing = fine.pre_smoothing;
        let fine_residual = if pre_smoothing {
            fine.sweep(b, x);
            defect(fine, b, x, residual);
            &*residual
        } else {
            b
        };
        rhs.par_chunks_mut(nic).enumerate().for_each(|(jc, row)| {
            for (ic, r) in row.iter_mut().enumerate() {
                *r = [[S::zero(); 4]; B];
                for j in 2 * jc..(2 * jc + 2).min(nj) {
                    for i in 2 * ic..(2 * ic + 2).min(ni) {
                        add(r, &fine_residual[j * ni + i]);
                    }
                }
            }
        });
        self.jacobian.apply_batch(rhs, solution);
        let coarse = &*solution;
        x.par_chunks_mut(ni).enumerate().for_each(|(j, row)| {
            for (i, x) in row.iter_mut().enumerate() {
                let e = &coarse[(j / 2) * nic + i / 2];
                if pre_smoothing {
                    add(x, e);
                } else {
                    *x = *e;
                }
            }
        });
        defect(fine, b, x, residual);
        fine.sweep(residual, correction);
        for (x, e) in x.iter_mut().zip(correction.iter()) {
            add(x, e);
        }
    }
}

/// `r = b - P x`.
fn defect<S: SystemScalar, const B: usize>(
    jacobian: &BlockJacobian<S>,
    b: &[Cell<S, B>],
    x: &[Cell<S, B>],
    r: &mut [Cell<S, B>],
) {
    jacobian.multiply_batch(x, r);
    r.par_iter_mut().zip(b.par_iter()).for_each(|(r, b)| {
        let mut d = *b;
        subtract(&mut d, r);
        *r = d;
    });
}

impl<S: SystemScalar> BlockJacobian<S> {
    /// `out = P x`, the product with the assembled first-order Jacobian.
    pub fn multiply(&self, x: &[[S; 4]], out: &mut [[S; 4]]) {
        self.multiply_batch::<1>(x.as_chunks().0, out.as_chunks_mut().0);
    }

    /// `out = P x` for a batch of vectors.
    fn multiply_batch<const B: usize>(&self, x: &[Cell<S, B>], out: &mut [Cell<S, B>]) {
        let (ni, nj) = (self.ni, self.nj);
        out.par_chunks_mut(ni).enumerate().for_each(|(j, row)| {
            for (i, o) in row.iter_mut().enumerate() {
                let k = j * ni + i;
                let (west, east) = (j * ni + (i + ni - 1) % ni, j * ni + (i + 1) % ni);
                let mut y = mul_cell(&self.diagonal[k], &x[k]);
                subtract(&mut y, &real_mul_cell(&self.i_faces[k][0], &x[west]));
                add(&mut y, &real_mul_cell(&self.i_faces[east][1], &x[east]));
                if j > 0 {
                    subtract(&mut y, &real_mul_cell(&self.j_faces[k][0], &x[k - ni]));
                }
                if j + 1 < nj {
                    let mut north = self.j_faces[k + ni][1];
                    if j == 0 {
                        north += self.wall_north[i];
                    }
                    add(&mut y, &real_mul_cell(&north, &x[k + ni]));
                }
                *o = y;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::Relaxation;
    use super::super::tests::{fixture_of, largest_difference};
    use super::*;
    use nalgebra::Complex;

    /// Each coarse level is the Galerkin product of the level above: for any coarse vector,
    /// `P_c x_c = R P Pr x_c`, on every level of grids whose cell counts halve to odd numbers
    /// (34 x 14 cells: 17 x 7, then 9 x 4; the last merged cell of a line or of the ring is
    /// then a single one).
    #[test]
    fn coarse_levels_are_the_galerkin_product() {
        let (ni, nj) = (34, 14);
        let f = fixture_of(ni, nj);
        let mut jac = BlockJacobian::new(ni, nj, Relaxation::Line).with_coarse_levels(8);
        jac.assemble(&f.disc, &f.state, &f.kin, &vec![0.3; ni * nj]);
        let mut fine = &jac;
        let mut sizes = vec![];
        while let Some(coarse) = fine.coarse.as_deref() {
            let (ni, nj) = (fine.ni, fine.nj);
            let (nic, njc) = (coarse.jacobian.ni, coarse.jacobian.nj);
            sizes.push((nic, njc));
            let merged = |k: usize| (k / ni / 2) * nic + (k % ni) / 2;
            let xc: Vec<[f64; 4]> = (0..nic * njc)
                .map(|k| std::array::from_fn(|c| ((k * 4 + c) as f64 * 0.61).sin()))
                .collect();
            let prolonged: Vec<[f64; 4]> = (0..ni * nj).map(|k| xc[merged(k)]).collect();
            let mut product = vec![[0.0; 4]; ni * nj];
            fine.multiply(&prolonged, &mut product);
            let mut restricted = vec![[0.0; 4]; nic * njc];
            for (k, p) in product.iter().enumerate() {
                for c in 0..4 {
                    restricted[merged(k)][c] += p[c];
                }
            }
            let mut galerkin = vec![[0.0; 4]; nic * njc];
            coarse.jacobian.multiply(&xc, &mut galerkin);
            let scale = restricted
                .as_flattened()
                .iter()
                .fold(0.0_f64, |m, x| m.max(x.abs()));
            let error = largest_difference(&galerkin, &restricted);
            assert!(
                error < 1e-12 * scale,
                "{nic} x {njc}: {error:e} of {scale:e}"
            );
            fine = &coarse.jacobian;
        }
        assert_eq!(sizes, [(17, 7), (9, 4)]);
    }

    /// The V-cycle is a closer inverse of the first-order Jacobian than the sweep alone, for
    /// the real system and for the complex one of a harmonic time dependence: the defect
    /// `|b - P M^-1 b|` it leaves is at most half the sweep's (measured: 0.31 and 0.19 of
    /// it). Without its first sweep, at the cost of one sweep, it is still the closer
    /// (measured: 0.49 and 0.41).
    #[test]
    fn the_cycle_leaves_a_smaller_defect_than_the_sweep() {
        let (ni, nj) = (32, 24);
        let f = fixture_of(ni, nj);
        fn defect_ratio<S: SystemScalar>(
            f: &super::super::tests::Fixture,
            time_term: S,
            levels: usize,
            pre_smoothing: bool,
        ) -> f64 {
            let (ni, nj) = (f.disc.ni(), f.disc.nj());
            let mut jac = BlockJacobian::new(ni, nj, Relaxation::Line).with_coarse_levels(levels);
            jac.pre_smooth(pre_smoothing);
            jac.assemble(&f.disc, &f.state, &f.kin, &vec![time_term; ni * nj]);
            let b: Vec<[S; 4]> = f.x.iter().map(|x| x.map(S::from_real)).collect();
            let mut x = vec![[S::zero(); 4]; b.len()];
            jac.apply(&b, &mut x);
            let mut r = vec![[S::zero(); 4]; b.len()];
            defect::<S, 1>(&jac, b.as_chunks().0, x.as_chunks().0, r.as_chunks_mut().0);
            let norm = |a: &[[S; 4]]| {
                a.iter()
                    .flatten()
                    .map(|z| z.modulus_squared())
                    .sum::<f64>()
                    .sqrt()
            };
            norm(&r) / norm(&b)
        }
        let complex = Complex::new(1e-3, 0.05);
        for (pre_smoothing, bound) in [(true, 0.5), (false, 1.0)] {
            for (name, sweep, cycle) in [
                (
                    "real",
                    defect_ratio(&f, 1e-3, 0, true),
                    defect_ratio(&f, 1e-3, 4, pre_smoothing),
                ),
                (
                    "complex",
                    defect_ratio(&f, complex, 0, true),
                    defect_ratio(&f, complex, 4, pre_smoothing),
                ),
            ] {
                assert!(
                    cycle < bound * sweep,
                    "{name}, pre-smoothing {pre_smoothing}: cycle {cycle:e}, sweep {sweep:e}"
                );
            }
        }
    }

    /// A batch of vectors goes through the cycle, point or line, with or without its first
    /// sweep, as each of them alone.
    #[test]
    fn a_batch_is_preconditioned_as_its_vectors_one_by_one() {
        let (ni, nj) = (32, 24);
        let f = fixture_of(ni, nj);
        let time_term = vec![Complex::new(1e-3, 0.05); ni * nj];
        for (relaxation, pre_smoothing) in [
            (Relaxation::Line, true),
            (Relaxation::Point, true),
            (Relaxation::Line, false),
        ] {
            let mut jac = BlockJacobian::new(ni, nj, relaxation).with_coarse_levels(4);
            jac.pre_smooth(pre_smoothing);
            jac.assemble(&f.disc, &f.state, &f.kin, &time_term);
            let vectors: [Vec<[Complex<f64>; 4]>; 3] = std::array::from_fn(|b| {
                f.x.iter()
                    .enumerate()
                    .map(|(k, x)| x.map(|x| Complex::new(x, ((b + 1) * k) as f64 * 0.01)))
                    .collect()
            });
            let batch: Vec<[[Complex<f64>; 4]; 3]> = (0..ni * nj)
                .map(|k| std::array::from_fn(|b| vectors[b][k]))
                .collect();
            let mut swept = batch.clone();
            jac.apply_batch(&batch, &mut swept);
            for (b, vector) in vectors.iter().enumerate() {
                let mut alone = vector.clone();
                jac.apply(vector, &mut alone);
                for k in 0..ni * nj {
                    for c in 0..4 {
                        let d = (swept[k][b][c] - alone[k][c]).norm();
                        assert!(d <= 1e-14 * (1.0 + alone[k][c].norm()), "{relaxation:?}");
                    }
                }
            }
        }
    }
}
