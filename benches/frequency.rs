//! Cost of the frequency-domain tangents on the reference case (NACA 0012, 300 x 100,
//! M = 0.5, alpha = 5 deg, `scenarios/paper_frequency.toml`), measured in one run: the steady
//! flow, the k = 0 solve (the steady alpha and q tangents), one frequency with its four
//! right-hand sides from a cold start (k = 0.0814, from the k = 0 solution), the same with the
//! line sweep alone as preconditioner (no multigrid coarse levels), one frequency from zero
//! with the V-cycle and with the sparse LU of the first-order Jacobian, the 12-frequency
//! sweep of the scenario (each k from the one before), and the five steady Taylor tangents of
//! the time-domain method, with the GMRES iterations of each solve against k and the ratios
//! of the times.
//! Run with `cargo bench --bench frequency [-- NI NJ]` (default the scenario's 300 x 100).
//!
//! `cargo bench --bench frequency -- square 64,128,256 [N [M]] [KEY=VALUE ...]` instead runs
//! one frequency (k = 0.0814, four right-hand sides from zero) on each grid of the square
//! family of the same case with each preconditioner, the multigrid V-cycle, the ILU(0) of the
//! exact second-order Jacobian's local part in natural and in reverse order, the sparse LU of
//! the first-order Jacobian on the grids of at most `N` cells each way (default all) and the
//! sparse LU of the exact second-order Jacobian's local part on those of at most `M` (default
//! none), and reports per grid and preconditioner the GMRES iterations per right-hand side,
//! the wall time and the peak of the bytes the frequency solver allocates (counted by the
//! bench's allocator), with the ratios between grids and between preconditioners, and on each
//! grid of the first LU the cost of one real factorisation of the steady flow's first-order
//! Jacobian (what a Newton step would pay for it). The LUs' fill grows faster than the grid
//! (7.2 GB for the first on 256 x 256, 6.8 GB for the second on 128 x 128). `KEY=VALUE`
//! overrides the scenario as `--set` does (`solver.reconstruction=first_order`: the system is
//! then the first-order one the first-order preconditioners invert).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::flow::jacobian::{BlockJacobian, IluOrdering, JacobianLu, Relaxation};
use aerosens::kinematics::Kinematics;
use aerosens::scenario::{GridConfig, Scenario, SquareGridSettings};
use aerosens::sensitivity::tangent::zero_tangents;
use aerosens::sensitivity::{
    FrequencyPreconditioner, FrequencySettings, FrequencySolver, HarmonicResponse, TangentSettings,
    TangentSolver, TimeSymbol,
};
use aerosens::time::SteadySolver;

/// A field of `/proc/self/status` in MB.
fn status_mb(field: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find_map(|l| {
                l.strip_prefix(field)?
                    .trim()
                    .strip_suffix("kB")?
                    .trim()
                    .parse()
                    .ok()
            })
        })
        .map_or(f64::NAN, |kb: f64| kb / 1024.0)
}

/// The global allocator, counting the bytes held and their peak: the memory a solver adds
/// is then what it allocates, whatever the allocator keeps of what was freed before.
struct Counting;

static HELD: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed on to the system allocator unchanged; only the counts are
// added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's layout, as the trait requires.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let held = HELD.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(held, Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as in `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            let held = HELD.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(held, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        // SAFETY: `p` was allocated by `alloc` with this layout.
        unsafe { System.dealloc(p, layout) };
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Starts a new peak at the bytes held now, and returns them.
fn start_peak() -> usize {
    let held = HELD.load(Ordering::Relaxed);
    PEAK.store(held, Ordering::Relaxed);
    held
}

/// The MB allocated at the peak since [`start_peak`] returned `base`, above `base`.
fn peak_mb_since(base: usize) -> f64 {
    (PEAK.load(Ordering::Relaxed) - base) as f64 / (1024.0 * 1024.0)
}

/// The path of the scenario of this bench.
fn scenario_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_frequency.toml")
}

/// One frequency's solve with one preconditioner, from zero: response, seconds, MB the solver
/// allocated at its peak.
struct Measured {
    response: HarmonicResponse,
    seconds: f64,
    peak_mb: f64,
}

