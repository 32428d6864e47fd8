//! Unsteady runs through the command line: a coarse forced-pitching case of the reference
//! scenario, its periodicity, restarts, and bad motion input.

use std::path::Path;
use std::process::{Command, Output, Stdio};

mod common;
use common::{COARSE_GRID, assert_success, summary};

/// What these tests set besides the coarse grid: the step; the plunge cross-check only where
/// it is tested.
const COARSE_EXTRA: [&str; 2] = [
    "time.steps_per_period=16",
    "sensitivities.plunge_cross_check=false",
];

fn command(out: &Path, extra: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aerosens"));
    cmd.args(["run", "scenarios/paper_k0814.toml", "--quiet", "--out"])
        .arg(out);
    for set in COARSE_GRID.iter().chain(&COARSE_EXTRA).chain(extra) {
        cmd.args(["--set", set]);
    }
    cmd
}

fn run(out: &Path, extra: &[&str]) -> Output {
    command(out, extra).output().expect("the binary runs")
}

/// Forced pitching from the steady pull-up at the initial pitch rate settles into periodic
/// loops: the cycle-to-cycle change of the Cl amplitude falls from cycle to cycle and is small
/// by the third, and the loop is a lag loop of the size `Cl_alpha alpha1` predicts.
#[test]
fn forced_pitching_becomes_periodic() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pitch");
    assert_success(&run(&out, &["time.periods=4"]));
    let s = summary(&out);
    let changes: Vec<f64> = s["cl_cycle_changes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["amplitude_change_percent"].as_f64().unwrap().abs())
        .collect();
    println!("Cl amplitude changes per cycle (%): {changes:?}");
    assert_eq!(changes.len(), 3);
    assert!(changes[2] < changes[0], "{changes:?}");
    assert!(changes[2] < 1.0, "{changes:?}");
    // Quasi-steady amplitude: Cl_alpha (about 8 per radian) times 0.2 deg is 0.028.
    let amplitude = s["cl_amplitude"].as_f64().unwrap();
    assert!(
        (0.01..0.05).contains(&amplitude),
        "Cl amplitude {amplitude}"
    );
    for key in [
        "cl_mean",
        "cl_phase_deg",
        "cm_mean",
        "cm_amplitude",
        "wall_seconds",
    ] {
        assert!(s[key].is_number(), "{key}");
    }
    assert!(out.join("loops.png").is_file());
    let rows = std::fs::read_to_string(out.join("history.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 1 + 4 * 16, "header, start and 64 steps");

    // The scenario has the sensitivities on: every derivative's last-cycle statistics, the
    // per-step table and the loops.
    for c in ["cl", "cd", "cm"] {
        for g in ["alpha", "alphadot", "alphaddot", "q", "qdot"] {
            for stat in ["mean", "min", "max", "cycle_change", "cycle_change_pct"] {
                let key = format!("{c}_{g}_{stat}");
                assert!(s[&key].is_number(), "{key}: {}", s[&key]);
            }
            let (lo, mean, hi) = (
                s[format!("{c}_{g}_min")].as_f64().unwrap(),
                s[format!("{c}_{g}_mean")].as_f64().unwrap(),
                s[format!("{c}_{g}_max")].as_f64().unwrap(),
            );
            assert!(lo <= mean && mean <= hi, "{c}_{g}: {lo} {mean} {hi}");
        }
    }
    // Signs of the thin-airfoil guide (docs/design.md section 5.3).
    let d = |k: &str| s[k].as_f64().unwrap();
    println!(
        "Cl_alpha {:.3}, Cl_q {:.3}, Cm_q {:.3}, Cm_q + Cm_alphadot {:.3}",
        d("cl_alpha_mean"),
        d("cl_q_mean"),
        d("cm_q_mean"),
        d("cm_q_mean") + d("cm_alphadot_mean")
    );
    assert!(d("cl_alpha_mean") > 0.0 && d("cl_q_mean") > 0.0);
    assert!(d("cm_q_mean") < 0.0 && d("cm_q_mean") + d("cm_alphadot_mean") < 0.0);
    let derivatives = std::fs::read_to_string(out.join("derivatives.csv")).unwrap();
    assert_eq!(derivatives.lines().count(), 1 + 1 + 4 * 16);
    assert!(derivatives.starts_with("step,t,s,alpha_deg,cl,cm,cl_alpha,cl_alphadot,"));
    assert!(out.join("derivatives_cl.png").is_file() && out.join("derivatives_cm.png").is_file());
}

/// A run continued from its checkpoint with more periods repeats the uninterrupted run
/// exactly, and a run killed mid-way and resumed does too.
#[test]
fn resumed_runs_repeat_uninterrupted_ones() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    assert_success(&run(&whole, &["time.periods=2", "time.checkpoint_every=8"]));
    let reference = std::fs::read_to_string(whole.join("history.csv")).unwrap();
    let reference_derivatives = std::fs::read_to_string(whole.join("derivatives.csv")).unwrap();

    let extended = dir.path().join("extended");
    assert_success(&run(
        &extended,
        &["time.periods=1", "time.checkpoint_every=8"],
    ));
    let mut resume = command(&extended, &["time.periods=2", "time.checkpoint_every=8"]);
    assert_success(&resume.arg("--resume").output().unwrap());
    assert_eq!(
        std::fs::read_to_string(extended.join("history.csv")).unwrap(),
        reference
    );
    assert_eq!(
        std::fs::read_to_string(extended.join("derivatives.csv")).unwrap(),
        reference_derivatives
    );

    let killed = dir.path().join("killed");
    let mut child = command(&killed, &["time.periods=2", "time.checkpoint_every=8"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = killed.join("checkpoint.bin");
    while !checkpoint.exists() && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().ok();
    child.wait().unwrap();
    let mut resume = command(&killed, &["time.periods=2", "time.checkpoint_every=8"]);
    assert_success(&resume.arg("--resume").output().unwrap());
    assert_eq!(
        std::fs::read_to_string(killed.join("history.csv")).unwrap(),
        reference
    );
    assert_eq!(
        std::fs::read_to_string(killed.join("derivatives.csv")).unwrap(),
        reference_derivatives
    );
}

/// A checkpoint of another scenario is refused as bad input.
#[test]
fn resume_refuses_another_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    assert_success(&run(&out, &["time.periods=0.5", "time.checkpoint_every=4"]));
    let mut other = command(&out, &["time.periods=1", "motion.alpha1_deg=0.3"]);
    let output = other.arg("--resume").output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("checkpoint.bin") && stderr.contains("another scenario"),
        "{stderr}"
    );
}

/// A prescribed history that is not sorted in time is bad input: exit status 2, the file and
/// the row named.
#[test]
fn unsorted_history_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("motion.csv");
    std::fs::write(&csv, "t,alpha_deg,theta_deg\n0,5,5\n2,5.1,5.1\n1,5.2,5.2\n").unwrap();
    let scenario = dir.path().join("history.toml");
    std::fs::write(
        &scenario,
        "[case]\nname = \"h\"\n[flow]\nmach = 0.5\nalpha_deg = 5\n\
         [motion]\nkind = \"history\"\nfile = \"motion.csv\"\n[time]\ndt = 0.5\n",
    )
    .unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_aerosens"))
        .args(["run", "--quiet", "--out"])
        .arg(dir.path().join("out"))
        .arg(&scenario)
        .args(COARSE_GRID.iter().flat_map(|s| ["--set", s]))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("motion.csv"), "{stderr}");
}

