//! Bad input is refused before anything runs: exit status 2 and one `error:` line of our own
//! that names the file or the field and what to change. Each case was accepted (or answered
//! wrongly, or failed with status 1 and the operating system's text) before. Also: a divergence
//! names only the files the run has written.

use std::path::{Path, PathBuf};

use aerosens::geometry::plot3d::{read_plot3d, write_plot3d};

mod common;
use common::{COARSE_GRID, aerosens, assert_bad_input, assert_success, run};

const STEADY: &str = "[case]\nname = \"bad\"\n[flow]\nmach = 0.5\nalpha_deg = 1.25\n";

const PITCH: &str = "[case]
name = \"bad_pitch\"
[flow]
mach = 0.5
alpha_deg = 5.0
[motion]
kind = \"pitch\"
alpha0_deg = 5.0
alpha1_deg = 0.2
k = 0.0814
[time]
periods = 0.5
steps_per_period = 16
checkpoint_every = 4
[output]
vtk = false
plots = false
";

/// A prescribed history read from `motion.csv` beside the scenario.
const HISTORY: &str = "[case]
name = \"bad_history\"
[flow]
mach = 0.5
alpha_deg = 2.0
[motion]
kind = \"history\"
file = \"motion.csv\"
[time]
dt = 0.25
checkpoint_every = 0
[output]
vtk = false
plots = false
";

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `aerosens database SWEEP --out OUT --executor slurm` with only `path` on the PATH (where
/// the tests put a stand-in `sbatch`, or none).
fn slurm_database(path: &Path, sweep: &Path, out: &Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_aerosens"))
        .env("PATH", path)
        .args(["database", s(sweep), "--out", s(out), "--executor", "slurm"])
        .output()
        .unwrap()
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// `args` with `--set` for each coarse-grid override appended.
fn coarse<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut all = args.to_vec();
    for set in COARSE_GRID {
        all.extend(["--set", set]);
    }
    all
}

/// Scenario values outside their documented ranges, through `check`.
#[test]
fn out_of_range_values_are_refused_by_check() {
    let dir = tempfile::tempdir().unwrap();
    let steady = write(dir.path(), "steady.toml", STEADY);
    let pitch = write(dir.path(), "pitch.toml", PITCH);
    for (scenario, set, names) in [
        (
            &steady,
            "flow.mach=1e-9",
            &["flow.mach = 1e-9", "[0.1, 1)"][..],
        ),
        (
            &pitch,
            "motion.k=1e-300",
            &["motion.k = 1e-300", "[0.001, 10]"],
        ),
        (&pitch, "motion.k=1e6", &["motion.k = 1e6", "[0.001, 10]"]),
        (
            &pitch,
            "time.periods=1e300",
            &["time.periods = 1e300", "from 1 to 1e6 time steps"],
        ),
        (
            &pitch,
            "time.periods=0.001",
            &["time.periods = 0.001", "0.001 x 16 = 0.016"],
        ),
        (
            &steady,
            "grid.ni=100000",
            &[
                "grid.ni = 100000, grid.nj = 100",
                "the generated grid folds at cell",
                "use fewer cells around (grid.ni) or a smaller grid.wall_spacing",
            ],
        ),
    ] {
        let output = aerosens(&["check", s(scenario), "--set", set]);
        assert_bad_input(&output, names);
    }
}

/// `check`, `fmu` and `run` read the motion history as a run does: a missing file, a NaN and
/// an angle of attack outside (-30, 30) degrees (which diverged) are bad input.
#[test]
fn bad_motion_histories_are_refused_by_check_fmu_and_run() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "history.toml", HISTORY);
    let fmu = dir.path().join("history.fmu");
    let out = dir.path().join("out");
    for (table, names) in [
        (None, &["motion.csv", "cannot read the motion history"][..]),
        (
            Some("t,alpha_deg,theta_deg\n0,2,2\n1,nan,2\n2,2,2\n"),
            &["motion.csv:3", "`alpha_deg` = `nan`", "not a finite number"],
        ),
        (
            Some("t,alpha_deg,theta_deg\n0,45,45\n1,45,45\n2,45,45\n"),
            &["motion.csv:2", "`alpha_deg` = `45`", "(-30, 30) degrees"],
        ),
        (
            Some("t,alpha_deg,theta_deg\n0,0,0\n1,0,0\n1.5,25,25\n3,25,25\n4,25,25\n"),
            &[
                "motion.csv",
                "`alpha_deg` reaches 35.7",
                "between the rows",
                "(-30, 30) degrees",
            ],
        ),
        (
            Some(
                "t,alpha_deg,theta_deg,v\n0,2,2,0.5\n1,2,2,0.5\n1.5,2,2,0.99\n2,2,2,0.99\n3,2,2,0.5\n",
            ),
            &[
                "motion.csv",
                "`v` reaches 1.05",
                "between the rows",
                "[0.1, 1)",
            ],
        ),
        (
            Some("t,alpha_deg,theta_deg,v\n0,2,2,0.5\n1,2,2,0.01\n2,2,2,0.5\n"),
            &["motion.csv:3", "`v` = `0.01`", "[0.1, 1)"],
        ),
    ] {
        let csv = dir.path().join("motion.csv");
        match table {
            Some(text) => std::fs::write(&csv, text).unwrap(),
            None => {
                let _ = std::fs::remove_file(&csv);
            }
        }
        assert_bad_input(&aerosens(&["check", s(&scenario)]), names);
        assert_bad_input(&aerosens(&["fmu", s(&scenario), "--out", s(&fmu)]), names);
        assert!(!fmu.exists(), "no FMU written");
        assert_bad_input(&run(s(&scenario), &out, COARSE_GRID), names);
    }
}

