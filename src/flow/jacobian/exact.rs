//! The exact Jacobian `dR/dU` of the second-order residual, assembled once by colouring, for
//! the many Jacobian-vector products of a linearised solve about one fixed state.
//!
//! A product by a dual evaluation of the residual costs about six flow residuals for the real
//! and imaginary parts of one complex vector; the frequency-domain tangents need hundreds of
//! them per frequency about the same steady state. Each residual depends on the cells at most
//! two away along each grid line (the MUSCL faces of the cell and of its neighbours) and, through
//! the far-field vortex, on the lift. So the blocks of the local part are exact dual parts of
//! the one generic residual with the lift held: cells that share no residual are seeded together
//! (a distance-two colouring of the nine-point cross, about a dozen colours), one
//! four-direction dual evaluation per colour. The lift's coupling is a rank-one term `g c^T`:
//! `c = dCl/dU` of the first two cell rows (the wall pressures), `g = dR/dCl` of the cells
//! whose ghosts carry the vortex, obtained exactly as `(J - J_held) c / (c . c)`.

use nalgebra::{Const, Matrix4, U1, Vector4};
use num_dual::{Dual64, DualSVec64};
use rayon::prelude::*;

use super::{Cell, real_mul, rows, seeded, v};
use crate::flow::residual::Discretisation;
use crate::kinematics::Kinematics;
use crate::linalg::SystemScalar;

/// The cells a residual depends on, as offsets `(di, dj)` from its own cell.
pub(super) const STENCIL: [(isize, isize); 9] = [
    (0, 0),
    (-1, 0),
    (1, 0),
    (-2, 0),
    (2, 0),
    (0, -1),
    (0, 1),
    (0, -2),
    (0, 2),
];

/// The Jacobian of the residual of a discretisation at one state and kinematics.
#[derive(Debug, Clone)]
pub struct ExactJacobian {
    pub(super) ni: usize,
    pub(super) nj: usize,
    /// `dR_k / dU_m` for the cells `m = k + STENCIL[s]` of each cell `k` (zero where `m` is
    /// outside the grid).
    pub(super) blocks: Vec<[Matrix4<f64>; 9]>,
    /// `dCl/dU` of the cells of the first two rows.
    lift_gradient: Vec<[f64; 4]>,
    /// `dR_k/dCl` of the cells whose residual sees the lift.
    lift_response: Vec<(usize, [f64; 4])>,
}

/// The cell at `offset` from cell `(i, j)`, if inside the grid; `i` wraps around the body.
pub(super) fn neighbour(
    ni: usize,
    nj: usize,
    i: usize,
    j: usize,
    offset: (isize, isize),
) -> Option<usize> {
    let jj = j as isize + offset.1;
    if jj < 0 || jj >= nj as isize {
        return None;
    }
    let ii = (i as isize + offset.0).rem_euclid(ni as isize) as usize;
    Some(jj as usize * ni + ii)
}

/// Colours of the lattice `i - 3 j mod 10`, which no two cells of one residual share: the
/// fewest a nine-point cross allows away from the wake cut.
const LATTICE: isize = 10;

/// A colouring of the cells in which no residual depends on two cells of the same colour,
/// and the number of colours: the lattice's where the wake cut lets it be (everywhere when
/// `ni` is a multiple of 10), greedy in cell order elsewhere.
fn colouring(ni: usize, nj: usize) -> (Vec<usize>, usize) {
    let mut conflicts: Vec<(isize, isize)> = STENCIL
        .iter()
        .flat_map(|a| STENCIL.iter().map(move |b| (a.0 - b.0, a.1 - b.1)))
        .filter(|d| *d != (0, 0))
        .collect();
    conflicts.sort_unstable();
    conflicts.dedup();
    let mut colour = vec![usize::MAX; ni * nj];
    let mut count = 0;
    let mut taken = Vec::new();
    for j in 0..nj {
        for i in 0..ni {
            taken.clear();
            taken.extend(
                conflicts
                    .iter()
                    .filter_map(|&d| neighbour(ni, nj, i, j, d))
                    .map(|m| colour[m])
                    .filter(|&c| c != usize::MAX),
            );
            let lattice = (i as isize - 3 * j as isize).rem_euclid(LATTICE) as usize;
            let c = if taken.contains(&lattice) {
                (0..).find(|c| !taken.contains(c)).unwrap_or(0)
            } else {
                lattice
            };
            colour[j * ni + i] = c;
            count = count.max(c + 1);
        }
    }
    (colour, count)
}

