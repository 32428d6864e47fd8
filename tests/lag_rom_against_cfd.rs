//! The lag-state model against the nonlinear CFD it was not fitted to (`aerosens model
//! replay`): a model built from a coarse frequency-response run flies the motion of a forced
//! pitching run of the same grid, and its loads are compared with the CFD's, step by step,
//! from the steady start on.
//!
//! The lag model is a continuous-time model; the CFD steps BDF2. So the difference must fall
//! at second order in the time step to the level of the fit and of the motion's nonlinearity,
//! while the quasi-steady Taylor limit of the same model stays off by tens of percent
//! (docs/rom.md).

mod common;

use std::path::Path;

use common::{aerosens, assert_bad_input, assert_success, run};

const GRID: [&str; 2] = ["grid.ni=48", "grid.nj=16"];

/// The replay's RMS error of Cl and Cm in percent of the CFD peak-to-peak.
fn replay(model: &Path, history: &Path, out: &Path, kind: &str) -> [f64; 2] {
    let output = aerosens(&[
        "model",
        "replay",
        model.to_str().unwrap(),
        "--history",
        history.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--rom-kind",
        kind,
    ]);
    assert_success(&output);
    let text = std::fs::read_to_string(out.join("replay.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let pct = |c: &str| json["error"][c]["rms_pct"].as_f64().unwrap();
    [pct("cl"), pct("cm")]
}

/// `aerosens model build RUN --out MODEL` about the quarter chord; returns `model`.
fn build_model(run: &Path, model: &Path) -> std::path::PathBuf {
    assert_success(&aerosens(&[
        "model",
        "build",
        run.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
        "--pivot",
        "0.25,0",
    ]));
    model.to_path_buf()
}

#[test]
fn the_lag_model_flies_a_forced_pitching_run_to_the_cfd_time_step_error() {
    let dir = tempfile::tempdir().unwrap();
    let frequency = dir.path().join("frequency");
    let mut sets: Vec<String> = GRID.iter().map(|s| s.to_string()).collect();
    sets.push("frequency_response.k=[0.005, 0.01, 0.02, 0.04, 0.08, 0.15, 0.3, 0.5]".into());
    sets.push("output.plots=false".into());
    assert_success(&run("scenarios/paper_frequency.toml", &frequency, &sets));
    let model = build_model(&frequency, &dir.path().join("lag.toml"));

    let mut errors = Vec::new();
    for steps in [32, 64, 128] {
        let cfd = dir.path().join(format!("pitch_{steps}"));
        let mut sets: Vec<String> = GRID.iter().map(|s| s.to_string()).collect();
        sets.extend([
            format!("time.steps_per_period={steps}"),
            "time.periods=3".into(),
            "sensitivities.enabled=false".into(),
            "sensitivities.plunge_cross_check=false".into(),
            "output.plots=false".into(),
        ]);
        assert_success(&run("scenarios/paper_k0814.toml", &cfd, &sets));
        let history = cfd.join("history.csv");
        let lag = replay(
            &model,
            &history,
            &dir.path().join(format!("lag_{steps}")),
            "lag",
        );
        let taylor = replay(
            &model,
            &history,
            &dir.path().join(format!("tay_{steps}")),
            "taylor",
        );
        errors.push((steps, lag, taylor));
    }
    eprintln!("steps, lag [Cl, Cm] %, Taylor [Cl, Cm] %: {errors:?}");
    // Measured: Cl 2.35, 0.60, 0.19 %; Cm 1.70, 0.58, 0.49 %; the Taylor limit 48 % and 30 %.
    let cl: Vec<f64> = errors.iter().map(|e| e.1[0]).collect();
    assert!(
        cl[0] / cl[1] > 3.0,
        "Cl error falls at second order: {cl:?}"
    );
    let [cl_fine, cm_fine] = errors[2].1;
    assert!(cl_fine < 0.5 && cm_fine < 1.0, "{:?}", errors[2]);
    for (_, lag, taylor) in &errors {
        assert!(taylor[0] > 10.0 * lag[0] && taylor[1] > 10.0 * lag[1].max(0.5));
    }
}

#[test]
fn a_replay_needs_a_history_with_the_motion_columns() {
    let dir = tempfile::tempdir().unwrap();
    let history = dir.path().join("history.csv");
    std::fs::write(
        &history,
        "t,alpha_deg,cl,cd,cm\n0,5,0.7,0,0\n1,5,0.7,0,0\n2,5,0.7,0,0\n",
    )
    .unwrap();
    let output = aerosens(&[
        "model",
        "replay",
        "models/paper_k0814.toml",
        "--history",
        history.to_str().unwrap(),
        "--out",
        dir.path().join("out").to_str().unwrap(),
    ]);
    assert_bad_input(&output, &["history.csv", "alpha_dot"]);
}

/// A history outside the model's `[validity]` (29 deg against the model's [4.8, 5.2], which
/// replayed without a word) is flown, with one warning line naming the angle and the range;
/// one inside it gives none.
#[test]
fn a_replay_outside_the_models_validity_warns() {
    let dir = tempfile::tempdir().unwrap();
    for (alpha, warned) in [("29", true), ("5", false)] {
        let history = dir.path().join(format!("history_{alpha}.csv"));
        let rows: Vec<String> = (0..4)
            .map(|t| format!("{t},{alpha},0,0,0.7,0.01,0"))
            .collect();
        let text = format!("t,alpha_deg,alpha_dot,q,cl,cd,cm\n{}\n", rows.join("\n"));
        std::fs::write(&history, text).unwrap();
        let out = dir.path().join(format!("out_{alpha}"));
        let output = aerosens(&[
            "model",
            "replay",
            "models/paper_k0814.toml",
            "--history",
            history.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_success(&output);
        let stderr = String::from_utf8_lossy(&output.stderr);
        if warned {
            assert_eq!(stderr.lines().count(), 1, "{stderr}");
            for name in [
                "warning: ",
                "angle of attack reaches 29 deg",
                "validity.alpha_deg_range [4.8, 5.2]",
                "paper_k0814.toml",
            ] {
                assert!(stderr.contains(name), "`{name}` not named: {stderr}");
            }
        } else {
            assert!(stderr.is_empty(), "{stderr}");
        }
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("replay.json")).unwrap())
                .unwrap();
        assert_eq!(json["outside_validity"].is_string(), warned, "{json}");
    }
}

/// The steady flow at `alphas` (degrees) of the coarse reference case, as a frequency-response
/// run's static curve: `(alpha_deg, cl, cm)`.
fn steady_points(out: &Path, k: &str, alphas: &str) -> Vec<[f64; 3]> {
    let mut sets: Vec<String> = GRID.iter().map(|s| s.to_string()).collect();
    sets.extend([
        format!("frequency_response.k={k}"),
        format!("frequency_response.static_alpha_deg={alphas}"),
        "frequency_response.taylor=false".into(),
        "output.plots=false".into(),
    ]);
    assert_success(&run("scenarios/paper_frequency.toml", out, &sets));
    let summary = common::summary(out);
    summary["static_curve"]
        .as_array()
        .expect("the run lists its steady points")
        .iter()
        .map(|p| {
            let get = |key: &str| p[key].as_f64().unwrap();
            assert_eq!(p["converged"], true, "{p}");
            [get("alpha_deg"), get("cl"), get("cm")]
        })
        .collect()
}

/// A model built with steady points half a degree either side of its reference predicts the
/// steady CFD at angles between them (a second run's points, not in the fit) far better than
/// the linear model: the static curve carries the steady nonlinearity of the supersonic
/// pocket, and leaves the slope at the reference, the linear dynamics, alone.
#[test]
fn the_static_curve_carries_the_steady_nonlinearity_between_its_points() {
    use aerosens::kinematics::Kinematics;
    use aerosens::rom::{LagRom, ModelFile};

    let dir = tempfile::tempdir().unwrap();
    let fitted = dir.path().join("fitted");
    steady_points(
        &fitted,
        "[0.005, 0.01, 0.02, 0.04, 0.08, 0.15, 0.3, 0.5]",
        "[4.5, 5.5]",
    );
    let model = build_model(&fitted, &dir.path().join("lag.toml"));
    let checks = steady_points(&dir.path().join("checks"), "[0.1]", "[4.75, 5.25, 5.4]");
    let file = ModelFile::load(&model).unwrap();
    assert_eq!(file.validity.alpha_deg_range, [4.5, 5.5]);
    let curved = file.lag_model().unwrap();
    let mut linear = curved.clone();
    linear.static_remainder = [[0.0; 2]; 3];
    let mut misses = Vec::new();
    for [alpha_deg, cl, cm] in checks {
        let at = |m: &aerosens::rom::LagModel| {
            let c = LagRom::at_rest(m.clone(), &Kinematics::steady(0.5, alpha_deg.to_radians()))
                .coefficients();
            [(c.cl - cl).abs(), (c.cm - cm).abs()]
        };
        misses.push((alpha_deg, at(&curved), at(&linear)));
    }
    eprintln!("alpha, |curved - CFD| [Cl, Cm], |linear - CFD| [Cl, Cm]: {misses:?}");
    for (alpha_deg, curved, linear) in &misses {
        for i in 0..2 {
            assert!(
                curved[i] < 0.2 * linear[i],
                "alpha {alpha_deg}: {curved:?} against the linear {linear:?}"
            );
        }
    }
}

/// The shipped model of the reference grid (`models/naca0012_m05_a5_lag.toml`, 300 x 100)
/// against CFD runs of the same grid it was not fitted to (tests/data/reference_grid), within
/// the goals of docs/rom.md: 1 % of the peak-to-peak for the forced pitch and plunge, 2 % for
/// the ramp. Its Cm in plunge at k = 0.0814 needs the static remainder of the effective angle:
/// of the geometric angle it misses by 1.47 % (docs/results.md section 3).
#[test]
fn the_shipped_lag_model_flies_the_reference_grid_cfd_within_the_goals() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = root.join("models/naca0012_m05_a5_lag.toml");
    let dir = tempfile::tempdir().unwrap();
    let mut errors = Vec::new();
    for (run, goal) in [
        ("pitch_k0814", 1.0),
        ("plunge_k0814", 1.0),
        ("pitch_k0407", 1.0),
        ("plunge_k0407", 1.0),
        ("ramp", 2.0),
    ] {
        let history = root.join(format!("tests/data/reference_grid/{run}.csv"));
        let error = replay(&model, &history, &dir.path().join(run), "lag");
        errors.push((run, error, goal));
    }
    eprintln!("run, lag [Cl, Cm] % of the CFD peak-to-peak, goal %: {errors:?}");
    // Measured: Cl 0.34, 0.28, 0.24, 0.21, 0.75 %; Cm 0.53, 0.95, 0.33, 0.55, 0.43 %.
    for (run, [cl, cm], goal) in errors {
        assert!(cl < goal && cm < goal, "{run}: Cl {cl} %, Cm {cm} %");
    }
}