/// `fmu` validates the grid file as `run` does: a truncated Plot3D file is not packaged.
#[test]
fn fmu_refuses_a_truncated_grid_file() {
    let dir = tempfile::tempdir().unwrap();
    let written = dir.path().join("whole.xyz");
    let steady = write(dir.path(), "steady.toml", STEADY);
    assert_success(&aerosens(&coarse(&[
        "grid",
        s(&steady),
        "--out",
        s(&written),
    ])));
    let text = std::fs::read_to_string(&written).unwrap();
    write(dir.path(), "grid.xyz", &text[..text.len() / 2]);
    let scenario = write(
        dir.path(),
        "file_grid.toml",
        &format!("{STEADY}[grid]\nfile = \"grid.xyz\"\n"),
    );
    let fmu = dir.path().join("grid.fmu");
    let names = ["grid.xyz", "coordinate values"];
    assert_bad_input(&aerosens(&["fmu", s(&scenario), "--out", s(&fmu)]), &names);
    assert!(!fmu.exists(), "no FMU written");
    assert_bad_input(&aerosens(&["check", s(&scenario)]), &names);
}

/// Output paths that cannot take the results, refused before any flow is computed: every
/// command's `--out` follows the one rule of `run --out` (the folder to hold the output must
/// exist and is not made, a folder output must not be a file, a file output not a folder),
/// with exit status 2 and one line naming the path. An error of the operating system's
/// while writing is named once.
#[test]
fn unusable_output_paths_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let steady = write(dir.path(), "steady.toml", STEADY);
    let file = write(dir.path(), "a_file", "");
    let under_file = file.join("out");
    assert_bad_input(
        &run(s(&steady), &file, COARSE_GRID),
        &["--out", "a_file", "is a file, not a folder"],
    );
    assert_bad_input(
        &run(s(&steady), &under_file, COARSE_GRID),
        &["--out", s(&under_file), "a_file is a file, not a folder"],
    );
    let folder = dir.path().join("folder");
    std::fs::create_dir(&folder).unwrap();
    assert_bad_input(
        &aerosens(&["fmu", s(&steady), "--out", s(&folder)]),
        &["--out", "is a folder; name the .fmu file"],
    );
    assert_bad_input(
        &aerosens(&["grid", s(&steady), "--out", s(&folder)]),
        &["--out", "is a folder; name the Plot3D file"],
    );

    let new_dir = dir.path().join("new/dir");
    let sweep = sweep_file(
        dir.path(),
        &steady,
        "[[axis]]\nkey = \"flow.mach\"\nvalues = [0.5]\n",
    );
    let model = "models/paper_k0814.toml";
    let wing = ["--chord-ft", "5", "--span-ft", "30"];
    let fmu_under_file = file.join("x.fmu");
    let fmu_in_new_dir = new_dir.join("x.fmu");
    let grid_under_file = file.join("x");
    let cases: [(Vec<&str>, &Path, &str); 9] = [
        (
            vec!["database", s(&sweep), "--quiet", "--out"],
            &file,
            "is a file, not a folder",
        ),
        (
            vec!["model", "build", "tests/fixtures/rom_steady_run", "--out"],
            &folder,
            "is a folder; name the model file",
        ),
        (
            vec!["model", "replay", model, "--history", "h.csv", "--out"],
            &file,
            "is a file, not a folder",
        ),
        (
            vec!["grid", s(&steady), "--out"],
            &grid_under_file,
            "a_file is a file, not a folder",
        ),
        (
            [&["export-jsbsim", model][..], &wing, &["--out"]].concat(),
            &folder,
            "is a folder; name the XML file",
        ),
        (
            vec!["fmu", s(&steady), "--out"],
            &fmu_under_file,
            "a_file is a file, not a folder",
        ),
        (
            vec!["fmu", s(&steady), "--out"],
            &fmu_in_new_dir,
            "new/dir does not exist",
        ),
        (
            vec!["run", s(&steady), "--quiet", "--out"],
            &new_dir,
            "new does not exist",
        ),
        (
            vec!["convergence", s(&steady), "--sizes", "16,32,64", "--out"],
            &grid_under_file,
            "a_file is a file, not a folder",
        ),
    ];
    for (args, out, reason) in cases {
        let output = aerosens(&[&args[..], &[s(out)]].concat());
        assert_bad_input(&output, &["--out", s(out), reason]);
    }
    assert!(!dir.path().join("new").exists(), "no folder is made");

    let full = aerosens(&coarse(&["grid", s(&steady), "--out", "/dev/full"]));
    let stderr = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert_eq!(
        stderr.matches("No space left on device").count(),
        1,
        "{stderr}"
    );
}

