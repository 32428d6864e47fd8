//! `aerosens export-jsbsim` checked with the real client: JSBSim (the `jsbsim` Python package)
//! loads an aircraft whose aerodynamics is the exported section, and the coefficients it
//! computes at its own alpha, q, alpha_dot and c/(2V) equal the reduced-order model's at the
//! same state (a Taylor model built from a hand-written fixture summary, made-up numbers, not
//! a CFD result, through the CLI). The lag model of the shipped reference model flies in
//! JSBSim with its lag filters, and JSBSim's coefficients along its own free flight converge
//! to the lag model's along the same history as JSBSim's step falls.

use std::path::{Path, PathBuf};

mod common;
use common::python::run_client;
use common::{aerosens, assert_bad_input, assert_success};

use aerosens::aero_model::AeroModel;
use aerosens::kinematics::Kinematics;
use aerosens::rom::{LagInput, LagRom, ModelFile, Rom};
use aerosens::sensitivity::Coefficient;

const CHORD_FT: &str = "5";
const SPAN_FT: &str = "20";

fn fixture_run() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rom_steady_run")
}

/// Builds the fixture model and exports it; returns (model path, XML path).
fn export(dir: &Path) -> (PathBuf, PathBuf) {
    std::fs::create_dir(dir.join("models")).unwrap();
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
    assert_success(&export_jsbsim(&model, &xml, &[]));
    (model, xml)
}

/// `aerosens export-jsbsim MODEL --out XML` for the test wing, with `extra` arguments.
fn export_jsbsim(model: &Path, xml: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "export-jsbsim",
        model.to_str().unwrap(),
        "--out",
        xml.to_str().unwrap(),
        "--chord-ft",
        CHORD_FT,
        "--span-ft",
        SPAN_FT,
    ];
    args.extend_from_slice(extra);
    aerosens(&args)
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

/// The lag model exported for the shipped reference model: the system file of lag filters
/// and the aerodynamics that reads them.
fn export_lag(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/naca0012_m05_a5_lag.toml");
    let xml = dir.join("aero.xml");
    assert_success(&export_jsbsim(&model, &xml, &[]));
    let system = dir.join("aero_lags.xml");
    assert!(system.is_file(), "the lag system is written beside --out");
    (model, xml, system)
}

