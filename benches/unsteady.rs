//! Unsteady benchmark on the reference case: NACA 0012, 300 x 100, M = 0.5, pitching about the
//! quarter chord, alpha = 5 + 0.2 sin(2 V k t) deg, k = 0.0814, flow only, BDF2 dual time
//! stepping. For 64, 128 and 256 steps per period: wall time per period and the Cl amplitude
//! of the second period, so the step count that converges the amplitude within 0.5 % can be
//! read off. Run with `cargo bench --bench unsteady [-- STEPS ...]` (default 64 128 256).

use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::maneuver::{ForcedPitch, Maneuver};
use aerosens::scenario::Scenario;
use aerosens::time::{Bdf2, DualTimeSettings, SteadySolver};

/// The reference motion.
fn motion() -> ForcedPitch {
    ForcedPitch::new(0.5, 5.0, 0.2, 0.0814).expect("valid reference motion")
}

/// The start: the steady pull-up at the initial pitch rate (as the unsteady driver does).
fn start_kinematics() -> Kinematics {
    let k = motion().kinematics(0.0);
    Kinematics {
        q: k.q,
        ..Kinematics::steady(k.v, k.alpha)
    }
}

fn converge(solver: &mut SteadySolver) {
    loop {
        let report = solver.iterate().expect("steady flow converges");
        if solver.converged(&report) {
            return;
        }
    }
}

fn main() {
    let scenario = Scenario::from_file(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/naca0012_steady.toml"),
    )
    .expect("the reference scenario is valid");
    let grid = build_grid(&scenario).expect("default grid");
    let disc = build_discretisation(&scenario, &grid);
    let start = Instant::now();
    let mut steady = SteadySolver::new(disc, start_kinematics(), steady_settings(&scenario));
    converge(&mut steady);
    println!("steady start: {:.1} s", start.elapsed().as_secs_f64());
    let maneuver = motion();
    let period = maneuver.period().expect("periodic");
    let mut amplitudes = Vec::new();
    let counts: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let counts = if counts.is_empty() {
        vec![64, 128, 256]
    } else {
        counts
    };
    for &steps in &counts {
        let mut bdf2 = Bdf2::new(steady.clone(), DualTimeSettings::default());
        let dt = period / steps as f64;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut inner, mut krylov) = (0, 0);
        let mut second_period_seconds = 0.0;
        for n in 1..=2 * steps {
            let t0 = Instant::now();
            let report = bdf2
                .step(&maneuver.kinematics(n as f64 * dt), dt)
                .expect("step");
            if n > steps {
                second_period_seconds += t0.elapsed().as_secs_f64();
                lo = lo.min(report.coefficients.cl);
                hi = hi.max(report.coefficients.cl);
                inner += report.inner_iterations;
                krylov += report.krylov_iterations;
            }
        }
        let amplitude = 0.5 * (hi - lo);
        println!(
            "{steps:4} steps/period: {second_period_seconds:6.1} s per period, Cl amplitude \
             {amplitude:.6e}, {:.1} inner and {:.1} GMRES iterations per step",
            inner as f64 / steps as f64,
            krylov as f64 / steps as f64
        );
        amplitudes.push(amplitude);
    }
    let (finest, finest_steps) = (amplitudes[amplitudes.len() - 1], counts[counts.len() - 1]);
    for (steps, a) in counts.iter().zip(&amplitudes) {
        println!(
            "{steps} steps/period: amplitude differs from {finest_steps} by {:+.2} %",
            (a - finest) / finest * 100.0
        );
    }
}
