//! Temporal order of the time integrators on a forced pitching case (docs/design.md section 8,
//! rung 5):
//! NACA 0012 on a coarse grid (far field at 20 chords), M = 0.5, `alpha = 2 + 0.5 sin(omega t)`
//! deg about the quarter chord at k = 0.3, started from the steady flow at the initial kinematics, integrated over an
//! eighth of a period.

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::maneuver::{ForcedPitch, Maneuver};
use aerosens::scenario::Scenario;

/// The steady reference case, `scenarios/naca0012_steady.toml`, the base of these runs.
const STEADY_REFERENCE: &str = include_str!("../scenarios/naca0012_steady.toml");
use aerosens::time::{Bdf2, DualTimeSettings, SspRk3, SteadySolver};

mod common;
use common::COARSE_GRID;

fn motion() -> ForcedPitch {
    ForcedPitch::new(0.5, 2.0, 0.5, 0.3).expect("valid pitching motion")
}

fn pitch(t: f64) -> Kinematics {
    motion().kinematics(t)
}

fn end_time() -> f64 {
    motion().period().expect("periodic") / 8.0
}

/// The steady pull-up at the initial pitch rate, the start the unsteady driver uses.
fn initial_flow() -> SteadySolver {
    let scenario = Scenario::from_toml_str_with_overrides(
        STEADY_REFERENCE,
        "naca0012_steady.toml",
        &COARSE_GRID,
    )
    .unwrap();
    let grid = build_grid(&scenario).unwrap();
    let disc = build_discretisation(&scenario, &grid);
    let k0 = pitch(0.0);
    let start = Kinematics {
        q: k0.q,
        ..Kinematics::steady(k0.v, k0.alpha)
    };
    let mut solver = SteadySolver::new(disc, start, steady_settings(&scenario));
    loop {
        let report = solver.iterate().unwrap();
        if report.drop_orders >= 12.0 {
            return solver;
        }
        assert!(report.iteration < 500, "steady start did not converge");
    }
}

/// Cl at the end time with BDF2 in `steps` steps, inner iterations converged 6 orders.
fn bdf2_lift(steps: usize) -> f64 {
    let settings = DualTimeSettings {
        inner_iterations: 40,
        inner_drop_orders: 6.0,
    };
    let mut bdf2 = Bdf2::new(initial_flow(), settings);
    let dt = end_time() / steps as f64;
    let mut cl = 0.0;
    for n in 1..=steps {
        let report = bdf2.step(&pitch(n as f64 * dt), dt).unwrap();
        assert!(report.inner_drop_orders >= 6.0, "step {n}: {report:?}");
        cl = report.coefficients.cl;
    }
    cl
}

#[test]
fn bdf2_is_second_order() {
    let reference = bdf2_lift(512);
    let errors: Vec<f64> = [16, 32, 64]
        .iter()
        .map(|&n| (bdf2_lift(n) - reference).abs())
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    println!("Cl(T) = {reference:.8}, errors {errors:?}, observed orders {orders:?}");
    for p in &orders {
        assert!((1.8..=2.3).contains(p), "observed order {p}");
    }
}

/// BDF2 and SSP-RK3 (at its stability limit, truncation error negligible) agree to the BDF2
/// truncation error, so both integrate the same semi-discrete equations.
#[test]
fn bdf2_and_ssprk3_agree() {
    let start = initial_flow();
    let disc = start.discretisation().clone();
    let mut rk3 = SspRk3::new(disc, start.state().to_vec());
    let dt_stable = rk3.stable_time_step(0.8);
    let steps = (end_time() / dt_stable).ceil() as usize;
    let dt = end_time() / steps as f64;
    let mut cl_rk3 = 0.0;
    for n in 0..steps {
        cl_rk3 = rk3.step(pitch, n as f64 * dt, dt).cl;
    }
    let (coarse, fine) = (bdf2_lift(32), bdf2_lift(64));
    let (e_coarse, e_fine) = ((coarse - cl_rk3).abs(), (fine - cl_rk3).abs());
    println!("RK3 ({steps} steps) Cl = {cl_rk3:.8}; BDF2 32: {coarse:.8}, 64: {fine:.8}");
    assert!(e_fine < 0.4 * e_coarse, "{e_coarse:e} -> {e_fine:e}");
    assert!(e_fine < 1e-3 * (cl_rk3 - start.current_coefficients().cl).abs().max(1e-3));
}
