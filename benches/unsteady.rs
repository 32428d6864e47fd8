//! Unsteady benchmark on the reference case: NACA 0012, 300 x 100, M = 0.5, pitching about the
//! quarter chord, alpha = 5 + 0.2 sin(2 V k t) deg, k = 0.0814, flow only, BDF2 dual time
//! stepping. For 64, 128 and 256 steps per period: wall time per period and the Cl amplitude
//! of the second period, so the step count that converges the amplitude within 0.5 % can be
//! read off. Run with `cargo bench --bench unsteady`.

use std::time::Instant;

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::scenario::Scenario;
use aerosens::time::{Bdf2, DualTimeSettings, SteadySolver};

const MACH: f64 = 0.5;
const K: f64 = 0.0814;

fn pitch(t: f64) -> Kinematics {
    let (a0, a1) = (5f64.to_radians(), 0.2f64.to_radians());
    let w = 2.0 * MACH * K;
    let alpha_dot = a1 * w * (w * t).cos();
    let alpha_ddot = -a1 * w * w * (w * t).sin();
    Kinematics {
        v: MACH,
        v_dot: 0.0,
        alpha: a0 + a1 * (w * t).sin(),
        alpha_dot,
        alpha_ddot,
        q: alpha_dot,
        q_dot: alpha_ddot,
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
    let scenario = Scenario::embedded_default();
    let grid = build_grid(&scenario).expect("default grid");
    let disc = build_discretisation(&scenario, &grid);
    let start = Instant::now();
    let mut steady = SteadySolver::new(disc, pitch(0.0), steady_settings(&scenario));
    converge(&mut steady);
    println!("steady start: {:.1} s", start.elapsed().as_secs_f64());
    let period = 2.0 * std::f64::consts::PI / (2.0 * MACH * K);
    let mut amplitudes = Vec::new();
    for steps in [64usize, 128, 256] {
        let mut bdf2 = Bdf2::new(steady.clone(), DualTimeSettings::default());
        let dt = period / steps as f64;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut inner, mut krylov) = (0, 0);
        let mut second_period_seconds = 0.0;
        for n in 1..=2 * steps {
            let t0 = Instant::now();
            let report = bdf2.step(&pitch(n as f64 * dt), dt).expect("step");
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
    let finest = amplitudes[2];
    for (steps, a) in [64, 128].iter().zip(&amplitudes) {
        println!(
            "{steps} steps/period: amplitude differs from 256 by {:+.2} %",
            (a - finest) / finest * 100.0
        );
    }
}
