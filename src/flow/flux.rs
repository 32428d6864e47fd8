//! Numerical fluxes through a face, on primitive left and right states.
//!
//! The face is given by its normal scaled by the face length; the flux returned is the
//! conservative flux through the whole face, from the left into the right cell. States are
//! rotated into the face frame implicitly through the normal velocity `u_n = u . n_hat`.

use crate::gas::Gas;
use crate::scalar::{Real, max, min};

/// The physical Euler flux `F(U) . n` of a primitive state through a face of scaled normal `n`.
#[inline]
pub fn euler_flux<T: Real>(gas: &Gas, w: &[T; 4], n: [f64; 2]) -> [T; 4] {
    let [rho, u, v, p] = *w;
    let un = u * n[0] + v * n[1];
    let mass = rho * un;
    let energy = p * (gas.gamma / (gas.gamma - 1.0)) + rho * (u * u + v * v) * 0.5;
    [mass, mass * u + p * n[0], mass * v + p * n[1], un * energy]
}

/// A numerical flux function for the Euler equations.
pub trait NumericalFlux {
    /// Flux through a face of scaled normal `n` from primitive states `wl` (left, the side the
    /// normal points away from) and `wr`.
    fn flux<T: Real>(&self, gas: &Gas, wl: &[T; 4], wr: &[T; 4], n: [f64; 2]) -> [T; 4];
}

/// The choice of numerical flux, made once from the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FluxScheme {
    /// [`Hll`], the default.
    #[default]
    Hll,
    /// [`Hllc`].
    Hllc,
    /// [`Hllem`].
    Hllem,
}

/// The fraction of the entropy and shear waves restored in the flux whose first-order block
/// Jacobian preconditions the contact-resolving fluxes ([`FluxScheme::preconditioning`]).
/// Measured at M = 0.8, alpha = 1.25 deg with HLLEM (iterations to 10 orders; 128 x 128 and
/// 256 x 256 at 150 chords, 300 x 100 at 50): all restored (its own Jacobian) 41, stalled at
/// 1.5-2.4 orders, 48; 0.9: 34, 83, 59; 0.8: 45, 111, 52; 0.5: 74 on 128 x 128; none (HLL's
/// Jacobian) 152, 4.5 orders in 100, 117 (docs/results.md section 5.2).
pub const PRECONDITIONER_RESTORED_WAVES: f64 = 0.9;

impl FluxScheme {
    /// The flux whose first-order block Jacobian preconditions this one's residual: the
    /// flux itself for HLL, and HLLEM with [`PRECONDITIONER_RESTORED_WAVES`] of its
    /// restored waves for the contact-resolving fluxes. Their own first-order Jacobian puts no
    /// dissipation on the entropy and shear waves where the normal velocity vanishes (along
    /// the wall, the wake), so its diagonal has no weight there: preconditioned by it,
    /// Newton-GMRES used all its Krylov vectors every step and stalled at M = 0.8 on
    /// 256 x 256. A tenth of HLL's dissipation on those waves restores the diagonal and keeps
    /// the Jacobian close to the flux's.
    pub fn preconditioning(self) -> Hllem {
        Hllem {
            restored: match self {
                FluxScheme::Hll => 0.0,
                FluxScheme::Hllc | FluxScheme::Hllem => PRECONDITIONER_RESTORED_WAVES,
            },
        }
    }
}

impl NumericalFlux for FluxScheme {
    #[inline]
    fn flux<T: Real>(&self, gas: &Gas, wl: &[T; 4], wr: &[T; 4], n: [f64; 2]) -> [T; 4] {
        match self {
            FluxScheme::Hll => Hll.flux(gas, wl, wr, n),
            FluxScheme::Hllc => Hllc.flux(gas, wl, wr, n),
            FluxScheme::Hllem => Hllem::FULL.flux(gas, wl, wr, n),
        }
    }
}

