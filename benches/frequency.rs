//! Cost of the frequency-domain tangents on the reference case (NACA 0012, 300 x 100,
//! M = 0.5, alpha = 5 deg, `scenarios/paper_frequency.toml`), measured in one run: the steady
//! flow, the k = 0 solve (the steady alpha and q tangents), one frequency with its four
//! right-hand sides from a cold start (k = 0.0814, from the k = 0 solution), the same with the
//! line sweep alone as preconditioner (no multigrid coarse levels), the 12-frequency
//! sweep of the scenario (each k from the one before), and the five steady Taylor tangents of
//! the time-domain method, with the GMRES iterations of each solve against k and the ratios
//! of the times.
//! Run with `cargo bench --bench frequency [-- NI NJ]` (default the scenario's 300 x 100).

use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::scenario::Scenario;
use aerosens::sensitivity::tangent::zero_tangents;
use aerosens::sensitivity::{
    FrequencySettings, FrequencySolver, TangentSettings, TangentSolver, TimeSymbol,
};
use aerosens::time::SteadySolver;

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_frequency.toml");
    let mut overrides = vec![];
    if let (Some(ni), Some(nj)) = (args.first(), args.get(1)) {
        overrides.push(format!("grid.ni={ni}"));
        overrides.push(format!("grid.nj={nj}"));
    }
    let scenario = Scenario::from_file_with_overrides(&path, &overrides)
        .expect("the frequency-response scenario is valid");
    let config = scenario
        .frequency_response
        .clone()
        .expect("the scenario has a [frequency_response] table");
    let grid = build_grid(&scenario).expect("the grid builds");
    let disc = build_discretisation(&scenario, &grid);
    let mach = scenario.flow.mach;
    let kin = aerosens::kinematics::Kinematics::steady(mach, scenario.flow.alpha_deg.to_radians());
    println!(
        "frequency domain, {} x {} cells, M = {mach}, alpha = {} deg, {} threads",
        grid.ni,
        grid.nj,
        scenario.flow.alpha_deg,
        rayon::current_num_threads()
    );

    let t0 = Instant::now();
    let mut flow = SteadySolver::new(disc, kin, steady_settings(&scenario));
    loop {
        let report = flow.iterate().expect("the steady flow converges");
        if flow.converged(&report) {
            break;
        }
    }
    let steady_seconds = t0.elapsed().as_secs_f64();
    let (disc, state) = (flow.discretisation(), flow.state());
    println!("steady flow: {steady_seconds:.2} s");

    let settings = config.settings();
    let new_solver = || FrequencySolver::new(disc, state, &kin, flow.time_term(), settings);
    let t0 = Instant::now();
    let mut solver = new_solver();
    let zero = solver.solve(disc, state, &kin, 0.0, TimeSymbol::Continuous);
    let zero_seconds = t0.elapsed().as_secs_f64();
    println!(
        "k = 0: {zero_seconds:.2} s, GMRES iterations {:?}",
        zero.krylov_iterations
    );
    let t0 = Instant::now();
    let one = solver.solve(
        disc,
        state,
        &kin,
        2.0 * mach * 0.0814,
        TimeSymbol::Continuous,
    );
    let one_seconds = t0.elapsed().as_secs_f64();
    println!(
        "k = 0.0814 after k = 0, four right-hand sides: {one_seconds:.2} s, GMRES iterations {:?}, \
         cycles {:?}, defect {:.1e}",
        one.krylov_iterations, one.cycles, one.relative_defect
    );

    let mut single = FrequencySolver::new(
        disc,
        state,
        &kin,
        flow.time_term(),
        FrequencySettings {
            coarse_levels: 0,
            ..settings
        },
    );
    single.solve(disc, state, &kin, 0.0, TimeSymbol::Continuous);
    let t0 = Instant::now();
    let swept = single.solve(
        disc,
        state,
        &kin,
        2.0 * mach * 0.0814,
        TimeSymbol::Continuous,
    );
    let single_seconds = t0.elapsed().as_secs_f64();
    println!(
        "the same with the line sweep alone as preconditioner (no coarse levels): \
         {single_seconds:.2} s, GMRES iterations {:?}, cycles {:?}; the V-cycle is {:.2} times \
         faster",
        swept.krylov_iterations,
        swept.cycles,
        single_seconds / one_seconds
    );

    let mut ks = config.k.clone();
    ks.sort_by(f64::total_cmp);
    let mut sweep = new_solver();
    let t0 = Instant::now();
    sweep.solve(disc, state, &kin, 0.0, TimeSymbol::Continuous);
    println!("sweep:\n  k         seconds  GMRES iterations (alpha, alpha_dot, q, q_dot)");
    for &k in &ks {
        let t = Instant::now();
        let r = sweep.solve(disc, state, &kin, 2.0 * mach * k, TimeSymbol::Continuous);
        println!(
            "  {k:<9} {:>7.2}  {:?}",
            t.elapsed().as_secs_f64(),
            r.krylov_iterations
        );
    }
    let sweep_seconds = t0.elapsed().as_secs_f64();
    println!(
        "sweep of {} frequencies (k = 0 included): {sweep_seconds:.2} s",
        ks.len()
    );

    let t0 = Instant::now();
    let mut fields = zero_tangents(state.len());
    let taylor = TangentSolver::new(disc, TangentSettings::default()).solve(
        flow.linearised(),
        &kin,
        None,
        None,
        &mut fields,
    );
    let taylor_seconds = t0.elapsed().as_secs_f64();
    println!(
        "steady Taylor tangents (five): {taylor_seconds:.2} s, {} GMRES iterations",
        taylor.krylov_iterations
    );
    println!(
        "ratios: one k / steady flow {:.2}, one k / Taylor tangents {:.2}, sweep / steady flow \
         {:.2}",
        one_seconds / steady_seconds,
        one_seconds / taylor_seconds,
        sweep_seconds / steady_seconds
    );
}