impl ExactJacobian {
    /// Assembles `dR/dU` of `disc` at `state` and `kin`.
    pub fn new(disc: &Discretisation, state: &[[f64; 4]], kin: &Kinematics) -> Self {
        let (ni, nj) = (disc.ni(), disc.nj());
        let n = ni * nj;
        let lift = disc
            .held_lift
            .unwrap_or_else(|| disc.coefficients(state, kin).cl);
        let mut held = disc.clone();
        held.held_lift = Some(lift);
        let (colour, colours) = colouring(ni, nj);
        let mut blocks = vec![[Matrix4::zeros(); 9]; n];
        let constant = kin.lifted::<DualSVec64<4>>();
        let mut workspace = held.workspace();
        let mut dual_state = vec![[DualSVec64::<4>::from(0.0); 4]; n];
        let mut dual_res = dual_state.clone();
        for c in 0..colours {
            dual_state.par_iter_mut().enumerate().for_each(|(k, d)| {
                *d = if colour[k] == c {
                    seeded::<4>(&state[k], 0)
                } else {
                    state[k].map(DualSVec64::from)
                }
            });
            held.residual(&dual_state, &constant, &mut workspace, &mut dual_res);
            let res = &dual_res;
            let colour = &colour;
            blocks.par_chunks_mut(ni).enumerate().for_each(|(j, row)| {
                for (i, cell) in row.iter_mut().enumerate() {
                    let k = j * ni + i;
                    for (s, &offset) in STENCIL.iter().enumerate() {
                        if neighbour(ni, nj, i, j, offset).is_some_and(|m| colour[m] == c) {
                            let r = rows::<4>(&res[k]);
                            cell[s] = Matrix4::from_fn(|a, b| r[a][b]);
                        }
                    }
                }
            });
        }
        let lift_gradient = lift_gradient(disc, state, kin);
        let lift_response = lift_response(disc, &held, state, kin, &lift_gradient);
        Self {
            ni,
            nj,
            blocks,
            lift_gradient,
            lift_response,
        }
    }

    /// `out = J x`.
    pub fn multiply<S: SystemScalar>(&self, x: &[[S; 4]], out: &mut [[S; 4]]) {
        self.multiply_batch([x], out.as_chunks_mut::<1>().0);
    }

    /// `out_b = J x_b` for a batch of `B` vectors, the results cell by cell: each block is
    /// read once for all of them, and reading the nine blocks of a cell (1152 bytes) is most
    /// of the cost of a product.
    pub fn multiply_batch<S: SystemScalar, const B: usize>(
        &self,
        x: [&[[S; 4]]; B],
        out: &mut [Cell<S, B>],
    ) {
        let (ni, nj) = (self.ni, self.nj);
        out.par_chunks_mut(ni).enumerate().for_each(|(j, row)| {
            for (i, o) in row.iter_mut().enumerate() {
                let k = j * ni + i;
                let blocks = &self.blocks[k];
                let mut y: [Vector4<S>; B] =
                    std::array::from_fn(|b| real_mul(&blocks[0], v(&x[b][k])));
                for (s, &offset) in STENCIL.iter().enumerate().skip(1) {
                    if let Some(m) = neighbour(ni, nj, i, j, offset) {
                        for (y, x) in y.iter_mut().zip(&x) {
                            *y += real_mul(&blocks[s], v(&x[m]));
                        }
                    }
                }
                for (o, y) in o.iter_mut().zip(&y) {
                    o.copy_from_slice(y.as_slice());
                }
            }
        });
        if self.lift_response.is_empty() {
            return;
        }
        let dcl = x.map(|x| {
            self.lift_gradient
                .iter()
                .zip(x)
                .fold(S::zero(), |sum, (c, x)| {
                    sum + x[0].scale(c[0]) + x[1].scale(c[1]) + x[2].scale(c[2]) + x[3].scale(c[3])
                })
        });
        for (k, g) in &self.lift_response {
            for (o, dcl) in out[*k].iter_mut().zip(&dcl) {
                for r in 0..4 {
                    o[r] += dcl.scale(g[r]);
                }
            }
        }
    }
}

