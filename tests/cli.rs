//! The `aerosens` binary: every class of bad input exits with status 2 and one `error:` line
//! naming the scenario file and the field; `check` prints the setup with overrides applied.

use std::path::Path;
use std::process::{Command, Output};

const VALID: &str = "[case]\nname = \"cli\"\n[flow]\nmach = 0.5\nalpha_deg = 1.25\n";

fn aerosens(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerosens"))
        .args(args)
        .output()
        .expect("the binary runs")
}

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
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr: {stderr}");
    assert!(output.stdout.is_empty(), "nothing on stdout");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains(file), "`{file}` not named: {stderr}");
    for name in names {
        assert!(stderr.contains(name), "`{name}` not named: {stderr}");
    }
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
    assert_rejected(&VALID.replace("0.5", "0.0"), &[], &["flow.mach", "(0, 1)"]);
}

#[test]
fn supersonic_mach_is_bad_input() {
    assert_rejected(
        &VALID.replace("0.5", "1.2"),
        &[],
        &["flow.mach = 1.2", "(0, 1)"],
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