/// `--resume` from a checkpoint that is cut, damaged, not a checkpoint or absent, and on runs
/// that write none: a sentence of our own, once, and how to start over.
#[test]
fn unusable_resumes_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let pitch = write(dir.path(), "pitch.toml", PITCH);
    let out = dir.path().join("run");
    assert_success(&run(s(&pitch), &out, COARSE_GRID));
    let checkpoint = out.join("checkpoint.bin");
    let good = std::fs::read(&checkpoint).unwrap();
    let mut damaged = good.clone();
    damaged[good.len() / 2] ^= 0xff;
    let resume = |out: &Path| aerosens(&coarse(&["run", s(&pitch), "--resume", "--out", s(out)]));
    for (bytes, names) in [
        (Some(&good[..300]), &["truncated checkpoint: 300 bytes"][..]),
        (Some(&damaged[..]), &["corrupt checkpoint"]),
        (
            Some(&b"t,alpha_deg\n0,1\n"[..]),
            &["not an aerosens checkpoint"],
        ),
        (None, &["does not exist", "time.checkpoint_every = 4"]),
    ] {
        match bytes {
            Some(b) => std::fs::write(&checkpoint, b).unwrap(),
            None => std::fs::remove_file(&checkpoint).unwrap(),
        }
        let output = resume(&out);
        assert_bad_input(
            &output,
            &[
                &["cannot resume: ", "checkpoint.bin", "run without --resume"][..],
                names,
            ]
            .concat(),
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!stderr.contains("os error"), "our own sentence: {stderr}");
    }
    let steady = write(dir.path(), "steady.toml", STEADY);
    let steady_out = dir.path().join("steady");
    assert_bad_input(
        &aerosens(&coarse(&[
            "run",
            s(&steady),
            "--resume",
            "--out",
            s(&steady_out),
        ])),
        &[
            "cannot resume",
            "only runs of a prescribed [motion]",
            "is steady",
        ],
    );
    assert!(!steady_out.exists(), "nothing written");
}

/// A history that rings before a step change: the flow diverges at time step 28, or at the
/// steady start when the step comes first. The message names the history and the
/// checkpoint only when they were written.
#[test]
fn divergence_names_only_the_files_written() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "history.toml", HISTORY);
    let flat: Vec<String> = (0..=10).map(|t| format!("{t},0,0")).collect();
    let late = format!(
        "t,alpha_deg,theta_deg\n{}\n10.02,0,29\n10.04,0,29\n13,0,29\n",
        flat.join("\n")
    );
    let early = "t,alpha_deg,theta_deg\n0,0,0\n1,0,0\n1.0001,0,29\n3,0,29\n";
    for (table, checkpoints, history, checkpoint) in [
        (late.as_str(), "0", true, false),
        (late.as_str(), "4", true, true),
        (early, "0", false, false),
    ] {
        write(dir.path(), "motion.csv", table);
        let out = dir.path().join(format!("out_{checkpoints}_{history}"));
        let sets = [
            "flow.mach=0.8",
            &format!("time.checkpoint_every={checkpoints}"),
        ];
        let output = run(s(&scenario), &out, COARSE_GRID.iter().copied().chain(sets));
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("diverged"), "{stderr}");
        assert_eq!(stderr.contains("history.csv"), history, "{stderr}");
        assert_eq!(stderr.contains("checkpoint.bin"), checkpoint, "{stderr}");
        assert_eq!(out.join("history.csv").is_file(), history);
        assert_eq!(out.join("checkpoint.bin").is_file(), checkpoint);
    }
}

