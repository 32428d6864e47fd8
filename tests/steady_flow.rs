//! Steady Euler flow around NACA 0012: the physics the flow core must get right.
//!
//! Coarse grids only; the fine-grid comparison with the published lift is the ignored test
//! `published_lift_is_approached_on_fine_grids` (run with `cargo test --release -- --ignored`).

use aerosens::driver::{build_discretisation, build_grid, steady_settings};
use aerosens::kinematics::Kinematics;
use aerosens::loads::ForceCoefficients;
use aerosens::scenario::Scenario;

/// The steady reference case, `scenarios/naca0012_steady.toml`, the base of these runs.
const STEADY_REFERENCE: &str = include_str!("../scenarios/naca0012_steady.toml");
use aerosens::time::SteadySolver;

fn scenario(overrides: &[&str]) -> Scenario {
    Scenario::from_toml_str_with_overrides(STEADY_REFERENCE, "naca0012_steady.toml", overrides)
        .expect("valid test scenario")
}

/// Converges a scenario and returns its coefficients and the residual drop reached.
fn converge(s: &Scenario) -> (ForceCoefficients<f64>, f64) {
    let grid = build_grid(s).expect("grid");
    let disc = build_discretisation(s, &grid);
    let fs = Kinematics::steady(s.flow.mach, s.flow.alpha_deg.to_radians());
    let mut solver = SteadySolver::new(disc, fs, steady_settings(s));
    for _ in 0..s.solver.max_iterations {
        let report = solver.iterate().expect("no divergence");
        if solver.converged(&report) {
            return (report.coefficients, report.drop_orders);
        }
    }
    panic!("not converged in {} iterations", s.solver.max_iterations);
}

/// A grid of `ni x nj` cells whose spacings scale with the cell size, so that a sequence of
/// them is a true refinement (ratio 2 when ni and nj double).
fn grid_overrides(ni: usize, nj: usize) -> Vec<String> {
    let h = 0.002 * 300.0 / ni as f64;
    vec![
        format!("grid.ni={ni}"),
        format!("grid.nj={nj}"),
        format!("grid.wall_spacing={h}"),
        format!("grid.leading_edge_spacing={h}"),
        format!("grid.trailing_edge_spacing={h}"),
    ]
}

fn coarse(extra: &[&str]) -> Scenario {
    let mut o = grid_overrides(64, 24);
    o.push("solver.residual_drop_orders=9".into());
    o.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = o.iter().map(String::as_str).collect();
    scenario(&refs)
}

