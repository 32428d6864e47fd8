//! `aerosens database` on the local cores: a Mach x alpha sweep on the coarse grid writes one
//! folder per point and `database.csv` with a row per point; the alpha continuation starts
//! each point from its neighbour's converged flow; a sweep killed part-way and run again
//! skips the complete points and ends with the table of an uninterrupted run, bit for bit.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::sweep::{coarse_sweep, table_without_timings};
use common::{aerosens, assert_success};

/// A 2 Mach x 3 alpha sweep of the steady NACA 0012 scenario on the coarse grid, one k.
fn small_sweep(dir: &Path, continuation: &str) -> PathBuf {
    coarse_sweep(
        dir,
        &format!("small_{continuation}.toml"),
        "small",
        &format!("k = [0.1]\ncontinuation = \"{continuation}\""),
        r#"[[axis]]
key = "flow.mach"
values = [0.3, 0.5]

[[axis]]
key = "flow.alpha_deg"
from = 0
to = 4
step = 2
"#,
    )
}

fn database(sweep: &Path, out: &Path) -> std::process::Output {
    aerosens(&[
        "database",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ])
}

#[test]
fn a_local_sweep_writes_every_point_and_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "alpha");
    let out = dir.path().join("db");
    let output = database(&sweep, &out);
    assert_success(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("6 points run, 0 complete before"),
        "{stdout}"
    );
    assert!(stdout.contains("6 converged"), "{stdout}");
    for id in 0..6 {
        assert!(out.join(format!("points/{id:04}/summary.json")).is_file());
    }
    for png in ["database_cl.png", "database_cm.png", "database_cm_q.png"] {
        assert!(out.join(png).is_file(), "{png}");
    }
    let (header, rows) = table_without_timings(&out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows.len(), 6);
    for name in [
        "cl",
        "cm",
        "cl_alpha",
        "cm_q",
        "k0.1_pitch_cm_damping",
        "k0.1_cl_alphadot",
        "k0.1_cm_q",
        "residual_drop_orders",
    ] {
        for row in &rows {
            let value: f64 = row[col(name)].parse().unwrap();
            assert!(value.is_finite(), "{name}");
        }
    }
    // First axis slowest; each Mach line starts at alpha = 0 from the free stream and continues
    // upward from its neighbour.
    let seeds: Vec<&str> = rows
        .iter()
        .map(|r| r[col("seeded_from")].as_str())
        .collect();
    assert_eq!(seeds, ["", "0000", "0001", "", "0003", "0004"]);
    let machs: Vec<&str> = rows.iter().map(|r| r[col("mach")].as_str()).collect();
    assert_eq!(machs, ["0.3", "0.3", "0.3", "0.5", "0.5", "0.5"]);
    // Lift grows with alpha and with Mach (Prandtl-Glauert) on every line.
    let cl: Vec<f64> = rows.iter().map(|r| r[col("cl")].parse().unwrap()).collect();
    assert!(cl[1] < cl[2] && cl[4] < cl[5] && cl[2] < cl[5], "{cl:?}");
    // Each point's summary is the row.
    let summary = common::summary(&out.join("points/0004"));
    assert_eq!(
        summary["cl"].as_f64().unwrap(),
        rows[4][col("cl")].parse::<f64>().unwrap()
    );
    assert_eq!(summary["seeded_from"].as_u64(), Some(3));
}

/// The continuation starts from the neighbour's flow: fewer steady iterations in all than
/// from the free stream, to the same loads within the convergence tolerance.
#[test]
fn continuation_reaches_the_cold_start_loads_in_fewer_iterations() {
    let dir = tempfile::tempdir().unwrap();
    let mut iterations = Vec::new();
    let mut cls = Vec::new();
    for continuation in ["alpha", "none"] {
        let out = dir.path().join(continuation);
        assert_success(&database(&small_sweep(dir.path(), continuation), &out));
        let (header, rows) = table_without_timings(&out);
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        let total: usize = rows
            .iter()
            .map(|r| r[col("iterations")].parse::<usize>().unwrap())
            .sum();
        iterations.push(total);
        cls.push(
            rows.iter()
                .map(|r| r[col("cl")].parse::<f64>().unwrap())
                .collect::<Vec<_>>(),
        );
        let seeded = rows
            .iter()
            .filter(|r| !r[col("seeded_from")].is_empty())
            .count();
        assert_eq!(seeded, if continuation == "alpha" { 4 } else { 0 });
    }
    println!(
        "steady iterations: continuation {}, cold {}",
        iterations[0], iterations[1]
    );
    assert!(iterations[0] < iterations[1], "{iterations:?}");
    for (a, b) in cls[0].iter().zip(&cls[1]) {
        assert!((a - b).abs() < 1e-6, "{a} {b}");
    }
}

/// A sweep killed while points are in flight loses only those: run again on the same folder,
/// it skips the complete points and its table equals that of an uninterrupted run.
#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_table() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "alpha");
    let whole = dir.path().join("whole");
    assert_success(&database(&sweep, &whole));

    let killed = dir.path().join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_aerosens"))
        .args(["database", sweep.to_str().unwrap(), "--out"])
        .arg(&killed)
        .arg("--quiet")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let first = killed.join("points/0000/summary.json");
    while !first.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before the kill"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let complete = (0..6)
        .filter(|i| killed.join(format!("points/{i:04}/summary.json")).exists())
        .count();
    assert!(
        (1..6).contains(&complete),
        "{complete} points complete at the kill"
    );

    let resumed = database(&sweep, &killed);
    assert_success(&resumed);
    let stdout = String::from_utf8_lossy(&resumed.stdout);
    assert!(
        stdout.contains(&format!(
            "{} points run, {complete} complete before (resumed)",
            6 - complete
        )),
        "{stdout}"
    );
    assert_eq!(
        table_without_timings(&whole),
        table_without_timings(&killed)
    );
}