/// `aerosens grid` writes the scenario's grid as Plot3D: it reads back identical to the grid
/// the run uses, and to the library's own write of it; bad input is status 2.
#[test]
fn grid_command_writes_the_scenarios_grid() {
    let dir = tempfile::tempdir().unwrap();
    let steady = write(dir.path(), "steady.toml", STEADY);
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let file = dir.path().join("sub/naca0012.xyz");
    let output = aerosens(&coarse(&["grid", s(&steady), "--out", s(&file)]));
    assert_success(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("O-grid 48 x 16 cells"), "{stdout}");
    assert!(stdout.contains("wall orthogonality"), "{stdout}");
    let read = read_plot3d(&file).unwrap();
    let sets: Vec<&str> = COARSE_GRID.to_vec();
    let scenario = aerosens::scenario::Scenario::from_file_with_overrides(&steady, &sets).unwrap();
    let built = aerosens::driver::setup::build_grid(&scenario).unwrap();
    assert_eq!(read, built);
    // And a grid read from a file passes through unchanged.
    let copy = dir.path().join("copy.xyz");
    let from_file = write(
        dir.path(),
        "from_file.toml",
        &format!("{STEADY}[grid]\nfile = \"sub/naca0012.xyz\"\n"),
    );
    assert_success(&aerosens(&["grid", s(&from_file), "--out", s(&copy)]));
    assert_eq!(read_plot3d(&copy).unwrap(), built);
    let library = dir.path().join("library.xyz");
    write_plot3d(&library, &built).unwrap();
    assert_eq!(
        std::fs::read(&library).unwrap(),
        std::fs::read(&copy).unwrap()
    );

    assert_bad_input(
        &aerosens(&["grid", s(&steady), "--out", s(&file), "--set", "grid.ni=15"]),
        &["grid.ni = 15"],
    );
    assert_bad_input(
        &aerosens(&["grid", "missing.toml", "--out", s(&file)]),
        &["missing.toml"],
    );
}

/// A sweep file for `aerosens database` over the steady scenario `base`, with `axes` (the
/// `[[axis]]` tables) appended.
fn sweep_file(dir: &Path, base: &Path, axes: &str) -> PathBuf {
    write(
        dir,
        "sweep.toml",
        &format!(
            "[sweep]\nname = \"bad_sweep\"\nbase = \"{}\"\nk = [0.1]\n{axes}",
            base.display()
        ),
    )
}

/// Database commands: an unknown key or an empty range in a sweep, a Slurm executor without
/// `sbatch`, a collect or export of a folder that is not a database.
#[test]
fn bad_sweeps_and_database_folders_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let base = write(dir.path(), "steady.toml", STEADY);
    let out = dir.path().join("db");
    let cases: [(&str, &[&str]); 5] = [
        (
            "[[axis]]\nkey = \"flow.machh\"\nvalues = [0.3, 0.5]\n",
            &["sweep.toml", "flow.machh", "unknown field `machh`"],
        ),
        (
            "[[axis]]\nkey = \"flow.mach\"\nfrom = 0.7\nto = 0.3\nstep = 0.1\n",
            &["sweep.toml", "flow.mach", "empty"],
        ),
        (
            "[[axis]]\nkey = \"flow.alpha_deg\"\nvalues = []\n",
            &["sweep.toml", "flow.alpha_deg", "at least one value"],
        ),
        (
            "[[axis]]\nkey = \"flow.mach\"\nvalues = [0.5, 1.5]\n",
            &["sweep.toml", "flow.mach", "1.5"],
        ),
        (
            "[[axis]]\nkey = \"flow.mach\"\nvalues = [0.5]\nstepp = 1\n",
            &["sweep.toml", "unknown field `stepp`"],
        ),
    ];
    for (axes, names) in cases {
        let sweep = sweep_file(dir.path(), &base, axes);
        let output = aerosens(&["database", s(&sweep), "--out", s(&out), "--quiet"]);
        assert_bad_input(&output, names);
        assert!(!out.exists(), "nothing is written for a bad sweep");
    }

    // Slurm asked for where there is no `sbatch`.
    let sweep = sweep_file(
        dir.path(),
        &base,
        "[[axis]]\nkey = \"flow.mach\"\nvalues = [0.5]\n",
    );
    let output = slurm_database(dir.path(), &sweep, &out);
    assert_bad_input(&output, &["--executor slurm", "sbatch"]);

    // A folder that is not a database.
    let plain = dir.path().join("plain");
    std::fs::create_dir_all(&plain).unwrap();
    assert_bad_input(
        &aerosens(&["database", "collect", s(&plain)]),
        &["plain", "not a database folder", "database.json"],
    );
    assert_bad_input(
        &aerosens(&[
            "export-jsbsim",
            "--database",
            s(&plain),
            "--out",
            s(&dir.path().join("aero.xml")),
            "--chord-ft",
            "5",
            "--span-ft",
            "20",
        ]),
        &["plain", "not a database folder"],
    );
}

