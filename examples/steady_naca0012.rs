//! A steady NACA 0012 solution composed from the library, without the driver's outputs:
//! grid, discretisation, Newton-GMRES iteration, coefficients.
//!
//! `cargo run --release --example steady_naca0012 -- [NI NJ]` (default 128 x 48).

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::scenario::Scenario;

/// The steady reference case, `scenarios/naca0012_steady.toml`, the base of these runs.
const STEADY_REFERENCE: &str = include_str!("../scenarios/naca0012_steady.toml");
use aerosens::time::SteadySolver;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ni = args.first().map_or("128", String::as_str);
    let nj = args.get(1).map_or("48", String::as_str);
    let scenario = Scenario::from_toml_str_with_overrides(
        STEADY_REFERENCE,
        "naca0012_steady.toml",
        &[format!("grid.ni={ni}"), format!("grid.nj={nj}")],
    )?;
    let grid = build_grid(&scenario)?;
    let kinematics = Kinematics::steady(scenario.flow.mach, scenario.flow.alpha_deg.to_radians());
    let disc = build_discretisation(&scenario, &grid);
    let mut solver = SteadySolver::new(disc, kinematics, steady_settings(&scenario));
    loop {
        let report = solver.iterate()?;
        if solver.converged(&report) || report.iteration == scenario.solver.max_iterations {
            let c = report.coefficients;
            println!(
                "{ni} x {nj}: Cl = {:.6}, Cd = {:.6}, Cm = {:.6} after {} iterations (-{:.1} orders)",
                c.cl, c.cd, c.cm, report.iteration, report.drop_orders
            );
            return Ok(());
        }
    }
}
