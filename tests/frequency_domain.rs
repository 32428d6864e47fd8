//! The frequency-domain tangents (docs/design.md section 5.1; section 8, rung 9) on the coarse
//! NACA 0012 grid
//! of the tests (48 x 16 cells, far field at 20 chords), M = 0.5, alpha = 2 deg.
//!
//! The transfer function of the discrete linearised flow, `H(w) = dC/dU (i w A + J)^-1 ...`,
//! expanded in powers of `i w`, gives back term by term the steady Taylor tangents of the
//! time-domain method with their lag terms (`U_alphadot` solves `J U = -R_alphadot - A U_alpha`,
//! and so on). So as k falls, `Re H_pitch -> C_alpha`, `Im H_pitch / k -> C_alphadot + C_q`,
//! `(C_alpha - Re H_pitch) / k^2 -> C_alphaddot + C_qdot`, with errors falling like k^2: an
//! identity of the discrete scheme, checked against the independent time-domain tangent solver.

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::maneuver::{ForcedPitch, ForcedPlunge, Maneuver};
use aerosens::output::cycles::cycle_statistics;
use aerosens::scenario::Scenario;
use aerosens::sensitivity::frequency::{C64, FrequencySettings, FrequencySolver, TimeSymbol};
use aerosens::sensitivity::tangent::zero_tangents;
use aerosens::sensitivity::{
    Coefficient, Parameter, StabilityDerivatives, TangentSettings, TangentSolver, TransferFunctions,
};
use aerosens::time::{Bdf2, DualTimeSettings, SteadySolver};

mod common;
use common::COARSE_GRID;
use common::flow::{coarse_scenario as coarse, converged_steady, converged_steady_of};

const MACH: f64 = 0.5;

/// The steady flow at alpha = 2 deg, converged to round-off.
fn steady() -> SteadySolver {
    converged_steady(Kinematics::steady(MACH, 2f64.to_radians()))
}

fn tight() -> FrequencySettings {
    FrequencySettings {
        tolerance: 1e-11,
        ..FrequencySettings::default()
    }
}

/// The steady Taylor tangents of the time-domain method, solved to 1e-11.
fn taylor(flow: &SteadySolver) -> StabilityDerivatives {
    let disc = flow.discretisation();
    let settings = TangentSettings {
        steady_tolerance: 1e-11,
        ..TangentSettings::default()
    };
    let mut fields = zero_tangents(flow.state().len());
    let report = TangentSolver::new(disc, settings).solve(
        flow.linearised(),
        flow.kinematics(),
        None,
        None,
        &mut fields,
    );
    assert!(report.relative_defect <= 1e-10, "{report:?}");
    report.derivatives(MACH)
}

/// What is compared, frequency domain against the Taylor tangents.
const LIMITS: [&str; 8] = [
    "Cl in-phase -> Cl_alpha",
    "Cm in-phase -> Cm_alpha",
    "Cl pitch damping -> Cl_alphadot + Cl_q",
    "Cm pitch damping -> Cm_alphadot + Cm_q",
    "Cl plunge damping -> Cl_alphadot",
    "Cm plunge damping -> Cm_alphadot",
    "(Cl_alpha - Cl in-phase) / k^2 -> Cl_alphaddot + Cl_qdot",
    "(Cm_alpha - Cm in-phase) / k^2 -> Cm_alphaddot + Cm_qdot",
];

#[test]
fn small_frequency_limit_is_the_steady_taylor_tangents() {
    assert_the_small_frequency_limit_is_the_taylor_tangents(&steady());
}

/// The same identity with camber: the NACA 2412, whose mean line makes the steady flow at
/// alpha = 2 deg asymmetric in a way thickness alone does not (Cm_alpha and the zero-alpha
/// loads change), on the same coarse grid.
#[test]
fn small_frequency_limit_is_the_steady_taylor_tangents_of_a_cambered_section() {
    let scenario = Scenario::from_toml_str_with_overrides(
        common::flow::STEADY_REFERENCE,
        "naca0012_steady.toml",
        &[COARSE_GRID.as_slice(), &["geometry.section=naca2412"]].concat(),
    )
    .unwrap();
    let flow = converged_steady_of(&scenario, Kinematics::steady(MACH, 2f64.to_radians()));
    assert_the_small_frequency_limit_is_the_taylor_tangents(&flow);
}