fn measure_one_frequency(
    flow: &SteadySolver,
    kin: &Kinematics,
    settings: FrequencySettings,
    preconditioner: FrequencyPreconditioner,
    omega: f64,
) -> Measured {
    let settings = FrequencySettings {
        preconditioner,
        ..settings
    };
    let (disc, state) = (flow.discretisation(), flow.state());
    let base = start_peak();
    let t0 = Instant::now();
    let mut solver = FrequencySolver::new(disc, state, kin, flow.time_term(), settings);
    let response = solver.solve(disc, state, kin, omega, TimeSymbol::Continuous);
    let seconds = t0.elapsed().as_secs_f64();
    let peak_mb = peak_mb_since(base);
    Measured {
        response,
        seconds,
        peak_mb,
    }
}

/// What a steady Newton step would pay for the sparse LU as its preconditioner: one real
/// factorisation of the first-order Jacobian at the flow's last pseudo-time step (assembly,
/// ordering and symbolic factorisation, numeric factorisation), and the memory it adds.
fn real_factorisation(flow: &SteadySolver) -> String {
    let (disc, state) = (flow.discretisation(), flow.state());
    let (ni, nj) = (disc.ni(), disc.nj());
    let base = start_peak();
    let t0 = Instant::now();
    let mut jacobian = BlockJacobian::<f64>::new(ni, nj, Relaxation::Point);
    jacobian.assemble(disc, state, flow.kinematics(), flow.time_term());
    let assembly = t0.elapsed().as_secs_f64();
    let mut lu = JacobianLu::<f64>::first_order(ni, nj).expect("the block pattern factors");
    let symbolic = t0.elapsed().as_secs_f64() - assembly;
    lu.factor(&jacobian)
        .expect("the first-order Jacobian is not singular");
    let numeric = t0.elapsed().as_secs_f64() - assembly - symbolic;
    format!(
        "one real sparse LU of its first-order Jacobian: assembly {assembly:.2} s, ordering \
         and symbolic {symbolic:.2} s, numeric {numeric:.2} s, {:.0} MB",
        peak_mb_since(base)
    )
}

