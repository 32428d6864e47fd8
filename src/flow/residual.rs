//! The finite-volume residual, written once for any [`Real`] scalar.
//!
//! `R(U)_c = sum over the faces of cell c of F(U) . n_out`, so the semi-discrete equations are
//! `area_c dU_c/dt = -R_c`. Evaluated with `f64` it drives the flow; evaluated with a dual
//! number it gives the exact tangent of the discrete scheme.
//!
//! The equations are those of the frame fixed to the moving body (docs/design.md section 4): the
//! velocities are relative to the frame, the far field sees the local relative wind
//! `W - omega z x r`, and each cell carries the non-inertial source terms of its centroid
//! (Coriolis, centrifugal, angular and linear acceleration of the frame), so a uniform
//! inertial flow stays the exact relative flow.
//!
//! Ghost cells: one row behind the wall (the slip-wall mirror of the first row, for the
//! reconstruction of the first interior j-faces; the wall face itself carries the pressure-only
//! wall flux) and two rows beyond the far field (the characteristic state).

use nalgebra::{Const, U1};
use num_dual::{Dual64, DualSVec64};
use rayon::prelude::*;

use crate::flow::boundary::{
    extrapolated_wall_ghost, far_field_state, slip_wall_flux, slip_wall_ghost, undisturbed_state,
    vortex_corrected_free_stream,
};
use crate::flow::flux::{FluxScheme, NumericalFlux};
use crate::flow::forces::force_coefficients;
use crate::flow::reconstruction::Reconstruction;
use crate::gas::Gas;
use crate::geometry::Metrics;
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::scalar::Real;

/// The point the far-field vortex sits at: the quarter chord, where thin-airfoil theory puts
/// the lift.
pub const VORTEX_CENTRE: [f64; 2] = [0.25, 0.0];

/// The ghost cell behind the wall, for the reconstruction of the first interior faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WallGhost {
    /// The mirror image of the first cell ([`slip_wall_ghost`]), the default.
    #[default]
    Mirror,
    /// Linear extrapolation from the first two cells ([`extrapolated_wall_ghost`]).
    Extrapolated,
}

/// What bounds the grid at `j = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InnerBoundary {
    /// The body surface: slip wall (the default).
    #[default]
    SlipWall,
    /// No body: a second characteristic far field (for tests of the frame terms).
    FarField,
}

/// Everything fixed about the spatial discretisation: gas, grid metrics, numerical flux,
/// reconstruction and boundary-condition options.
#[derive(Debug, Clone)]
pub struct Discretisation {
    /// The gas.
    pub gas: Gas,
    /// Grid metrics.
    pub metrics: Metrics,
    /// Numerical flux.
    pub flux: FluxScheme,
    /// Face-state reconstruction.
    pub reconstruction: Reconstruction,
    /// Far-field point-vortex correction on or off.
    pub vortex_correction: bool,
    /// The lift whose point vortex the far field carries, if held fixed; `None` (the default,
    /// every solver but the one below): the current lift. A frequency response with
    /// `far_field_lift = "steady"` holds the steady state's for k > 0 (docs/design.md,
    /// far-field vortex: the vorticity shed during a period is still inside the boundary and
    /// cancels the change of bound circulation; measured in docs/results.md section 1.12).
    pub held_lift: Option<f64>,
    /// Moment reference point (pivot) and origin of the body frame, chords.
    pub pivot: [f64; 2],
    /// The boundary at `j = 0`.
    pub inner_boundary: InnerBoundary,
    /// The ghost behind the wall.
    pub wall_ghost: WallGhost,
    /// Unit outward normals of the far-field faces.
    pub(crate) far_normal: Vec<[f64; 2]>,
    /// Unit normals of the wall faces (into the fluid).
    pub(crate) wall_unit_normal: Vec<[f64; 2]>,
    /// Linear-extrapolation weight of the wall pressure, `p_w = p_0 + w (p_0 - p_1)`.
    pub(crate) wall_extrapolation: Vec<f64>,
    /// Cell size `sqrt(area)`, which scales the limiter threshold.
    cell_size: Vec<f64>,
}