/// Length of a face's scaled normal. Not `f64::hypot`: its guard against overflow took a
/// tenth of a run's time, and face normals are far from the range where it matters.
#[inline]
pub fn face_length(n: [f64; 2]) -> f64 {
    (n[0] * n[0] + n[1] * n[1]).sqrt()
}

/// Roe's averages of two primitive states (Roe 1981): the state whose flux Jacobian carries
/// the jump between them exactly, and from which the wave speeds and waves are taken.
#[derive(Debug, Clone, Copy)]
struct RoeAverage<T> {
    rho: T,
    u: T,
    v: T,
    c: T,
}

impl<T: Real> RoeAverage<T> {
    #[inline]
    fn new(gas: &Gas, wl: &[T; 4], wr: &[T; 4], cl: T, cr: T) -> Self {
        let g = gas.gamma;
        let sl = wl[0].sqrt();
        let sr = wr[0].sqrt();
        let inv = (sl + sr).recip();
        let u = (wl[1] * sl + wr[1] * sr) * inv;
        let v = (wl[2] * sl + wr[2] * sr) * inv;
        let hl = (cl * cl) / (g - 1.0) + (wl[1] * wl[1] + wl[2] * wl[2]) * 0.5;
        let hr = (cr * cr) / (g - 1.0) + (wr[1] * wr[1] + wr[2] * wr[2]) * 0.5;
        let h = (hl * sl + hr * sr) * inv;
        let c = ((h - (u * u + v * v) * 0.5) * (g - 1.0)).sqrt();
        Self {
            rho: sl * sr,
            u,
            v,
            c,
        }
    }
}

/// Einfeldt's wave-speed estimates (HLLE): `S_L = min(u_nL - c_L, u_n~ - c~)`,
/// `S_R = max(u_nR + c_R, u_n~ + c~)` with Roe-averaged `u_n~`, `c~`. They bound the physical
/// signal speeds, so HLL with them is positively conservative. Returned per unit normal, with
/// the Roe average they came from.
#[inline]
fn einfeldt_speeds<T: Real>(
    gas: &Gas,
    wl: &[T; 4],
    wr: &[T; 4],
    nx: f64,
    ny: f64,
) -> (T, T, RoeAverage<T>) {
    let unl = wl[1] * nx + wl[2] * ny;
    let unr = wr[1] * nx + wr[2] * ny;
    let cl = gas.sound_speed(wl[0], wl[3]);
    let cr = gas.sound_speed(wr[0], wr[3]);
    let roe = RoeAverage::new(gas, wl, wr, cl, cr);
    let un = roe.u * nx + roe.v * ny;
    (min(unl - cl, un - roe.c), max(unr + cr, un + roe.c), roe)
}

/// The HLL flux of Harten, Lax and van Leer (1983) with Einfeldt's wave speeds:
/// `F = (S_R F_L - S_L F_R + S_L S_R (U_R - U_L)) / (S_R - S_L)` with `S_L <= 0 <= S_R`
/// clipped, which reduces to full upwinding for supersonic faces.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hll;

impl NumericalFlux for Hll {
    #[inline]
    fn flux<T: Real>(&self, gas: &Gas, wl: &[T; 4], wr: &[T; 4], n: [f64; 2]) -> [T; 4] {
        hll_with_restored_waves(gas, wl, wr, n, 0.0)
    }
}

