//! Steady-solver benchmark on the reference 300 x 100 NACA 0012 grid (M = 0.5, alpha =
//! 1.25 deg): residual evaluations per second (cell updates per second) on one thread and on
//! all cores, and the wall time to drop the density residual 10 orders.
//!
//! Run with `cargo bench --bench steady`. Ratios between lines are measured in the same run.

use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::scenario::Scenario;
use aerosens::time::SteadySolver;

fn main() {
    let scenario = Scenario::from_file(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/naca0012_steady.toml"),
    )
    .expect("the reference scenario is valid");
    let grid = build_grid(&scenario).expect("default grid");
    let disc = build_discretisation(&scenario, &grid);
    let fs = Kinematics::steady(scenario.flow.mach, scenario.flow.alpha_deg.to_radians());
    let cells = grid.cell_count() as f64;
    let state = disc.free_stream(&fs);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut per_thread = Vec::new();
    for threads in [1, cores] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        let rate = pool.install(|| {
            let mut ws = disc.workspace();
            let mut res = vec![[0.0; 4]; state.len()];
            let repeats = 200;
            disc.residual(&state, &fs, &mut ws, &mut res);
            let start = Instant::now();
            for _ in 0..repeats {
                disc.residual(&state, &fs, &mut ws, &mut res);
            }
            repeats as f64 / start.elapsed().as_secs_f64()
        });
        println!(
            "residual, {threads} thread(s): {rate:8.1} evaluations/s = {:.2e} cell updates/s",
            rate * cells
        );
        per_thread.push(rate);
    }
    println!(
        "parallel speed-up of the residual on {cores} cores: {:.2}",
        per_thread[1] / per_thread[0]
    );

    // The solve a run makes: `converge` stops on the first state that meets the drop, without
    // a linear solve for it.
    let start = Instant::now();
    let mut solver = SteadySolver::new(disc, fs, steady_settings(&scenario));
    let mut gmres = 0;
    let convergence = solver
        .converge(|report| gmres += report.krylov_iterations)
        .expect("converges");
    assert!(convergence.converged(), "{}", convergence.shortfall());
    println!(
        "10-order convergence on {} x {}, {} thread(s): {:.1} s, {} Newton iterations, \
         {gmres} GMRES iterations, Cl = {:.6}",
        grid.ni,
        grid.nj,
        rayon::current_num_threads(),
        start.elapsed().as_secs_f64(),
        convergence.last.iteration,
        convergence.last.coefficients.cl
    );
}
