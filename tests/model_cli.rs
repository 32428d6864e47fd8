//! `aerosens model build`, `model show` and `export-jsbsim` from the command line: a model
//! built from a fixture summary (hand-written numbers, not a CFD result) shows what it holds,
//! and unusable input exits with status 2 and one line naming the file and the key.

use std::path::Path;

mod common;
use common::{aerosens, assert_bad_input};

fn build_fixture(dir: &Path) -> String {
    let run = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rom_steady_run");
    let out = dir.join("m.toml").to_str().unwrap().to_owned();
    let built = aerosens(&[
        "model",
        "build",
        run.to_str().unwrap(),
        "--out",
        &out,
        "--pivot",
        "0.25,0",
        "--alpha-range-deg",
        "1.5,2.5",
    ]);
    assert!(built.status.success(), "{built:?}");
    out
}

#[test]
fn built_model_shows_its_provenance_validity_and_derivatives() {
    let dir = tempfile::tempdir().unwrap();
    let model = build_fixture(dir.path());
    let shown = aerosens(&["model", "show", &model]);
    assert!(shown.status.success(), "{shown:?}");
    let text = String::from_utf8_lossy(&shown.stdout);
    assert!(
        text.contains("fixture_steady, grid 64 x 32; steady run"),
        "{text}"
    );
    assert!(
        text.contains("M = 0.5, alpha in [1.5, 2.5] deg, pivot (0.25, 0)"),
        "{text}"
    );
    assert!(
        text.contains("Cl = 0.24, Cd = 0.0012, Cm = -0.0035"),
        "{text}"
    );
    let cm_row = text
        .lines()
        .find(|l| l.trim_start().starts_with("cm "))
        .unwrap();
    assert!(cm_row.contains("-0.910000"), "{cm_row}");
}

#[test]
fn model_with_a_missing_derivative_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let model = build_fixture(dir.path());
    let text = std::fs::read_to_string(&model).unwrap();
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("cl_alphadot ="))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&model, text).unwrap();
    assert_bad_input(
        &aerosens(&["model", "show", &model]),
        &[&model, "missing `derivatives.cl_alphadot`"],
    );
    let xml = dir.path().join("a.xml");
    let export = aerosens(&[
        "export-jsbsim",
        &model,
        "--out",
        xml.to_str().unwrap(),
        "--chord-ft",
        "1",
        "--span-ft",
        "1",
    ]);
    assert_bad_input(&export, &[&model, "cl_alphadot"]);
    assert!(!xml.exists());
}

#[test]
fn model_with_a_non_finite_value_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let model = build_fixture(dir.path());
    let text = std::fs::read_to_string(&model).unwrap();
    std::fs::write(&model, text.replace("cm_q = -0.91", "cm_q = inf")).unwrap();
    assert_bad_input(
        &aerosens(&["model", "show", &model]),
        &[&model, "`derivatives.cm_q` = inf: must be a finite number"],
    );
}

#[test]
fn run_folder_without_summary_or_pivot_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.toml");
    let empty = dir.path().to_str().unwrap();
    assert_bad_input(
        &aerosens(&["model", "build", empty, "--out", out.to_str().unwrap()]),
        &["summary.json", "cannot read"],
    );
    let run = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rom_steady_run");
    assert_bad_input(
        &aerosens(&[
            "model",
            "build",
            run.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]),
        &["summary.json", "missing `pivot`"],
    );
    assert!(!out.exists());
}

#[test]
fn non_positive_chord_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let model = build_fixture(dir.path());
    let xml = dir.path().join("a.xml");
    let export = aerosens(&[
        "export-jsbsim",
        &model,
        "--out",
        xml.to_str().unwrap(),
        "--chord-ft",
        "0",
        "--span-ft",
        "10",
    ]);
    assert_bad_input(&export, &["chord", "positive"]);
}