/// Scratch arrays of one residual evaluation, allocated once per solver.
#[derive(Debug, Clone)]
pub struct Workspace<T> {
    /// Primitive states with ghost rows: row `r = j + 1`, `j = -1 ..= nj + 1`.
    prim: Vec<[T; 4]>,
    /// Fluxes through the i-faces.
    i_flux: Vec<[T; 4]>,
    /// Fluxes through the j-faces.
    j_flux: Vec<[T; 4]>,
    /// Wall pressure of each wall face.
    pub wall_pressure: Vec<T>,
    /// Force coefficients of the state last evaluated.
    pub coefficients: ForceCoefficients<T>,
    /// The discretisation error of the undisturbed relative flow of a rotating frame,
    /// subtracted from the residual (see [`Discretisation::residual`]).
    background: Vec<[T; 4]>,
    /// The kinematics (real parts) `background` was computed for. Dual kinematics with the
    /// same real parts are taken to carry the same seeds, until
    /// [`Workspace::forget_background`].
    background_kinematics: Option<[f64; 7]>,
}

impl<T> Workspace<T> {
    /// Has the next evaluation recompute the background correction: for a caller that seeds
    /// other directions of the same kinematics.
    pub fn forget_background(&mut self) {
        self.background_kinematics = None;
    }
}

impl Workspace<Dual64> {
    /// Takes direction `direction` of the background correction of a many-direction
    /// workspace, for evaluations at the same kinematics with that direction's parameters
    /// seeded alone: the correction depends on the kinematics only, and linearly on their
    /// seeds, so the one evaluation of all directions serves each of them.
    pub fn adopt_background<const N: usize>(
        &mut self,
        from: &Workspace<DualSVec64<N>>,
        direction: usize,
    ) {
        self.background_kinematics = from.background_kinematics;
        if from.background_kinematics.is_some() {
            self.background
                .par_iter_mut()
                .zip(from.background.par_iter())
                .for_each(|(b, f)| {
                    *b = f.map(|x| {
                        Dual64::new(x.re, x.eps.unwrap_generic(Const::<N>, U1)[direction])
                    });
                });
        }
    }
}

impl Discretisation {
    /// Builds the discretisation on given metrics.
    pub fn new(
        gas: Gas,
        metrics: Metrics,
        flux: FluxScheme,
        reconstruction: Reconstruction,
        vortex_correction: bool,
        pivot: [f64; 2],
    ) -> Self {
        let (ni, nj) = (metrics.ni, metrics.nj);
        let unit = |n: [f64; 2]| {
            let l = n[0].hypot(n[1]);
            [n[0] / l, n[1] / l]
        };
        let far_normal = (0..ni)
            .map(|i| unit(metrics.j_normal[nj * ni + i]))
            .collect();
        let wall_unit_normal: Vec<[f64; 2]> = (0..ni).map(|i| unit(metrics.j_normal[i])).collect();
        let wall_extrapolation = (0..ni)
            .map(|i| {
                let f = metrics.j_face_centre[i];
                let n = wall_unit_normal[i];
                let dist = |c: [f64; 2]| (c[0] - f[0]) * n[0] + (c[1] - f[1]) * n[1];
                let d0 = dist(metrics.centroid[i]);
                let d1 = dist(metrics.centroid[ni + i]);
                d0 / (d1 - d0)
            })
            .collect();
        let cell_size = metrics.area.iter().map(|a| a.sqrt()).collect();
        Self {
            cell_size,
            gas,
            metrics,
            flux,
            reconstruction,
            vortex_correction,
            held_lift: None,
            pivot,
            inner_boundary: InnerBoundary::SlipWall,
            wall_ghost: WallGhost::Mirror,
            far_normal,
            wall_unit_normal,
            wall_extrapolation,
        }
    }

    /// Cells around the body.
    pub fn ni(&self) -> usize {
        self.metrics.ni
    }

    /// Cells outward.
    pub fn nj(&self) -> usize {
        self.metrics.nj
    }

    /// A workspace sized for this grid.
    pub fn workspace<T: Real>(&self) -> Workspace<T> {
        let (ni, nj) = (self.ni(), self.nj());
        let zero = [T::cst(0.0); 4];
        Workspace {
            prim: vec![zero; ni * (nj + 3)],
            i_flux: vec![zero; ni * nj],
            j_flux: vec![zero; ni * (nj + 1)],
            wall_pressure: vec![T::cst(0.0); ni],
            coefficients: ForceCoefficients {
                cl: T::cst(0.0),
                cd: T::cst(0.0),
                cm: T::cst(0.0),
            },
            background: vec![zero; ni * nj],
            background_kinematics: None,
        }
    }

    /// The undisturbed relative flow `W - omega z x r`, `rho_inf`, `p_inf` of every cell,
    /// conservative: the initial state of a run.
    pub fn free_stream<T: Real>(&self, kin: &Kinematics<T>) -> Vec<[T; 4]> {
        self.metrics
            .centroid
            .par_iter()
            .map(|c| {
                let r = [c[0] - self.pivot[0], c[1] - self.pivot[1]];
                self.gas.conservative(&undisturbed_state(&self.gas, kin, r))
            })
            .collect()
    }