/// Counts that size memory or threads have upper bounds, checked by `check`, `run` and `grid`
/// alike, and by a sweep file (as `sweep.threads_per_point` and as an axis) and `--workers`:
/// `solver.max_iterations = 1e12` asked for an 88 TB history, `sweep.threads_per_point =
/// 100000` failed in the operating system's thread spawn.
#[test]
fn counts_that_size_memory_or_threads_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let steady = write(dir.path(), "steady.toml", STEADY);
    let frequency = write(
        dir.path(),
        "frequency.toml",
        &format!("{STEADY}[frequency_response]\nk = [0.1]\n"),
    );
    let out = dir.path().join("out");
    for (scenario, set, names) in [
        (
            &steady,
            "solver.max_iterations=1000000000000",
            &["solver.max_iterations = 1000000000000", "from 1 to 1000000"][..],
        ),
        (
            &steady,
            "solver.krylov_dimension=100000",
            &["solver.krylov_dimension = 100000", "from 0 to 500"],
        ),
        (
            &steady,
            "solver.threads=100000",
            &["solver.threads = 100000", "from 0 to 1024"],
        ),
        (
            &steady,
            "sensitivities.krylov_dimension=501",
            &["sensitivities.krylov_dimension = 501", "from 1 to 500"],
        ),
        (
            &steady,
            "sensitivities.max_cycles=1000000",
            &["sensitivities.max_cycles = 1000000", "from 1 to 1000"],
        ),
        (
            &frequency,
            "frequency_response.krylov_dimension=100000",
            &[
                "frequency_response.krylov_dimension = 100000",
                "from 1 to 500",
            ],
        ),
    ] {
        let names = [&["(--set)"], names].concat();
        assert_bad_input(&aerosens(&["check", s(scenario), "--set", set]), &names);
        assert_bad_input(&run(s(scenario), &out, [set]), &names);
        let grid = dir.path().join("grid.x");
        let args = ["grid", s(scenario), "--out", s(&grid), "--set", set];
        assert_bad_input(&aerosens(&args), &names);
        assert!(!out.exists() && !grid.exists(), "nothing is written");
    }

    let db = dir.path().join("db");
    let threads = write(
        dir.path(),
        "threads.toml",
        &format!(
            "[sweep]\nname = \"threads\"\nbase = \"{}\"\nk = [0.1]\nthreads_per_point = \
             100000\n[[axis]]\nkey = \"flow.mach\"\nvalues = [0.5]\n",
            steady.display()
        ),
    );
    assert_bad_input(
        &aerosens(&["database", s(&threads), "--out", s(&db), "--quiet"]),
        &[
            "threads.toml",
            "sweep.threads_per_point = 100000",
            "from 1 to 1024",
        ],
    );
    let axis = sweep_file(
        dir.path(),
        &steady,
        "[[axis]]\nkey = \"solver.krylov_dimension\"\nvalues = [20, 100000]\n",
    );
    assert_bad_input(
        &aerosens(&["database", s(&axis), "--out", s(&db), "--quiet"]),
        &[
            "sweep.toml",
            "key = \"solver.krylov_dimension\"",
            "solver.krylov_dimension = 100000",
            "from 0 to 500",
        ],
    );
    let workers = sweep_file(
        dir.path(),
        &steady,
        "[[axis]]\nkey = \"flow.mach\"\nvalues = [0.5]\n",
    );
    assert_bad_input(
        &aerosens(&[
            "database",
            s(&workers),
            "--out",
            s(&db),
            "--workers",
            "0",
            "--quiet",
        ]),
        &["--workers 0", "from 1 to 1024"],
    );
    assert!(!db.exists(), "nothing is written for a bad sweep");
}

