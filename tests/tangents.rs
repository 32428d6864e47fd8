//! The tangents against central finite differences of full nonlinear runs (docs/design.md section
//! 8, rung 4),
//! on a coarse NACA 0012 grid (48 x 16 cells, far field at 20 chords) at M = 0.5.
//!
//! Exact identities of the model (docs/design.md section 5): a constant offset of alpha or q
//! perturbs the flow by exactly `U_alpha` or `U_q`, steady or along a maneuver; a perturbation
//! of alpha growing like `eps (t - t0)` perturbs it by `U_alphadot + (t - t0) U_alpha`, and
//! so on. The first two hold for the discrete scheme to the finite-difference error; the
//! others up to the time integrator's truncation error, which must fall at its order.

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::flow::{Discretisation, FluxScheme, InnerBoundary, Workspace};
use aerosens::kinematics::Kinematics;
use aerosens::maneuver::{Maneuver, Ramp};
use aerosens::scenario::Scenario;

use aerosens::sensitivity::tangent::{Dual5, TangentFields, zero_tangents};
use aerosens::sensitivity::{Parameter, TangentReport, TangentSettings, TangentSolver};
use aerosens::time::{Bdf2, DualTimeSettings, Sensitivities, SteadySolver};

mod common;
use common::flow::{STEADY_REFERENCE, coarse_scenario, converged_steady as steady};

fn discretisation() -> Discretisation {
    let scenario = coarse_scenario();
    build_discretisation(&scenario, &build_grid(&scenario).unwrap())
}

/// Tangents converged far below the tolerances of the checks (the default, 1e-8, leaves the
/// weakly determined circulation mode a few 1e-7 off in Cm).
fn tight() -> TangentSettings {
    TangentSettings {
        tolerance: 1e-11,
        steady_tolerance: 1e-11,
        ..TangentSettings::default()
    }
}

fn solve_steady_tangents(
    flow: &SteadySolver,
    settings: TangentSettings,
) -> (TangentReport, TangentFields) {
    let disc = flow.discretisation();
    let mut tangents = zero_tangents(flow.state().len());
    let report = TangentSolver::new(disc, settings).solve(
        flow.linearised(),
        flow.kinematics(),
        None,
        None,
        &mut tangents,
    );
    (report, tangents)
}

fn steady_tangents(flow: &SteadySolver) -> (TangentReport, TangentFields) {
    let (report, tangents) = solve_steady_tangents(flow, tight());
    assert!(report.relative_defect <= 1e-9, "{report:?}");
    (report, tangents)
}

fn norm(v: impl Iterator<Item = f64>) -> f64 {
    v.map(|x| x * x).sum::<f64>().sqrt()
}

/// `|a - b| / |b|` over all cells and components.
fn field_error(a: &[[f64; 4]], b: &[[f64; 4]]) -> f64 {
    let d = norm(
        a.iter()
            .zip(b)
            .flat_map(|(x, y)| (0..4).map(move |c| x[c] - y[c])),
    );
    d / norm(b.iter().flatten().copied())
}

/// Steady alpha and q tangents: Cl, Cm and the flow state against central differences of
/// steady solutions at `p +- 1e-4, +- 2e-4`, to a relative 1e-6.
#[test]
fn steady_tangents_are_the_derivatives_of_the_steady_flow() {
    let base = Kinematics::steady(0.5, 2f64.to_radians());
    let (report, tangents) = steady_tangents(&steady(base));
    let eps = 1e-4;
    type Perturbed = Box<dyn Fn(f64) -> Kinematics>;
    let perturbed: [(Parameter, Perturbed); 2] = [
        (
            Parameter::Alpha,
            Box::new(move |e| Kinematics::steady(0.5, base.alpha + e)),
        ),
        (Parameter::Q, Box::new(move |e| Kinematics { q: e, ..base })),
    ];
    for (g, kin) in perturbed {
        // Fourth-order central differences, so the truncation error (eps^4) is far below the
        // tolerance.
        let runs: Vec<SteadySolver> = [2.0, 1.0, -1.0, -2.0]
            .iter()
            .map(|s| steady(kin(s * eps)))
            .collect();
        let weights = [-1.0, 8.0, -8.0, 1.0].map(|w| w / (12.0 * eps));
        let difference = |f: &dyn Fn(&SteadySolver) -> f64| {
            runs.iter().zip(weights).map(|(r, w)| w * f(r)).sum::<f64>()
        };
        let i = g.index();
        let fd = [
            difference(&|r| r.current_coefficients().cl),
            difference(&|r| r.current_coefficients().cm),
        ];
        let tangent = [
            report.coefficient_tangents.cl[i],
            report.coefficient_tangents.cm[i],
        ];
        let state: Vec<[f64; 4]> = (0..runs[0].state().len())
            .map(|k| std::array::from_fn(|c| difference(&|r| r.state()[k][c])))
            .collect();
        let state_error = field_error(&tangents[i], &state);
        eprintln!(
            "steady {g:?}: Cl {:.9} (fd {:.9}), Cm {:.9} (fd {:.9}), state {state_error:.1e}",
            tangent[0], fd[0], tangent[1], fd[1]
        );
        for k in 0..2 {
            assert!(
                ((tangent[k] - fd[k]) / fd[k]).abs() < 1e-6,
                "{g:?}: {tangent:?} vs {fd:?}"
            );
        }
        assert!(state_error < 1e-6, "{g:?}: state {state_error:e}");
    }
}

