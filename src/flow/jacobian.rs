//! The first-order block Jacobian of the residual, for preconditioning.
//!
//! Each block is the exact derivative, by dual numbers, of the same kernels the residual uses
//! (numerical flux of piecewise-constant states, slip-wall flux with its extrapolated
//! pressure, characteristic far-field flux, frame source terms), so nothing is differentiated
//! by hand. Left out: the second-order reconstruction (its stencil is wider) and the global
//! coupling of the far-field vortex to the lift. Applied as one symmetric block Gauss-Seidel
//! sweep, `(D + L) D^-1 (D + U)`, it preconditions the Newton-GMRES iteration far better than
//! the scalar LU-SGS diagonal.

use nalgebra::{Const, Matrix4, U1};
use num_dual::DualSVec64;
use rayon::prelude::*;

use crate::flow::boundary::{far_field_state, slip_wall_flux};
use crate::flow::flux::NumericalFlux;
use crate::flow::residual::{Discretisation, FrameTerms, InnerBoundary};
use crate::kinematics::Kinematics;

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

fn block<const N: usize>(rows: &[[f64; N]; 4], offset: usize) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| rows[r][offset + c])
}

/// The first-order block Jacobian `area/dt + dR/dU` of a state, with its diagonal inverted.
#[derive(Debug, Clone)]
pub struct BlockJacobian {
    ni: usize,
    nj: usize,
    diagonal_inverse: Vec<Matrix4<f64>>,
    /// `[dF/dU_left, dF/dU_right]` of each i-face.
    i_faces: Vec<[Matrix4<f64>; 2]>,
    /// The same for each j-face (`ni (nj + 1)`; the boundary rows are not used).
    j_faces: Vec<[Matrix4<f64>; 2]>,
    /// `dR/dU` of the second cell row in the first, through the extrapolated wall pressure.
    wall_north: Vec<Matrix4<f64>>,
}

impl BlockJacobian {
    /// Storage for a grid of `ni x nj` cells.
    pub fn new(ni: usize, nj: usize) -> Self {
        let zero = Matrix4::zeros();
        Self {
            ni,
            nj,
            diagonal_inverse: vec![zero; ni * nj],
            i_faces: vec![[zero; 2]; ni * nj],
            j_faces: vec![[zero; 2]; ni * (nj + 1)],
            wall_north: vec![zero; ni],
        }
    }