/// The square-grid family study of the module docs, the sparse LU of the first-order and of
/// the second-order Jacobian on the grids of at most `lu_up_to` cells each way.
/// `overrides` (`KEY=VALUE`) are applied to the scenario first.
fn square_family(sizes: &[usize], lu_up_to: [usize; 2], overrides: &[String]) {
    let k = 0.0814;
    println!(
        "one frequency, k = {k}, four right-hand sides from zero, square grids, {} threads",
        rayon::current_num_threads()
    );
    println!(
        "  N     cells    steady s  preconditioner           GMRES per RHS (alpha, alpha_dot, q, q_dot)  \
         mean    seconds  peak MB  bytes/cell"
    );
    let mut previous: Option<[f64; 5]> = None;
    for &n in sizes {
        let mut scenario = Scenario::from_file_with_overrides(scenario_path(), overrides)
            .expect("the frequency-response scenario is valid");
        // Set here, not by `--set grid.family=square`: the square family refuses the
        // scenario's `ni` and `nj`, which an override cannot remove.
        scenario.grid = GridConfig::Square(SquareGridSettings {
            n,
            ..SquareGridSettings::default()
        });
        let grid = build_grid(&scenario).expect("the square grid builds");
        let disc = build_discretisation(&scenario, &grid);
        let mach = scenario.flow.mach;
        let kin = Kinematics::steady(mach, scenario.flow.alpha_deg.to_radians());
        let t0 = Instant::now();
        let mut flow = SteadySolver::new(disc, kin, steady_settings(&scenario));
        let convergence = flow.converge(|_| {}).expect("the steady flow converges");
        assert!(convergence.converged(), "{}", convergence.shortfall());
        let steady_seconds = t0.elapsed().as_secs_f64();
        let cells = grid.cell_count();
        let factorisation = if n <= lu_up_to[0] {
            real_factorisation(&flow)
        } else {
            "no sparse LU on this grid".to_owned()
        };
        println!(
            "  {n:<5} steady flow {steady_seconds:.1} s, {} Newton iterations; {factorisation}",
            convergence.last.iteration,
        );
        let settings = scenario
            .frequency_response
            .as_ref()
            .expect("the scenario has a [frequency_response] table")
            .settings();
        let mut means = [0.0; 5];
        let mut measured = Vec::new();
        let all = [
            FrequencyPreconditioner::Multigrid,
            FrequencyPreconditioner::SecondOrderIlu(IluOrdering::Natural),
            FrequencyPreconditioner::SecondOrderIlu(IluOrdering::Reverse),
            FrequencyPreconditioner::FirstOrderLu,
            FrequencyPreconditioner::SecondOrderLu,
        ];
        let preconditioners = &all[..3 + lu_up_to.iter().filter(|&&m| n <= m).count()];
        for (p, &preconditioner) in preconditioners.iter().enumerate() {
            let m = measure_one_frequency(&flow, &kin, settings, preconditioner, 2.0 * mach * k);
            let iterations = m.response.krylov_iterations;
            means[p] = iterations.iter().sum::<usize>() as f64 / 4.0;
            println!(
                "  {n:<5} {cells:<9} {steady_seconds:<9.1} {:<24} {:<44} {:<7.1} {:<8.2} {:<8.0} {:.0}",
                format!("{preconditioner:?}"),
                format!("{iterations:?}"),
                means[p],
                m.seconds,
                m.peak_mb,
                m.peak_mb * 1024.0 * 1024.0 / cells as f64
            );
            measured.push(m);
        }
        let mg = &measured[0];
        let cl = |m: &Measured| m.response.coefficients.cl[0];
        for (p, lu) in measured.iter().enumerate().skip(1) {
            println!(
                "        {:?} / multigrid: iterations {:.3}, time {:.3}, memory {:.3}; \
                 Cl_alpha {:.8} against {:.8}, relative difference {:.1e}",
                preconditioners[p],
                means[p] / means[0],
                lu.seconds / mg.seconds,
                lu.peak_mb / mg.peak_mb,
                cl(lu),
                cl(mg),
                (cl(lu) - cl(mg)).norm() / cl(mg).norm()
            );
        }
        if let Some(before) = previous {
            let growth: Vec<String> = preconditioners
                .iter()
                .enumerate()
                .filter(|&(p, _)| before[p] > 0.0)
                .map(|(p, name)| format!("{name:?} {:.2}", means[p] / before[p]))
                .collect();
            println!(
                "        growth of the iterations from the grid before: {}",
                growth.join(", ")
            );
        }
        previous = Some(means);
    }
    println!("process peak resident memory {:.0} MB", status_mb("VmHWM:"));
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    if args.first().map(String::as_str) == Some("square") {
        let sizes: Vec<usize> = args
            .get(1)
            .map_or("64,128,256", String::as_str)
            .split(',')
            .map(|n| n.trim().parse().expect("grid sizes such as 64,128,256"))
            .collect();
        let (overrides, rest): (Vec<String>, Vec<String>) =
            args.iter().skip(2).cloned().partition(|a| a.contains('='));
        let lu_up_to = [0, 1].map(|a| {
            rest.get(a)
                .map_or(if a == 0 { usize::MAX } else { 0 }, |n| {
                    n.parse().expect("the largest grid for each sparse LU")
                })
        });
        square_family(&sizes, lu_up_to, &overrides);
        return;
    }
    let path = scenario_path();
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
    println!("{}", real_factorisation(&flow));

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

    let cold: Vec<Measured> = [
        FrequencyPreconditioner::Multigrid,
        FrequencyPreconditioner::FirstOrderLu,
    ]
    .into_iter()
    .map(|preconditioner| {
        let m = measure_one_frequency(&flow, &kin, settings, preconditioner, 2.0 * mach * 0.0814);
        println!(
            "k = 0.0814 from zero, {preconditioner:?}, solver built and solved: {:.2} s, GMRES \
             iterations {:?}, {:.0} MB added at the peak",
            m.seconds, m.response.krylov_iterations, m.peak_mb
        );
        m
    })
    .collect();
    println!(
        "  direct / multigrid: time {:.2}, memory {:.2}",
        cold[1].seconds / cold[0].seconds,
        cold[1].peak_mb / cold[0].peak_mb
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
