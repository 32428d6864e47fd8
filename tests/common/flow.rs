//! The steady flows the solver-level tests start from: the reference steady scenario on the
//! coarse grid, converged to round-off.

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::scenario::Scenario;
use aerosens::time::SteadySolver;

use super::COARSE_GRID;

/// `scenarios/naca0012_steady.toml`, every key listed.
pub const STEADY_REFERENCE: &str = include_str!("../../scenarios/naca0012_steady.toml");

/// The reference steady scenario on the coarse grid.
pub fn coarse_scenario() -> Scenario {
    Scenario::from_toml_str_with_overrides(STEADY_REFERENCE, "naca0012_steady.toml", &COARSE_GRID)
        .unwrap()
}

/// The steady flow of `kin` on the coarse grid, converged 13 orders (to round-off), so that
/// derivative checks see no iteration error.
pub fn converged_steady(kin: Kinematics) -> SteadySolver {
    converged_steady_of(&coarse_scenario(), kin)
}

/// The steady flow of `kin` on the grid of `scenario`, converged 13 orders.
pub fn converged_steady_of(scenario: &Scenario, kin: Kinematics) -> SteadySolver {
    let scenario = scenario.clone();
    let disc = build_discretisation(&scenario, &build_grid(&scenario).unwrap());
    let mut solver = SteadySolver::new(disc, kin, steady_settings(&scenario));
    loop {
        let report = solver.iterate().unwrap();
        if report.drop_orders >= 13.0 {
            return solver;
        }
        assert!(
            report.iteration < 800,
            "steady flow did not converge: {report:?}"
        );
    }
}
