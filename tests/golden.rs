//! Coarse-grid golden values: headline figures of the default suite's 48 x 16 grid, pinned so
//! that an unintended change of the scheme, the grid generator, the settings or the start shows
//! here as a failing test rather than as a quiet change of the README's numbers.
//!
//! Tolerance 1e-6 relative. The runs are deterministic (residual sums in row order, whatever
//! the thread count), and converge 10 orders (steady) or to the inner tolerance of each step,
//! so the figures repeat to ~1e-10 on one machine; 1e-6 leaves room for another CPU or libm
//! rounding the transcendental functions differently, while any change of the discretisation
//! or of a default moves these figures by 1e-4 or more. Steady values measured at commit
//! b46f0d5 (2026-12-17); the forced-pitching values again on 2026-12-18, when a time step began
//! to end on the first state that meets its inner drop instead of one Newton step past it
//! (they moved by 2e-7 to 8e-6). Change a value only with the reason in the commit message.

use std::path::Path;

mod common;
use common::{COARSE_GRID, assert_success, run, summary};

const TOLERANCE: f64 = 1e-6;

fn assert_pinned(what: &str, value: f64, pinned: f64) {
    let relative = (value - pinned).abs() / pinned.abs();
    assert!(
        relative <= TOLERANCE,
        "{what} = {value:e}, pinned {pinned:e} (relative change {relative:.1e} > {TOLERANCE:e})"
    );
}

/// The steady reference case (NACA 0012, M = 0.5, alpha = 1.25 deg) on the coarse grid.
#[test]
fn steady_reference_case_coarse_grid_loads_are_pinned() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("steady");
    let extra = ["output.vtk=false", "output.plots=false"];
    assert_success(&run(
        "scenarios/naca0012_steady.toml",
        &out,
        COARSE_GRID.iter().chain(&extra),
    ));
    let s = summary(&out);
    assert_pinned("Cl", s["cl"].as_f64().unwrap(), 0.169_207_397_402_239_1);
    assert_pinned("Cm", s["cm"].as_f64().unwrap(), -2.519_755_468_215_434_6e-3);
}

/// The reference forced pitching (5 +- 0.2 deg, k = 0.0814) on the coarse grid, 16 steps per
/// period, two periods from the steady pull-up: mean and amplitude of Cl and Cm over the
/// second cycle.
#[test]
fn forced_pitching_coarse_grid_cycle_is_pinned() {
    let dir = tempfile::tempdir().unwrap();
    let out: &Path = &dir.path().join("pitch");
    let extra = [
        "time.steps_per_period=16",
        "time.periods=2",
        "sensitivities.enabled=false",
        "sensitivities.plunge_cross_check=false",
        "output.vtk=false",
        "output.plots=false",
    ];
    assert_success(&run(
        "scenarios/paper_k0814.toml",
        out,
        COARSE_GRID.iter().chain(&extra),
    ));
    let s = summary(out);
    let last = |key: &str, field: &str| {
        let cycles = s[key].as_array().unwrap();
        cycles.last().unwrap()[field].as_f64().unwrap()
    };
    assert_pinned("Cl amplitude", last("cl_cycles", "amplitude"), CL_AMPLITUDE);
    assert_pinned("Cl mean", last("cl_cycles", "mean"), CL_MEAN);
    assert_pinned("Cm amplitude", last("cm_cycles", "amplitude"), CM_AMPLITUDE);
    assert_pinned("Cm mean", last("cm_cycles", "mean"), CM_MEAN);
}

const CL_AMPLITUDE: f64 = 2.208_499_999_040_251_8e-2;
const CL_MEAN: f64 = 0.676_920_013_983_342_1;
const CM_AMPLITUDE: f64 = 7.026_296_468_477_465e-4;
const CM_MEAN: f64 = -1.344_449_589_644_735_8e-2;
