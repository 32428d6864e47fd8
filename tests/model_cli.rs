//! `aerosens model build`, `model show` and `export-jsbsim` from the command line: a model
//! built from a fixture summary (hand-written numbers, not a CFD result) shows what it holds,
//! and unusable input exits with status 2 and one line naming the file and the key.

use std::path::Path;

mod common;
use common::{COARSE_GRID, aerosens, assert_bad_input, assert_success, run, summary};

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

/// A frequency-response run folder (written here from exactly rational transfer functions,
/// not a CFD result): `model build` fits the lag model, `model show` prints it, and a model
/// with an unstable lag root is refused naming the key.
#[test]
fn lag_model_is_built_from_a_frequency_response_folder() {
    use aerosens::rom::RationalFunction;
    use nalgebra::Complex;
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    std::fs::create_dir(&run).unwrap();
    let h = |a0: f64, scale: f64| RationalFunction {
        a0,
        a1: 0.5 * scale,
        a2: 0.0,
        poles: vec![0.08, 0.6],
        residues: vec![-scale, 0.4 * scale],
    };
    let functions = [
        ("cl", h(7.2, 1.0), h(7.6, 0.8)),
        ("cd", h(0.05, 0.01), h(0.02, 0.005)),
        ("cm", h(-0.02, -0.3), h(-0.9, -0.2)),
    ];
    let mut header = vec!["k".to_owned()];
    for (c, _, _) in &functions {
        for u in ["alpha", "q"] {
            header.push(format!("h_{u}_{c}_re"));
            header.push(format!("h_{u}_{c}_im"));
        }
    }
    let mut csv = header.join(",") + "\n";
    for i in 0..24 {
        let k = 0.01 * 100f64.powf(i as f64 / 23.0);
        let s = Complex::new(0.0, k);
        let mut row = vec![k.to_string()];
        for (_, alpha, q) in &functions {
            for f in [alpha, q] {
                let v = f.evaluate(s);
                row.extend([v.re.to_string(), v.im.to_string()]);
            }
        }
        csv += &(row.join(",") + "\n");
    }
    std::fs::write(run.join("frequency_response.csv"), csv).unwrap();
    let summary = "{\"case\": \"fixture_lfd\", \"mach\": 0.5, \"alpha_deg\": 5.0, \"ni\": 64, \
                   \"nj\": 32, \"cl\": 0.58, \"cd\": 0.002, \"cm\": 0.004, \"cl_alpha\": 7.2, \
                   \"cd_alpha\": 0.05, \"cm_alpha\": -0.02, \"cl_q\": 7.6, \"cd_q\": 0.02, \
                   \"cm_q\": -0.9, \"frequency_response\": [], \"wall_seconds\": 1.0}";
    std::fs::write(run.join("summary.json"), summary).unwrap();
    let out = dir.path().join("lag.toml");
    let built = aerosens(&[
        "model",
        "build",
        run.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--pivot",
        "0.25,0",
    ]);
    assert!(built.status.success(), "{built:?}");
    let shown = aerosens(&["model", "show", out.to_str().unwrap()]);
    assert!(shown.status.success(), "{shown:?}");
    let text = String::from_utf8_lossy(&shown.stdout);
    assert!(
        text.contains("lag model    rational fit of 24 samples"),
        "{text}"
    );
    assert!(text.contains("cm.alpha"), "{text}");
    assert!(text.contains("b = 0.08"), "{text}");
    let toml = std::fs::read_to_string(&out).unwrap();
    assert!(toml.contains("[lag.cl.alpha]"), "{toml}");
    let first_pole = toml.find("poles = [").unwrap() + "poles = [".len();
    let mut bad = toml.clone();
    bad.insert(first_pole, '-');
    let bad_path = dir.path().join("bad.toml");
    std::fs::write(&bad_path, bad).unwrap();
    let refused = aerosens(&["model", "show", bad_path.to_str().unwrap()]);
    assert_bad_input(&refused, &["bad.toml", "lag.cl.alpha.poles", "> 0"]);
}

