//! The 2-D wake's memory on a bounded grid (docs/design.md section 5.2): the steady Taylor
//! tangent `Cl_alphadot` grows without bound with the far-field radius R, at the rate
//! `dCl_alphadot / d ln R = -Cl_alpha^2 / (2 pi beta)` (rates per c/(2V)) that the uniform
//! vortex sheet of the shed circulation and the compressible `2 M^2 phi_xt / V` term predict.
//! Without the compressible term the rate would be `beta^2` times that, 25 % smaller at M = 0.5.
//!
//! The grids keep the same near field: 64 cells around, a wall spacing of 0.01436 chords and
//! layers growing by 2^(1/5), so each doubling of R adds five layers outside the same ones.

use std::f64::consts::{LN_2, PI};

mod common;
use common::{assert_success, run, summary};

const SCENARIO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/naca0012_steady.toml"
);

const MACH: f64 = 0.5;

/// `(Cl_alpha, Cl_alphadot)` of the steady tangents at alpha = 0 with the far field at
/// `radius` chords and `layers` cells outward.
fn taylor_lift(radius: u32, layers: u32) -> (f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let output = run(
        SCENARIO,
        dir.path(),
        [
            "grid.ni=64".to_owned(),
            format!("grid.nj={layers}"),
            "grid.wall_spacing=0.01436".to_owned(),
            format!("grid.far_field_radius={radius}"),
            format!("flow.mach={MACH}"),
            "flow.alpha_deg=0".to_owned(),
            "sensitivities.enabled=true".to_owned(),
            "output.vtk=false".to_owned(),
            "output.plots=false".to_owned(),
        ],
    );
    assert_success(&output);
    let summary = summary(dir.path());
    let value = |key: &str| {
        summary[key]
            .as_f64()
            .unwrap_or_else(|| panic!("summary.json has no number `{key}`"))
    };
    (value("cl_alpha"), value("cl_alphadot"))
}

/// Each doubling of R (25, 50, 100 chords) adds the same `-Cl_alpha^2 ln 2 / (2 pi beta)` to
/// `Cl_alphadot`: measured within 0.41 % on this grid, 0.32 % on the reference grid
/// (docs/results.md section 1.17).
#[test]
fn taylor_alphadot_lift_grows_with_the_log_of_the_far_field_radius() {
    let runs = [
        taylor_lift(25, 40),
        taylor_lift(50, 45),
        taylor_lift(100, 50),
    ];
    let beta = (1.0 - MACH * MACH).sqrt();
    for pair in runs.windows(2) {
        let (cl_alpha, near) = pair[0];
        let far = pair[1].1;
        let predicted = -cl_alpha * cl_alpha * LN_2 / (2.0 * PI * beta);
        let growth = far - near;
        assert!(
            (growth / predicted - 1.0).abs() < 0.01,
            "Cl_alphadot from {near:.3} to {far:.3} as R doubles: {growth:.3}, predicted \
             {predicted:.3}"
        );
    }
}