    /// Evaluates the residual `res` of the conservative `state`, and leaves the wall pressure
    /// and force coefficients of that state in the workspace.
    ///
    /// In a rotating frame the undisturbed relative flow `W - omega z x r` is not uniform, and
    /// its own discretisation error, integrated over a far field of tens of chords where its
    /// speed grows like `q r`, is a spurious circulation of the size of the airfoil's. The
    /// residual therefore subtracts that error, `R_0(U_inf; kin) + area dU_inf/dt` with `R_0`
    /// the residual on the grid without body ([`Discretisation::uncorrected_residual`] with a
    /// far field at `j = 0` and no vortex correction): the scheme stays consistent and second
    /// order, and the undisturbed flow becomes an exact discrete solution. Without rotation
    /// the correction is zero to round-off and is skipped.
    pub fn residual<T: Real>(
        &self,
        state: &[[T; 4]],
        kin: &Kinematics<T>,
        ws: &mut Workspace<T>,
        res: &mut [[T; 4]],
    ) {
        // A seeded zero rate rotates the tangent: its correction is not zero.
        let rotating = !kin.omega().vanishes() || !kin.omega_dot().vanishes();
        if rotating {
            self.update_background(kin, ws);
        }
        self.uncorrected_residual(
            state,
            kin,
            ws,
            res,
            self.inner_boundary,
            self.vortex_correction,
        );
        if rotating {
            res.par_iter_mut()
                .zip(ws.background.par_iter())
                .for_each(|(r, b)| {
                    for q in 0..4 {
                        r[q] -= b[q];
                    }
                });
        }
    }

    /// Recomputes the background correction of [`Discretisation::residual`] if `kin` changed.
    fn update_background<T: Real>(&self, kin: &Kinematics<T>, ws: &mut Workspace<T>) {
        let key = [
            kin.v,
            kin.v_dot,
            kin.alpha.value(),
            kin.alpha_dot.value(),
            kin.alpha_ddot.value(),
            kin.q.value(),
            kin.q_dot.value(),
        ];
        if ws.background_kinematics == Some(key) {
            return;
        }
        let undisturbed = self.free_stream(kin);
        let mut background = std::mem::take(&mut ws.background);
        self.uncorrected_residual(
            &undisturbed,
            kin,
            ws,
            &mut background,
            InnerBoundary::FarField,
            false,
        );
        // dU/dt of the undisturbed flow at each centroid: rho = 1, p = p_inf,
        // du/dt = dW/dt - omega_dot z x r with dW/dt = V_dot w + V alpha_dot n_L.
        let (w, n) = (kin.wind_direction(), kin.lift_direction());
        let dw = [
            w[0] * kin.v_dot + n[0] * kin.alpha_dot * kin.v,
            w[1] * kin.v_dot + n[1] * kin.alpha_dot * kin.v,
        ];
        background.par_iter_mut().enumerate().for_each(|(k, b)| {
            let c = self.metrics.centroid[k];
            let r = [c[0] - self.pivot[0], c[1] - self.pivot[1]];
            let u = kin.local_relative_wind(r);
            let du = [dw[0] - kin.q_dot * r[1], dw[1] + kin.q_dot * r[0]];
            let area = self.metrics.area[k];
            b[1] += du[0] * area;
            b[2] += du[1] * area;
            b[3] += (u[0] * du[0] + u[1] * du[1]) * area;
        });
        ws.background = background;
        ws.background_kinematics = Some(key);
    }

