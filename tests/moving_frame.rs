//! The Euler equations in the moving body frame (docs/design.md section 8, rungs 2 and 5).
//!
//! A uniform inertial flow seen from a frame that pitches, plunges and accelerates is the
//! relative flow `W(t) - omega(t) z x r` with `rho = 1`, `p = p_inf`. On a grid without a
//! body (the inner boundary is a far field too) the semi-discrete equations must reproduce its
//! time derivative up to a truncation error that falls at second order with the grid. A wrong
//! sign in any frame term (Coriolis, centrifugal, angular or linear acceleration) leaves an
//! error of order one instead. That is checked on the plain discretisation
//! (`uncorrected_residual`); the residual the solvers use subtracts this truncation error of
//! the undisturbed flow, which makes it exact to round-off and the lift of a steady pull-up
//! independent of the far-field radius.

use aerosens::flow::{Discretisation, FluxScheme, InnerBoundary, Reconstruction};
use aerosens::gas::Gas;
use aerosens::geometry::{Grid, Metrics};
use aerosens::kinematics::Kinematics;

/// An annulus between radii 1 and 8 about the origin, `ni x nj` cells, radii geometric.
fn annulus(ni: usize, nj: usize) -> Grid {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for j in 0..=nj {
        let r = 8f64.powf(j as f64 / nj as f64);
        for i in 0..ni {
            let t = -(i as f64) * 2.0 * std::f64::consts::PI / ni as f64;
            x.push(r * t.cos());
            y.push(r * t.sin());
        }
    }
    Grid { ni, nj, x, y }
}

fn frame_disc(grid: &Grid) -> Discretisation {
    let mut disc = Discretisation::new(
        Gas::default(),
        Metrics::new(grid),
        FluxScheme::Hll,
        Reconstruction::default(),
        false,
        [0.0, 0.0],
    );
    disc.inner_boundary = InnerBoundary::FarField;
    disc
}

/// Pitching, plunging and speeding up at once.
fn general_motion() -> Kinematics {
    Kinematics {
        v: 0.5,
        v_dot: 0.02,
        alpha: 0.1,
        alpha_dot: 0.05,
        alpha_ddot: 0.01,
        q: 0.03,
        q_dot: 0.02,
    }
}

/// `dU/dt` of the exact relative flow at a point `c` from the pivot: `rho = 1`, `p = p_inf`,
/// `du/dt = dW/dt - q_dot z x c` with `dW/dt = V_dot w + V alpha_dot n_L`.
fn exact_rate(kin: &Kinematics, c: [f64; 2]) -> [f64; 4] {
    let (w, n) = (kin.wind_direction(), kin.lift_direction());
    let u = kin.local_relative_wind(c);
    let du = [
        kin.v_dot * w[0] + kin.v * kin.alpha_dot * n[0] - kin.q_dot * c[1],
        kin.v_dot * w[1] + kin.v * kin.alpha_dot * n[1] + kin.q_dot * c[0],
    ];
    [0.0, du[0], du[1], u[0] * du[0] + u[1] * du[1]]
}

/// Mean over the interior cells of `|R/area + dU/dt|` for the relative flow of the motion
/// `flow` seen from a frame moving as `kin` (exact when they are the same), and the mean of
/// `|dU/dt|` itself (the size of the frame effects). The mean (L1 norm) is used because the
/// van Albada limiter flattens the slopes at the smooth extrema of the relative velocity along
/// each ring, a first-order error in a fraction `h` of the cells: second order in L1, 1.5 in
/// RMS. The two cell rows next to each boundary
/// are left out: the characteristic boundary faces are first-order, which is an error of
/// order one in `R/area` of their cells, but not in the solution.
fn consistency_error(ni: usize, nj: usize, flow: &Kinematics, kin: &Kinematics) -> (f64, f64) {
    let grid = annulus(ni, nj);
    let disc = frame_disc(&grid);
    let state = disc.free_stream(flow);
    let mut ws = disc.workspace();
    let mut res = vec![[0.0; 4]; state.len()];
    disc.uncorrected_residual(
        &state,
        kin,
        &mut ws,
        &mut res,
        InnerBoundary::FarField,
        false,
    );
    let (mut err, mut size) = (0.0, 0.0);
    let interior = 2 * ni..(nj - 2) * ni;
    for (k, c) in disc
        .metrics
        .centroid
        .iter()
        .enumerate()
        .take(interior.end)
        .skip(interior.start)
    {
        let exact = exact_rate(kin, *c);
        for q in 0..4 {
            let e = res[k][q] / disc.metrics.area[k] + exact[q];
            err += e.abs();
            size += exact[q].abs();
        }
    }
    let cells = interior.len() as f64;
    (err / cells, size / cells)
}

#[test]
fn frame_terms_keep_uniform_flow_exact() {
    let kin = general_motion();
    let (coarse, size) = consistency_error(64, 16, &kin, &kin);
    let (fine, _) = consistency_error(128, 32, &kin, &kin);
    let (finer, _) = consistency_error(256, 64, &kin, &kin);
    let order = (coarse / fine).log2();
    let order_fine = (fine / finer).log2();
    println!(
        "errors {coarse:.3e} {fine:.3e} {finer:.3e} (dU/dt {size:.3e}): orders {order:.2} {order_fine:.2}"
    );
    assert!(
        fine < 0.05 * size,
        "error {fine:e} against frame effects {size:e}"
    );
    assert!(order_fine > 1.8, "observed order {order_fine}");
}

/// Without rotation or acceleration the uniform flow is exact to round-off.
#[test]
fn uniform_translation_is_exact() {
    let kin = Kinematics::steady(0.5, 0.2);
    let (error, _) = consistency_error(64, 16, &kin, &kin);
    assert!(error < 1e-13, "{error:e}");
}

/// The test is not blind: the relative flow of a frame that does not rotate, seen from the
/// rotating frame, leaves an error of the size of the frame effects.
#[test]
fn a_wrong_relative_flow_is_detected() {
    let kin = general_motion();
    let wrong = Kinematics { q: 0.0, ..kin };
    let (right, _) = consistency_error(128, 32, &kin, &kin);
    let (error, size) = consistency_error(128, 32, &wrong, &kin);
    assert!(
        error > 100.0 * right && error > 0.1 * size,
        "{error:e} vs {right:e}, {size:e}"
    );
}

/// With the background correction the undisturbed flow of the rotating frame is an exact
/// discrete solution: `R + area dU/dt = 0` to round-off in every cell.
#[test]
fn corrected_residual_keeps_the_undisturbed_flow_exactly() {
    let kin = general_motion();
    let grid = annulus(64, 16);
    let disc = frame_disc(&grid);
    let state = disc.free_stream(&kin);
    let mut ws = disc.workspace();
    let mut corrected = vec![[0.0; 4]; state.len()];
    let mut plain = vec![[0.0; 4]; state.len()];
    disc.residual(&state, &kin, &mut ws, &mut corrected);
    disc.uncorrected_residual(
        &state,
        &kin,
        &mut ws,
        &mut plain,
        InnerBoundary::FarField,
        false,
    );
    // corrected = plain - (plain + area dU/dt), so corrected + area dU/dt = 0 up to round-off
    // of the sum; compare with the size of the fluxes.
    let mut worst = 0.0f64;
    for (k, c) in disc.metrics.centroid.iter().enumerate() {
        let exact = exact_rate(&kin, *c);
        for q in 0..4 {
            let a = disc.metrics.area[k];
            worst = worst.max((corrected[k][q] + a * exact[q]).abs() / a.max(1.0));
        }
    }
    assert!(worst < 1e-12, "{worst:e}");
}
