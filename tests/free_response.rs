//! Free-response runs through the command line (issue 6): the coupled CFD free-pitch release
//! on a coarse grid decays at the frequency and damping its own loads imply, the coupled run
//! converges at second order under step refinement, sub-iterations converge, the typical
//! section shows both modes, and bad rigid-body input is exit status 2 naming file and key.

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{COARSE_GRID, assert_success, columns, summary};

/// What these tests set besides the coarse grid.
const COARSE_EXTRA: [&str; 2] = ["output.vtk=false", "solver.threads=1"];

/// Runs `scenario` on the coarse grid with `extra` overrides into `out`.
fn run(scenario: &str, out: &Path, extra: &[&str]) -> Output {
    common::run(
        scenario,
        out,
        COARSE_GRID.iter().chain(&COARSE_EXTRA).chain(extra),
    )
}

/// Identified mode `i`: frequency, its standard error, damping ratio, its standard error.
fn mode(s: &serde_json::Value, i: usize) -> [f64; 4] {
    let m = &s["modes"][i];
    [
        "frequency",
        "frequency_std",
        "damping_ratio",
        "damping_ratio_std",
    ]
    .map(|key| m[key].as_f64().unwrap_or_else(|| panic!("{key}: {s}")))
}

/// The rig of `models/free_pitch_rig.toml`: inertia, stiffness (solver units).
const RIG: (f64, f64) = (40.0, 0.169);

/// Released 1 deg above its rest angle, the rig oscillates and its own aerodynamics damp it:
/// every swing is smaller than the one before, and the frequency and damping ratio fitted to
/// the pitch history are those a quasi-steady moment regressed on the same run's `Cm`,
/// `theta` and `q` predicts (`K - q_inf Cm_alpha`, `C = -q_inf Cm_q c / (2 V)`), with a pitch
/// damping derivative of the sign and size thin-airfoil theory gives (`-pi/2` per `q c/(2V)`).
#[test]
fn free_pitch_release_decays_at_the_damping_of_its_own_loads() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("free_pitch");
    assert_success(&run(
        "scenarios/free_pitch.toml",
        &out,
        &["time.periods=4", "time.steps_per_period=32"],
    ));
    let s = summary(&out);
    let [omega, omega_std, zeta, zeta_std] = mode(&s, 0);
    println!("fitted omega = {omega:.6} +- {omega_std:.1e}, zeta = {zeta:.5} +- {zeta_std:.1e}");
    assert!(out.join("response.png").is_file());

    let h = columns(&out.join("history.csv"));
    for column in [
        "t",
        "theta_deg",
        "q",
        "h",
        "h_dot",
        "alpha_deg",
        "cl",
        "cm",
        "energy",
    ] {
        assert_eq!(h[column].len(), 1 + 4 * 32, "{column}");
    }
    // Swings about the fitted equilibrium, peak to peak, shrink every half cycle.
    let equilibrium = s["equilibrium_theta_deg"].as_f64().unwrap();
    let theta = &h["theta_deg"];
    let extremes: Vec<f64> = (1..theta.len() - 1)
        .filter(|&i| (theta[i] - theta[i - 1]) * (theta[i + 1] - theta[i]) <= 0.0)
        .map(|i| (theta[i] - equilibrium).abs())
        .collect();
    println!("swing amplitudes (deg): {extremes:.4?}");
    assert!(extremes.len() >= 7, "{extremes:?}");
    assert!(extremes.windows(2).all(|w| w[1] < w[0]), "{extremes:?}");

    // Quasi-steady regression Cm = c0 + Cm_alpha theta + Cm_q q c / (2V).
    let v = 0.5;
    let rows = theta.len();
    let a = nalgebra::DMatrix::from_fn(rows, 3, |r, c| match c {
        0 => 1.0,
        1 => h["theta_deg"][r].to_radians(),
        _ => h["q"][r] / (2.0 * v),
    });
    let b = nalgebra::DVector::from_column_slice(&h["cm"]);
    let x = a.svd(true, true).solve(&b, 1e-14).unwrap();
    let (cm_alpha, cm_q) = (x[1], x[2]);
    let q_inf = 0.5 * v * v;
    let (inertia, stiffness) = RIG;
    let k = stiffness - q_inf * cm_alpha;
    let c = -q_inf * cm_q / (2.0 * v);
    let omega_qs = (k / inertia).sqrt();
    let zeta_qs = c / (2.0 * (k * inertia).sqrt());
    println!(
        "regressed Cm_alpha = {cm_alpha:.4}, Cm_q = {cm_q:.4}: omega {omega_qs:.6}, zeta {zeta_qs:.5}"
    );
    assert!((-3.0..-1.0).contains(&cm_q), "Cm_q = {cm_q}");
    assert!(
        (omega / omega_qs - 1.0).abs() < 5e-3,
        "{omega} vs {omega_qs}"
    );
    assert!((zeta / zeta_qs - 1.0).abs() < 0.05, "{zeta} vs {zeta_qs}");
    assert!(omega_std < 1e-3 * omega && zeta_std < 0.02 * zeta, "{s}");
}