/// `F = (S_R F_L - S_L F_R + S_L S_R (U_R - U_L - d)) / (S_R - S_L)` with the clipped
/// Einfeldt speeds, where `d` is `restored` times the part of the jump the entropy and shear
/// waves carry (see [`Hllem`]): HLL for `restored = 0` (then `d` is not computed), HLLEM for 1.
#[inline]
fn hll_with_restored_waves<T: Real>(
    gas: &Gas,
    wl: &[T; 4],
    wr: &[T; 4],
    n: [f64; 2],
    restored: f64,
) -> [T; 4] {
    let len = face_length(n);
    let (nx, ny) = (n[0] / len, n[1] / len);
    let (sl, sr, roe) = einfeldt_speeds(gas, wl, wr, nx, ny);
    let zero = T::cst(0.0);
    let sl = min(sl, zero) * len;
    let sr = max(sr, zero) * len;
    let fl = euler_flux(gas, wl, n);
    let fr = euler_flux(gas, wr, n);
    let ul = gas.conservative(wl);
    let ur = gas.conservative(wr);
    let mut jump: [T; 4] = std::array::from_fn(|k| ur[k] - ul[k]);
    if restored != 0.0 {
        let un = roe.u * nx + roe.v * ny;
        let ut = roe.v * nx - roe.u * ny;
        let delta = roe.c / (roe.c + un.abs()) * restored;
        let entropy = (wr[0] - wl[0] - (wr[3] - wl[3]) / (roe.c * roe.c)) * delta;
        let shear = roe.rho * ((wr[2] - wl[2]) * nx - (wr[1] - wl[1]) * ny) * delta;
        jump[0] -= entropy;
        jump[1] -= entropy * roe.u - shear * ny;
        jump[2] -= entropy * roe.v + shear * nx;
        jump[3] -= entropy * (roe.u * roe.u + roe.v * roe.v) * 0.5 + shear * ut;
    }
    let inv = (sr - sl).recip();
    let slsr = sl * sr;
    std::array::from_fn(|k| (fl[k] * sr - fr[k] * sl + jump[k] * slsr) * inv)
}

/// Toro's HLLC flux (Toro, Spruce and Speares 1994): HLL with the contact wave restored, the
/// contact speed `S* = (p_R - p_L + rho_L u_L (S_L - u_L) - rho_R u_R (S_R - u_R)) /
/// (rho_L (S_L - u_L) - rho_R (S_R - u_R))`, same Einfeldt outer speeds as [`Hll`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Hllc;

impl NumericalFlux for Hllc {
    #[inline]
    fn flux<T: Real>(&self, gas: &Gas, wl: &[T; 4], wr: &[T; 4], n: [f64; 2]) -> [T; 4] {
        let len = face_length(n);
        let (nx, ny) = (n[0] / len, n[1] / len);
        let (sl, sr, _) = einfeldt_speeds(gas, wl, wr, nx, ny);
        if sl.value() >= 0.0 {
            return euler_flux(gas, wl, n);
        }
        if sr.value() <= 0.0 {
            return euler_flux(gas, wr, n);
        }
        let unl = wl[1] * nx + wl[2] * ny;
        let unr = wr[1] * nx + wr[2] * ny;
        let ml = wl[0] * (sl - unl);
        let mr = wr[0] * (sr - unr);
        let s_star = (wr[3] - wl[3] + ml * unl - mr * unr) / (ml - mr);
        let (w, s, un) = if s_star.value() >= 0.0 {
            (wl, sl, unl)
        } else {
            (wr, sr, unr)
        };
        let u = gas.conservative(w);
        let f = euler_flux(gas, w, n);
        // Star state of Toro's eq. 10.39, written for a rotated normal.
        let factor = w[0] * (s - un) / (s - s_star);
        let e = u[3] / w[0];
        let ustar = [
            factor,
            factor * (w[1] + (s_star - un) * nx),
            factor * (w[2] + (s_star - un) * ny),
            factor * (e + (s_star - un) * (s_star + w[3] / (w[0] * (s - un)))),
        ];
        std::array::from_fn(|k| f[k] + (ustar[k] - u[k]) * s * len)
    }
}

