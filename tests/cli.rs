//! The `aerosens` binary: every class of bad input exits with status 2 and one `error:` line
//! naming the scenario file and the field; `check` prints the setup with overrides applied.

use std::path::Path;
use std::process::Output;

mod common;
use common::aerosens;

const VALID: &str = "[case]\nname = \"cli\"\n[flow]\nmach = 0.5\nalpha_deg = 1.25\n";

/// Writes `text` as `bad.toml` in `dir` and returns its path as a string.
fn scenario_file(dir: &Path, text: &str) -> String {
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).expect("write scenario");
    path.to_str().expect("UTF-8 temp path").to_owned()
}

/// Runs `check` on `text` with `overrides` and asserts a bad-input failure naming the file and
/// each of `names`.
fn assert_rejected(text: &str, overrides: &[&str], names: &[&str]) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = scenario_file(dir.path(), text);
    let mut args = vec!["check", path.as_str()];
    for set in overrides {
        args.extend(["--set", set]);
    }
    assert_bad_input(&aerosens(&args), &path, names);
}

fn assert_bad_input(output: &Output, file: &str, names: &[&str]) {
    common::assert_bad_input(output, &[&[file][..], names].concat());
}

#[test]
fn unknown_key_in_a_table_is_bad_input() {
    let text = VALID.replace("mach =", "machh =");
    assert_rejected(&text, &[], &["machh", "[flow]", "mach, alpha_deg, gamma"]);
}

#[test]
fn unknown_key_at_top_level_is_bad_input() {
    assert_rejected(
        &format!("title = \"x\"\n{VALID}"),
        &[],
        &["title", "top level"],
    );
}

#[test]
fn missing_required_field_is_bad_input() {
    let text = VALID.replace("alpha_deg = 1.25\n", "");
    assert_rejected(&text, &[], &["missing field flow.alpha_deg"]);
}

#[test]
fn mach_zero_is_bad_input() {
    assert_rejected(
        &VALID.replace("0.5", "0.0"),
        &[],
        &["flow.mach", "[0.1, 1)"],
    );
}

#[test]
fn supersonic_mach_is_bad_input() {
    assert_rejected(
        &VALID.replace("0.5", "1.2"),
        &[],
        &["flow.mach = 1.2", "[0.1, 1)"],
    );
}

#[test]
fn nan_is_bad_input() {
    assert_rejected(
        &VALID.replace("1.25", "nan"),
        &[],
        &["flow.alpha_deg = nan", "finite"],
    );
}

#[test]
fn infinity_is_bad_input() {
    let text = VALID.replace("alpha_deg = 1.25", "alpha_deg = 1.25\ngamma = inf");
    assert_rejected(&text, &[], &["flow.gamma = inf", "finite"]);
}

#[test]
fn zero_cells_around_is_bad_input() {
    assert_rejected(&format!("{VALID}[grid]\nni = 0\n"), &[], &["grid.ni = 0"]);
}

#[test]
fn zero_cells_outward_is_bad_input() {
    assert_rejected(&format!("{VALID}[grid]\nnj = 0\n"), &[], &["grid.nj = 0"]);
}

#[test]
fn far_field_inside_the_body_is_bad_input() {
    assert_rejected(
        &format!("{VALID}[grid]\nfar_field_radius = 0.5\n"),
        &[],
        &["grid.far_field_radius = 0.5", ">= 2"],
    );
}

#[test]
fn grid_file_with_generator_fields_is_bad_input() {
    assert_rejected(
        &format!("{VALID}[grid]\nfile = \"o.p3d\"\nni = 64\n"),
        &[],
        &["grid", "`file`", "`ni`"],
    );
}

#[test]
fn set_without_equals_is_bad_input() {
    assert_rejected(VALID, &["flow.mach"], &["--set `flow.mach`", "KEY=VALUE"]);
}

#[test]
fn set_with_empty_key_is_bad_input() {
    assert_rejected(VALID, &["=0.6"], &["--set `=0.6`"]);
    assert_rejected(VALID, &["flow.=0.6"], &["--set `flow.=0.6`"]);
}