fn assert_the_small_frequency_limit_is_the_taylor_tangents(flow: &SteadySolver) {
    use Coefficient::{Cl, Cm};
    use Parameter::*;
    let (disc, state, kin) = (flow.discretisation(), flow.state(), flow.kinematics());
    let d = taylor(flow);
    let g = |c, p| d.get(c, p);
    let taylor = [
        g(Cl, Alpha),
        g(Cm, Alpha),
        g(Cl, AlphaDot) + g(Cl, Q),
        g(Cm, AlphaDot) + g(Cm, Q),
        g(Cl, AlphaDot),
        g(Cm, AlphaDot),
        g(Cl, AlphaDdot) + g(Cl, QDot),
        g(Cm, AlphaDdot) + g(Cm, QDot),
    ];
    let mut lfd = FrequencySolver::new(disc, state, kin, flow.time_term(), tight());
    let ks = [4e-3, 2e-3, 1e-3];
    let values: Vec<[f64; 8]> = ks
        .iter()
        .map(|&k| {
            let response = lfd.solve(disc, state, kin, 2.0 * MACH * k, TimeSymbol::Continuous);
            assert!(response.relative_defect <= 1e-10, "{response:?}");
            let h = TransferFunctions::new(&response, MACH);
            let (pitch, plunge) = (h.pitch(), h.plunge());
            [
                pitch.cl_in_phase,
                pitch.cm_in_phase,
                pitch.cl_damping,
                pitch.cm_damping,
                plunge.cl_damping,
                plunge.cm_damping,
                (taylor[0] - pitch.cl_in_phase) / (k * k),
                (taylor[1] - pitch.cm_in_phase) / (k * k),
            ]
        })
        .collect();
    for (row, what) in LIMITS.iter().enumerate() {
        let errors: Vec<f64> = values
            .iter()
            .map(|v| ((v[row] - taylor[row]) / taylor[row]).abs())
            .collect();
        let errors_text: Vec<String> = errors.iter().map(|e| format!("{e:.2e}")).collect();
        println!(
            "{what}: Taylor {:.8}; relative error at k = {ks:?}: {errors_text:?}",
            taylor[row]
        );
        // The error falls like k^2 ...
        for pair in errors.windows(2) {
            let order = (pair[0] / pair[1]).log2();
            assert!((order - 2.0).abs() < 0.1, "{what}: observed order {order}");
        }
        // ... and the extrapolation of the two smallest k, `(4 f(k/2) - f(k)) / 3` (error
        // O(k^4)), is the Taylor tangent to the solvers' tolerance: 1e-6, and 1e-5 for the
        // second rates, whose division by k^2 = 1e-6 magnifies the loads' solver error (about
        // 1e-10 in Cm, the weakly determined circulation mode) to about 1e-4.
        let extrapolated = (4.0 * values[2][row] - values[1][row]) / 3.0;
        let error = ((extrapolated - taylor[row]) / taylor[row]).abs();
        println!("  extrapolated {extrapolated:.8} ({error:.1e})");
        let tolerance = if row < 6 { 1e-6 } else { 1e-5 };
        assert!(
            error < tolerance,
            "{what}: extrapolated {extrapolated} against {}",
            taylor[row]
        );
    }
}

