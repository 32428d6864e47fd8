//! Boundary states: slip wall and characteristic far field.

use crate::gas::Gas;
use crate::kinematics::Kinematics;
use crate::scalar::Real;

/// Mirror image of a primitive state in a slip wall of unit normal `n`: same density and
/// pressure, normal velocity reversed. Used as the ghost cell behind the wall, so that the
/// reconstruction next to the wall sees a symmetric flow.
#[inline]
pub fn slip_wall_ghost<T: Real>(w: &[T; 4], n: [f64; 2]) -> [T; 4] {
    let un = w[1] * n[0] + w[2] * n[1];
    [
        w[0],
        w[1] - un * (2.0 * n[0]),
        w[2] - un * (2.0 * n[1]),
        w[3],
    ]
}

/// The ghost state behind a slip wall of unit normal `n` for the reconstruction of the first
/// interior faces, from the first two cells' primitive states `w0` and `w1`: density,
/// pressure and tangential velocity extrapolated linearly (`2 w0 - w1`), the normal velocity
/// mirrored (`-u_n0`, zero at the wall). The mirror ghost ([`slip_wall_ghost`]) makes every
/// wall-normal profile an extremum at the first cell, where the limiter then clips the slope
/// and the scheme drops to first order; this one keeps a linear profile linear. Where the
/// extrapolated density or pressure would not be positive the mirror ghost is returned.
#[inline]
pub fn extrapolated_wall_ghost<T: Real>(w0: &[T; 4], w1: &[T; 4], n: [f64; 2]) -> [T; 4] {
    let g: [T; 4] = std::array::from_fn(|k| w0[k] * 2.0 - w1[k]);
    if g[0].value() <= 0.0 || g[3].value() <= 0.0 {
        return slip_wall_ghost(w0, n);
    }
    let un_g = g[1] * n[0] + g[2] * n[1];
    let un_0 = w0[1] * n[0] + w0[2] * n[1];
    [
        g[0],
        g[1] - (un_g + un_0) * n[0],
        g[2] - (un_g + un_0) * n[1],
        g[3],
    ]
}

/// The slip-wall flux `(0, p_w n_x, p_w n_y, 0)` for a wall pressure `p_w` and a scaled
/// normal `n`: no mass or energy crosses the wall.
#[inline]
pub fn slip_wall_flux<T: Real>(p_wall: T, n: [f64; 2]) -> [T; 4] {
    let zero = T::cst(0.0);
    [zero, p_wall * n[0], p_wall * n[1], zero]
}

/// The undisturbed air seen from the frame at `r` from the pivot, primitive: `rho_inf = 1`,
/// `p_inf = 1/gamma`, velocity `W - omega z x r` (the uniform `M (cos a, sin a)` in steady
/// flight).
#[inline]
pub fn undisturbed_state<T: Real>(gas: &Gas, kin: &Kinematics<T>, r: [f64; 2]) -> [T; 4] {
    let [u, v] = kin.local_relative_wind(r);
    [T::cst(1.0), u, v, T::cst(gas.p_inf())]
}

/// The free stream corrected by the far-field point vortex of a lifting airfoil
/// (Thomas and Salas 1986, the compressible form of Usab and Murman):
/// with circulation `Gamma = Cl V c / 2` at the vortex centre, `r, theta` the polar coordinates
/// of the point about it and `beta = sqrt(1 - M^2)`,
/// `u = V cos a + f sin theta`, `v = V sin a - f cos theta`,
/// `f = Gamma beta / (2 pi r (1 - M^2 sin^2(theta - a)))`; the thermodynamic state follows from
/// constant total enthalpy and entropy. Positive lift gives a clockwise circulation.
#[inline]
pub fn vortex_corrected_free_stream<T: Real>(
    gas: &Gas,
    mach: f64,
    alpha: T,
    cl: T,
    offset: [f64; 2],
) -> [T; 4] {
    let g = gas.gamma;
    let r = offset[0].hypot(offset[1]);
    let theta = offset[1].atan2(offset[0]);
    let beta = (1.0 - mach * mach).sqrt();
    let s = (-alpha + theta).sin();
    let f =
        cl * (mach * beta / (4.0 * std::f64::consts::PI * r)) / ((s * s) * (-mach * mach) + 1.0);
    let (sa, ca) = alpha.sin_cos();
    let u = ca * mach + f * theta.sin();
    let v = sa * mach - f * theta.cos();
    let c2 = (-(u * u + v * v) + mach * mach) * ((g - 1.0) * 0.5) + 1.0;
    let rho = c2.powf(1.0 / (g - 1.0));
    let p = rho * c2 / g;
    [rho, u, v, p]
}