#[test]
fn set_of_unknown_key_is_bad_input() {
    assert_rejected(VALID, &["flow.machh=0.6"], &["(--set)", "machh", "[flow]"]);
}

#[test]
fn set_of_out_of_range_value_is_bad_input() {
    assert_rejected(VALID, &["flow.mach=1.2"], &["(--set)", "flow.mach = 1.2"]);
}

#[test]
fn missing_scenario_file_is_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("absent.toml");
    let path = path.to_str().expect("UTF-8 temp path");
    assert_bad_input(&aerosens(&["check", path]), path, &["cannot read"]);
}

#[test]
fn scenario_path_that_is_a_folder_is_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().to_str().expect("UTF-8 temp path");
    assert_bad_input(&aerosens(&["check", path]), path, &["cannot read"]);
}

#[test]
fn run_rejects_bad_overrides_of_the_embedded_default() {
    let output = aerosens(&["run", "--quiet", "--set", "grid.ni=0"]);
    assert_bad_input(&output, "<embedded default>", &["grid.ni = 0"]);
}

#[test]
fn usage_error_is_bad_input() {
    let output = aerosens(&["run", "--no-such-option"]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn check_prints_the_setup_with_overrides_applied() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = scenario_file(dir.path(), VALID);
    let output = aerosens(&[
        "check",
        &path,
        "--set",
        "flow.mach=0.6",
        "--set",
        "grid.ni=128",
        "--set",
        "solver.flux=hllc",
        "--set",
        "geometry.pivot=[0.3,0.0]",
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for expected in [
        "case      cli",
        "M = 0.6",
        "128 x 100",
        "HLLC flux",
        "pivot (0.3, 0)",
    ] {
        assert!(stdout.contains(expected), "`{expected}` not in\n{stdout}");
    }
}

/// A scenario file naming a grid file, written in `dir` beside `grid`.
fn grid_scenario(dir: &Path, grid: &str) -> String {
    scenario_file(dir, &format!("{VALID}[grid]\nfile = \"{grid}\"\n"))
}

#[test]
fn unreadable_grid_file_is_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = grid_scenario(dir.path(), "missing.p3d");
    assert_bad_input(&aerosens(&["check", &path]), "missing.p3d", &[]);
}

#[test]
fn grid_with_an_inverted_cell_is_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    // A 4 x 2-cell ring around the unit square whose middle ring node 1 is pulled inside the
    // wall, which turns two cells inside out.
    let wall = [(1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0), (1.0, 0.0)];
    let scale = [1.0, 2.0, 4.0];
    let mut xs = vec![];
    let mut ys = vec![];
    for (j, s) in scale.iter().enumerate() {
        for (i, (x, y)) in wall.iter().enumerate() {
            let s = if j == 1 && i == 1 { 0.2 } else { *s };
            xs.push(x * s);
            ys.push(y * s);
        }
    }
    let numbers = |v: &[f64]| {
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let text = format!("1\n5 3\n{}\n{}\n", numbers(&xs), numbers(&ys));
    std::fs::write(dir.path().join("inverted.p3d"), text).expect("write grid");
    let path = grid_scenario(dir.path(), "inverted.p3d");
    assert_bad_input(&aerosens(&["check", &path]), "inverted.p3d", &["cell"]);
}

/// Runs the steady reference scenario on a 32 x 8 grid into `out` with further `--set`
/// overrides.
fn run_on_a_tiny_grid(out: &Path, overrides: &[&str]) -> Output {
    let mut args = vec![
        "run",
        "scenarios/naca0012_steady.toml",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    for set in ["grid.ni=32", "grid.nj=8"].iter().chain(overrides) {
        args.extend(["--set", set]);
    }
    aerosens(&args)
}

/// A run on a tiny grid writes every output, and summary.json carries the flat keys.
#[test]
fn run_writes_all_outputs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    let output = run_on_a_tiny_grid(&out, &["solver.residual_drop_orders=6"]);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for file in [
        "history.csv",
        "surface.csv",
        "field.vts",
        "steady.png",
        "summary.json",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "cl",
        "cd",
        "cm",
        "residual_drop_orders",
        "iterations",
        "wall_seconds",
    ] {
        assert!(summary[key].is_number(), "{key} in {summary}");
    }
    assert!(summary["residual_drop_orders"].as_f64().unwrap() >= 6.0);
    let surface = std::fs::read_to_string(out.join("surface.csv")).unwrap();
    assert_eq!(surface.lines().next(), Some("x,y,cp"));
    assert_eq!(surface.lines().count(), 33);
}

/// A diverging run stops with exit status 1 and a message naming the iteration and the cell;
/// the history file stays readable. The case is a Newton step at CFL 1e300, which leaves no
/// pseudo-time term: the positivity damping keeps density and pressure positive, but the
/// state ends non-finite. Each failed step is taken back and tried again at a tenth of the
/// CFL number, eight times, before the run gives up naming the setting to change. An
/// impulsive start at CFL 1e5, which diverged at iteration 1 before the damping, converges.
#[test]
fn diverging_run_names_the_iteration_and_the_cell() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    let output = run_on_a_tiny_grid(
        &out,
        &[
            "flow.mach=0.95",
            "flow.alpha_deg=29",
            "solver.cfl=1e300",
            "solver.cfl_max=1e300",
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("diverged at iteration ") && stderr.contains("cell (i = "),
        "{stderr}"
    );
    assert!(stderr.contains("solver.cfl"), "{stderr}");
    // Before giving up, each failed step was taken back: the next iteration measured the
    // state before it again, at a tenth of the CFL number.
    let history = std::fs::read_to_string(out.join("history.csv")).expect("history");
    let rows: Vec<Vec<f64>> = history
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let retried = rows
        .windows(2)
        .filter(|w| w[1][1] == w[0][1] && (w[1][6] / w[0][6] - 0.1).abs() < 1e-9)
        .count();
    assert_eq!(retried, 8, "{history}");
}

/// With the sensitivities on, a steady run writes the fifteen derivatives to summary.json
/// (keys `cl_alpha`, ..., `cm_qdot`) and to derivatives.csv beside the thin-airfoil guide, and
/// prints the main ones; the lift slope is that of a thin airfoil within tens of percent.
#[test]
fn steady_run_with_sensitivities_writes_the_derivatives() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    let output = run_on_a_tiny_grid(
        &out,
        &["sensitivities.enabled=true", "grid.ni=48", "grid.nj=16"],
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        stdout.contains("Cl_alpha = ") && stdout.contains("Cm_q = "),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for c in ["cl", "cd", "cm"] {
        for g in ["alpha", "alphadot", "alphaddot", "q", "qdot"] {
            assert!(
                summary[format!("{c}_{g}")].is_number(),
                "{c}_{g} in {summary}"
            );
        }
    }
    let cl_alpha = summary["cl_alpha"].as_f64().unwrap();
    assert!((5.0..10.0).contains(&cl_alpha), "Cl_alpha {cl_alpha}");
    let table = std::fs::read_to_string(out.join("derivatives.csv")).unwrap();
    assert_eq!(
        table.lines().next(),
        Some("derivative,value,thin_airfoil_guide")
    );
    assert_eq!(table.lines().count(), 16);
    assert!(table.contains("cl_q,"));
}

/// The explicit scheme does not carry tangents: asking for both is bad input.
#[test]
fn sensitivities_with_the_explicit_scheme_are_bad_input() {
    assert_rejected(
        "[case]\nname = \"x\"\n[flow]\nmach = 0.5\nalpha_deg = 5.0\n\
         [motion]\nkind = \"pitch\"\nalpha0_deg = 5.0\nalpha1_deg = 0.2\nk = 0.08\n\
         [time]\nscheme = \"ssprk3\"\nperiods = 1.0\nsteps_per_period = 16\n\
         [sensitivities]\nenabled = true\n",
        &[],
        &["sensitivities.enabled", "bdf2"],
    );
}

/// The tangent tolerances must lie in (0, 1); the error names the key.
#[test]
fn tangent_tolerances_outside_the_unit_interval_are_bad_input() {
    for (key, value) in [
        ("sensitivities.tolerance", "0"),
        ("sensitivities.steady_tolerance", "1.5"),
    ] {
        assert_rejected(VALID, &[&format!("{key}={value}")], &[key]);
    }
}

/// `aerosens convergence` runs the steady reference (M = 0.5, alpha = 1.25 deg) on three
/// O-grids of 64, 128 and 256 cells around and writes each run, the table, the figure and
/// the summary. The lift converges monotonically at an order between one and two (the
/// limiter and the wall extrapolation are first order where they act), and its Richardson
/// extrapolate lands within 0.2 % of Vassberg and Jameson's extrapolated value (0.179784
/// for the unscaled section; measured 0.17968, 0.06 % below).
#[test]
fn convergence_study_gives_the_lift_its_order_and_error_bar() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("study");
    let output = aerosens(&[
        "convergence",
        "scenarios/naca0012_steady.toml",
        "--sizes",
        "64,128,256",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "output.vtk=false",
        "--set",
        "output.plots=false",
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for file in [
        "convergence.csv",
        "convergence.png",
        "summary.json",
        "n64/summary.json",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    let cl = summary["quantities"]
        .as_array()
        .and_then(|q| q.iter().find(|q| q["name"] == "cl"))
        .expect("cl studied");
    assert_eq!(cl["behaviour"], "monotone", "{cl}");
    let order = cl["observed_order"].as_f64().expect("order");
    assert!((1.0..2.2).contains(&order), "order {order}");
    let extrapolated = cl["extrapolated"].as_f64().expect("extrapolate") * 1.00893;
    assert!(
        (extrapolated / 0.179784 - 1.0).abs() < 0.002,
        "{extrapolated}"
    );
    assert!(cl["gci_fine"].as_f64().expect("GCI") > 0.0);
}

/// A study needs three sizes, each twice the one before: anything else is bad input.
#[test]
fn convergence_study_refuses_sizes_that_are_not_a_family() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("study");
    for sizes in ["64,128", "64,128,200"] {
        let output = aerosens(&[
            "convergence",
            "scenarios/naca0012_steady.toml",
            "--sizes",
            sizes,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(output.status.code(), Some(2), "{sizes}");
        assert!(String::from_utf8_lossy(&output.stderr).contains("--sizes"));
        assert!(!out.exists());
    }
}

/// A tangent solve does not start from a steady state that did not converge: with three
/// iterations allowed the run stops with exit status 1 naming the key that allows it, and
/// with that key it runs and records the shortfall.
#[test]
fn an_unconverged_steady_state_starts_nothing_unless_allowed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    let limited = ["solver.max_iterations=3", "sensitivities.enabled=true"];
    let output = run_on_a_tiny_grid(&out, &limited);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("did not converge") && stderr.contains("solver.allow_unconverged_start"),
        "{stderr}"
    );
    let allowed = [
        limited[0],
        limited[1],
        "solver.allow_unconverged_start=true",
    ];
    let output = run_on_a_tiny_grid(&out, &allowed);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["converged"], false);
    assert!(summary["cl_alpha"].as_f64().is_some());
}

/// Runs `aerosens convergence` of the steady reference on O-grids of 32, 64 and 128 cells
/// around with `overrides`, and returns the lift's study from its summary.
fn lift_study(out: &Path, overrides: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "convergence",
        "scenarios/naca0012_steady.toml",
        "--sizes",
        "32,64,128",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    for set in ["output.vtk=false", "output.plots=false"]
        .iter()
        .chain(overrides)
    {
        args.extend(["--set", set]);
    }
    let output = aerosens(&args);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    summary["quantities"]
        .as_array()
        .and_then(|q| q.iter().find(|q| q["name"] == "cl").cloned())
        .expect("cl studied")
}

/// The mirror ghost behind the wall makes every wall-normal profile an extremum at the first
/// cell, where the limiter clips the slope: the lift converges at order 1.12 on these grids.
/// Extrapolated, the ghost leaves linear profiles linear and the order rises to 1.72, with an
/// extrapolate 0.1 % from Vassberg and Jameson's (0.17961 against 0.179784 for the unscaled
/// section).
#[test]
fn an_extrapolated_wall_ghost_raises_the_order_of_the_lift() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mirror = lift_study(&dir.path().join("mirror"), &[]);
    let extrapolated = lift_study(
        &dir.path().join("extrapolated"),
        &["solver.wall_ghost=extrapolated"],
    );
    let order = |s: &serde_json::Value| s["observed_order"].as_f64().expect("order");
    assert!(order(&mirror) < 1.3, "{mirror}");
    assert!(order(&extrapolated) > 1.5, "{extrapolated}");
    let limit = extrapolated["extrapolated"].as_f64().expect("extrapolate") * 1.00893;
    assert!((limit / 0.179784 - 1.0).abs() < 0.003, "{limit}");
}

/// A run into the folder of an earlier run of another kind leaves only its own results: the
/// steady run after a forced one removes the forced run's derivatives, reconstruction,
/// checkpoint and its plunge and harmonic subfolders, and keeps a file of the user's.
#[test]
fn a_run_into_an_old_results_folder_leaves_only_its_own_results() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let forced = scenarios.join("paper_k0814_coarse.toml");
    let steady = scenarios.join("naca0012_steady.toml");
    let run = |scenario: &Path, extra: &[&str]| {
        let mut args = vec!["run", scenario.to_str().unwrap(), "--quiet", "--out"];
        args.push(out.to_str().unwrap());
        for set in extra {
            args.extend(["--set", set]);
        }
        let output = aerosens(&args);
        assert_eq!(output.status.code(), Some(0), "{output:?}");
    };
    run(&forced, &["time.periods=0.25", "time.checkpoint_every=2"]);
    for left in [
        "derivatives.csv",
        "reconstruction.csv",
        "checkpoint.bin",
        "plunge",
    ] {
        assert!(out.join(left).exists(), "the forced run wrote {left}");
    }
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    run(&steady, &["grid.ni=32", "grid.nj=8"]);
    for gone in [
        "derivatives.csv",
        "reconstruction.csv",
        "checkpoint.bin",
        "plunge",
        "harmonic",
        "loops.png",
    ] {
        assert!(!out.join(gone).exists(), "{gone} of the forced run is left");
    }
    for kept in ["summary.json", "surface.csv", "history.csv", "notes.txt"] {
        assert!(out.join(kept).exists(), "{kept}");
    }
}