    /// The residual without the background correction, with the given boundary at `j = 0`
    /// and far-field vortex correction: the plain finite-volume discretisation of the
    /// body-frame equations.
    pub fn uncorrected_residual<T: Real>(
        &self,
        state: &[[T; 4]],
        kin: &Kinematics<T>,
        ws: &mut Workspace<T>,
        res: &mut [[T; 4]],
        inner_boundary: InnerBoundary,
        vortex_correction: bool,
    ) {
        let (ni, nj) = (self.ni(), self.nj());
        let gas = self.gas;
        debug_assert_eq!(state.len(), ni * nj);

        // Primitive variables of the interior rows.
        ws.prim[ni..ni * (nj + 1)]
            .par_chunks_mut(ni)
            .zip(state.par_chunks(ni))
            .for_each(|(w, u)| {
                for (w, u) in w.iter_mut().zip(u) {
                    *w = gas.primitive(u);
                }
            });

        // Wall: pressure, forces, mirror ghosts.
        self.wall_pressures(&ws.prim[ni..3 * ni], &mut ws.wall_pressure);
        ws.coefficients = self.force_coefficients(&ws.wall_pressure, kin);
        let cl = self.held_lift.map_or(ws.coefficients.cl, T::cst);
        for i in 0..ni {
            let interior = ws.prim[ni + i];
            ws.prim[i] = match inner_boundary {
                InnerBoundary::SlipWall => match self.wall_ghost {
                    WallGhost::Mirror => slip_wall_ghost(&interior, self.wall_unit_normal[i]),
                    WallGhost::Extrapolated => extrapolated_wall_ghost(
                        &interior,
                        &ws.prim[2 * ni + i],
                        self.wall_unit_normal[i],
                    ),
                },
                InnerBoundary::FarField => {
                    let n = self.wall_unit_normal[i];
                    let exterior = self.exterior_state(
                        kin,
                        self.metrics.j_face_centre[i],
                        cl,
                        vortex_correction,
                    );
                    far_field_state(&gas, &interior, &exterior, [-n[0], -n[1]])
                }
            };
        }

        // Far field: characteristic state in both ghost rows.
        for i in 0..ni {
            let exterior = self.exterior_state(
                kin,
                self.metrics.j_face_centre[nj * ni + i],
                cl,
                vortex_correction,
            );
            let interior = ws.prim[nj * ni + i];
            let b = far_field_state(&gas, &interior, &exterior, self.far_normal[i]);
            ws.prim[(nj + 1) * ni + i] = b;
            ws.prim[(nj + 2) * ni + i] = b;
        }

        let prim = &ws.prim;
        let metrics = &self.metrics;
        let recon = self.reconstruction;
        let flux = self.flux;
        let size = &self.cell_size;

        // i-faces: face (i, j) between cells i-1 and i; the line wraps around the body.
        ws.i_flux
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, fluxes)| {
                let row = &prim[(j + 1) * ni..(j + 2) * ni];
                let normals = &metrics.i_normal[j * ni..(j + 1) * ni];
                let size = &size[j * ni..(j + 1) * ni];
                for i in 0..ni {
                    let im2 = (i + ni - 2) % ni;
                    let im1 = (i + ni - 1) % ni;
                    let ip1 = (i + 1) % ni;
                    let (wl, wr) = recon.face_states(
                        &row[im2],
                        &row[im1],
                        &row[i],
                        &row[ip1],
                        [size[im1], size[i]],
                    );
                    fluxes[i] = flux.flux(&gas, &wl, &wr, normals[i]);
                }
            });

        // j-faces: the wall row carries the wall flux, the others the numerical flux.
        let wall_pressure = &ws.wall_pressure;
        let inner = inner_boundary;
        ws.j_flux
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, fluxes)| {
                let normals = &metrics.j_normal[j * ni..(j + 1) * ni];
                if j == 0 {
                    for i in 0..ni {
                        fluxes[i] = match inner {
                            InnerBoundary::SlipWall => slip_wall_flux(wall_pressure[i], normals[i]),
                            InnerBoundary::FarField => {
                                let ghost = &prim[i];
                                let (wl, wr) = recon.face_states(
                                    ghost,
                                    ghost,
                                    &prim[ni + i],
                                    &prim[2 * ni + i],
                                    [size[i], size[i]],
                                );
                                flux.flux(&gas, &wl, &wr, normals[i])
                            }
                        };
                    }
                    return;
                }
                // Cells j-2, j-1, j, j+1 sit in prim rows j-1 .. j+2.
                let (a, b, c, d) = (
                    &prim[(j - 1) * ni..],
                    &prim[j * ni..],
                    &prim[(j + 1) * ni..],
                    &prim[(j + 2) * ni..],
                );
                for i in 0..ni {
                    let (wl, wr) = recon.face_states(
                        &a[i],
                        &b[i],
                        &c[i],
                        &d[i],
                        // The far-field ghost takes the size of the last cell.
                        [size[(j - 1) * ni + i], size[j.min(nj - 1) * ni + i]],
                    );
                    fluxes[i] = flux.flux(&gas, &wl, &wr, normals[i]);
                }
            });

        // Sum of the outward fluxes of each cell, less the frame source terms.
        let (i_flux, j_flux) = (&ws.i_flux, &ws.j_flux);
        let frame = FrameTerms::new(kin);
        let pivot = self.pivot;
        res.par_chunks_mut(ni).enumerate().for_each(|(j, res)| {
            let row = &prim[(j + 1) * ni..(j + 2) * ni];
            for i in 0..ni {
                let ip1 = if i + 1 == ni { 0 } else { i + 1 };
                let k = j * ni + i;
                let fw = &i_flux[k];
                let fe = &i_flux[j * ni + ip1];
                let fs = &j_flux[k];
                let fn_ = &j_flux[k + ni];
                let c = metrics.centroid[k];
                let source = frame.source(&row[i], [c[0] - pivot[0], c[1] - pivot[1]]);
                let area = metrics.area[k];
                res[i] = std::array::from_fn(|q| fe[q] - fw[q] + fn_[q] - fs[q] - source[q] * area);
            }
        });
    }

    /// Wall pressure of each wall face by linear extrapolation of the first two cell pressures
    /// along the grid line, from the primitive states of rows 0 and 1 (`2 ni` entries).
    pub fn wall_pressures<T: Real>(&self, first_rows: &[[T; 4]], out: &mut [T]) {
        let ni = self.ni();
        for i in 0..ni {
            let p0 = first_rows[i][3];
            let p1 = first_rows[ni + i][3];
            out[i] = p0 + (p0 - p1) * self.wall_extrapolation[i];
        }
    }

    /// Force coefficients of a conservative state (the residual computes them on the way).
    pub fn coefficients<T: Real>(
        &self,
        state: &[[T; 4]],
        kin: &Kinematics<T>,
    ) -> ForceCoefficients<T> {
        let ni = self.ni();
        let rows: Vec<[T; 4]> = state[..2 * ni]
            .iter()
            .map(|u| self.gas.primitive(u))
            .collect();
        let mut p = vec![T::cst(0.0); ni];
        self.wall_pressures(&rows, &mut p);
        self.force_coefficients(&p, kin)
    }

    /// Force coefficients of the wall pressures of the wall faces.
    pub fn force_coefficients<T: Real>(
        &self,
        wall_pressure: &[T],
        kin: &Kinematics<T>,
    ) -> ForceCoefficients<T> {
        force_coefficients(
            &self.metrics,
            self.gas.p_inf(),
            self.pivot,
            wall_pressure,
            kin,
        )
    }

    /// The exterior state of a far-field face centred at `x`: the undisturbed relative flow
    /// there, with the point-vortex perturbation of the current lift if enabled.
    pub(crate) fn exterior_state<T: Real>(
        &self,
        kin: &Kinematics<T>,
        x: [f64; 2],
        cl: T,
        vortex_correction: bool,
    ) -> [T; 4] {
        let r = [x[0] - self.pivot[0], x[1] - self.pivot[1]];
        if vortex_correction {
            let offset = [x[0] - VORTEX_CENTRE[0], x[1] - VORTEX_CENTRE[1]];
            let w = vortex_corrected_free_stream(&self.gas, kin.v, kin.alpha, cl, offset);
            // The frame rotation adds its solid-body velocity to the steady vortex field.
            [w[0], w[1] - kin.q * r[1], w[2] + kin.q * r[0], w[3]]
        } else {
            undisturbed_state(&self.gas, kin, r)
        }
    }
}