/// The lag model fitted to the reference grid's frequency response (tests/fixtures/lfd_reference)
/// is well conditioned: in every coefficient and input the residues add up to no more than 100
/// times the largest sample (an unguarded fit of 6 nearly coincident roots had residues of
/// 1e10 cancelling one another), and it holds the samples to 1.5 %.
#[test]
fn lag_model_of_the_reference_frequency_response_is_well_conditioned() {
    let dir = tempfile::tempdir().unwrap();
    let run = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/lfd_reference");
    let out = dir.path().join("reference.toml");
    let built = aerosens(&[
        "model",
        "build",
        run,
        "--out",
        out.to_str().unwrap(),
        "--pivot",
        "0.25,0",
    ]);
    assert!(built.status.success(), "{built:?}");
    let model: toml::Table = std::fs::read_to_string(&out).unwrap().parse().unwrap();
    let mut reader = csv::Reader::from_path(format!("{run}/frequency_response.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    for c in ["cl", "cd", "cm"] {
        for u in ["alpha", "q"] {
            let column = |part: &str| {
                let name = format!("h_{u}_{c}_{part}");
                let i = header.iter().position(|h| h == name).unwrap();
                rows.iter().map(move |r| r[i].parse::<f64>().unwrap())
            };
            let size = column("re")
                .zip(column("im"))
                .map(|(re, im)| re.hypot(im))
                .fold(0.0, f64::max);
            let fit = model["lag"][c][u].as_table().unwrap();
            let residues: f64 = fit["residues"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| r.as_float().unwrap().abs())
                .sum();
            let error = fit["fit_error"].as_float().unwrap();
            println!(
                "{c}.{u}: sum |r| = {residues:.3}, largest |H| = {size:.3}, error {error:.2e}"
            );
            assert!(
                residues <= 100.0 * size,
                "{c}.{u}: {residues} against {size}"
            );
            assert!(error < 1.5e-2, "{c}.{u}: fit error {error}");
        }
    }
}

/// The summary a run writes is the one `model build` reads: the model built from a coarse
/// steady run with sensitivities, and from a coarse forced-pitching run, holds the run's
/// loads and derivatives exactly (steady values, and cycle means).
#[test]
fn a_model_built_from_a_run_holds_its_summary_values() {
    let dir = tempfile::tempdir().unwrap();
    let steady = dir.path().join("steady");
    let mut overrides = COARSE_GRID.to_vec();
    overrides.push("sensitivities.enabled=true");
    assert_success(&run("scenarios/naca0012_steady.toml", &steady, &overrides));
    let pitch = dir.path().join("pitch");
    let mut overrides = COARSE_GRID.to_vec();
    overrides.extend([
        "time.steps_per_period=16",
        "time.periods=1",
        "sensitivities.plunge_cross_check=false",
    ]);
    assert_success(&run("scenarios/paper_k0814.toml", &pitch, &overrides));
    // Each run's folder holds its scenario as run, which gives the pivot and the reference
    // angle: without it both builds fail for want of a pivot.
    for (run_dir, suffix) in [(&steady, ""), (&pitch, "_mean")] {
        assert!(run_dir.join("scenario.toml").is_file());
        let model = dir.path().join(format!("model{suffix}.toml"));
        let built = aerosens(&[
            "model",
            "build",
            run_dir.to_str().unwrap(),
            "--out",
            model.to_str().unwrap(),
        ]);
        assert_success(&built);
        let s = summary(run_dir);
        let m: toml::Table = std::fs::read_to_string(&model).unwrap().parse().unwrap();
        for key in ["cl_alpha", "cl_alphadot", "cd_q", "cm_alphaddot", "cm_qdot"] {
            assert_eq!(
                m["derivatives"][key].as_float(),
                s[format!("{key}{suffix}")].as_f64(),
                "{key} of {}",
                run_dir.display()
            );
        }
        for key in ["cl", "cd", "cm"] {
            assert_eq!(
                m["reference"][key].as_float(),
                s[format!("{key}{suffix}")].as_f64(),
                "{key} of {}",
                run_dir.display()
            );
        }
    }
}

/// The wing's chord and span are lengths an aircraft can have: not zero, and not
/// `--chord-ft 1e300`, which wrote an infinite wing area into the JSBSim file with exit
/// status 0.
#[test]
fn export_refuses_a_wing_no_aircraft_has() {
    let dir = tempfile::tempdir().unwrap();
    let model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/naca0012_m05_a5_lag.toml"
    );
    let xml = dir.path().join("a.xml");
    for (chord, span, named) in [
        ("1e300", "20", "--chord-ft 1e300"),
        ("0", "10", "--chord-ft 0.0"),
        ("5", "NaN", "--span-ft NaN"),
    ] {
        let export = aerosens(&[
            "export-jsbsim",
            model,
            "--out",
            xml.to_str().unwrap(),
            "--chord-ft",
            chord,
            "--span-ft",
            span,
        ]);
        assert_bad_input(&export, &[named, "in feet in (0, 10000]"]);
        assert!(!xml.exists());
    }
}