/// The method's own verification on the coarse grid (32 steps a period, 3 periods). At
/// k = 0.0814 the loads rebuilt from the derivative histories miss the CFD by 17 % (Cl) and
/// 8 % (Cm) RMS of the peak-to-peak change, and the plunge predicted from the pitching
/// derivatives by 18 % and 11 %: about as well as the pitching itself, so `alpha_dot` and `q`
/// are separated as far as the model reaches. What limits the model is the truncation of its
/// Taylor series in the rates: at k / 4 the error of the rebuilt Cl falls to 0.8 %, a factor
/// of 22 (measured; the next terms of the series carry k^2 and k^3). Bounds: the measured
/// values with a margin of a fifth.
#[test]
fn derivatives_rebuild_the_loads_up_to_the_truncation_of_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let pct = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{k}"));
    let base = ["time.steps_per_period=32", "time.periods=3"];
    let out = dir.path().join("k0814");
    let mut extra = base.to_vec();
    extra.push("sensitivities.plunge_cross_check=true");
    assert_success(&run(&out, &extra));
    let s = summary(&out);
    let (recon_cl, recon_cm) = (pct(&s, "recon_cl_rms_pct"), pct(&s, "recon_cm_rms_pct"));
    let (plunge_cl, plunge_cm) = (pct(&s, "plunge_cl_rms_pct"), pct(&s, "plunge_cm_rms_pct"));
    println!(
        "k = 0.0814: rebuilt Cl {recon_cl:.2} %, Cm {recon_cm:.2} %; plunge Cl {plunge_cl:.2} %, Cm {plunge_cm:.2} %"
    );
    assert!(recon_cl < 20.0 && recon_cm < 10.0);
    assert!(plunge_cl < 21.0 && plunge_cm < 13.0);
    for file in [
        "reconstruction.csv",
        "reconstruction.png",
        "plunge_prediction.csv",
        "plunge/history.csv",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }

    let slow = dir.path().join("k0204");
    let mut extra = base.to_vec();
    extra.push("motion.k=0.02035");
    assert_success(&run(&slow, &extra));
    let slow_cl = pct(&summary(&slow), "recon_cl_rms_pct");
    println!(
        "k = 0.0204: rebuilt Cl {slow_cl:.2} % (ratio {:.1})",
        recon_cl / slow_cl
    );
    assert!(slow_cl < 1.0 && recon_cl / slow_cl > 16.0);
}