/// The first harmonic (amplitude, phase in degrees against `sin(w t)`) of Cl and Cm over the
/// last period of a forced motion run with BDF2 from the steady pull-up at its start, flow
/// only, and the cycle-to-cycle change of the Cl amplitude (relative) of that period.
fn time_domain_harmonics(
    maneuver: &dyn Maneuver,
    steps_per_period: usize,
    periods: usize,
) -> ([(f64, f64); 2], f64) {
    let scenario = coarse();
    let disc = build_discretisation(&scenario, &build_grid(&scenario).unwrap());
    let k0 = maneuver.kinematics(0.0);
    let mut start = SteadySolver::new(
        disc,
        Kinematics {
            q: k0.q,
            ..Kinematics::steady(k0.v, k0.alpha)
        },
        steady_settings(&scenario),
    );
    while start.iterate().unwrap().drop_orders < 13.0 {}
    let inner = DualTimeSettings {
        inner_iterations: 60,
        inner_drop_orders: 8.0,
    };
    let mut bdf2 = Bdf2::new(start, inner);
    let period = maneuver.period().unwrap();
    let dt = period / steps_per_period as f64;
    let (mut t, mut cl, mut cm) = (vec![], vec![], vec![]);
    for n in 1..=steps_per_period * periods {
        let time = n as f64 * dt;
        let report = bdf2.step(&maneuver.kinematics(time), dt).unwrap();
        t.push(time);
        cl.push(report.coefficients.cl);
        cm.push(report.coefficients.cm);
    }
    let last = |y: &[f64]| {
        let stats = cycle_statistics(&t, y, period).unwrap();
        let c = stats.last().unwrap();
        let before = &stats[stats.len() - 2];
        (
            (c.amplitude, c.phase_deg),
            c.amplitude / before.amplitude - 1.0,
        )
    };
    let ((l, change), (m, _)) = (last(&cl), last(&cm));
    ([l, m], change)
}

/// With the BDF2 symbol of the time step, the frequency-domain response is the
/// small-amplitude limit of the periodic state of the time-domain solver at that step
/// (docs/design.md section 5.1, check (b)): at alpha1 = 0.01 deg about alpha0 = 5 deg, pitching
/// and plunging at k = 0.0814, the first harmonics of Cl and Cm of the third period agree to
/// 1e-4 in amplitude and 0.005 deg in phase at 32 and 64 steps per period (measured: 1.4e-5
/// and 4e-4 deg, the start's transient, which after 8 periods leaves 3e-8). Against the
/// continuous `i w` the difference is BDF2's truncation error: it falls at second order in
/// the step.
#[test]
fn bdf2_symbol_gives_the_periodic_state_of_the_time_domain_solver() {
    let (alpha0, alpha1, k): (f64, f64, f64) = (5.0, 0.01, 0.0814);
    let scenario = coarse();
    let disc = build_discretisation(&scenario, &build_grid(&scenario).unwrap());
    let kin = Kinematics::steady(MACH, alpha0.to_radians());
    let mut flow = SteadySolver::new(disc, kin, steady_settings(&scenario));
    while flow.iterate().unwrap().drop_orders < 13.0 {}
    let (disc, state) = (flow.discretisation(), flow.state());
    let mut lfd = FrequencySolver::new(disc, state, &kin, flow.time_term(), tight());
    let omega = 2.0 * MACH * k;
    let first_harmonic = |h: &aerosens::loads::ForceCoefficients<C64>| {
        let a = alpha1.to_radians();
        [h.cl, h.cm].map(|z| (a * z.norm(), z.arg().to_degrees()))
    };
    let continuous = TransferFunctions::new(
        &lfd.solve(disc, state, &kin, omega, TimeSymbol::Continuous),
        MACH,
    );
    let pitch = ForcedPitch::new(MACH, alpha0, alpha1, k).unwrap();
    let plunge = ForcedPlunge::new(MACH, alpha0, alpha1, k).unwrap();
    let motions: [(&str, &dyn Maneuver); 2] = [("pitch", &pitch), ("plunge", &plunge)];
    for (name, maneuver) in motions {
        let mut continuous_error = vec![];
        for n in [32, 64] {
            let symbol = TimeSymbol::Bdf2 {
                steps_per_period: n,
            };
            let h = TransferFunctions::new(&lfd.solve(disc, state, &kin, omega, symbol), MACH);
            let select = |h: &TransferFunctions| {
                if name == "pitch" {
                    h.h_pitch
                } else {
                    h.h_alpha
                }
            };
            let lfd = first_harmonic(&select(&h));
            let exact = first_harmonic(&select(&continuous));
            let (time, change) = time_domain_harmonics(maneuver, n, 3);
            let mut error = 0.0_f64;
            for (c, coefficient) in ["Cl", "Cm"].iter().enumerate() {
                let amplitude = lfd[c].0 / time[c].0 - 1.0;
                let phase = lfd[c].1 - time[c].1;
                println!(
                    "{name} N = {n} {coefficient}: time domain {:.6e} {:+.4} deg (last cycle \
                     amplitude change {change:.1e}); BDF2 symbol {:.6e} {:+.4} deg: amplitude \
                     {amplitude:+.2e}, phase {phase:+.4} deg; continuous {:.6e} {:+.4} deg",
                    time[c].0, time[c].1, lfd[c].0, lfd[c].1, exact[c].0, exact[c].1
                );
                assert!(
                    amplitude.abs() < 1e-4 && phase.abs() < 5e-3,
                    "{name} N = {n}"
                );
                error = error.max((exact[c].0 / time[c].0 - 1.0).abs());
            }
            continuous_error.push(error);
        }
        let order = (continuous_error[0] / continuous_error[1]).log2();
        println!("{name}: continuous against time domain {continuous_error:?}, order {order:.2}");
        assert!((order - 2.0).abs() < 0.2, "{name}: order {order}");
    }
}