/// A deterministic pseudo-random number in [-1, 1).
fn random(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// The dual part of the residual in a random direction of the state and all parameters
/// equals a central difference of the `f64` residual in that direction, cell by cell: at the
/// wall, in the interior and at the far field; with the slip wall or a far field inside, with
/// and without the vortex correction (of the current lift, or of a held one), HLL and HLLC,
/// and a frame that pitches, plunges and
/// accelerates (so the background correction of the rotating frame is differentiated too).
#[test]
fn dual_residual_is_the_derivative_of_the_residual() {
    let base = Kinematics::steady(0.5, 2f64.to_radians());
    let flow = steady(base);
    let kin = Kinematics {
        alpha_dot: 0.011,
        alpha_ddot: -0.002,
        q: 0.007,
        q_dot: 0.003,
        ..base
    };
    let mut seed = 7;
    let held = Some(flow.current_coefficients().cl);
    let cases = [
        (InnerBoundary::SlipWall, true, None, FluxScheme::Hll),
        (InnerBoundary::SlipWall, true, held, FluxScheme::Hll),
        (InnerBoundary::SlipWall, false, None, FluxScheme::Hllc),
        (InnerBoundary::FarField, false, None, FluxScheme::Hll),
    ];
    for (inner, vortex, held_lift, flux) in cases {
        let mut disc = discretisation();
        disc.inner_boundary = inner;
        disc.vortex_correction = vortex;
        disc.held_lift = held_lift;
        disc.flux = flux;
        let n = flow.state().len();
        let du: Vec<[f64; 4]> = (0..n)
            .map(|_| std::array::from_fn(|_| 0.01 * random(&mut seed)))
            .collect();
        let dp: [f64; 5] = std::array::from_fn(|_| random(&mut seed));
        let along = |e: f64| Kinematics {
            alpha: kin.alpha + e * dp[0],
            alpha_dot: kin.alpha_dot + e * dp[1],
            alpha_ddot: kin.alpha_ddot + e * dp[2],
            q: kin.q + e * dp[3],
            q_dot: kin.q_dot + e * dp[4],
            ..kin
        };
        // The state direction and the parameter direction together, in the first dual
        // component.
        let direction = |x: f64, d: f64| Dual5::from_re(x) + Dual5::from_re(0.0).derivative(0) * d;
        let dual_kin = Kinematics {
            v: kin.v,
            v_dot: kin.v_dot,
            alpha: direction(kin.alpha, dp[0]),
            alpha_dot: direction(kin.alpha_dot, dp[1]),
            alpha_ddot: direction(kin.alpha_ddot, dp[2]),
            q: direction(kin.q, dp[3]),
            q_dot: direction(kin.q_dot, dp[4]),
        };
        let dual_state: Vec<[Dual5; 4]> = flow
            .state()
            .iter()
            .zip(&du)
            .map(|(u, d)| std::array::from_fn(|c| direction(u[c], d[c])))
            .collect();
        let mut ws: Workspace<Dual5> = disc.workspace();
        let mut dual_res = vec![[Dual5::from(0.0); 4]; n];
        disc.residual(&dual_state, &dual_kin, &mut ws, &mut dual_res);
        let eps = 1e-6;
        let residual = |e: f64| {
            let state: Vec<[f64; 4]> = flow
                .state()
                .iter()
                .zip(&du)
                .map(|(u, d)| std::array::from_fn(|c| u[c] + e * d[c]))
                .collect();
            let mut ws = disc.workspace();
            let mut res = vec![[0.0; 4]; n];
            disc.residual(&state, &along(e), &mut ws, &mut res);
            res
        };
        let (rp, rm) = (residual(eps), residual(-eps));
        let ni = disc.ni();
        let nj = disc.nj();
        let mut worst = [0.0f64; 3];
        let mut scale = 0.0f64;
        for k in 0..n {
            let row = match k / ni {
                0 => 0,
                j if j == nj - 1 => 2,
                _ => 1,
            };
            for c in 0..4 {
                let fd = (rp[k][c] - rm[k][c]) / (2.0 * eps);
                let d = dual_res[k][c]
                    .eps
                    .unwrap_generic(nalgebra::Const::<5>, nalgebra::U1)[0];
                scale = scale.max(d.abs());
                worst[row] = worst[row].max((fd - d).abs());
            }
        }
        let relative = worst.map(|w| w / scale);
        eprintln!(
            "{inner:?}, vortex {vortex} (held lift {held_lift:?}), {flux:?}: wall, interior, far-field rows {relative:?}"
        );
        assert!(relative.iter().all(|r| *r < 1e-7), "{relative:?}");
    }
}

/// The maneuver of the unsteady checks: a C2 pitch ramp about the quarter chord from 2 to
/// 3 deg over 6 time units `c / a_inf`, of which the checks follow the first 2.5, from the
/// steady flow at 2 deg. It starts from rest, so the flow and its tangents are smooth in time
/// from the start, and BDF2's truncation error shows its order.
fn pitching() -> Ramp {
    Ramp::new(0.5, 2.0, 3.0, 6.0, true).unwrap()
}

fn end_time() -> f64 {
    2.5
}

fn inner() -> DualTimeSettings {
    DualTimeSettings {
        inner_iterations: 60,
        inner_drop_orders: 10.0,
    }
}

/// The start: the steady pull-up at the initial kinematics `k0` (of the maneuver, or
/// perturbed).
fn start(k0: Kinematics) -> SteadySolver {
    steady(Kinematics {
        q: k0.q,
        ..Kinematics::steady(k0.v, k0.alpha)
    })
}

/// Cl and Cm at the end time of a BDF2 run in `steps` steps with the kinematics `kin(t)`.
fn run(start: &SteadySolver, steps: usize, kin: &dyn Fn(f64) -> Kinematics) -> [f64; 2] {
    let mut bdf2 = Bdf2::new(start.clone(), inner());
    let dt = end_time() / steps as f64;
    let mut c = [0.0; 2];
    for n in 1..=steps {
        let report = bdf2.step(&kin(n as f64 * dt), dt).unwrap();
        c = [report.coefficients.cl, report.coefficients.cm];
    }
    c
}

/// The tangents of Cl and Cm at the end time, started from the steady tangents of the start
/// except those of `from_zero`. Each identity needs the tangent it checks to start from zero
/// (the perturbed runs all start from the same flow); the alpha and q tangents start from
/// their steady values, as the offset runs start from perturbed steady flows; and a lagging
/// tangent left at its steady value starts without a transient, so its truncation error is
/// smooth.
fn tangent_run(start: &SteadySolver, steps: usize, from_zero: &[Parameter]) -> TangentReport {
    let disc = start.discretisation();
    let solver = TangentSolver::new(disc, tight());
    let (_, mut initial) = steady_tangents(start);
    for g in from_zero {
        initial[g.index()] = vec![[0.0; 4]; start.state().len()];
    }
    let sensitivities = Sensitivities::new(solver, initial);
    let mut bdf2 = Bdf2::new(start.clone(), inner()).with_sensitivities(sensitivities);
    let dt = end_time() / steps as f64;
    let mut last = None;
    for n in 1..=steps {
        let report = bdf2
            .step(&pitching().kinematics(n as f64 * dt), dt)
            .unwrap();
        let tangents = report.tangents.unwrap();
        assert!(tangents.relative_defect <= 1e-9, "step {n}: {tangents:?}");
        last = Some(tangents);
    }
    last.unwrap()
}

/// A perturbation of the motion by `eps` and what the tangents predict for it at time `t`:
/// the weights of `(U_alpha, U_alphadot, U_alphaddot, U_q, U_qdot)`.
struct Perturbation {
    parameter: Parameter,
    kinematics: fn(Kinematics, f64, f64) -> Kinematics,
    weights: fn(f64) -> [f64; 5],
}

fn perturbations() -> [Perturbation; 5] {
    [
        Perturbation {
            parameter: Parameter::Alpha,
            kinematics: |k, _, e| Kinematics {
                alpha: k.alpha + e,
                ..k
            },
            weights: |_| [1.0, 0.0, 0.0, 0.0, 0.0],
        },
        Perturbation {
            parameter: Parameter::Q,
            kinematics: |k, _, e| Kinematics { q: k.q + e, ..k },
            weights: |_| [0.0, 0.0, 0.0, 1.0, 0.0],
        },
        Perturbation {
            parameter: Parameter::AlphaDot,
            kinematics: |k, t, e| Kinematics {
                alpha: k.alpha + e * t,
                alpha_dot: k.alpha_dot + e,
                ..k
            },
            weights: |t| [t, 1.0, 0.0, 0.0, 0.0],
        },
        Perturbation {
            parameter: Parameter::AlphaDdot,
            kinematics: |k, t, e| Kinematics {
                alpha: k.alpha + e * t * t / 2.0,
                alpha_dot: k.alpha_dot + e * t,
                alpha_ddot: k.alpha_ddot + e,
                ..k
            },
            weights: |t| [t * t / 2.0, t, 1.0, 0.0, 0.0],
        },
        Perturbation {
            parameter: Parameter::QDot,
            kinematics: |k, t, e| Kinematics {
                q: k.q + e * t,
                q_dot: k.q_dot + e,
                ..k
            },
            weights: |t| [0.0, 0.0, 0.0, t, 1.0],
        },
    ]
}

/// `[dCl/deps, dCm/deps]` by central differences of perturbed runs: fourth order for the
/// offsets, whose tangents must agree to 1e-6, second order for the rates, whose discrepancy
/// is BDF2's truncation error.
fn finite_difference(start: &SteadySolver, steps: usize, p: &Perturbation) -> [f64; 2] {
    let eps = 1e-4;
    let stencil: &[(f64, f64)] = &[(2.0, -1.0), (1.0, 8.0), (-1.0, -8.0), (-2.0, 1.0)];
    let mut d = [0.0; 2];
    for &(s, w) in stencil {
        let kin = |t| (p.kinematics)(pitching().kinematics(t), t, s * eps);
        // An offset changes the initial kinematics, and with them the steady start.
        let perturbed_start;
        let start = if p.parameter.lag().is_none() {
            perturbed_start = self::start(kin(0.0));
            &perturbed_start
        } else {
            start
        };
        let c = run(start, steps, &kin);
        for k in 0..2 {
            d[k] += w * c[k] / (12.0 * eps);
        }
    }
    d
}

fn predicted(report: &TangentReport, p: &Perturbation) -> [f64; 2] {
    let w = (p.weights)(end_time());
    let c = &report.coefficient_tangents;
    let dot = |d: &[f64; 5]| (0..5).map(|g| w[g] * d[g]).sum::<f64>();
    [dot(&c.cl), dot(&c.cm)]
}

/// Along the maneuver, constant offsets of alpha and q: the tangents equal the finite
/// differences to a relative 1e-6; the rate parameters `alpha_dot`, `alpha_ddot`, `q_dot`:
/// the discrepancy is BDF2's truncation error and falls at second order (16, 32, 64 steps).
#[test]
fn unsteady_tangents_are_the_derivatives_of_the_maneuver() {
    let start = start(pitching().kinematics(0.0));
    let steps = [16, 32, 64];
    let runs = |from_zero: &[Parameter]| -> Vec<TangentReport> {
        steps
            .iter()
            .map(|&n| tangent_run(&start, n, from_zero))
            .collect()
    };
    let first_rates = runs(&[Parameter::AlphaDot, Parameter::QDot]);
    let second_rate = runs(&[Parameter::AlphaDdot]);
    for p in perturbations() {
        let reports = match p.parameter {
            Parameter::AlphaDdot => &second_rate,
            _ => &first_rates,
        };
        // One step size for the offsets (exact for any), three for the rates.
        let sizes = if p.parameter.lag().is_none() {
            1..2
        } else {
            0..3
        };
        let discrepancy: Vec<[f64; 2]> = steps[sizes.clone()]
            .iter()
            .zip(&reports[sizes])
            .map(|(&n, r)| {
                let fd = finite_difference(&start, n, &p);
                let t = predicted(r, &p);
                eprintln!(
                    "{:?}, {n} steps: Cl tangent {:.9} fd {:.9}; Cm tangent {:.9} fd {:.9}",
                    p.parameter, t[0], fd[0], t[1], fd[1]
                );
                std::array::from_fn(|k| ((t[k] - fd[k]) / fd[k]).abs())
            })
            .collect();
        eprintln!("{:?}: relative discrepancy {discrepancy:?}", p.parameter);
        if p.parameter.lag().is_none() {
            assert!(discrepancy.iter().flatten().all(|d| *d < 1e-6));
        } else {
            for k in 0..2 {
                let orders: Vec<f64> = discrepancy
                    .windows(2)
                    .map(|d| (d[0][k] / d[1][k]).log2())
                    .collect();
                eprintln!("    orders {orders:.2?}");
                // Second order: the finest pair's observed order is at least 1.85 (above 2
                // where the discrepancy nears the finite differences' noise floor, about 1e-7
                // relative), and the coarser pair, not yet asymptotic, at least 1.5.
                assert!(
                    orders[1] > 1.85 && orders[0] > 1.5,
                    "{:?}: {orders:?}",
                    p.parameter
                );
            }
        }
    }
}

/// Validation (docs/design.md section 8, rung 3 for the derivatives): the steady lift slope at M =
/// 0.5,
/// alpha = 1.25 deg on the fine grid of the reference family (600 x 200, far field at 50
/// chords), referenced like the published data (section chord 1.00893, reference length 1),
/// within 2 % of the slope derived from the published converged lift, 8.24 per radian.
/// Run with `cargo test --release --test tangents -- --ignored --nocapture`.
#[test]
#[ignore = "validation run: minutes on two cores"]
fn lift_slope_matches_the_published_data_on_the_fine_grid() {
    const PUBLISHED_SLOPE: f64 = 8.24;
    const CHORD: f64 = 1.008930411365;
    for (ni, nj) in [(300, 100), (600, 200)] {
        let h = 0.002 * 300.0 / ni as f64;
        let overrides = [
            format!("grid.ni={ni}"),
            format!("grid.nj={nj}"),
            format!("grid.wall_spacing={h}"),
            format!("grid.leading_edge_spacing={h}"),
            format!("grid.trailing_edge_spacing={h}"),
        ];
        let refs: Vec<&str> = overrides.iter().map(String::as_str).collect();
        let scenario =
            Scenario::from_toml_str_with_overrides(STEADY_REFERENCE, "naca0012_steady.toml", &refs)
                .unwrap();
        let grid = build_grid(&scenario).unwrap();
        let disc = build_discretisation(&scenario, &grid);
        let kin = Kinematics::steady(0.5, 1.25f64.to_radians());
        let start = std::time::Instant::now();
        let mut flow = SteadySolver::new(disc, kin, steady_settings(&scenario));
        loop {
            let report = flow.iterate().unwrap();
            if flow.converged(&report) {
                break;
            }
        }
        let flow_seconds = start.elapsed().as_secs_f64();
        // The default tolerance: the validation is of the method as users run it.
        let settings = TangentSettings::default();
        let (report, _) = solve_steady_tangents(&flow, settings);
        assert!(
            report.relative_defect <= settings.steady_tolerance,
            "{ni}x{nj}: steady tangents not converged: {report:?}"
        );
        let slope = report.coefficient_tangents.cl[0] * CHORD;
        let error = (slope - PUBLISHED_SLOPE) / PUBLISHED_SLOPE * 100.0;
        println!(
            "{ni}x{nj}: Cl_alpha = {slope:.4} per rad ({error:+.2} % from {PUBLISHED_SLOPE}); \
             flow {flow_seconds:.0} s, tangents {:.0} s ({} GMRES iterations, defect {:.1e})",
            start.elapsed().as_secs_f64() - flow_seconds,
            report.krylov_iterations,
            report.relative_defect
        );
        if ni == 600 {
            assert!(error.abs() < 2.0, "{slope}");
        }
    }
}
