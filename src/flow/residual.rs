//! The finite-volume residual, written once for any [`Real`] scalar.
//!
//! `R(U)_c = sum over the faces of cell c of F(U) . n_out`, so the semi-discrete equations are
//! `area_c dU_c/dt = -R_c`. Evaluated with `f64` it drives the flow; evaluated with a dual
//! number it gives the exact tangent of the discrete scheme.
//!
//! Ghost cells: one row behind the wall (the slip-wall mirror of the first row, for the
//! reconstruction of the first interior j-faces; the wall face itself carries the pressure-only
//! wall flux) and two rows beyond the far field (the characteristic state).

use rayon::prelude::*;

use crate::flow::boundary::{
    far_field_state, free_stream_state, slip_wall_flux, slip_wall_ghost,
    vortex_corrected_free_stream,
};
use crate::flow::flux::{FluxScheme, NumericalFlux};
use crate::flow::reconstruction::Reconstruction;
use crate::gas::Gas;
use crate::geometry::Metrics;
use crate::loads::{ForceCoefficients, force_coefficients};
use crate::scalar::Real;

/// The point the far-field vortex sits at: the quarter chord, where thin-airfoil theory puts
/// the lift.
pub const VORTEX_CENTRE: [f64; 2] = [0.25, 0.0];

/// The flow parameters the residual depends on (later: the full kinematics of the frame).
#[derive(Debug, Clone, Copy)]
pub struct FreeStream<T> {
    /// Free-stream Mach number (the speed in units of `a_inf`).
    pub mach: f64,
    /// Angle of attack, radians.
    pub alpha: T,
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
    /// Moment reference point (pivot), chords.
    pub pivot: [f64; 2],
    /// Unit outward normals of the far-field faces.
    far_normal: Vec<[f64; 2]>,
    /// Unit normals of the wall faces (into the fluid).
    wall_unit_normal: Vec<[f64; 2]>,
    /// Linear-extrapolation weight of the wall pressure, `p_w = p_0 + w (p_0 - p_1)`.
    wall_extrapolation: Vec<f64>,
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
        Self {
            gas,
            metrics,
            flux,
            reconstruction,
            vortex_correction,
            pivot,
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
        }
    }

    /// The uniform free-stream state, conservative, for every cell.
    pub fn free_stream<T: Real>(&self, fs: &FreeStream<T>) -> Vec<[T; 4]> {
        let u = self
            .gas
            .conservative(&free_stream_state(&self.gas, fs.mach, fs.alpha));
        vec![u; self.metrics.area.len()]
    }

    /// Evaluates the residual `res` of the conservative `state`, and leaves the wall pressure
    /// and force coefficients of that state in the workspace.
    pub fn residual<T: Real>(
        &self,
        state: &[[T; 4]],
        fs: &FreeStream<T>,
        ws: &mut Workspace<T>,
        res: &mut [[T; 4]],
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
        ws.coefficients = force_coefficients(self, &ws.wall_pressure, fs.mach, fs.alpha);
        for i in 0..ni {
            ws.prim[i] = slip_wall_ghost(&ws.prim[ni + i], self.wall_unit_normal[i]);
        }

        // Far field: characteristic state in both ghost rows.
        let cl = ws.coefficients.cl;
        for i in 0..ni {
            let exterior = if self.vortex_correction {
                let c = self.metrics.j_face_centre[nj * ni + i];
                let offset = [c[0] - VORTEX_CENTRE[0], c[1] - VORTEX_CENTRE[1]];
                vortex_corrected_free_stream(&gas, fs.mach, fs.alpha, cl, offset)
            } else {
                free_stream_state(&gas, fs.mach, fs.alpha)
            };
            let interior = ws.prim[nj * ni + i];
            let b = far_field_state(&gas, &interior, &exterior, self.far_normal[i]);
            ws.prim[(nj + 1) * ni + i] = b;
            ws.prim[(nj + 2) * ni + i] = b;
        }

        let prim = &ws.prim;
        let metrics = &self.metrics;
        let recon = self.reconstruction;
        let flux = self.flux;

        // i-faces: face (i, j) between cells i-1 and i; the line wraps around the body.
        ws.i_flux
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, fluxes)| {
                let row = &prim[(j + 1) * ni..(j + 2) * ni];
                let normals = &metrics.i_normal[j * ni..(j + 1) * ni];
                for i in 0..ni {
                    let im2 = (i + ni - 2) % ni;
                    let im1 = (i + ni - 1) % ni;
                    let ip1 = (i + 1) % ni;
                    let (wl, wr) = recon.face_states(&row[im2], &row[im1], &row[i], &row[ip1]);
                    fluxes[i] = flux.flux(&gas, &wl, &wr, normals[i]);
                }
            });

        // j-faces: the wall row carries the wall flux, the others the numerical flux.
        let wall_pressure = &ws.wall_pressure;
        ws.j_flux
            .par_chunks_mut(ni)
            .enumerate()
            .for_each(|(j, fluxes)| {
                let normals = &metrics.j_normal[j * ni..(j + 1) * ni];
                if j == 0 {
                    for i in 0..ni {
                        fluxes[i] = slip_wall_flux(wall_pressure[i], normals[i]);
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
                    let (wl, wr) = recon.face_states(&a[i], &b[i], &c[i], &d[i]);
                    fluxes[i] = flux.flux(&gas, &wl, &wr, normals[i]);
                }
            });

        // Sum of the outward fluxes of each cell.
        let (i_flux, j_flux) = (&ws.i_flux, &ws.j_flux);
        res.par_chunks_mut(ni).enumerate().for_each(|(j, res)| {
            for i in 0..ni {
                let ip1 = if i + 1 == ni { 0 } else { i + 1 };
                let fw = &i_flux[j * ni + i];
                let fe = &i_flux[j * ni + ip1];
                let fs = &j_flux[j * ni + i];
                let fn_ = &j_flux[(j + 1) * ni + i];
                res[i] = std::array::from_fn(|k| fe[k] - fw[k] + fn_[k] - fs[k]);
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
        fs: &FreeStream<T>,
    ) -> ForceCoefficients<T> {
        let ni = self.ni();
        let rows: Vec<[T; 4]> = state[..2 * ni]
            .iter()
            .map(|u| self.gas.primitive(u))
            .collect();
        let mut p = vec![T::cst(0.0); ni];
        self.wall_pressures(&rows, &mut p);
        force_coefficients(self, &p, fs.mach, fs.alpha)
    }
}
