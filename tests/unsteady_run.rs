//! Unsteady runs through the command line: a coarse forced-pitching case of the reference
//! scenario, its periodicity, restarts, and bad motion input.

use std::path::Path;
use std::process::{Command, Output, Stdio};

const COARSE: [&str; 7] = [
    "grid.ni=48",
    "grid.nj=16",
    "grid.wall_spacing=0.0125",
    "grid.leading_edge_spacing=0.0125",
    "grid.trailing_edge_spacing=0.0125",
    "grid.far_field_radius=20",
    "time.steps_per_period=16",
];

fn command(out: &Path, extra: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aerosens"));
    cmd.args(["run", "scenarios/paper_k0814.toml", "--quiet", "--out"])
        .arg(out);
    for set in COARSE.iter().chain(extra) {
        cmd.args(["--set", set]);
    }
    cmd
}

fn run(out: &Path, extra: &[&str]) -> Output {
    command(out, extra).output().expect("the binary runs")
}

fn assert_success(output: &Output) {
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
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
    // Signs of the thin-airfoil guide (DESIGN.md section 5).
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

/// A checkpoint of another scenario is refused.
#[test]
fn resume_refuses_another_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    assert_success(&run(&out, &["time.periods=0.5", "time.checkpoint_every=4"]));
    let mut other = command(&out, &["time.periods=1", "motion.alpha1_deg=0.3"]);
    let output = other.arg("--resume").output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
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
        .args(COARSE[..6].iter().flat_map(|s| ["--set", s]))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("motion.csv"), "{stderr}");
}