/// JSBSim flies the exported lag model (3 s of free flight from a pitch rate, the airspeed
/// falling from 100 to about 70 ft/s) at the time step `dt`; returns the largest difference
/// of CL and of Cm from the aerosens lag model flown through JSBSim's own history, each over
/// the peak-to-peak of JSBSim's coefficient.
fn lag_model_against_jsbsim(model: &Path, xml: &Path, system: &Path, dt: f64) -> [f64; 2] {
    let stdout = run_client(
        "jsbsim_lag_check.py",
        &[
            xml.to_str().unwrap(),
            system.to_str().unwrap(),
            CHORD_FT,
            SPAN_FT,
            &dt.to_string(),
            "3",
        ],
    );
    let rows: Vec<serde_json::Value> = stdout
        .lines()
        .filter(|line| line.starts_with('{'))
        .map(|line| serde_json::from_str(line).unwrap())
        .collect();
    assert!(rows.len() > 100, "{stdout}");
    let file = ModelFile::load(model).unwrap();
    let lag = file
        .lag_model()
        .expect("the shipped model has a [lag] table");
    let chord: f64 = CHORD_FT.parse().unwrap();
    // The lag model only sees non-dimensional rates and the chords travelled: fly it at the
    // solver speed v = 1/2, where a rate g^ = g c/(2V) is g^ itself and a step of
    // s = 2 V t / c is a step of time.
    let v = 0.5;
    let kinematics = |row: &serde_json::Value| {
        let get = |key: &str| row[key].as_f64().unwrap();
        let ci2vel = get("aero/ci2vel");
        Kinematics {
            alpha: get("aero/alpha-rad"),
            alpha_dot: get("aero/alphadot-rad_sec") * ci2vel,
            q: get("velocities/q-aero-rad_sec") * ci2vel,
            q_dot: get("accelerations/qdot-rad_sec2") * ci2vel * ci2vel,
            ..Kinematics::steady(v, 0.0)
        }
    };
    let mut rom = LagRom::at_rest(lag.clone(), &kinematics(&rows[0]));
    let get = |row: &serde_json::Value, key: &str| row[key].as_f64().unwrap();
    let mut worst = [0.0f64; 2];
    let mut range = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
    for (n, row) in rows.iter().enumerate() {
        let kin = kinematics(row);
        if n > 0 {
            let previous = &rows[n - 1];
            let ds = (get(previous, "velocities/vt-fps") + get(row, "velocities/vt-fps"))
                * (get(row, "t") - get(previous, "t"))
                / chord;
            rom.step(&kin, ds).unwrap();
        }
        let c = rom.coefficients();
        for (i, (coefficient, key, model_value)) in [
            (Coefficient::Cl, "aero/coefficient/CL_total", c.cl),
            (Coefficient::Cm, "aero/coefficient/Cm_total", c.cm),
        ]
        .into_iter()
        .enumerate()
        {
            // The export leaves the q_dot term a1_q out (JSBSim has no property for it), and
            // alpha_ddot is 0 here.
            let expected = model_value - lag.function(coefficient, LagInput::Q).a1 * kin.q_dot;
            let jsbsim = get(row, key);
            worst[i] = worst[i].max((jsbsim - expected).abs());
            range[i] = [range[i][0].min(jsbsim), range[i][1].max(jsbsim)];
        }
    }
    std::array::from_fn(|i| worst[i] / (range[i][1] - range[i][0]))
}

#[test]
fn jsbsim_lag_filters_fly_the_lag_model() {
    let dir = tempfile::tempdir().unwrap();
    let (model, xml, system) = export_lag(dir.path());
    let text = std::fs::read_to_string(&xml).unwrap();
    assert!(text.contains("<system file=\"aero_lags\"/>"), "{text}");
    assert!(!text.contains("Left out: the lag model"));
    let filters = std::fs::read_to_string(&system).unwrap();
    let states = ModelFile::load(&model)
        .unwrap()
        .lag_model()
        .unwrap()
        .state_count();
    assert_eq!(filters.matches("<lag_filter ").count(), states);
    // JSBSim's default step, then two steps a quarter apart. JSBSim runs its systems before
    // it updates alpha and the rates of the frame, so each filter reads its input one frame
    // late: the difference is first order in the step, and nothing else is left.
    let errors = [1.0 / 120.0, 1.0 / 400.0, 1.0 / 1600.0]
        .map(|dt| lag_model_against_jsbsim(&model, &xml, &system, dt));
    println!(
        "JSBSim lag filters against the lag model, largest difference over the peak-to-peak \
         (CL, Cm) at dt = 1/120, 1/400, 1/1600 s: {errors:?}"
    );
    for (i, name) in ["CL", "Cm"].iter().enumerate() {
        let order = (errors[1][i] / errors[2][i]).log(4.0);
        assert!(order > 0.8, "{name}: observed order {order} ({errors:?})");
        assert!(errors[2][i] < 2e-3, "{name}: {errors:?}");
    }
}

/// The lag export of a model without a `[lag]` table is refused, naming the file and the
/// way out; nothing is written.
#[test]
fn a_lag_export_of_a_taylor_model_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/paper_k0814.toml");
    let xml = dir.path().join("aero.xml");
    let output = export_jsbsim(&model, &xml, &["--rom-kind", "lag"]);
    assert_bad_input(
        &output,
        &["paper_k0814.toml", "no [lag] table", "--rom-kind taylor"],
    );
    assert!(!xml.exists());
}