    /// Assembles the Jacobian of `disc` at `state` and `kin`, with `time_term[k] I` (the
    /// pseudo- and physical-time terms) added to each diagonal block.
    pub fn assemble(
        &mut self,
        disc: &Discretisation,
        state: &[[f64; 4]],
        kin: &Kinematics,
        time_term: &[f64],
    ) {
        let (ni, nj) = (self.ni, self.nj);
        let gas = disc.gas;
        let flux = disc.flux;
        let m = &disc.metrics;
        let face_blocks = |ul: &[f64; 4], ur: &[f64; 4], n: [f64; 2]| {
            let wl = gas.primitive(&seeded::<8>(ul, 0));
            let wr = gas.primitive(&seeded::<8>(ur, 4));
            let r = rows(&flux.flux(&gas, &wl, &wr, n));
            [block(&r, 0), block(&r, 4)]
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
        let cl = disc.coefficients(state, kin).cl;
        let wall_north: Vec<Matrix4<f64>> = (0..ni)
            .map(|i| match disc.inner_boundary {
                InnerBoundary::SlipWall => {
                    // R_k holds -F_wall(p_w), p_w = p0 + w (p0 - p1).
                    let w = disc.wall_extrapolation[i];
                    let u1 = seeded::<4>(&state[ni + i], 0);
                    let p1 = gas.primitive(&u1)[3];
                    let f = slip_wall_flux(p1 * (-w), m.j_normal[i]);
                    -block(&rows(&f), 0)
                }
                InnerBoundary::FarField => Matrix4::zeros(),
            })
            .collect();
        self.diagonal_inverse
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, diag)| {
                for (i, d) in diag.iter_mut().enumerate() {
                    let k = j * ni + i;
                    let east = j * ni + (i + 1) % ni;
                    let mut a = Matrix4::identity() * time_term[k];
                    a += i_faces[east][0] - i_faces[k][1];
                    if j + 1 < nj {
                        a += j_faces[k + ni][0];
                    }
                    if j > 0 {
                        a -= j_faces[k][1];
                    }
                    let u = seeded::<4>(&state[k], 0);
                    let w = gas.primitive(&u);
                    let c = m.centroid[k];
                    let r = [c[0] - disc.pivot[0], c[1] - disc.pivot[1]];
                    let frame = FrameTerms {
                        a0: frame.a0.map(DualSVec64::from),
                        omega: frame.omega.into(),
                        omega_dot: frame.omega_dot.into(),
                    };
                    a -= block(&rows(&frame.source(&w, r)), 0) * m.area[k];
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
                    *d = a.try_inverse().unwrap_or_else(|| {
                        Matrix4::identity() * (1.0 / time_term[k].max(f64::MIN_POSITIVE))
                    });
                }
            });
        self.wall_north = wall_north;
    }

    /// `x = (D + U)^-1 D (D + L)^-1 b`: one symmetric block Gauss-Seidel sweep, one block of
    /// grid rows per thread (the faces between blocks are left out).
    pub fn apply(&self, b: &[[f64; 4]], x: &mut [[f64; 4]]) {
        let (ni, nj) = (self.ni, self.nj);
        let blocks = rayon::current_num_threads().clamp(1, (nj / 4).max(1));
        let rows_per_block = nj.div_ceil(blocks);
        x.par_chunks_mut(rows_per_block * ni)
            .enumerate()
            .for_each(|(blk, x)| self.sweep(b, blk * rows_per_block, x));
    }

    fn sweep(&self, b: &[[f64; 4]], j0: usize, x: &mut [[f64; 4]]) {
        let ni = self.ni;
        let rows = x.len() / ni;
        let base = j0 * ni;
        let v = |a: &[f64; 4]| nalgebra::Vector4::from_column_slice(a);
        let store = |x: &mut [f64; 4], y: nalgebra::Vector4<f64>| {
            x.copy_from_slice(y.as_slice());
        };
        // Lower neighbours: west (i > 0), the periodic east neighbour of i = ni - 1, south.
        for jl in 0..rows {
            let j = j0 + jl;
            for i in 0..ni {
                let k = j * ni + i;
                let mut r = v(&b[k]);
                if i > 0 {
                    r += self.i_faces[k][0] * v(&x[k - 1 - base]);
                }
                if i == ni - 1 {
                    r -= self.i_faces[j * ni][1] * v(&x[j * ni - base]);
                }
                if jl > 0 {
                    r += self.j_faces[k][0] * v(&x[k - ni - base]);
                }
                store(&mut x[k - base], self.diagonal_inverse[k] * r);
            }
        }
        // Upper neighbours: east (i < ni - 1), the periodic west neighbour of i = 0, north.
        for jl in (0..rows).rev() {
            let j = j0 + jl;
            for i in (0..ni).rev() {
                let k = j * ni + i;
                let mut s = nalgebra::Vector4::zeros();
                if i + 1 < ni {
                    s += self.i_faces[k + 1][1] * v(&x[k + 1 - base]);
                }
                if i == 0 {
                    s -= self.i_faces[k][0] * v(&x[j * ni + ni - 1 - base]);
                }
                if jl + 1 < rows {
                    let mut north = self.j_faces[k + ni][1];
                    if j == 0 {
                        north += self.wall_north[i];
                    }
                    s += north * v(&x[k + ni - base]);
                }
                let y = v(&x[k - base]) - self.diagonal_inverse[k] * s;
                store(&mut x[k - base], y);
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

    /// `out = A x` with the stored blocks (the inverse diagonal inverted back).
    fn multiply(jac: &BlockJacobian, x: &[[f64; 4]]) -> Vec<[f64; 4]> {
        let (ni, nj) = (jac.ni, jac.nj);
        let v = |a: &[f64; 4]| nalgebra::Vector4::from_column_slice(a);
        (0..ni * nj)
            .map(|k| {
                let (i, j) = (k % ni, k / ni);
                let (west, east) = (j * ni + (i + ni - 1) % ni, j * ni + (i + 1) % ni);
                let d = jac.diagonal_inverse[k].try_inverse().unwrap();
                let mut y = d * v(&x[k]);
                y -= jac.i_faces[k][0] * v(&x[west]);
                y += jac.i_faces[east][1] * v(&x[east]);
                if j > 0 {
                    y -= jac.j_faces[k][0] * v(&x[k - ni]);
                }
                if j + 1 < nj {
                    let mut north = jac.j_faces[k + ni][1];
                    if j == 0 {
                        north += jac.wall_north[i];
                    }
                    y += north * v(&x[k + ni]);
                }
                [y[0], y[1], y[2], y[3]]
            })
            .collect()
    }

    /// The assembled blocks are the derivative of the first-order residual: their product
    /// with a vector equals the dual part of the residual evaluated on `U + eps v`, in every
    /// cell (interior, wall, far field) of a pitching and plunging frame.
    #[test]
    fn blocks_are_the_derivative_of_the_first_order_residual() {
        let section = NacaSection::new(0.12, TrailingEdge::Sharp).unwrap();
        let params = OGridParams {
            ni: 16,
            nj: 4,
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
        let n = grid.cell_count();
        let state: Vec<[f64; 4]> = disc
            .free_stream(&kin)
            .iter()
            .enumerate()
            .map(|(k, u)| {
                let s = 1.0 + 0.05 * (k as f64 * 0.37).sin();
                [u[0] * s, u[1] * s, u[2] * s * s, u[3] * s]
            })
            .collect();
        let x: Vec<[f64; 4]> = (0..n)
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
        let mut jac = BlockJacobian::new(grid.ni, grid.nj);
        jac.assemble(&disc, &state, &kin, &vec![0.0; n]);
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