/// The preconditioner changes the path to the solution, not the solution: with the V-cycle,
/// with the exact sparse LU of the first-order Jacobian, with that of the second-order
/// Jacobian's local part and with its ILU(0) in both orderings the load response at the reference k agrees to the solvers'
/// tolerance (1e-10 on the defect; 1e-6 asked of the loads), every coefficient and forced
/// parameter.
#[test]
fn multigrid_and_direct_preconditioners_give_the_same_response() {
    use aerosens::flow::jacobian::IluOrdering;
    use aerosens::sensitivity::FrequencyPreconditioner;
    let flow = steady();
    let (disc, state, kin) = (flow.discretisation(), flow.state(), flow.kinematics());
    let omega = 2.0 * MACH * 0.0814;
    let response = |preconditioner| {
        let settings = FrequencySettings {
            tolerance: 1e-10,
            preconditioner,
            ..FrequencySettings::default()
        };
        let mut solver = FrequencySolver::new(disc, state, kin, flow.time_term(), settings);
        let r = solver.solve(disc, state, kin, omega, TimeSymbol::Continuous);
        assert!(r.relative_defect <= 1e-10, "{preconditioner:?}: {r:?}");
        r
    };
    let multigrid = response(FrequencyPreconditioner::Multigrid);
    for preconditioner in [
        FrequencyPreconditioner::FirstOrderLu,
        FrequencyPreconditioner::SecondOrderLu,
        FrequencyPreconditioner::SecondOrderIlu(IluOrdering::Natural),
        FrequencyPreconditioner::SecondOrderIlu(IluOrdering::Reverse),
    ] {
        let direct = response(preconditioner);
        let pairs = [
            ("Cl", multigrid.coefficients.cl, direct.coefficients.cl),
            ("Cd", multigrid.coefficients.cd, direct.coefficients.cd),
            ("Cm", multigrid.coefficients.cm, direct.coefficients.cm),
        ];
        for (name, a, b) in pairs {
            let scale = a.iter().fold(0.0_f64, |m, z| m.max(z.norm()));
            for (p, (a, b)) in a.iter().zip(&b).enumerate() {
                let difference = (a - b).norm() / scale;
                assert!(
                    difference < 1e-6,
                    "{preconditioner:?}, {name}, parameter {p}: multigrid {a}, {b} \
                     ({difference:.1e})"
                );
            }
        }
        println!(
            "GMRES iterations: multigrid {:?}, {preconditioner:?} {:?}",
            multigrid.krylov_iterations, direct.krylov_iterations
        );
    }
}
