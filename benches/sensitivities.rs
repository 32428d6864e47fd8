//! Cost of the sensitivities on the reference case (NACA 0012, 300 x 100, M = 0.5, pitching
//! about the quarter chord, alpha = 5 + 0.2 sin(2 V k t) deg, k = 0.0814): wall time of
//! BDF2 steps with the five tangents against the same steps of the flow alone, measured in
//! the same run from the same steady start (the runs advance in lockstep, a step of each in
//! turn), and the same ratio for the steady start itself.
//! With a TOLERANCE, the steps are also run with that tolerance for the time steps' tangents,
//! and the derivatives after the last step are compared with those at the default: what the
//! cheaper tolerance costs in accuracy, measured in the same run.
//! Run with `cargo bench --bench sensitivities [-- STEPS STEPS_PER_PERIOD TOLERANCE
//! KEY=VALUE ...]` (default 8 128, no comparison; each `KEY=VALUE` overrides the scenario,
//! such as `grid.ni=600 grid.nj=200`). Prints the resident memory per cell of the steady flow
//! solver and of each time-stepping run, and where the time steps' tangents spent their time.

use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::maneuver::{ForcedPitch, Maneuver};
use aerosens::scenario::Scenario;
use aerosens::sensitivity::tangent::zero_tangents;
use aerosens::sensitivity::{TangentSeconds, TangentSettings, TangentSolver};
use aerosens::time::{Bdf2, DualTimeSettings, Sensitivities, SteadySolver};