/// The HLLEM flux of Einfeldt, Munz, Roe and Sjogreen (J. Comput. Phys. 92, 1991): HLL with the
/// linearly degenerate waves restored. HLL's dissipation `S_L S_R (U_R - U_L) / (S_R - S_L)`
/// acts on the whole jump; HLLEM takes from the jump the parts carried by the entropy wave,
/// `alpha_e (1, u~, v~, |u~|^2 / 2)` with `alpha_e = d rho - d p / c~^2`, and by the shear
/// wave, `alpha_s (0, t, u_t~)` with `alpha_s = rho~ d u_t` (t the face tangent), each scaled
/// by `delta = c~ / (c~ + |u_n~|)`. A stationary contact or slip line is then kept exactly, as
/// by HLLC, and the flux is a continuous function of the states with no switch on the contact
/// speed. Without the restored waves HLL diffuses the slip line shed from the trailing edge
/// of a lifting section with a shock, and with it the Kutta condition (docs/numerics.md,
/// the numerical flux).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hllem {
    /// The fraction of the entropy and shear waves restored: 1 for HLLEM, 0 gives HLL.
    pub restored: f64,
}

impl Hllem {
    /// HLLEM proper, every wave restored.
    pub const FULL: Hllem = Hllem { restored: 1.0 };
}

