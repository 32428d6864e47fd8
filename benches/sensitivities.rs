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
//! such as `grid.ni=600 grid.nj=200`). Prints the peak resident memory per cell, after the
//! steady flow and at the end, and where the time steps' tangents spent their time.

use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::maneuver::{ForcedPitch, Maneuver};
use aerosens::scenario::Scenario;
use aerosens::sensitivity::tangent::zero_tangents;
use aerosens::sensitivity::{TangentSeconds, TangentSettings, TangentSolver};
use aerosens::time::{Bdf2, DualTimeSettings, Sensitivities, SteadySolver};

fn main() {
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

    let t0 = Instant::now();
    let mut steady = SteadySolver::new(disc, start, steady_settings(&scenario));
    loop {
        let report = steady.iterate().expect("steady flow converges");
        if steady.converged(&report) {
            break;
        }
    }
    let steady_seconds = t0.elapsed().as_secs_f64();
    let flow_memory = peak_resident_bytes();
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
    let mut runs: Vec<Bdf2> = std::iter::once(None)
        .chain(tolerances.iter().map(|&tolerance| {
            Some(TangentSettings {
                tolerance,
                ..settings
            })
        }))
        .map(|tangents| {
            let bdf2 = Bdf2::new(steady.clone(), DualTimeSettings::default());
            match tangents {
                None => bdf2,
                Some(t) => {
                    let solver = TangentSolver::new(steady.discretisation(), t);
                    bdf2.with_sensitivities(Sensitivities::new(solver, fields.clone()))
                }
            }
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
            let t = Instant::now();
            let report = bdf2.step(&kin, dt).expect("step");
            seconds[r] += t.elapsed().as_secs_f64();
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
    if let (Some(flow_memory), Some(all)) = (flow_memory, peak_resident_bytes()) {
        println!(
            "{} x {} cells, {} threads: peak resident memory {:.0} MB after the steady flow \
             ({:.0} bytes per cell), {:.0} MB at the end with the flow-only and the \
             flow + tangents runs side by side ({:.0} bytes per cell)",
            grid.ni,
            grid.nj,
            rayon::current_num_threads(),
            flow_memory / 1e6,
            flow_memory / cells,
            all / 1e6,
            all / cells
        );
    }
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
            "    the tangents' {:.3} s/step: forcings {:.0} %, defects {:.0} %, products {:.0} %, \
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

/// The peak resident memory of this process so far (`VmHWM`), bytes; `None` where
/// `/proc/self/status` is not there.
fn peak_resident_bytes() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kilobytes: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kilobytes * 1024.0)
}
