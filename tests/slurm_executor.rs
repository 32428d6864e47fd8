//! `aerosens database --executor slurm` on a real Slurm: `tests/slurm/start_slurm.sh`
//! installs Slurm and munge from the distribution's packages when they are missing and starts
//! a single-node controller and compute daemon on localhost; a 3 Mach x 3 alpha sweep on the
//! coarse grid goes through `sbatch` as a job array, `database collect` merges it, and the
//! table equals the local executor's bit for bit. A lost point is then found missing by
//! `collect`, and `--resubmit` runs only its array task again, to the same table.
//!
//! The test does not pass without Slurm: if the cluster cannot be started it fails with the
//! script's reason.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

mod common;
use common::assert_success;
use common::sweep::{THREE_BY_THREE, coarse_sweep, table_without_timings};

/// Longest wait for a job before the test gives up (a hang guard, not a measurement).
const JOB_WAIT: Duration = Duration::from_secs(1800);

fn slurm_conf() -> PathBuf {
    let state = Path::new(env!("CARGO_TARGET_TMPDIR")).join("slurm");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/slurm/start_slurm.sh");
    let output = Command::new("bash")
        .arg(script)
        .arg(&state)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "the single-node Slurm cluster did not start:\n{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    state.join("slurm.conf")
}

fn aerosens(conf: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerosens"))
        .env("SLURM_CONF", conf)
        .args(args)
        .output()
        .unwrap()
}

/// The job id in `submitted job N: ...` or `... as job N`.
fn job_id(stdout: &str) -> String {
    let after = stdout.split("job ").nth(1).expect("a job id is printed");
    after
        .chars()
        .take_while(char::is_ascii_digit)
        .collect::<String>()
}

/// Waits until the job has left the queue.
fn wait_for(conf: &Path, job: &str) {
    let start = Instant::now();
    loop {
        let queue = Command::new("squeue")
            .env("SLURM_CONF", conf)
            .args(["-h", "-j", job, "-o", "%i %T"])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&queue.stdout);
        // squeue forgets a finished job after MinJobAge, and then reports an invalid id.
        if text.trim().is_empty() || !queue.status.success() {
            return;
        }
        assert!(start.elapsed() < JOB_WAIT, "job {job} still queued: {text}");
        std::thread::sleep(Duration::from_millis(500));
    }
}

fn sweep(dir: &Path) -> PathBuf {
    let slurm = r#"
[slurm]
lines_per_task = 2
time = "00:30:00"
mem = "500M"
"#;
    coarse_sweep(
        dir,
        "sweep.toml",
        "slurm_small",
        "k = [0.1]",
        &format!("{THREE_BY_THREE}{slurm}"),
    )
}

#[test]
fn a_slurm_job_array_gives_the_local_table_bit_for_bit() {
    let conf = slurm_conf();
    let dir = tempfile::tempdir().unwrap();
    let sweep = sweep(dir.path());
    let s = |p: &Path| p.to_str().unwrap().to_owned();

    let local = dir.path().join("local");
    assert_success(&aerosens(
        &conf,
        &["database", &s(&sweep), "--out", &s(&local), "--quiet"],
    ));

    let cluster = dir.path().join("cluster");
    let submitted = aerosens(
        &conf,
        &[
            "database",
            &s(&sweep),
            "--out",
            &s(&cluster),
            "--executor",
            "slurm",
        ],
    );
    assert_success(&submitted);
    let stdout = String::from_utf8_lossy(&submitted.stdout);
    assert!(stdout.contains("2 array tasks for 9 points"), "{stdout}");
    let script = std::fs::read_to_string(cluster.join("database.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=0-1",
        "#SBATCH --cpus-per-task=1",
        "#SBATCH --mem=500M",
    ] {
        assert!(script.contains(line), "{line}\n{script}");
    }
    wait_for(&conf, &job_id(&stdout));

    let collected = aerosens(&conf, &["database", "collect", &s(&cluster)]);
    assert_success(&collected);
    let report = String::from_utf8_lossy(&collected.stdout);
    assert!(report.contains("9 points: 9 converged"), "{report}");
    assert_eq!(
        table_without_timings(&local),
        table_without_timings(&cluster),
        "Slurm and local tables differ"
    );
    // Each task wrote its log; the points of a line continue from one another there too.
    let logs = std::fs::read_dir(cluster.join("slurm")).unwrap().count();
    assert!(logs >= 3, "two task logs and the job list");

    // A lost point (a task killed before its last point) is missing; --resubmit runs its
    // task only, and the table is whole again.
    let lost = cluster.join("points/0007");
    std::fs::remove_dir_all(&lost).unwrap();
    let resubmitted = aerosens(&conf, &["database", "collect", &s(&cluster), "--resubmit"]);
    assert_success(&resubmitted);
    let stdout = String::from_utf8_lossy(&resubmitted.stdout);
    assert!(stdout.contains("1 missing"), "{stdout}");
    assert!(
        stdout.contains("point 0007 (M = 0.6, alpha = 2 deg): missing (array task 1)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("resubmitted array tasks 1 as job"),
        "{stdout}"
    );
    wait_for(&conf, &job_id(stdout.split("resubmitted").nth(1).unwrap()));
    assert_success(&aerosens(&conf, &["database", "collect", &s(&cluster)]));
    assert_eq!(
        table_without_timings(&local),
        table_without_timings(&cluster),
        "after the resubmission"
    );
}