/// `frequency_response.k` has the floor of `motion.k` (`k = 1e-300` ran to NaN in
/// frequency_response.csv with exit status 0), and a reduced frequency given twice, in a
/// scenario or as `sweep.k`, is refused.
#[test]
fn tiny_and_repeated_reduced_frequencies_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let frequency = write(
        dir.path(),
        "frequency.toml",
        &format!("{STEADY}[frequency_response]\nk = [0.1]\n"),
    );
    for (set, names) in [
        (
            "frequency_response.k=[1e-300]",
            &["frequency_response.k = 1e-300", "[0.001, 10]"][..],
        ),
        (
            "frequency_response.k=[0.05, 0.1, 0.05]",
            &[
                "frequency_response.k = [0.05, 0.1, 0.05]",
                "k = 0.05 is given twice",
            ],
        ),
    ] {
        let names = [&["frequency.toml (--set)"], names].concat();
        assert_bad_input(&aerosens(&["check", s(&frequency), "--set", set]), &names);
        let out = dir.path().join("out");
        assert_bad_input(&run(s(&frequency), &out, [set]), &names);
        assert!(!out.exists(), "nothing is written");
    }

    let base = write(dir.path(), "steady.toml", STEADY);
    let db = dir.path().join("db");
    let sweep = write(
        dir.path(),
        "sweep.toml",
        &format!(
            "[sweep]\nname = \"twice\"\nbase = \"{}\"\nk = [0.1, 0.2, 0.1]\n[[axis]]\nkey = \
             \"flow.mach\"\nvalues = [0.5]\n",
            base.display()
        ),
    );
    assert_bad_input(
        &aerosens(&["database", s(&sweep), "--out", s(&db), "--quiet"]),
        &["sweep.toml", "sweep.k", "k = 0.1 is given twice"],
    );
    assert!(!db.exists(), "nothing is written for a bad sweep");
}

/// Text that a sweep writes into the Slurm batch script is checked when the sweep is read: a
/// name with shell syntax (it went into the script as written), `[slurm] time = "forever"` and
/// `mem = "-5G"` (which only sbatch refused, after the folder was made) are bad input.
#[test]
fn sweep_text_for_the_job_script_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    let base = write(dir.path(), "steady.toml", STEADY);
    let db = dir.path().join("db");
    for (name, slurm, names) in [
        (
            "x\\\"; rm -rf \\\"$HOME",
            "",
            &[
                "sweep.name = \"x\\\"; rm -rf \\\"$HOME\"",
                "letters, digits",
            ][..],
        ),
        (
            "envelope",
            "time = \"forever\"\n",
            &["slurm.time = \"forever\"", "D-HH:MM:SS"],
        ),
        (
            "envelope",
            "mem = \"-5G\"\n",
            &["slurm.mem = \"-5G\"", "positive integer"],
        ),
        (
            "envelope",
            "partition = \"a\\nb\"\n",
            &["slurm.partition = \"a\\nb\"", "partition name"],
        ),
    ] {
        let sweep = write(
            dir.path(),
            "sweep.toml",
            &format!(
                "[sweep]\nname = \"{name}\"\nbase = \"{}\"\nk = [0.1]\n[[axis]]\nkey = \
                 \"flow.mach\"\nvalues = [0.5]\n[slurm]\n{slurm}",
                base.display()
            ),
        );
        let names = [&["sweep.toml"], names].concat();
        assert_bad_input(
            &aerosens(&["database", s(&sweep), "--out", s(&db), "--quiet"]),
            &names,
        );
        assert!(!db.exists(), "nothing is written for a bad sweep");
    }
}

