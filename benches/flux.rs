//! Cost of each numerical flux, measured in the same run: residual evaluations per second on
//! the reference 300 x 100 grid, and the Newton iterations and wall time to a 10-order
//! steady state of the transonic case (NACA 0012, M = 0.8, alpha = 1.25 deg) on 128 x 128
//! cells with the far field at 150 chords and on 300 x 100; ratios against HLL.
//!
//! Run with `cargo bench --bench flux` (`-- 256` adds the 256 x 256 grid: minutes).

use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::scenario::Scenario;
use aerosens::time::SteadySolver;

const FLUXES: [&str; 3] = ["hll", "hllc", "hllem"];

fn scenario(flux: &str, grid: &[String]) -> Scenario {
    let mut overrides = vec![format!("solver.flux={flux}"), "flow.mach=0.8".to_string()];
    overrides.extend(grid.iter().cloned());
    Scenario::from_file_with_overrides(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/naca0012_steady.toml"),
        &overrides,
    )
    .expect("a valid scenario")
}

/// Residual evaluations per second of `flux` on the scenario's grid, at its free stream.
fn residual_rate(flux: &str) -> f64 {
    let s = scenario(flux, &[]);
    let grid = build_grid(&s).expect("grid");
    let disc = build_discretisation(&s, &grid);
    let fs = Kinematics::steady(s.flow.mach, s.flow.alpha_deg.to_radians());
    let state = disc.free_stream(&fs);
    let mut ws = disc.workspace();
    let mut res = vec![[0.0; 4]; state.len()];
    disc.residual(&state, &fs, &mut ws, &mut res);
    let repeats = 200;
    let start = Instant::now();
    for _ in 0..repeats {
        disc.residual(&state, &fs, &mut ws, &mut res);
    }
    repeats as f64 / start.elapsed().as_secs_f64()
}

/// Wall seconds, Newton iterations and lift of the converged steady state.
fn steady_cost(flux: &str, grid: &[String]) -> (f64, usize, f64) {
    let s = scenario(flux, grid);
    let g = build_grid(&s).expect("grid");
    let fs = Kinematics::steady(s.flow.mach, s.flow.alpha_deg.to_radians());
    let start = Instant::now();
    let mut solver = SteadySolver::new(build_discretisation(&s, &g), fs, steady_settings(&s));
    let convergence = solver.converge(|_| ()).expect("no divergence");
    assert!(
        convergence.converged(),
        "{flux}: {}",
        convergence.shortfall()
    );
    (
        start.elapsed().as_secs_f64(),
        convergence.last.iteration,
        convergence.last.coefficients.cl,
    )
}

fn main() {
    let rates: Vec<f64> = FLUXES.iter().map(|f| residual_rate(f)).collect();
    for (flux, rate) in FLUXES.iter().zip(&rates) {
        println!(
            "residual, {flux:5}, 300 x 100: {rate:7.1} evaluations/s, {:.2} times HLL's cost",
            rates[0] / rate
        );
    }
    let square = |n: usize| {
        vec![
            format!("grid.ni={n}"),
            format!("grid.nj={n}"),
            "grid.far_field_radius=150".to_string(),
        ]
    };
    let mut grids = vec![("128 x 128, 150 c", square(128)), ("300 x 100", vec![])];
    if std::env::args().any(|a| a == "256") {
        grids.push(("256 x 256, 150 c", square(256)));
    }
    for (name, grid) in grids {
        let costs: Vec<(f64, usize, f64)> = FLUXES.iter().map(|f| steady_cost(f, &grid)).collect();
        for (flux, (seconds, iterations, cl)) in FLUXES.iter().zip(&costs) {
            println!(
                "steady M 0.8, {name}, {flux:5}: {seconds:6.1} s ({:.2} times HLL's), \
                 {iterations} iterations, Cl (unscaled section) {:.5}",
                seconds / costs[0].0,
                cl * 1.00893
            );
        }
    }
}