impl NumericalFlux for Hllem {
    #[inline]
    fn flux<T: Real>(&self, gas: &Gas, wl: &[T; 4], wr: &[T; 4], n: [f64; 2]) -> [T; 4] {
        hll_with_restored_waves(gas, wl, wr, n, self.restored)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAS: Gas = Gas { gamma: 1.4 };

    fn schemes() -> [FluxScheme; 3] {
        [FluxScheme::Hll, FluxScheme::Hllc, FluxScheme::Hllem]
    }

    fn assert_close(a: &[f64; 4], b: &[f64; 4], tol: f64) {
        for k in 0..4 {
            assert!(
                (a[k] - b[k]).abs() <= tol * (1.0 + b[k].abs()),
                "component {k}: {a:?} vs {b:?}"
            );
        }
    }

    /// Consistency: the numerical flux of two equal states is the physical flux.
    #[test]
    fn flux_is_consistent() {
        let w = [1.1, 0.4, -0.2, 0.8];
        let n = [0.3, -1.7];
        for s in schemes() {
            assert_close(&s.flux(&GAS, &w, &w, n), &euler_flux(&GAS, &w, n), 1e-14);
        }
    }

    /// Rotational invariance: rotating both states and the normal rotates the momentum flux
    /// and leaves mass and energy fluxes unchanged.
    #[test]
    fn flux_is_rotationally_invariant() {
        let wl = [1.0, 0.5, 0.1, 0.714];
        let wr = [0.8, 0.2, -0.3, 0.5];
        let n = [0.6, 0.8];
        let (s, c) = 0.7f64.sin_cos();
        let rot = |w: &[f64; 4]| [w[0], c * w[1] - s * w[2], s * w[1] + c * w[2], w[3]];
        let rn = [c * n[0] - s * n[1], s * n[0] + c * n[1]];
        for scheme in schemes() {
            let f = scheme.flux(&GAS, &wl, &wr, n);
            let g = scheme.flux(&GAS, &rot(&wl), &rot(&wr), rn);
            let f_rot = [f[0], c * f[1] - s * f[2], s * f[1] + c * f[2], f[3]];
            assert_close(&g, &f_rot, 1e-13);
        }
    }

    /// Upwinding: for a face supersonic in the normal's direction the flux is the left
    /// physical flux, in the opposite direction the right one.
    #[test]
    fn supersonic_faces_are_fully_upwinded() {
        let wl = [1.0, 2.5, 0.3, 0.714];
        let wr = [0.9, 2.2, -0.1, 0.6];
        let n = [2.0, 0.0];
        for s in schemes() {
            assert_close(&s.flux(&GAS, &wl, &wr, n), &euler_flux(&GAS, &wl, n), 1e-14);
            let wl_back = [wl[0], -wl[1], wl[2], wl[3]];
            let wr_back = [wr[0], -wr[1], wr[2], wr[3]];
            assert_close(
                &s.flux(&GAS, &wl_back, &wr_back, n),
                &euler_flux(&GAS, &wr_back, n),
                1e-14,
            );
        }
    }

    /// HLLC and HLLEM resolve a stationary contact with a shear jump exactly (the physical
    /// flux: no mass, tangential momentum or energy flux, the pressure on the normal), on a
    /// face of any orientation; HLL smears it.
    #[test]
    fn contact_resolving_fluxes_keep_a_stationary_slip_line() {
        let (s, c) = 0.4f64.sin_cos();
        let n = [1.3 * c, 1.3 * s];
        // Zero normal velocity, different tangential velocities and densities, equal pressure.
        let along = |ut: f64| [-s * ut, c * ut];
        let [ul, vl] = along(0.3);
        let [ur, vr] = along(-0.2);
        let wl = [1.0, ul, vl, 0.714];
        let wr = [0.5, ur, vr, 0.714];
        let exact = euler_flux(&GAS, &wl, n);
        for scheme in [FluxScheme::Hllc, FluxScheme::Hllem] {
            assert_close(&scheme.flux(&GAS, &wl, &wr, n), &exact, 1e-14);
        }
        assert!(Hll.flux(&GAS, &wl, &wr, n)[0].abs() > 1e-3);
    }

    /// A contact moving through the face at speed `u_n`: HLL's mass flux misses the exact
    /// upwind one `rho_L u_n` by `S_L d rho (S_R - u_n) / (S_R - S_L)`, HLLEM's by
    /// `S_L d rho (S_R (1 - delta) - u_n) / (S_R - S_L)`, `delta = c~ / (c~ + |u_n|)`: here
    /// about a fiftieth of HLL's.
    #[test]
    fn hllem_restores_a_moving_contact_in_proportion() {
        let wl = [1.0, 0.1, 0.0, 0.714];
        let wr = [0.6, 0.1, 0.0, 0.714];
        let n = [1.0, 0.0];
        let exact = wl[0] * wl[1];
        let hll = Hll.flux(&GAS, &wl, &wr, n)[0] - exact;
        let hllem = Hllem::FULL.flux(&GAS, &wl, &wr, n)[0] - exact;
        assert!(hll.abs() > 1e-2, "{hll}");
        assert!(hllem.abs() < 0.2 * hll.abs(), "{hllem} against {hll}");
    }

    /// HLLEM with no wave restored is HLL to the last bit, so HLL's preconditioner is its own
    /// Jacobian as before; every fraction between keeps the flux consistent.
    #[test]
    fn hllem_without_restored_waves_is_hll() {
        let wl = [1.0, 0.5, 0.1, 0.714];
        let wr = [0.8, 0.2, -0.3, 0.5];
        let n = [0.6, 0.8];
        assert_eq!(
            Hllem { restored: 0.0 }.flux(&GAS, &wl, &wr, n),
            Hll.flux(&GAS, &wl, &wr, n)
        );
        assert_eq!(FluxScheme::Hll.preconditioning(), Hllem { restored: 0.0 });
        let w = [1.1, 0.4, -0.2, 0.8];
        let partial = FluxScheme::Hllem.preconditioning();
        assert_close(
            &partial.flux(&GAS, &w, &w, n),
            &euler_flux(&GAS, &w, n),
            1e-14,
        );
    }

    /// Swapping left and right and reversing the normal reverses the flux (conservation).
    #[test]
    fn flux_is_antisymmetric() {
        let wl = [1.0, 0.5, 0.1, 0.714];
        let wr = [0.8, 0.2, -0.3, 0.5];
        for s in schemes() {
            let f = s.flux(&GAS, &wl, &wr, [0.6, 0.8]);
            let g = s.flux(&GAS, &wr, &wl, [-0.6, -0.8]);
            assert_close(&f, &g.map(|x| -x), 1e-14);
        }
    }
}