/// A results folder takes one run at a time. While a long pitching run writes into a folder,
/// a second run on it is refused with the folder and the first run's process named, and
/// writes nothing there; so is a run on a folder whose lock file holds a live process (the
/// test itself). The lock of a killed run is taken over, and a run leaves no lock behind,
/// whether it succeeds or fails.
#[test]
fn a_results_folder_takes_one_run_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let steady = write(dir.path(), "steady.toml", STEADY);
    let pitch = write(dir.path(), "pitch.toml", PITCH);
    let out = dir.path().join("out");
    let lock = out.join(".aerosens.lock");
    let quick = [
        &COARSE_GRID[..],
        &["output.vtk=false", "output.plots=false"],
    ]
    .concat();

    let mut first = std::process::Command::new(env!("CARGO_BIN_EXE_aerosens"))
        .args(coarse(&["run", s(&pitch), "--quiet", "--out", s(&out)]))
        .args(["--set", "time.periods=1000"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while !lock.is_file() {
        assert!(
            start.elapsed() < std::time::Duration::from_secs(120),
            "the first run takes its lock"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let pid = first.id().to_string();
    let second = run(s(&steady), &out, &quick);
    assert_bad_input(&second, &[s(&out), "in use", &pid, ".aerosens.lock"]);
    assert!(
        !out.join("summary.json").exists(),
        "the second run wrote nothing"
    );
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(lock.is_file(), "a killed run leaves its lock");

    assert_success(&run(s(&steady), &out, &quick));
    assert!(!lock.exists(), "the lock is released at the end");

    std::fs::write(&lock, format!("{}\n", std::process::id())).unwrap();
    let held = run(s(&steady), &out, &quick);
    assert_bad_input(&held, &[s(&out), "in use", &std::process::id().to_string()]);
    std::fs::remove_file(&lock).unwrap();

    // The sudden jump of the pitch attitude of divergence_names_only_the_files_written.
    let history = write(dir.path(), "history.toml", HISTORY);
    write(
        dir.path(),
        "motion.csv",
        "t,alpha_deg,theta_deg\n0,0,0\n1,0,0\n1.0001,0,29\n3,0,29\n",
    );
    let sets = [&quick[..], &["flow.mach=0.8", "time.checkpoint_every=0"]].concat();
    let failed = run(s(&history), &out, sets);
    let stderr = String::from_utf8_lossy(&failed.stderr);
    assert_eq!(failed.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("diverged"), "{stderr}");
    assert!(!lock.exists(), "the lock is released on error");
}

/// A database folder whose path holds a newline, a space, a quote or `%` is refused for the
/// Slurm executor before anything is written: the path goes into the job script's `#SBATCH
/// --output` line, where the newline started a shell command, a space ended the argument and
/// `%` is a file-name pattern.
#[test]
fn a_database_folder_path_with_a_newline_or_a_space_is_refused_for_slurm() {
    let dir = tempfile::tempdir().unwrap();
    let base = write(dir.path(), "steady.toml", STEADY);
    let sweep = sweep_file(
        dir.path(),
        &base,
        "[[axis]]\nkey = \"flow.mach\"\nvalues = [0.5]\n",
    );
    // Found on the PATH, never run: the folder is refused first.
    write(dir.path(), "sbatch", "");
    let out = dir.path().join("db\ntouch injected");
    let output = slurm_database(dir.path(), &sweep, &out);
    assert_bad_input(&output, &["--out", "db\\ntouch injected", "newline"]);
    assert!(!out.exists(), "nothing is written");
    for (name, held) in [
        ("db with spaces", "' '"),
        ("db%j", "'%'"),
        ("db'quote", "'\\''"),
        ("db\"quote", "'\"'"),
    ] {
        let out = dir.path().join(name);
        let output = slurm_database(dir.path(), &sweep, &out);
        assert_bad_input(&output, &["--out", &format!("holds {held}"), "#SBATCH"]);
        assert!(!out.exists(), "nothing is written for {name:?}");
    }
}

/// A free response on the coarse grid flying the rigid-body model `rig.toml` beside it.
const FREE_PITCH: &str = "[case]
name = \"bad_free_pitch\"
[flow]
mach = 0.5
alpha_deg = 5.0
[dynamics]
model = \"rig.toml\"
[time]
periods = 0.5
steps_per_period = 8
";

/// Rigid-body model values no physical case has, which the ODE solver met as `t = inf`, a
/// step size underflow or a stiff problem, are refused by `check` naming the model file, the
/// key and the range; so are lag roots and coefficients beyond a physical range, by `model
/// show`, with the number written as a number.
#[test]
fn rigid_body_and_lag_model_values_outside_their_ranges_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "free.toml", FREE_PITCH);
    let rig = std::fs::read_to_string("models/free_pitch_rig.toml").unwrap();
    let section = std::fs::read_to_string("models/pitch_plunge_section.toml").unwrap();
    for (model, from, to, names) in [
        (
            &rig,
            "inertia = 40.0 ",
            "inertia = 1e-300 ",
            &["inertia = 1e-300", "[0.001, 1e6]"][..],
        ),
        (
            &rig,
            "stiffness = 0.169 ",
            "stiffness = 1e300 ",
            &["stiffness = 1e300", "[0.0002, 20]", "[1.6e-6, 16000]"],
        ),
        (
            &rig,
            "damping_ratio = 0.0 ",
            "damping_ratio = 1e10 ",
            &["damping_ratio = 1e10", "[0, 1]"],
        ),
        (
            &section,
            "reduced_velocity = 3.0 ",
            "reduced_velocity = 1e300 ",
            &["reduced_velocity = 1e300", "[0.1, 1000]"],
        ),
        (
            &section,
            "mass_ratio = 100.0 ",
            "mass_ratio = 1e-300 ",
            &["mass_ratio = 1e-300", "[0.1, 100000]"],
        ),
        (
            &section,
            "damping_ratio_pitch = 0.0 ",
            "damping_ratio_pitch = 2.0 ",
            &["damping_ratio_pitch = 2", "[0, 1]"],
        ),
    ] {
        assert!(model.contains(from), "{from}");
        let path = write(dir.path(), "rig.toml", &model.replace(from, to));
        let output = aerosens(&coarse(&["check", s(&scenario)]));
        assert_bad_input(&output, &[&[s(&path)][..], names].concat());
    }

    let lag = std::fs::read_to_string("models/naca0012_m05_a5_lag.toml").unwrap();
    let first_a1 = lag.lines().find(|l| l.starts_with("a1 = ")).unwrap();
    let first_poles = lag.lines().find(|l| l.starts_with("poles = ")).unwrap();
    for (from, to, names) in [
        (
            first_poles,
            "poles = [0.02, 0.08, 1e300]",
            &["poles` = 1e300", "[5e-6, 500]"][..],
        ),
        (first_a1, "a1 = 1e308", &["a1` = 1e308", "[-1e6, 1e6]"]),
    ] {
        let path = write(dir.path(), "lag.toml", &lag.replacen(from, to, 1));
        let output = aerosens(&["model", "show", s(&path)]);
        assert_bad_input(&output, &[&[s(&path)][..], names].concat());
    }
}

/// The inner iterations of a time step, the coarse levels of the preconditioner and the Slurm
/// counts of a sweep have an upper bound too, named with the key.
#[test]
fn iteration_and_job_array_counts_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let steady = write(dir.path(), "steady.toml", STEADY);
    let pitch = write(dir.path(), "pitch.toml", PITCH);
    for (scenario, set, names) in [
        (
            &pitch,
            "time.inner_iterations=1000000000",
            &["time.inner_iterations = 1000000000", "from 1 to 1000"][..],
        ),
        (
            &pitch,
            "time.inner_iterations=0",
            &["time.inner_iterations = 0", "from 1 to 1000"],
        ),
        (
            &steady,
            "solver.coarse_levels=100000",
            &["solver.coarse_levels = 100000", "from 0 to 16"],
        ),
        (
            &steady,
            "solver.stall_iterations=1000000000000",
            &[
                "solver.stall_iterations = 1000000000000",
                "from 0 to 1000000",
            ],
        ),
        (
            &steady,
            "solver.first_order_iterations=1000000000000",
            &[
                "solver.first_order_iterations = 1000000000000",
                "from 0 to 1000000",
            ],
        ),
        (
            &pitch,
            "time.checkpoint_every=1000000000000",
            &["time.checkpoint_every = 1000000000000", "from 0 to 1000000"],
        ),
        (
            &pitch,
            "time.vtk_every=1000000000000",
            &["time.vtk_every = 1000000000000", "from 0 to 1000000"],
        ),
    ] {
        let output = aerosens(&["check", s(scenario), "--set", set]);
        assert_bad_input(&output, &[&["(--set)"], names].concat());
    }
    let db = dir.path().join("db");
    for (slurm, names) in [
        (
            "lines_per_task = 1000000",
            &["slurm.lines_per_task = 1000000", "from 1 to 100000"][..],
        ),
        (
            "lines_per_task = 0",
            &["slurm.lines_per_task = 0", "from 1"],
        ),
        (
            "max_running = 0",
            &["slurm.max_running = 0", "from 1 to 100000"],
        ),
        (
            "max_running = 1000000",
            &["slurm.max_running = 1000000", "from 1 to 100000"],
        ),
    ] {
        let sweep = sweep_file(
            dir.path(),
            &steady,
            &format!("[[axis]]\nkey = \"flow.mach\"\nvalues = [0.5]\n[slurm]\n{slurm}\n"),
        );
        let output = aerosens(&["database", s(&sweep), "--out", s(&db), "--quiet"]);
        assert_bad_input(&output, &[&["sweep.toml"], names].concat());
        assert!(!db.exists(), "nothing is written for a bad sweep");
    }
}