/// A folder whose plan is not a database plan is refused rather than overwritten.
#[test]
fn a_folder_with_an_unreadable_plan_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("db");
    std::fs::create_dir_all(out.join("points")).unwrap();
    let plan = small_sweep(dir.path(), "alpha");
    std::fs::write(out.join("database.json"), "{}").unwrap();
    let output = database(&plan, &out);
    common::assert_bad_input(&output, &["database.json"]);
}

/// `database collect` on points whose `summary.json` is damaged: a converged point with
/// `"cl": null` (which panicked with status 101, "converged points have loads") and one whose
/// file is not UTF-8 (which failed the whole collection) are reported as failed with their
/// file named, and the other points are collected as before.
#[test]
fn collect_reports_points_with_a_damaged_summary_as_failed() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "none");
    let out = dir.path().join("db");
    assert_success(&database(&sweep, &out));

    let nulled = out.join("points/0000/summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&nulled).unwrap()).unwrap();
    assert_eq!(summary["converged"], true);
    summary["cl"] = serde_json::Value::Null;
    std::fs::write(&nulled, summary.to_string()).unwrap();
    let not_utf8 = out.join("points/0001/summary.json");
    std::fs::write(&not_utf8, b"{\"index\": 1, \"mach\": \xff}").unwrap();

    let output = aerosens(&["database", "collect", out.to_str().unwrap()]);
    assert_success(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("6 points: 4 converged, 0 not converged, 0 diverged, 0 missing, 2 failed"),
        "{stdout}"
    );
    for path in [&nulled, &not_utf8] {
        let line = stdout
            .lines()
            .find(|line| line.contains(path.to_str().unwrap()))
            .unwrap_or_else(|| panic!("{} not named: {stdout}", path.display()));
        assert!(line.contains("failed"), "{line}");
    }
    let (header, rows) = table_without_timings(&out);
    let status = header.iter().position(|h| h == "status").unwrap();
    let statuses: Vec<&str> = rows.iter().map(|r| r[status].as_str()).collect();
    assert_eq!(statuses[..2], ["failed", "failed"]);
    assert!(
        statuses[2..].iter().all(|s| *s == "converged"),
        "{statuses:?}"
    );
}

/// A point continued from a complete neighbour starts from the neighbour's `state.bin`: run
/// again over a folder where that file is missing (the point started cold without a word),
/// is the flow of another point (it was used as the start), or is not a flow, the run stops
/// with one line naming the file, and the point is not run from it.
#[test]
fn a_missing_or_foreign_state_of_a_continued_point_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "alpha");
    let out = dir.path().join("db");
    assert_success(&database(&sweep, &out));
    let summary = |i: usize| -> serde_json::Value {
        let path = out.join(format!("points/{i:04}/summary.json"));
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    };
    let child = (0..6)
        .find(|&i| summary(i)["seeded_from"].is_u64())
        .expect("a continued point");
    let parent = summary(child)["seeded_from"].as_u64().unwrap() as usize;
    let state = out.join(format!("points/{parent:04}/state.bin"));
    let other = (0..6)
        .map(|i| out.join(format!("points/{i:04}/state.bin")))
        .find(|path| *path != state && path.is_file())
        .expect("another point's state");
    let own = std::fs::read(&state).unwrap();
    for (bytes, names) in [
        (None, &["missing"][..]),
        (
            Some(std::fs::read(&other).unwrap()),
            &["the flow of point", "not of this point"],
        ),
        (Some(b"not a flow".to_vec()), &["remove the point's folder"]),
    ] {
        match &bytes {
            Some(bytes) => std::fs::write(&state, bytes).unwrap(),
            None => std::fs::remove_file(&state).unwrap(),
        }
        let rerun = out.join(format!("points/{child:04}/summary.json"));
        let _ = std::fs::remove_file(&rerun);
        let output = database(&sweep, &out);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(state.to_str().unwrap()), "{stderr}");
        for name in names {
            assert!(stderr.contains(name), "`{name}` not named: {stderr}");
        }
        assert!(!rerun.exists(), "the continued point is not run: {stderr}");
    }
    std::fs::write(&state, own).unwrap();
    assert_success(&database(&sweep, &out));
    assert_eq!(summary(child)["seeded_from"].as_u64(), Some(parent as u64));
}

/// A database folder takes one `database` or `collect` at a time, as a run's folder does: a
/// lock held by a live process (here the test's own) refuses both with one line naming the
/// folder, and a finished command leaves no lock behind.
#[test]
fn a_database_folder_takes_one_command_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "none");
    let out = dir.path().join("db");
    assert_success(&database(&sweep, &out));
    let lock = out.join(".aerosens.lock");
    assert!(!lock.exists(), "the lock is released");
    std::fs::write(&lock, format!("{}\n", std::process::id())).unwrap();
    let pid = std::process::id().to_string();
    let names = [out.to_str().unwrap(), "in use", pid.as_str()];
    common::assert_bad_input(&database(&sweep, &out), &names);
    let collect = aerosens(&["database", "collect", out.to_str().unwrap()]);
    common::assert_bad_input(&collect, &names);
    std::fs::remove_file(&lock).unwrap();
    assert_success(&aerosens(&["database", "collect", out.to_str().unwrap()]));
    assert!(!lock.exists(), "collect releases the lock");
}