/// `dCl/dU` of each cell of the first two rows: the lift is a sum over the wall faces, each
/// face's pressure extrapolated from the two cells below it, so one eight-direction dual
/// evaluation per wall face.
fn lift_gradient(disc: &Discretisation, state: &[[f64; 4]], kin: &Kinematics) -> Vec<[f64; 4]> {
    let ni = disc.ni();
    let constant = kin.lifted::<DualSVec64<8>>();
    let faces: Vec<[[f64; 4]; 2]> = (0..ni)
        .into_par_iter()
        .map(|i| {
            let mut rows: Vec<[DualSVec64<8>; 4]> = state[..2 * ni]
                .iter()
                .map(|u| u.map(DualSVec64::from))
                .collect();
            rows[i] = seeded::<8>(&state[i], 0);
            rows[ni + i] = seeded::<8>(&state[ni + i], 4);
            let g = disc
                .coefficients(&rows, &constant)
                .cl
                .eps
                .unwrap_generic(Const::<8>, U1);
            [
                std::array::from_fn(|c| g[c]),
                std::array::from_fn(|c| g[4 + c]),
            ]
        })
        .collect();
    let mut gradient = vec![[0.0; 4]; 2 * ni];
    for (i, [first, second]) in faces.into_iter().enumerate() {
        gradient[i] = first;
        gradient[ni + i] = second;
    }
    gradient
}

