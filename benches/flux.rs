//! Cost of each numerical flux, measured in the same run: residual evaluations per second on
//! the reference 300 x 100 grid, and the Newton iterations and wall time to a 10-order
//! steady state of the transonic case (NACA 0012, M = 0.8, alpha = 1.25 deg) on 128 x 128
//! cells with the far field at 150 chords and on 300 x 100, then one frequency of its
//! linearisation about that state (k = 0.0814, the four right-hand sides, default frequency
//! settings) with its GMRES iterations; ratios against HLL.
//!
//! Run with `cargo bench --bench flux` (`-- 256` adds the 256 x 256 grid: minutes).

use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::scenario::Scenario;
use aerosens::sensitivity::{FrequencySettings, FrequencySolver, TimeSymbol};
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

/// The cost of one flux on one grid.
struct Cost {
    steady_seconds: f64,
    iterations: usize,
    cl: f64,
    frequency_seconds: f64,
    gmres_iterations: usize,
}

/// Wall seconds, Newton iterations and lift of the converged steady state, and the wall
/// seconds and GMRES iterations of one frequency about it.
fn cost(flux: &str, grid: &[String]) -> Cost {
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
    let steady_seconds = start.elapsed().as_secs_f64();
    let (disc, state, kin) = (solver.discretisation(), solver.state(), solver.kinematics());
    let start = Instant::now();
    let settings = FrequencySettings::default();
    let mut frequency = FrequencySolver::new(disc, state, kin, solver.time_term(), settings);
    let omega = 2.0 * s.flow.mach * 0.0814;
    let response = frequency.solve(disc, state, kin, omega, TimeSymbol::Continuous);
    Cost {
        steady_seconds,
        iterations: convergence.last.iteration,
        cl: convergence.last.coefficients.cl,
        frequency_seconds: start.elapsed().as_secs_f64(),
        gmres_iterations: response.total_krylov_iterations(),
    }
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
        let costs: Vec<Cost> = FLUXES.iter().map(|f| cost(f, &grid)).collect();
        for (flux, c) in FLUXES.iter().zip(&costs) {
            println!(
                "steady M 0.8, {name}, {flux:5}: {:6.1} s ({:.2} times HLL's), {} iterations, \
                 Cl (unscaled section) {:.5}; one frequency {:6.1} s ({:.2} times HLL's), {} \
                 GMRES iterations",
                c.steady_seconds,
                c.steady_seconds / costs[0].steady_seconds,
                c.iterations,
                c.cl * 1.00893,
                c.frequency_seconds,
                c.frequency_seconds / costs[0].frequency_seconds,
                c.gmres_iterations
            );
        }
    }
}
