//! `aerosens export-jsbsim` checked with the real client: JSBSim (the `jsbsim` Python package)
//! loads an aircraft whose aerodynamics is the exported section, and the coefficients it
//! computes at its own alpha, q, alpha_dot and c/(2V) equal the reduced-order model's at the
//! same state. The model is built from a hand-written fixture summary (made-up numbers, not a
//! CFD result) through the CLI.

use std::path::{Path, PathBuf};

mod common;
use common::aerosens;
use common::python::run_client;

use aerosens::kinematics::Kinematics;
use aerosens::rom::{ModelFile, Rom};

const CHORD_FT: &str = "5";
const SPAN_FT: &str = "20";

fn fixture_run() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rom_steady_run")
}

/// Builds the fixture model and exports it; returns (model path, XML path).
fn export(dir: &Path) -> (PathBuf, PathBuf) {
    let model = dir.join("models/fixture.toml");
    let xml = dir.join("aero.xml");
    let run = fixture_run();
    let built = aerosens(&[
        "model",
        "build",
        run.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
        "--pivot",
        "0.25,0",
    ]);
    assert!(built.status.success(), "{built:?}");
    let exported = aerosens(&[
        "export-jsbsim",
        model.to_str().unwrap(),
        "--out",
        xml.to_str().unwrap(),
        "--chord-ft",
        CHORD_FT,
        "--span-ft",
        SPAN_FT,
    ]);
    assert!(exported.status.success(), "{exported:?}");
    (model, xml)
}

/// The section names JSBSim's own properties, leaves the second rates out and says so, and
/// tells where AERORP must be.
#[test]
fn exported_section_uses_jsbsim_properties_and_states_its_limits() {
    let dir = tempfile::tempdir().unwrap();
    let (_, xml) = export(dir.path());
    let text = std::fs::read_to_string(xml).unwrap();
    for property in [
        "aero/qbar-psf",
        "metrics/Sw-sqft",
        "metrics/cbarw-ft",
        "aero/alpha-rad",
        "aero/ci2vel",
        "velocities/q-aero-rad_sec",
        "aero/alphadot-rad_sec",
    ] {
        assert!(
            text.contains(&format!("<property>{property}</property>")),
            "{property}"
        );
    }
    for axis in ["LIFT", "DRAG", "PITCH"] {
        assert!(text.contains(&format!("<axis name=\"{axis}\">")), "{axis}");
    }
    assert!(text.contains("Left out: the alpha_ddot and q_dot terms"));
    assert!(text.contains("put the aircraft's AERORP at the pivot"));
    assert!(text.contains("<wingarea unit=\"FT2\"> 100 </wingarea>"));
    assert!(!text.contains("alphaddot-rad"), "no invented property");
}

#[test]
fn jsbsim_coefficients_equal_the_reduced_order_model() {
    let dir = tempfile::tempdir().unwrap();
    let (model_path, xml) = export(dir.path());
    let stdout = run_client(
        "jsbsim_check.py",
        &[xml.to_str().unwrap(), CHORD_FT, SPAN_FT],
    );
    let rom = Rom::from_model_file(&ModelFile::load(&model_path).unwrap());
    let states: Vec<serde_json::Value> = stdout
        .lines()
        .filter(|line| line.starts_with('{'))
        .map(|line| serde_json::from_str(line).unwrap())
        .collect();
    assert_eq!(states.len(), 3, "{stdout}");
    let mut worst = 0.0f64;
    for state in &states {
        let get = |key: &str| state[key].as_f64().unwrap();
        // The ROM's kinematics in solver units at any speed V: a rate g with g^ = g_dim c/(2V)
        // is g^ 2V (chord 1); JSBSim's c/(2V) is aero/ci2vel.
        let v = 0.5;
        let ci2vel = get("aero/ci2vel");
        let kin = Kinematics {
            alpha: get("aero/alpha-rad"),
            alpha_dot: get("aero/alphadot-rad_sec") * ci2vel * 2.0 * v,
            q: get("velocities/q-aero-rad_sec") * ci2vel * 2.0 * v,
            ..Kinematics::steady(v, 0.0)
        };
        let c = rom.coefficients(&kin).unwrap();
        for (key, expected) in [
            ("aero/coefficient/CL_total", c.cl),
            ("aero/coefficient/CD_total", c.cd),
            ("aero/coefficient/Cm_total", c.cm),
        ] {
            let relative = (get(key) - expected).abs() / expected.abs();
            worst = worst.max(relative);
            assert!(relative < 1e-9, "{key}: JSBSim {} ROM {expected}", get(key));
        }
    }
    // The states exercise every exported term: rates far from zero.
    assert!(
        states
            .iter()
            .any(|s| s["velocities/q-aero-rad_sec"].as_f64().unwrap().abs() > 0.1)
    );
    assert!(
        states
            .iter()
            .all(|s| s["aero/alphadot-rad_sec"].as_f64().unwrap().abs() > 0.01)
    );
    println!("JSBSim against the ROM: worst relative difference {worst:.2e}");
}