/// A uniform flow is an exact solution of the interior scheme on the curvilinear grid: the
/// face normals of every cell close, and MUSCL slopes of a uniform field vanish. Only the
/// cells that see the wall (rows 0 and 1) feel the body.
#[test]
fn free_stream_is_preserved() {
    let s = coarse(&["solver.vortex_correction=false"]);
    let grid = build_grid(&s).unwrap();
    let disc = build_discretisation(&s, &grid);
    let fs = Kinematics::steady(0.5, 1.25f64.to_radians());
    let state = disc.free_stream(&fs);
    let mut ws = disc.workspace();
    let mut res = vec![[0.0; 4]; state.len()];
    disc.residual(&state, &fs, &mut ws, &mut res);
    let ni = disc.ni();
    let worst = res[2 * ni..]
        .iter()
        .flat_map(|r| r.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(worst < 1e-12, "free-stream residual {worst:e}");
    let at_wall = res[..ni].iter().fold(0.0f64, |m, r| m.max(r[2].abs()));
    assert!(at_wall > 1e-6, "the wall must deflect the flow");
}

/// Mirror image about the chord of a conservative state: `v -> -v`.
fn mirror(u: &[f64; 4]) -> [f64; 4] {
    [u[0], u[1], -u[2], u[3]]
}

/// Symmetry of the discrete operator: the grid is symmetric about the chord (cell `i` mirrors
/// cell `ni - 1 - i`), so at zero incidence a mirror-symmetric state has a mirror-symmetric
/// residual and zero lift and moment, to round-off.
#[test]
fn residual_of_a_symmetric_state_is_symmetric() {
    let s = coarse(&["flow.alpha_deg=0", "solver.residual_drop_orders=4"]);
    let grid = build_grid(&s).unwrap();
    let disc = build_discretisation(&s, &grid);
    let fs = Kinematics::steady(0.5, 0.0);
    let mut solver = SteadySolver::new(disc.clone(), fs, steady_settings(&s));
    for _ in 0..20 {
        solver.iterate().unwrap();
    }
    let ni = disc.ni();
    let u = solver.state();
    let symmetric: Vec<[f64; 4]> = (0..u.len())
        .map(|k| {
            let (i, j) = (k % ni, k / ni);
            let m = mirror(&u[j * ni + ni - 1 - i]);
            std::array::from_fn(|c| 0.5 * (u[k][c] + m[c]))
        })
        .collect();
    let mut ws = disc.workspace();
    let mut res = vec![[0.0; 4]; u.len()];
    disc.residual(&symmetric, &fs, &mut ws, &mut res);
    // Round-off of face fluxes of order one (pressure times face length at the far field).
    let tolerance = 1e-14;
    for k in 0..res.len() {
        let (i, j) = (k % ni, k / ni);
        let m = mirror(&res[j * ni + ni - 1 - i]);
        for c in 0..4 {
            let (a, b) = (res[k][c], m[c]);
            assert!(
                (a - b).abs() < tolerance,
                "cell ({i}, {j}), {c}: {a:e} vs {b:e}"
            );
        }
    }
    let coefficients = ws.coefficients;
    assert!(coefficients.cl.abs() < 1e-13, "Cl = {:e}", coefficients.cl);
    assert!(coefficients.cm.abs() < 1e-13, "Cm = {:e}", coefficients.cm);
}

/// The converged flows at opposite incidences are mirror images: opposite lift and moment,
/// equal drag, and zero lift at zero incidence, to the level the residual was converged to
/// (9 orders; the Gauss-Seidel sweeps are not symmetric, so the iterates are mirror images
/// only in the limit).
#[test]
fn opposite_incidences_give_opposite_lift() {
    let (zero, _) = converge(&coarse(&["flow.alpha_deg=0"]));
    assert!(zero.cl.abs() < 1e-6, "Cl(0) = {:e}", zero.cl);
    assert!(zero.cm.abs() < 1e-6, "Cm(0) = {:e}", zero.cm);
    let (up, _) = converge(&coarse(&["flow.alpha_deg=2"]));
    let (down, _) = converge(&coarse(&["flow.alpha_deg=-2"]));
    assert!(up.cl > 0.1);
    assert!((up.cl + down.cl).abs() < 1e-6, "{up:?} {down:?}");
    assert!((up.cm + down.cm).abs() < 1e-6, "{up:?} {down:?}");
    assert!((up.cd - down.cd).abs() < 1e-7, "{up:?} {down:?}");
}

/// Grid convergence at M = 0.5, alpha = 1.25 deg on three grids refined by 2: the lift
/// converges monotonically at an order between 1 and 3 (second-order scheme, reduced near the
/// sharp trailing edge and by the limiter at the suction peak), and the spurious drag of the
/// inviscid subsonic flow falls towards zero at an order of at least 1.5.
#[test]
fn lift_and_spurious_drag_converge_with_the_grid() {
    let results: Vec<ForceCoefficients<f64>> = [(48, 16), (96, 32), (192, 64)]
        .iter()
        .map(|&(ni, nj)| {
            let mut o = grid_overrides(ni, nj);
            o.push("solver.residual_drop_orders=9".into());
            let refs: Vec<&str> = o.iter().map(String::as_str).collect();
            converge(&scenario(&refs)).0
        })
        .collect();
    let order = |f: [f64; 3]| ((f[0] - f[1]) / (f[1] - f[2])).log2();
    let cl = [results[0].cl, results[1].cl, results[2].cl];
    let cd = [results[0].cd, results[1].cd, results[2].cd];
    let p_cl = order(cl);
    let p_cd = (cd[1] / cd[2]).log2();
    println!("Cl {cl:?}: observed order {p_cl:.2}; Cd {cd:?}: order {p_cd:.2}");
    assert!(
        (cl[0] - cl[1]).signum() == (cl[1] - cl[2]).signum(),
        "monotone: {cl:?}"
    );
    assert!((1.0..=3.0).contains(&p_cl), "Cl order {p_cl}");
    assert!(cd.iter().all(|&d| d > 0.0), "drag positive: {cd:?}");
    assert!(p_cd >= 1.5, "Cd order {p_cd}");
}

/// Validation against Vassberg and Jameson (2010): grid-converged Cl = 0.179784 at M = 0.5,
/// alpha = 1.25 deg for the sharp section at chord 1.00893 (reference length 1), that is our
/// unit-chord Cl times 1.00893. Two fine grids and their Richardson extrapolation must come
/// within 1 %.
#[test]
#[ignore = "validation run: minutes on two cores"]
fn published_lift_is_approached_on_fine_grids() {
    const PUBLISHED: f64 = 0.179784;
    const CHORD: f64 = 1.008930411365;
    let cls: Vec<f64> = [(300, 100), (600, 200)]
        .iter()
        .map(|&(ni, nj)| {
            let o = grid_overrides(ni, nj);
            let refs: Vec<&str> = o.iter().map(String::as_str).collect();
            converge(&scenario(&refs)).0.cl * CHORD
        })
        .collect();
    let extrapolated = cls[1] + (cls[1] - cls[0]) / 3.0;
    for (name, cl) in [
        ("300x100", cls[0]),
        ("600x200", cls[1]),
        ("extrapolated", extrapolated),
    ] {
        let error = (cl - PUBLISHED) / PUBLISHED * 100.0;
        println!("{name}: Cl = {cl:.6} ({error:+.2} % from {PUBLISHED})");
    }
    assert!(((cls[1] - PUBLISHED) / PUBLISHED).abs() < 0.01);
    assert!(((extrapolated - PUBLISHED) / PUBLISHED).abs() < 0.01);
}

/// A Newton step with one Krylov vector, preconditioned by the sweep alone, cannot converge
/// the coarse case: two stalls lower the largest CFL number from 5000 to 50 (5.4 orders then,
/// measured), and the third stops the iteration 50 iterations after its last gain of 0.1
/// orders, naming the linear solve, instead of running to the iteration limit. With two
/// vectors the same case converges, so the rule does not stop slow progress. (With the
/// default V-cycle one vector converges it.)
#[test]
fn a_stalled_steady_iteration_stops_and_says_why() {
    use aerosens::time::Stop;
    let solve = |krylov: usize| {
        let s = scenario(&[
            "grid.ni=48",
            "grid.nj=16",
            "flow.alpha_deg=5.0",
            "solver.coarse_levels=0",
            &format!("solver.krylov_dimension={krylov}"),
        ]);
        let grid = build_grid(&s).expect("grid");
        let fs = Kinematics::steady(s.flow.mach, s.flow.alpha_deg.to_radians());
        let mut solver =
            SteadySolver::new(build_discretisation(&s, &grid), fs, steady_settings(&s));
        solver.converge(|_| {}).expect("no divergence")
    };
    let stalled = solve(1);
    let Stop::Stalled {
        since,
        best_drop_orders,
        krylov_capped,
    } = stalled.stop
    else {
        panic!("expected a stall, got {:?}", stalled.stop);
    };
    assert_eq!(stalled.last.iteration, since + 50);
    assert_eq!(stalled.last.cfl, 50.0);
    assert!(best_drop_orders < 6.0, "{best_drop_orders}");
    assert!(krylov_capped);
    assert!(stalled.shortfall().contains("solver.krylov_dimension"));
    assert!(solve(2).converged());
}

/// A Newton iteration that limit-cycles at the largest CFL number: M = 0.2, alpha = 0 on
/// the reference grid (300 x 100), where the density residual bounced between 4.7 and 3.7
/// orders at CFL 5000 until the stall rule stopped it at iteration 63, NOT converged; the
/// same start converges at CFL 500 (docs/results.md 5.8). The stall now lowers the largest
/// CFL number tenfold and the run converges, to the symmetric flow.
#[test]
fn a_limit_cycle_at_the_largest_cfl_number_is_damped_by_a_smaller_one() {
    let s = scenario(&["flow.mach=0.2", "flow.alpha_deg=0.0"]);
    let grid = build_grid(&s).expect("grid");
    let fs = Kinematics::steady(s.flow.mach, 0.0);
    let mut solver = SteadySolver::new(build_discretisation(&s, &grid), fs, steady_settings(&s));
    let run = solver.converge(|_| {}).expect("no divergence");
    assert!(run.converged(), "{:?}", run.stop);
    assert_eq!(run.last.cfl, 500.0, "the first back-off's CFL number");
    assert!(
        run.last.coefficients.cl.abs() < 1e-6,
        "{}",
        run.last.coefficients.cl
    );
}

/// The transonic AGARD case, M = 0.8 at 1.25 deg, on 128 x 40: a shock on each side. The
/// undamped Newton step diverged there at iteration 24 with a negative pressure; with the
/// positivity damping (docs/numerics.md section 3) the iteration cuts its CFL where the
/// shock forms and then converges 10 orders. The lift with the default HLL flux is 6 % above
/// the published 256 x 256 value (measured 0.3776 for the unit chord, 0.3810 for the unscaled
/// section), and this is not the grid's doing: HLL's missing contact wave is, as the test of
/// HLLEM on 128 x 128 below shows (1.3 % above with the same start).
#[test]
fn the_transonic_case_converges_through_the_shock_formation() {
    let s = scenario(&["flow.mach=0.8", "grid.ni=128", "grid.nj=40"]);
    let grid = build_grid(&s).expect("grid");
    let fs = Kinematics::steady(s.flow.mach, s.flow.alpha_deg.to_radians());
    let mut solver = SteadySolver::new(build_discretisation(&s, &grid), fs, steady_settings(&s));
    let mut cfl = Vec::new();
    let convergence = solver
        .converge(|report| cfl.push(report.cfl))
        .expect("no divergence");
    assert!(convergence.converged(), "{:?}", convergence.stop);
    let cuts = cfl.windows(2).filter(|w| w[1] < w[0]).count();
    assert!(cuts > 0, "the CFL was never cut: {cfl:?}");
    // The unit-chord section's lift times its chord ratio is the unscaled section's.
    let cl = convergence.last.coefficients.cl * 1.00893;
    let published = 0.35907;
    println!(
        "Cl {cl:.5} (unscaled section), {cuts} CFL cuts in {} iterations",
        cfl.len()
    );
    assert!((cl / published - 1.0).abs() < 0.1, "Cl {cl}");
}

/// Runs `s` from the free stream to its residual drop and returns every iteration's report.
fn reports_of(s: &Scenario) -> Vec<aerosens::time::IterationReport> {
    let grid = build_grid(s).expect("grid");
    let fs = Kinematics::steady(s.flow.mach, s.flow.alpha_deg.to_radians());
    let mut solver = SteadySolver::new(build_discretisation(s, &grid), fs, steady_settings(s));
    let mut reports = Vec::new();
    let convergence = solver
        .converge(|report| reports.push(*report))
        .expect("no divergence");
    assert!(convergence.converged(), "{:?}", convergence.stop);
    reports
}

/// The transonic case on a 128 x 128 O-grid with the far field at 150 chords, as in
/// Vassberg and Jameson's study. HLL has no contact wave: it diffuses the slip line that the
/// trailing edge sheds behind the upper shock (entropy 0.0143 and 0.0060 in the two cells
/// across the wake at 300 x 100, against 0.0218 and 0.0030 with HLLC) and with it the
/// Kutta condition (a trailing-edge Cp jump of 0.051 against 0.013), which moves both shocks
/// and puts the lift 8-10 % above the published values on every grid (128 x 128 and 256 x 256). HLLEM restores the
/// entropy and shear waves; its lift here is 1.3 % above the published 256 x 256 value
/// (measured 0.36361 for the unscaled section), so a 2 % bound fails for the HLL error.
#[test]
fn the_transonic_lift_with_the_contact_restored_meets_the_published_value() {
    let mut o = vec!["flow.mach=0.8", "grid.ni=128", "grid.nj=128"];
    o.push("grid.far_field_radius=150");
    o.push("solver.flux=hllem");
    let reports = reports_of(&scenario(&o));
    let cl = reports.last().expect("reports").coefficients.cl * 1.00893;
    let published = 0.35907;
    println!(
        "Cl {cl:.5} (unscaled section) in {} iterations",
        reports.len()
    );
    assert!((cl / published - 1.0).abs() < 0.02, "Cl {cl}");
}

/// On the same grid with HLL the start diverged at iteration 10: a non-finite residual where
/// the shock forms, after the CFL number had grown to 2187 by the default factor 3. The
/// positivity damping bounded the new pressure by its chord to the full Newton step, which
/// bounds nothing where that step's density is negative; bounded on the density-safe step
/// instead, the damped step keeps the state physical, the damping cuts the CFL number, and
/// the start converges (in 29 iterations).
#[test]
fn the_start_converges_through_the_shock_formation_on_a_150_chord_far_field() {
    let o = [
        "flow.mach=0.8",
        "grid.ni=128",
        "grid.nj=128",
        "grid.far_field_radius=150",
    ];
    let reports = reports_of(&scenario(&o));
    let cuts = reports.windows(2).filter(|w| w[1].cfl < w[0].cfl).count();
    assert!(cuts > 0, "the CFL was never cut");
}

/// A first-order phase that meets the residual drop by itself does not end the run: at
/// M = 0.8 on 64 x 64 cells the first-order flow falls to round-off (15 orders) within 40
/// iterations, and its lift is 42 % below the second-order one. The run goes on to the second-order
/// solution, the same as without the phase.
#[test]
fn a_first_order_phase_never_ends_a_run_as_converged() {
    let base = [
        "flow.mach=0.8",
        "grid.ni=64",
        "grid.nj=64",
        "grid.far_field_radius=150",
    ];
    let plain = reports_of(&scenario(&base));
    let mut with_phase = base.to_vec();
    with_phase.push("solver.first_order_iterations=40");
    let phased = reports_of(&scenario(&with_phase));
    let last = phased.last().expect("reports");
    assert!(last.iteration > 40, "stopped at {}", last.iteration);
    let cl = plain.last().expect("reports").coefficients.cl;
    assert!(
        (last.coefficients.cl - cl).abs() < 1e-6 * cl.abs(),
        "{} against {cl}",
        last.coefficients.cl
    );
}

/// The transonic scenario of Vassberg and Jameson's grid study on the square family,
/// `scenarios/naca0012_transonic_square.toml`.
const TRANSONIC_SQUARE: &str = include_str!("../scenarios/naca0012_transonic_square.toml");

/// Vassberg and Jameson's transonic case (M = 0.8, alpha = 1.25 deg) on their grid family,
/// the conformal O-grids of 32, 64 and 128 cells each way at 150 chords, each every other
/// line of the next: with the contact and shear waves restored the lift converges
/// monotonically, on these coarse grids at an order between one and two, and its
/// Richardson extrapolate lies within 3 % of their 2048 x 2048 value
/// (0.35459 for the unscaled section, our unit-chord lift times 1.00893). Measured: order
/// 1.22 (HLLC) and 1.25 (HLLEM), extrapolates 0.36244 and 0.36207, 2.2 % and 2.1 % above;
/// HLL's extrapolate is 0.36942, 4.2 % above. On 64 to 512 the same fluxes reach order
/// 2.2-2.5 and extrapolates 0.6 % above (docs/results.md 5.9).
#[test]
fn the_transonic_lift_converges_on_the_square_family_to_the_published_value() {
    const PUBLISHED_2048: f64 = 0.35459;
    for flux in ["hllc", "hllem"] {
        let cls: Vec<f64> = [32, 64, 128]
            .iter()
            .map(|n| {
                let grid = format!("grid.n={n}");
                let flux = format!("solver.flux={flux}");
                let overrides = [grid.as_str(), flux.as_str()];
                let s = Scenario::from_toml_str_with_overrides(
                    TRANSONIC_SQUARE,
                    "naca0012_transonic_square.toml",
                    &overrides,
                )
                .expect("valid test scenario");
                reports_of(&s).last().expect("reports").coefficients.cl * 1.00893
            })
            .collect();
        let study = aerosens::grid_convergence::estimate(&cls, 2.0);
        println!("{flux}: Cl {cls:?} (unscaled section), {study:?}");
        assert_eq!(
            study.behaviour,
            aerosens::grid_convergence::Behaviour::Monotone,
            "{flux}: {cls:?}"
        );
        let order = study.observed_order.expect("order");
        assert!((1.0..=2.0).contains(&order), "{flux}: order {order}");
        let limit = study.extrapolated.expect("extrapolate");
        assert!(
            (limit / PUBLISHED_2048 - 1.0).abs() < 0.03,
            "{flux}: extrapolate {limit}"
        );
    }
}