/// `--resume` checks what it continues: a history cut short before the checkpoint's step, or a
/// scenario asking for fewer steps than the checkpoint holds, is refused (exit status 2); an
/// intact run resumes with the steady start of the first run in its summary.
#[test]
fn a_resume_refuses_a_cut_history_and_a_shorter_run_and_keeps_the_steady_start() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("forced");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_k0814_coarse.toml");
    let run = |periods: &str, resume: bool| {
        let periods = format!("time.periods={periods}");
        let mut args = vec!["run", scenario.to_str().unwrap(), "--quiet", "--out"];
        args.push(out.to_str().unwrap());
        args.extend(["--set", &periods, "--set", "time.checkpoint_every=4"]);
        if resume {
            args.push("--resume");
        }
        aerosens(&args)
    };
    let first = run("0.5", false);
    assert_eq!(first.status.code(), Some(0), "{first:?}");
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let steady_keys = |out: &Path| {
        let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
        let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
        summary["steady_iterations"].as_u64()
    };
    let iterations = steady_keys(&out).expect("the first run records its steady start");

    let shorter = run("0.25", true);
    let stderr = String::from_utf8_lossy(&shorter.stderr);
    assert_eq!(shorter.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("beyond"), "{stderr}");

    let cut: String = history.lines().take(4).map(|l| format!("{l}\n")).collect();
    std::fs::write(out.join("history.csv"), cut).unwrap();
    let after_cut = run("1", true);
    let stderr = String::from_utf8_lossy(&after_cut.stderr);
    assert_eq!(after_cut.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("cut short") && stderr.contains("history.csv"),
        "{stderr}"
    );

    std::fs::write(out.join("history.csv"), &history).unwrap();
    let resumed = run("1", true);
    assert_eq!(resumed.status.code(), Some(0), "{resumed:?}");
    assert_eq!(steady_keys(&out), Some(iterations));
}