/// The characteristic far-field state on a face of outward unit normal `n`, from the interior
/// state `wi` and the exterior state `we` (free stream, possibly vortex-corrected), both
/// primitive. The outgoing Riemann invariant `u_n + 2c/(gamma-1)` is taken from the interior,
/// the incoming `u_n - 2c/(gamma-1)` from outside; entropy and tangential velocity come from the
/// upwind side. Valid for a subsonic far field.
#[inline]
pub fn far_field_state<T: Real>(gas: &Gas, wi: &[T; 4], we: &[T; 4], n: [f64; 2]) -> [T; 4] {
    let g = gas.gamma;
    let uni = wi[1] * n[0] + wi[2] * n[1];
    let une = we[1] * n[0] + we[2] * n[1];
    let ci = gas.sound_speed(wi[0], wi[3]);
    let ce = gas.sound_speed(we[0], we[3]);
    let r_out = uni + ci * (2.0 / (g - 1.0));
    let r_in = une - ce * (2.0 / (g - 1.0));
    let unb = (r_out + r_in) * 0.5;
    let cb = (r_out - r_in) * ((g - 1.0) * 0.25);
    let (w, un) = if unb.value() > 0.0 {
        (wi, uni)
    } else {
        (we, une)
    };
    let entropy = w[3] / w[0].powf(g);
    let rho = (cb * cb / (entropy * g)).powf(1.0 / (g - 1.0));
    [
        rho,
        w[1] + (unb - un) * n[0],
        w[2] + (unb - un) * n[1],
        rho * cb * cb / g,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAS: Gas = Gas { gamma: 1.4 };

    fn free_stream_state(gas: &Gas, mach: f64, alpha: f64) -> [f64; 4] {
        undisturbed_state(gas, &Kinematics::steady(mach, alpha), [0.0, 0.0])
    }

    /// The extrapolated ghost of a linear wall-normal profile continues it (density, pressure,
    /// tangential velocity), mirrors the normal velocity, and falls back to the mirror where
    /// the extrapolated pressure would be negative.
    #[test]
    fn the_extrapolated_wall_ghost_continues_a_linear_profile() {
        let n = [0.6, 0.8];
        let t = [-0.8, 0.6];
        let state = |d: f64, ut: f64, un: f64| {
            [
                1.0 + 0.1 * d,
                ut * t[0] + un * n[0],
                ut * t[1] + un * n[1],
                0.7 - 0.05 * d,
            ]
        };
        let (w0, w1) = (state(1.0, 0.5, 0.02), state(2.0, 0.45, 0.05));
        let g = extrapolated_wall_ghost(&w0, &w1, n);
        let expected = state(0.0, 0.55, -0.02);
        for k in 0..4 {
            assert!((g[k] - expected[k]).abs() < 1e-14, "{g:?} vs {expected:?}");
        }
        let w1_high = [1.0, 0.0, 0.0, 1.5];
        let w0_low = [1.0, 0.0, 0.0, 0.7];
        assert_eq!(
            extrapolated_wall_ghost(&w0_low, &w1_high, n),
            slip_wall_ghost(&w0_low, n)
        );
    }

    /// A uniform flow is its own far-field state, inflow or outflow.
    #[test]
    fn far_field_of_the_free_stream_is_the_free_stream() {
        let w = free_stream_state(&GAS, 0.5, 0.1);
        for n in [[1.0, 0.0], [-0.6, 0.8], [0.0, -1.0]] {
            let b = far_field_state(&GAS, &w, &w, n);
            for k in 0..4 {
                assert!((b[k] - w[k]).abs() < 1e-14, "{n:?}: {b:?} vs {w:?}");
            }
        }
    }

    /// Outgoing acoustic information passes: a pressure rise inside an outflow face raises
    /// the boundary pressure, but only half of it (the incoming invariant is held).
    #[test]
    fn far_field_is_partially_reflecting_only_for_incoming_waves() {
        let we = free_stream_state(&GAS, 0.5, 0.0);
        let c: f64 = 1.0 + 0.01;
        let wi = [c.powf(2.0 / 0.4), 0.5, 0.0, c.powf(2.0 / 0.4) * c * c / 1.4];
        let b = far_field_state(&GAS, &wi, &we, [1.0, 0.0]);
        assert!(b[3] > we[3] && b[3] < wi[3]);
    }

    /// The vortex correction vanishes without lift, speeds the flow up above a lifting airfoil
    /// and slows it below, and keeps the total enthalpy.
    #[test]
    fn vortex_correction_has_the_sign_of_the_lift() {
        let m = 0.5;
        let plain = free_stream_state(&GAS, m, 0.0);
        let zero = vortex_corrected_free_stream(&GAS, m, 0.0, 0.0, [3.0, 4.0]);
        for k in 0..4 {
            assert!((zero[k] - plain[k]).abs() < 1e-15);
        }
        let above = vortex_corrected_free_stream(&GAS, m, 0.0, 0.5, [0.0, 10.0]);
        let below = vortex_corrected_free_stream(&GAS, m, 0.0, 0.5, [0.0, -10.0]);
        assert!(above[1] > m && below[1] < m);
        let h = |w: [f64; 4]| 1.4 / 0.4 * w[3] / w[0] + 0.5 * (w[1] * w[1] + w[2] * w[2]);
        assert!((h(above) - h(plain)).abs() < 1e-14);
    }
}