fn main() {
    // Every large block in a mapping of its own, returned to the system when freed (a fixed
    // threshold turns off glibc's raising it after frees): the growth of the resident memory
    // while a run is made and stepped is then what that run holds, not pages of the heap
    // left resident by earlier frees.
    // SAFETY: called before any other thread exists, as mallopt requires.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 1 << 17);
    }
    let (overrides, args): (Vec<String>, Vec<String>) = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .partition(|a| a.contains('='));
    let steps = args.first().and_then(|a| a.parse().ok()).unwrap_or(8);
    let per_period = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(128);
    let settings = TangentSettings::default();
    let compared: Option<f64> = args.get(2).and_then(|a| a.parse().ok());
    let scenario = Scenario::from_file_with_overrides(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/naca0012_steady.toml"),
        &overrides,
    )
    .expect("the reference scenario is valid");
    let grid = build_grid(&scenario).expect("default grid");
    let disc = build_discretisation(&scenario, &grid);
    let maneuver = ForcedPitch::new(0.5, 5.0, 0.2, 0.0814).expect("reference motion");
    let k0 = maneuver.kinematics(0.0);
    let start = Kinematics {
        q: k0.q,
        ..Kinematics::steady(k0.v, k0.alpha)
    };

    let before_flow = resident_bytes();
    let t0 = Instant::now();
    let mut steady = SteadySolver::new(disc, start, steady_settings(&scenario));
    loop {
        let report = steady.iterate().expect("steady flow converges");
        if steady.converged(&report) {
            break;
        }
    }
    let steady_seconds = t0.elapsed().as_secs_f64();
    let flow_memory = resident_bytes() - before_flow;
    let t0 = Instant::now();
    let disc = steady.discretisation();
    let mut fields = zero_tangents(steady.state().len());
    let mut solver = TangentSolver::new(disc, settings);
    let report = solver.solve(
        steady.linearised(),
        steady.kinematics(),
        None,
        None,
        &mut fields,
    );
    let tangent_seconds = t0.elapsed().as_secs_f64();
    drop(solver);
    println!(
        "steady start: flow {steady_seconds:.1} s, five tangents {tangent_seconds:.1} s \
         ({} GMRES iterations); (flow + tangents) / flow = {:.2}",
        report.krylov_iterations,
        (steady_seconds + tangent_seconds) / steady_seconds
    );

    let dt = maneuver.period().expect("periodic") / per_period as f64;
    let v = maneuver.kinematics(0.0).v;
    // The runs advance in lockstep, one step of each in turn, so that a change of the
    // machine's load during the benchmark falls on all of them alike.
    let tolerances: Vec<f64> = std::iter::once(settings.tolerance)
        .chain(compared)
        .collect();
    // Each run's resident memory: what making it and its steps add to the process.
    let mut memory = Vec::new();
    let mut runs: Vec<Bdf2> = std::iter::once(None)
        .chain(tolerances.iter().map(|&tolerance| {
            Some(TangentSettings {
                tolerance,
                ..settings
            })
        }))
        .map(|tangents| {
            let before = resident_bytes();
            let bdf2 = Bdf2::new(steady.clone(), DualTimeSettings::default());
            let run = match tangents {
                None => bdf2,
                Some(t) => {
                    let solver = TangentSolver::new(steady.discretisation(), t);
                    bdf2.with_sensitivities(Sensitivities::new(solver, fields.clone()))
                }
            };
            memory.push(resident_bytes() - before);
            run
        })
        .collect();
    let mut seconds = vec![0.0; runs.len()];
    let mut krylov = vec![0; runs.len()];
    let mut split = vec![TangentSeconds::default(); runs.len()];
    let mut inner = 0;
    let mut last = vec![None; runs.len()];
    for n in 1..=steps {
        let kin = maneuver.kinematics(n as f64 * dt);
        for (r, bdf2) in runs.iter_mut().enumerate() {
            // Read before the clock starts: the timed step holds no file I/O.
            let before = resident_bytes();
            let t = Instant::now();
            let report = bdf2.step(&kin, dt).expect("step");
            seconds[r] += t.elapsed().as_secs_f64();
            memory[r] += resident_bytes() - before;
            if r == 0 {
                inner += report.inner_iterations;
            }
            krylov[r] += report.tangents.as_ref().map_or(0, |t| t.krylov_iterations);
            if let Some(t) = &report.tangents {
                split[r] += t.seconds;
            }
            last[r] = report.tangents.map(|t| t.derivatives(v));
        }
    }
    let flow = seconds[0];
    let cells = (grid.ni * grid.nj) as f64;
    println!(
        "{} x {} cells, {} threads: resident memory of the steady flow solver {:.0} MB ({:.0} \
         bytes per cell), of the flow's time stepping {:.0} MB ({:.0} bytes per cell), of flow \
         + tangents {:.0} MB ({:.0} bytes per cell); peak of the process {:.0} MB",
        grid.ni,
        grid.nj,
        rayon::current_num_threads(),
        flow_memory / 1e6,
        flow_memory / cells,
        memory[0] / 1e6,
        memory[0] / cells,
        memory[1] / 1e6,
        memory[1] / cells,
        status_bytes("VmHWM:") / 1e6,
    );
    println!(
        "{steps} BDF2 steps at {per_period} steps/period: flow {:.3} s/step ({:.1} inner \
         iterations)",
        flow / steps as f64,
        inner as f64 / steps as f64,
    );
    let mut reference = None;
    for (r, tolerance) in tolerances.iter().enumerate().map(|(r, t)| (r + 1, t)) {
        let both = seconds[r];
        println!(
            "  tangent tolerance {tolerance:e}: flow + tangents {:.3} s/step ({:.1} tangent GMRES \
             iterations); (flow + tangents) / flow = {:.2}",
            both / steps as f64,
            krylov[r] as f64 / steps as f64,
            both / flow
        );
        let t = split[r];
        let share = |x: f64| 100.0 * x / t.total;
        println!(
            "    the tangents' {:.3} s/step: forcings and start defects {:.0} %, defects after cycles {:.0} %, products {:.0} %, \
             preconditioner {:.0} %, the rest of GMRES {:.0} %",
            t.total / steps as f64,
            share(t.forcing),
            share(t.defects),
            share(t.products),
            share(t.preconditioner),
            share(t.krylov)
        );
        let last = last[r].take().expect("tangents were solved");
        match reference {
            None => reference = Some(last),
            Some(ref r) => {
                // The largest relative change among the Cl and Cm derivatives (the Cd ones
                // are small differences), with its name.
                let (change, name) = r
                    .named()
                    .into_iter()
                    .zip(last.named())
                    .filter(|((name, _), _)| !name.starts_with("cd"))
                    .map(|((name, a), (_, b))| (((b - a) / a).abs(), name))
                    .fold((0.0, String::new()), |w, c| if c.0 > w.0 { c } else { w });
                println!(
                    "    derivatives after the last step against the default: largest \
                     relative change {change:.1e} ({name})"
                );
            }
        }
    }
}

/// The resident memory of this process now (`VmRSS`), bytes.
fn resident_bytes() -> f64 {
    status_bytes("VmRSS:")
}

/// A memory figure of `/proc/self/status`, bytes (Linux).
fn status_bytes(key: &str) -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux /proc/self/status");
    let line = status
        .lines()
        .find(|l| l.starts_with(key))
        .expect("the memory figure is in /proc/self/status");
    let kilobytes: f64 = line
        .split_whitespace()
        .nth(1)
        .and_then(|k| k.parse().ok())
        .expect("a number of kilobytes");
    kilobytes * 1024.0
}