/// `dR/dCl` as `(J - J_held) c / (c . c)` with `c` the lift gradient: the two products differ
/// only where the residual sees the lift, and there by `dR/dCl (c . c)`.
fn lift_response(
    disc: &Discretisation,
    held: &Discretisation,
    state: &[[f64; 4]],
    kin: &Kinematics,
    gradient: &[[f64; 4]],
) -> Vec<(usize, [f64; 4])> {
    let n = state.len();
    let length = gradient.iter().flatten().map(|c| c * c).sum::<f64>();
    if disc.held_lift.is_some() || length == 0.0 {
        return Vec::new();
    }
    let seeded: Vec<[Dual64; 4]> = (0..n)
        .map(|k| {
            let c = gradient.get(k).copied().unwrap_or([0.0; 4]);
            std::array::from_fn(|r| Dual64::new(state[k][r], c[r]))
        })
        .collect();
    let constant = kin.lifted::<Dual64>();
    let product = |d: &Discretisation| {
        let mut ws = d.workspace();
        let mut res = vec![[Dual64::from(0.0); 4]; n];
        d.residual(&seeded, &constant, &mut ws, &mut res);
        res
    };
    let (full, local) = (product(disc), product(held));
    full.iter()
        .zip(&local)
        .enumerate()
        .filter_map(|(k, (a, b))| {
            let g: [f64; 4] = std::array::from_fn(|r| (a[r].eps - b[r].eps) / length);
            g.iter().any(|x| *x != 0.0).then_some((k, g))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::tests::{fixture_of, largest_difference};
    use super::*;
    use crate::flow::Reconstruction;
    use crate::flow::reconstruction::DEFAULT_LIMITER_THRESHOLD;

    /// No residual depends on two cells of one colour, across the wake cut included; the
    /// lattice's ten colours do when `ni` is a multiple of ten, and a few more elsewhere.
    #[test]
    fn no_residual_sees_two_cells_of_one_colour() {
        for (ni, nj) in [(16, 6), (21, 7), (128, 40), (300, 100)] {
            let (colour, count) = colouring(ni, nj);
            assert!(count <= 15, "{ni} x {nj}: {count} colours");

            if ni % 10 == 0 {
                assert_eq!(count, 10, "{ni} x {nj}");
            }
            for j in 0..nj {
                for i in 0..ni {
                    let mut seen: Vec<usize> = STENCIL
                        .iter()
                        .filter_map(|&d| neighbour(ni, nj, i, j, d))
                        .map(|m| colour[m])
                        .collect();
                    let all = seen.len();
                    seen.sort_unstable();
                    seen.dedup();
                    assert_eq!(seen.len(), all, "cell ({i}, {j}) of {ni} x {nj}");
                }
            }
        }
    }

    /// The assembled product equals the dual part of the residual seeded with the vector, to
    /// round-off: second order with the limiter, in a pitching and plunging frame, with the
    /// far-field vortex of the current lift, of a held lift, and without it.
    #[test]
    fn product_is_the_dual_part_of_the_residual() {
        let mut f = fixture_of(20, 10);
        f.disc.reconstruction = Reconstruction::VanAlbada {
            threshold: DEFAULT_LIMITER_THRESHOLD,
        };
        for (vortex, held) in [(true, None), (true, Some(0.3)), (false, None)] {
            f.disc.vortex_correction = vortex;
            f.disc.held_lift = held;
            let n = f.state.len();
            let seeded: Vec<[Dual64; 4]> = (0..n)
                .map(|k| std::array::from_fn(|r| Dual64::new(f.state[k][r], f.x[k][r])))
                .collect();
            let mut ws = f.disc.workspace();
            let mut res = seeded.clone();
            f.disc.residual(&seeded, &f.kin.lifted(), &mut ws, &mut res);
            let expected: Vec<[f64; 4]> = res.iter().map(|r| r.map(|x| x.eps)).collect();
            let jacobian = ExactJacobian::new(&f.disc, &f.state, &f.kin);
            assert_eq!(jacobian.lift_response.is_empty(), !vortex || held.is_some());
            let mut product = vec![[0.0; 4]; n];
            jacobian.multiply(&f.x, &mut product);
            let scale = largest_difference(&expected, &vec![[0.0; 4]; n]);
            let error = largest_difference(&product, &expected);
            assert!(
                error < 1e-12 * scale,
                "vortex {vortex}, held {held:?}: error {error:e} against {scale:e}"
            );
        }
    }

    /// A batch of complex vectors gives each vector's own product, bit for bit, the lift's
    /// coupling included.
    #[test]
    fn a_batch_is_multiplied_as_its_vectors_one_by_one() {
        use nalgebra::Complex;
        let mut f = fixture_of(20, 10);
        f.disc.vortex_correction = true;
        f.disc.held_lift = None;
        let jacobian = ExactJacobian::new(&f.disc, &f.state, &f.kin);
        assert!(!jacobian.lift_response.is_empty());
        let n = f.state.len();
        let vectors: [Vec<[Complex<f64>; 4]>; 3] = std::array::from_fn(|b| {
            (0..n)
                .map(|k| {
                    std::array::from_fn(|r| {
                        let t = (b * 4 * n + 4 * k + r) as f64;
                        Complex::new((0.37 * t).sin(), (0.11 * t).cos())
                    })
                })
                .collect()
        });
        let mut batch = vec![[[Complex::new(0.0, 0.0); 4]; 3]; n];
        jacobian.multiply_batch(vectors.each_ref().map(|v| &v[..]), &mut batch);
        for (b, x) in vectors.iter().enumerate() {
            let mut alone = vec![[Complex::new(0.0, 0.0); 4]; n];
            jacobian.multiply(x, &mut alone);
            for k in 0..n {
                assert_eq!(batch[k][b], alone[k], "vector {b}, cell {k}");
            }
        }
    }
}