/// `aerosens run` without a scenario runs the embedded default, the coarse reference case, and
/// writes every output and figure of the method's verification (here on a smaller grid and
/// fewer steps, which only makes the numbers coarser).
#[test]
fn embedded_default_writes_the_whole_verification() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("default");
    let output = Command::new(env!("CARGO_BIN_EXE_aerosens"))
        .args(["run", "--out"])
        .arg(&out)
        .args(
            [
                "grid.ni=32",
                "grid.nj=12",
                "time.periods=2",
                "time.steps_per_period=16",
            ]
            .iter()
            .flat_map(|s| ["--set", s]),
        )
        .output()
        .unwrap();
    assert_success(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    for printed in [
        "rebuilt from the derivatives",
        "linear model",
        "plunge predicted",
        "frequency-domain model at the motion's k",
        "plunge predicted in the frequency domain",
        "the same with the static curve",
        "beyond any linear model",
    ] {
        assert!(stdout.contains(printed), "`{printed}` not in\n{stdout}");
    }
    for file in [
        "history.csv",
        "derivatives.csv",
        "loops.png",
        "derivatives_cl.png",
        "derivatives_cm.png",
        "reconstruction.csv",
        "reconstruction.png",
        "plunge_prediction.csv",
        "plunge_prediction.png",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let s = summary(&out);
    assert_eq!(s["case"], "paper_k0814_coarse");
    for prefix in [
        "recon",
        "linear",
        "plunge",
        "harmonic",
        "harmonic_plunge",
        "harmonic_static_curve",
        "harmonic_plunge_static_curve",
    ] {
        for stat in ["cl_rms_pct", "cl_max_pct", "cm_rms_pct", "cm_max_pct"] {
            let key = format!("{prefix}_{stat}");
            let value = s[&key].as_f64().unwrap_or_else(|| panic!("{key}"));
            assert!(value.is_finite() && value >= 0.0, "{key} = {value}");
        }
    }
    // The frequency-domain model at the motion's k holds what the Taylor series in the rates
    // loses at k = 0.0814: on this 32 x 12 grid at 16 steps per period it rebuilds the
    // pitching Cl several times better than the Taylor reconstruction (the remainder is the
    // time step's error, as the BDF2-symbol test of tests/frequency_domain.rs shows).
    let (harmonic, taylor) = (
        s["harmonic_cl_rms_pct"].as_f64().unwrap(),
        s["recon_cl_rms_pct"].as_f64().unwrap(),
    );
    println!("Cl rms: frequency domain {harmonic:.2} %, Taylor {taylor:.2} %");
    assert!(harmonic < taylor / 3.0, "{harmonic} against {taylor}");
    let point = &s["frequency_domain"];
    assert_eq!(point["k"].as_f64(), Some(0.0814));
    assert!(point["pitch"]["cm_damping"].as_f64().unwrap() < 0.0);
}

/// The harmonic model is linear; the CFD's answer to a forced motion at the supersonic pocket
/// is not. On the coarse reference case (64 x 24, 32 steps per period) the part of the CFD's
/// last cycle that no linear model can hold (its mean's shift and higher harmonics,
/// `*_nonlinear_pct`) is the quadratic term's: in % of the peak-to-peak it grows in proportion
/// to the amplitude, five times from 0.2 to 1 deg. At 2 deg it dominates the linear model's
/// miss of Cm, and the static curve of the effective angle takes most of it out, pitching and
/// plunging.
#[test]
fn the_static_curve_holds_the_nonlinear_part_of_a_large_forced_motion() {
    let dir = tempfile::tempdir().unwrap();
    let at = |alpha1: &str| {
        let out = dir.path().join(alpha1);
        assert_success(&common::run(
            "scenarios/paper_k0814_coarse.toml",
            &out,
            [
                format!("motion.alpha1_deg={alpha1}"),
                "output.plots=false".into(),
            ],
        ));
        summary(&out)
    };
    let runs = [at("0.2"), at("1.0"), at("2.0")];
    let get = |s: &serde_json::Value, key: &str| s[key].as_f64().unwrap_or_else(|| panic!("{key}"));
    for motion in ["harmonic", "harmonic_plunge"] {
        let key = format!("{motion}_cm_nonlinear_pct");
        let part: Vec<f64> = runs.iter().map(|s| get(s, &key)).collect();
        let linear = get(&runs[2], &format!("{motion}_cm_rms_pct"));
        let curved = get(&runs[2], &format!("{motion}_static_curve_cm_rms_pct"));
        let lift = [
            get(&runs[2], &format!("{motion}_cl_rms_pct")),
            get(&runs[2], &format!("{motion}_static_curve_cl_rms_pct")),
        ];
        eprintln!(
            "{motion}: Cm nonlinear part {part:?} % at 0.2, 1, 2 deg; at 2 deg Cm linear \
             {linear} %, with the static curve {curved} %; Cl {lift:?} %"
        );
        // Measured: pitch 0.15, 0.75, 1.93 %; plunge 0.21, 1.06, 2.72 %; at 2 deg Cm 2.07 and
        // 0.69 % pitching, 2.93 and 0.81 % plunging.
        let ratio = part[1] / part[0];
        assert!((4.5..5.5).contains(&ratio), "{motion}: {part:?}");
        assert!(
            part[2] > 1.0 && linear >= part[2],
            "{motion}: {linear} / {part:?}"
        );
        assert!(curved < 0.5 * linear, "{motion}: {curved} against {linear}");
        assert!(lift[1] <= lift[0], "{motion}: Cl {lift:?}");
    }
}