/// Coupling time accuracy with the CFD: the identified frequency and damping ratio change at
/// second order as the step is halved (BDF2 flow, predictor-corrector with linear load ramps,
/// Dop853 plant), inner iterations converged 6 orders so that they do not blur the order.
#[test]
fn coupled_cfd_frequency_and_damping_converge_at_second_order() {
    let dir = tempfile::tempdir().unwrap();
    let fits: Vec<[f64; 4]> = [16, 32, 64]
        .iter()
        .map(|n| {
            let out = dir.path().join(format!("n{n}"));
            let steps = format!("time.steps_per_period={n}");
            assert_success(&run(
                "scenarios/free_pitch.toml",
                &out,
                &[
                    "time.periods=2",
                    &steps,
                    "time.inner_drop_orders=6",
                    "time.inner_iterations=40",
                    "output.plots=false",
                ],
            ));
            mode(&summary(&out), 0)
        })
        .collect();
    for (what, i) in [("frequency", 0), ("damping ratio", 2)] {
        let changes: Vec<f64> = fits.windows(2).map(|f| (f[1][i] - f[0][i]).abs()).collect();
        let order = (changes[0] / changes[1]).log2();
        println!(
            "{what} at 16, 32, 64 steps per period: {:?}, changes {:.2e} and {:.2e}, order {order:.2}",
            fits.iter().map(|f| f[i]).collect::<Vec<_>>(),
            changes[0],
            changes[1]
        );
        assert!((1.7..2.6).contains(&order), "{what}: order {order}");
    }
}

/// Sub-iterations repeat the flow step from the corrected motion until pitch stops changing:
/// with the CFD they converge to 1e-10 rad within the limit on every step.
#[test]
fn sub_iterations_converge_with_the_cfd() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sub");
    assert_success(&run(
        "scenarios/free_pitch.toml",
        &out,
        &[
            "time.periods=0.5",
            "time.steps_per_period=16",
            "dynamics.sub_iterations=10",
            "dynamics.sub_iteration_tolerance=1e-10",
            "output.plots=false",
        ],
    ));
    let sub = &columns(&out.join("history.csv"))["sub_iterations"];
    println!("sub-iterations per step: {sub:?}");
    assert!(
        sub[1..].iter().all(|&k| (1.0..10.0).contains(&k)),
        "{sub:?}"
    );
}

/// The typical section released in pitch responds in both coupled modes; below its flutter
/// speed both are damped, and the aerodynamic coupling draws the two frequencies together
/// (the approach to coalescence at flutter).
#[test]
fn typical_section_shows_two_damped_modes_drawn_together() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pitch_plunge");
    assert_success(&run(
        "scenarios/pitch_plunge.toml",
        &out,
        &["time.periods=8", "time.steps_per_period=24"],
    ));
    let s = summary(&out);
    let wind_off: Vec<f64> = s["wind_off_frequencies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_f64().unwrap())
        .collect();
    let (low, high) = (mode(&s, 0), mode(&s, 1));
    println!("wind off {wind_off:?}; identified {low:?}, {high:?}");
    assert!(low[0] > wind_off[0] && high[0] < wind_off[1], "{s}");
    assert!((low[0] / wind_off[0] - 1.0).abs() < 0.2 && (high[0] / wind_off[1] - 1.0).abs() < 0.2);
    for m in [low, high] {
        assert!(m[2] > 3.0 * m[3] && m[2] < 0.2, "damping {m:?}");
    }
    let h = columns(&out.join("history.csv"));
    let largest_plunge = h["h"].iter().fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(
        largest_plunge > 1e-3,
        "the plunge mode is excited: {largest_plunge}"
    );
}

/// A rigid-body model with `line` replacing the line starting like it, written beside a
/// free-pitch scenario that uses it; returns the scenario path and the model path.
fn scenario_with_model(dir: &Path, kind: &str, replace: &str, line: &str) -> (String, String) {
    let source = match kind {
        "free_pitch" => "models/free_pitch_rig.toml",
        _ => "models/pitch_plunge_section.toml",
    };
    let text = std::fs::read_to_string(source).unwrap();
    let model: String = text
        .lines()
        .map(|l| if l.starts_with(replace) { line } else { l })
        .collect::<Vec<_>>()
        .join("\n");
    let model_path = dir.join("bad_model.toml");
    std::fs::write(&model_path, model).unwrap();
    let scenario_path = dir.join("release.toml");
    std::fs::write(
        &scenario_path,
        "[case]\nname = \"release\"\n[flow]\nmach = 0.5\nalpha_deg = 5.0\n\
         [dynamics]\nmodel = \"bad_model.toml\"\nrelease_pitch_deg = 1.0\n",
    )
    .unwrap();
    (
        scenario_path.to_str().unwrap().to_owned(),
        model_path.to_str().unwrap().to_owned(),
    )
}

