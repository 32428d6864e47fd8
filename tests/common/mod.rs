//! What several test files share: the coarse grid, running the binary, reading its outputs,
//! and the Python clients the plugin tests drive.
// Each test file is its own crate and uses a part of these helpers.
#![allow(dead_code)]

pub mod flow;
pub mod python;
pub mod sweep;

use std::collections::HashMap;
use std::path::Path;
use std::process::{Command, Output};

/// Overrides that put a scenario on the coarse O-grid of the tests: 48 x 16 cells, far field at
/// 20 chords, a uniform wall spacing of 0.0125 chords.
pub const COARSE_GRID: [&str; 6] = [
    "grid.ni=48",
    "grid.nj=16",
    "grid.wall_spacing=0.0125",
    "grid.leading_edge_spacing=0.0125",
    "grid.trailing_edge_spacing=0.0125",
    "grid.far_field_radius=20",
];

/// Runs the `aerosens` binary with `args`.
pub fn aerosens(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerosens"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `aerosens run SCENARIO --quiet --out OUT` with a `--set` for each of `overrides`.
pub fn run<S: AsRef<str>>(
    scenario: &str,
    out: &Path,
    overrides: impl IntoIterator<Item = S>,
) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aerosens"));
    cmd.args(["run", scenario, "--quiet", "--out"]).arg(out);
    for set in overrides {
        cmd.args(["--set", set.as_ref()]);
    }
    cmd.output().expect("the binary runs")
}

/// Asserts exit status 0, showing both streams otherwise.
pub fn assert_success(output: &Output) {
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// Asserts a bad-input failure: exit status 2, nothing on stdout, one `error:` line on stderr
/// that contains each of `names`.
pub fn assert_bad_input(output: &Output, names: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr: {stderr}");
    assert!(
        output.stdout.is_empty(),
        "nothing on stdout: {}",
        String::from_utf8_lossy(&output.stdout)
    );
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    for name in names {
        assert!(stderr.contains(name), "`{name}` not named: {stderr}");
    }
}

/// The `summary.json` of a run's output folder.
pub fn summary(out: &Path) -> serde_json::Value {
    let path = out.join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The columns of a CSV file of numbers by name.
pub fn columns(file: &Path) -> HashMap<String, Vec<f64>> {
    let mut reader =
        csv::Reader::from_path(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let names: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let mut columns: HashMap<String, Vec<f64>> =
        names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for record in reader.records() {
        for (name, value) in names.iter().zip(record.unwrap().iter()) {
            columns.get_mut(name).unwrap().push(value.parse().unwrap());
        }
    }
    columns
}