/// The frame quantities the non-inertial source terms need, evaluated once per residual.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FrameTerms<T> {
    pub(crate) a0: [T; 2],
    pub(crate) omega: T,
    pub(crate) omega_dot: T,
}

impl<T: Real> FrameTerms<T> {
    pub(crate) fn new(kin: &Kinematics<T>) -> Self {
        Self {
            a0: kin.frame_acceleration(),
            omega: kin.omega(),
            omega_dot: kin.omega_dot(),
        }
    }

    /// Source of `dU/dt` at a point `r` from the origin for the primitive state `w`
    /// (docs/design.md section 4): the fictitious forces per volume are `-rho a_f` with
    /// `a_f = a0 + omega_dot z x r + 2 omega z x u - omega^2 r`, and only the non-Coriolis part
    /// does work.
    #[inline]
    pub(crate) fn source(&self, w: &[T; 4], r: [f64; 2]) -> [T; 4] {
        let [rho, u, v, _] = *w;
        let om2 = self.omega * self.omega;
        let ax = self.a0[0] - self.omega_dot * r[1] - om2 * r[0];
        let ay = self.a0[1] + self.omega_dot * r[0] - om2 * r[1];
        let cx = -self.omega * v * 2.0;
        let cy = self.omega * u * 2.0;
        [
            T::cst(0.0),
            -rho * (ax + cx),
            -rho * (ay + cy),
            -rho * (u * ax + v * ay),
        ]
    }
}