fn assert_bad_input(output: &Output, names: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr: {stderr}");
    assert!(output.stdout.is_empty(), "nothing on stdout");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    for name in names {
        assert!(stderr.contains(name), "`{name}` not named: {stderr}");
    }
}

/// Inertia or mass out of its range, a non-positive stiffness, a damping ratio that is not
/// finite, stops that exclude the rest angle, an unknown key: exit status 2 from `run` (before any output) and
/// from `check`, one line naming the model file, the key and what is allowed.
#[test]
fn bad_rigid_body_models_are_bad_input() {
    let cases = [
        (
            "free_pitch",
            "inertia",
            "inertia = 0.0",
            vec!["inertia = 0", "[0.001, 1e6]"],
        ),
        (
            "free_pitch",
            "stiffness",
            "stiffness = -0.1",
            vec!["stiffness = -0.1", "> 0"],
        ),
        (
            "free_pitch",
            "damping_ratio",
            "damping_ratio = nan",
            vec!["damping_ratio = nan", "finite"],
        ),
        (
            "free_pitch",
            "stops_deg",
            "stops_deg = [6.0, 20.0]",
            vec!["stops_deg = 6", "rest angle"],
        ),
        (
            "free_pitch",
            "pivot",
            "pivot = [0.25, 0.0]\nmass = 3.0",
            vec!["mass"],
        ),
        (
            "pitch_plunge",
            "mass_ratio",
            "mass_ratio = 0.0",
            vec!["mass_ratio = 0", "[0.1, 100000]"],
        ),
        (
            "pitch_plunge",
            "damping_ratio_pitch",
            "damping_ratio_pitch = inf",
            vec!["damping_ratio_pitch = inf", "finite"],
        ),
        (
            "pitch_plunge",
            "static_unbalance",
            "static_unbalance = 0.6",
            vec!["static_unbalance = 0.6", "r_alpha"],
        ),
    ];
    for (kind, key, line, names) in cases {
        let dir = tempfile::tempdir().unwrap();
        let (scenario, model) = scenario_with_model(dir.path(), kind, key, line);
        let out = dir.path().join("out");
        let output = Command::new(env!("CARGO_BIN_EXE_aerosens"))
            .args(["run", &scenario, "--quiet", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let mut expected = names.clone();
        expected.push(&model);
        assert_bad_input(&output, &expected);
        assert!(!out.exists(), "{key}: nothing written");
        let check = Command::new(env!("CARGO_BIN_EXE_aerosens"))
            .args(["check", &scenario])
            .output()
            .unwrap();
        assert_bad_input(&check, &expected);
    }
}

/// A scenario whose `[dynamics]` does not fit: beside `[motion]`, with a time step of a
/// non-periodic motion, a plunge release for a rig without plunge, a pivot other than the
/// model's, a release beyond the stops, a missing model file.
#[test]
fn dynamics_that_do_not_fit_the_scenario_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let model = std::fs::canonicalize("models/free_pitch_rig.toml").unwrap();
    let base = format!(
        "[case]\nname = \"release\"\n[flow]\nmach = 0.5\nalpha_deg = 5.0\n\
         [dynamics]\nmodel = {:?}\n",
        model.to_str().unwrap()
    );
    let cases = [
        (
            format!("{base}[motion]\nkind = \"pitch\"\nalpha0_deg = 5\nalpha1_deg = 1\nk = 0.1\n"),
            vec!["motion", "[dynamics]"],
        ),
        (
            format!("{base}[time]\ndt = 0.5\n"),
            vec!["time.dt", "periods"],
        ),
        (
            format!("{base}release_plunge = 0.1\n"),
            vec!["release_plunge", "no plunge"],
        ),
        (
            format!("{base}[geometry]\npivot = [0.3, 0.0]\n"),
            vec!["geometry.pivot", "free_pitch_rig.toml"],
        ),
        (
            format!("{base}release_pitch_deg = 20.0\n"),
            vec!["release_pitch_deg = 20", "stops"],
        ),
        (
            base.replace("free_pitch_rig.toml", "no_such_rig.toml"),
            vec!["no_such_rig.toml", "cannot read"],
        ),
    ];
    for (text, names) in cases {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let output = Command::new(env!("CARGO_BIN_EXE_aerosens"))
            .args(["check"])
            .arg(&path)
            .output()
            .unwrap();
        assert_bad_input(&output, &names);
    }
}
