//! `aerosens fmu` checked with the real client: FMPy (the `fmpy` Python package) validates the
//! FMU, drives it with the reference forced-pitch motion and with a free-pitch equation of
//! motion of its own, and calls it wrongly; each result is compared with the native runs of
//! the same scenario (`tests/python/fmu_check.py` is the master).
//!
//! All on the coarse 48 x 16 grid with the far field at 20 chords, a few seconds each.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::python::python;
use common::{aerosens, assert_success, columns, summary};

use aerosens::dynamics::RigidBodyModel;
use aerosens::dynamics::identification::fit_damped_modes;
use aerosens::kinematics::Kinematics;
use aerosens::maneuver::{ForcedPitch, Maneuver};
use aerosens::rom::{ModelFile, ReferenceState, Rom};
use aerosens::sensitivity::{StabilityDerivatives, non_dimensional_parameters};

const V: f64 = 0.5;

const COARSE_GRID: &str = "
[grid]
ni = 48
nj = 16
wall_spacing = 0.0125
leading_edge_spacing = 0.0125
trailing_edge_spacing = 0.0125
far_field_radius = 20

[solver]
threads = 1

[output]
vtk = false
plots = false
";

/// The reference forced pitching (alpha = 5 + 0.2 sin(omega t) deg, k = 0.0814), 16 steps per
/// period, half a period.
fn pitch_scenario() -> String {
    format!(
        "[case]\nname = \"fmu_pitch\"\n\n[flow]\nmach = {V}\nalpha_deg = 5.0\n{COARSE_GRID}
[motion]
kind = \"pitch\"
alpha0_deg = 5.0
alpha1_deg = 0.2
k = 0.0814

[sensitivities]
enabled = true

[time]
periods = 0.5
steps_per_period = 16
"
    )
}

/// The free-to-pitch rig of `models/free_pitch_rig.toml` released 1 deg above its rest angle,
/// 32 steps per wind-off period, two periods.
fn free_pitch_scenario() -> String {
    let rig = rig_file();
    format!(
        "[case]\nname = \"fmu_free_pitch\"\n\n[flow]\nmach = {V}\nalpha_deg = 5.0\n{COARSE_GRID}
[dynamics]
model = \"{}\"
release_pitch_deg = 1.0

[time]
periods = 2.0
steps_per_period = 32
",
        rig.display()
    )
}

fn rig_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/free_pitch_rig.toml")
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Writes `text` as `dir/name.toml`, runs it natively into `dir/native` and packages it as
/// `dir/name.fmu` (with a model file, if given); returns (native folder, FMU).
fn native_and_fmu(dir: &Path, name: &str, text: &str, model: Option<&Path>) -> (PathBuf, PathBuf) {
    let scenario = dir.join(format!("{name}.toml"));
    std::fs::write(&scenario, text).unwrap();
    let native = dir.join("native");
    assert_success(&aerosens(&[
        "run",
        path(&scenario),
        "--quiet",
        "--out",
        path(&native),
    ]));
    (native, package(dir, &scenario, model))
}

fn package(dir: &Path, scenario: &Path, model: Option<&Path>) -> PathBuf {
    let fmu = dir.join(format!(
        "{}.fmu",
        scenario.file_stem().unwrap().to_string_lossy()
    ));
    let mut args = vec!["fmu", path(scenario), "--out", path(&fmu)];
    if let Some(m) = model {
        args.extend(["--model", path(m)]);
    }
    assert_success(&aerosens(&args));
    fmu
}

/// Runs the FMPy master in `mode` with `args`; returns its standard output.
fn master(mode: &str, args: &[&str]) -> String {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/fmu_check.py");
    let output = Command::new(python())
        .arg(script)
        .arg(mode)
        .args(args)
        .output()
        .expect("the client Python runs");
    assert_success(&output);
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// Builds the fixture model file (made-up derivatives, not a CFD result) into `dir`.
fn fixture_model(dir: &Path) -> PathBuf {
    let model = dir.join("fixture_model.toml");
    let run = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rom_steady_run");
    assert_success(&aerosens(&[
        "model",
        "build",
        path(&run),
        "--out",
        path(&model),
        "--pivot",
        "0.25,0",
    ]));
    model
}

/// Writes the motion inputs of the reference pitching at each step, `t_n = n dt` (the native
/// driver's instants), as the master's input table, and returns the kinematics the FMU forms
/// from them: held inputs carry no `alpha_ddot` (the FMU takes it from the derivative of
/// `alpha_dot`, which this master does not give), a rate the flow does not depend on.
fn pitch_inputs(file: &Path, dt: f64, steps: usize) -> Vec<Kinematics> {
    let motion = ForcedPitch::new(V, 5.0, 0.2, 0.0814).unwrap();
    let kinematics: Vec<Kinematics> = (0..=steps)
        .map(|n| {
            let t = if n == 0 {
                0.0
            } else {
                (n - 1) as f64 * dt + dt
            };
            Kinematics {
                alpha_ddot: 0.0,
                ..motion.kinematics(t)
            }
        })
        .collect();
    let mut text = String::from("t,V,alpha,alpha_dot,q,q_dot\n");
    for (n, k) in kinematics.iter().enumerate() {
        text.push_str(&format!(
            "{},{},{},{},{},{}\n",
            n as f64 * dt,
            k.v,
            k.alpha,
            k.alpha_dot,
            k.q,
            k.q_dot
        ));
    }
    std::fs::write(file, text).unwrap();
    kinematics
}

/// FMPy's `validate_fmu` finds no problem in the FMU of a forced-pitch scenario, with and
/// without a reduced-order model file; the model description lists every variable of the
/// library's table at its value reference, and the archive holds what the issue asks.
#[test]
fn fmpy_validates_the_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("pitch.toml");
    std::fs::write(&scenario, pitch_scenario()).unwrap();
    let plain = package(dir.path(), &scenario, None);
    let with_rom_dir = dir.path().join("rom");
    std::fs::create_dir(&with_rom_dir).unwrap();
    let with_rom = package(&with_rom_dir, &scenario, Some(&fixture_model(dir.path())));
    for fmu in [&plain, &with_rom] {
        let problems = master("validate", &[path(fmu)]);
        assert_eq!(problems.trim(), "[]", "{}: {problems}", fmu.display());
    }
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&with_rom).unwrap()).unwrap();
    for name in [
        "modelDescription.xml",
        "binaries/linux64/aerosens.so",
        "resources/scenario.toml",
        "resources/rom_model.toml",
    ] {
        assert!(archive.by_name(name).is_ok(), "{name}");
    }
    let mut xml = String::new();
    std::io::Read::read_to_string(
        &mut archive.by_name("modelDescription.xml").unwrap(),
        &mut xml,
    )
    .unwrap();
    for v in aerosens::fmi::variables::variables() {
        assert!(
            xml.contains(&format!(
                "name=\"{}\" valueReference=\"{}\"",
                v.name, v.value_reference
            )),
            "{}",
            v.name
        );
    }
    assert!(
        xml.contains(r#"<String start="rom"/>"#),
        "a packaged model is the default"
    );
}

/// The ROM of a model file behind FMI is the ROM: at each step the FMU's Cl, Cd, Cm are the
/// linear model's at that step's kinematics.
#[test]
fn fmpy_rom_fidelity_is_the_model_file() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("pitch.toml");
    std::fs::write(&scenario, pitch_scenario()).unwrap();
    let model = fixture_model(dir.path());
    let fmu = package(dir.path(), &scenario, Some(&model));
    let dt = 2.0;
    let inputs = dir.path().join("inputs.csv");
    let kinematics = pitch_inputs(&inputs, dt, 8);
    let out = dir.path().join("fmu.csv");
    master(
        "pitch",
        &[path(&fmu), path(&inputs), &dt.to_string(), path(&out)],
    );
    let got = columns(&out);
    let rom = Rom::from_model_file(&ModelFile::load(&model).unwrap());
    for (n, kin) in kinematics.iter().enumerate() {
        let c = rom.coefficients(kin).unwrap();
        assert_eq!(got["Cl"][n], c.cl, "step {n}");
        assert_eq!(got["Cd"][n], c.cd, "step {n}");
        assert_eq!(got["Cm"][n], c.cm, "step {n}");
    }
    let lift: Vec<f64> = got["Cl"].clone();
    assert!(
        lift.iter().any(|&cl| (cl - lift[0]).abs() > 1e-3),
        "the motion moves the lift: {lift:?}"
    );
}

/// Forced pitching through FMI is the native forced pitching: FMPy holds the motion of each
/// step's end over the step (what the native driver gives the flow), the FMU starts from the
/// same steady pull-up and takes the same BDF2 steps, so Cl(t), Cm(t) and the live
/// derivatives equal the native history to round-off. The ROM-versus-CFD monitor is the
/// linear model about the previous step predicting this one, recomputed here from the
/// outputs.
#[test]
fn fmpy_forced_pitch_equals_the_native_run() {
    let dir = tempfile::tempdir().unwrap();
    let (native, fmu) = native_and_fmu(dir.path(), "pitch", &pitch_scenario(), None);
    let dt = summary(&native)["dt"].as_f64().unwrap();
    let history = columns(&native.join("history.csv"));
    let derivatives = columns(&native.join("derivatives.csv"));
    let steps = history["t"].len() - 1;
    assert_eq!(steps, 8);
    let inputs = dir.path().join("inputs.csv");
    let kinematics = pitch_inputs(&inputs, dt, steps);
    let out = dir.path().join("fmu.csv");
    master(
        "pitch",
        &[path(&fmu), path(&inputs), &dt.to_string(), path(&out)],
    );
    let got = columns(&out);
    assert_eq!(got["t"].len(), steps + 1);

    let mut worst: HashMap<&str, f64> = HashMap::new();
    let mut compare = |what: &'static str, fmu: &[f64], native: &[f64]| {
        let scale = native.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (n, (a, b)) in fmu.iter().zip(native).enumerate() {
            let relative = (a - b).abs() / scale;
            let w = worst.entry(what).or_default();
            *w = w.max(relative);
            // Round-off: the same operations on the same numbers; 1e-12 of the largest
            // value leaves room for a different order of summation in the far field only.
            assert!(relative < 1e-12, "{what} at step {n}: FMU {a}, native {b}");
        }
    };
    compare("Cl", &got["Cl"], &history["cl"]);
    compare("Cm", &got["Cm"], &history["cm"]);
    compare("Cd", &got["Cd"], &history["cd"]);
    for name in ["Cl_alpha", "Cl_q", "Cm_alphadot", "Cm_q", "Cm_qdot"] {
        compare(name, &got[name], &derivatives[&name.to_lowercase()]);
    }
    println!("FMU against native, largest difference relative to the largest value: {worst:?}");

    // The monitor, recomputed: the ROM about step n - 1 predicting step n, minus the CFD.
    let derivatives_at = |n: usize| {
        let pick = |c: &str| -> [f64; 5] {
            ["alpha", "alphadot", "alphaddot", "q", "qdot"].map(|g| got[&format!("{c}_{g}")][n])
        };
        StabilityDerivatives {
            cl: pick("Cl"),
            cd: pick("Cd"),
            cm: pick("Cm"),
        }
    };
    let start = Kinematics {
        q: kinematics[0].q,
        ..Kinematics::steady(V, kinematics[0].alpha)
    };
    for n in 1..=steps {
        let previous = if n == 1 { start } else { kinematics[n - 1] };
        let rom = Rom::new(
            ReferenceState {
                parameters: non_dimensional_parameters(&previous),
                coefficients: aerosens::loads::ForceCoefficients {
                    cl: got["Cl"][n - 1],
                    cd: got["Cd"][n - 1],
                    cm: got["Cm"][n - 1],
                },
            },
            derivatives_at(n - 1),
        );
        let predicted = rom.coefficients(&kinematics[n]).unwrap();
        let error = predicted.cl - got["Cl"][n];
        assert!(
            (got["rom_error_Cl"][n] - error).abs() < 1e-12,
            "step {n}: {} against {error}",
            got["rom_error_Cl"][n]
        );
        assert!((got["rom_error_Cm"][n] - (predicted.cm - got["Cm"][n])).abs() < 1e-12);
    }
    println!("ROM-versus-CFD monitor, Cl: {:?}", got["rom_error_Cl"]);
}

/// A section from a coordinate file travels in the FMU: `resources/section.dat` is the file,
/// the packaged scenario names it so, and FMPy's forced pitching of the packaged cambered
/// section (the NACA 2412 of `models/sections/naca2412.dat`) gives the native run's Cl and Cm
/// to round-off, as for the analytic section above.
#[test]
fn fmpy_forced_pitch_of_a_section_from_a_coordinate_file_equals_the_native_run() {
    let dir = tempfile::tempdir().unwrap();
    let coordinates = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/sections/naca2412.dat");
    let text = pitch_scenario().replace(
        "[flow]",
        &format!(
            "[geometry]\nsection = \"file\"\ncoordinates = \"{}\"\n\n[flow]",
            coordinates.display()
        ),
    );
    let (native, fmu) = native_and_fmu(dir.path(), "pitch2412", &text, None);
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut packaged = (String::new(), String::new());
    std::io::Read::read_to_string(
        &mut archive.by_name("resources/scenario.toml").unwrap(),
        &mut packaged.0,
    )
    .unwrap();
    std::io::Read::read_to_string(
        &mut archive.by_name("resources/section.dat").unwrap(),
        &mut packaged.1,
    )
    .unwrap();
    assert!(
        packaged.0.contains("coordinates = \"section.dat\""),
        "{}",
        packaged.0
    );
    assert_eq!(packaged.1, std::fs::read_to_string(&coordinates).unwrap());

    let dt = summary(&native)["dt"].as_f64().unwrap();
    let history = columns(&native.join("history.csv"));
    let steps = history["t"].len() - 1;
    let inputs = dir.path().join("inputs.csv");
    pitch_inputs(&inputs, dt, steps);
    let out = dir.path().join("fmu.csv");
    master(
        "pitch",
        &[path(&fmu), path(&inputs), &dt.to_string(), path(&out)],
    );
    let got = columns(&out);
    for (fmu_name, native_name) in [("Cl", "cl"), ("Cm", "cm")] {
        let scale = history[native_name]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        for (n, (a, b)) in got[fmu_name].iter().zip(&history[native_name]).enumerate() {
            assert!(
                (a - b).abs() < 1e-12 * scale,
                "{fmu_name} at step {n}: FMU {a}, native {b}"
            );
        }
    }
    // Camber: the NACA 2412 carries more lift at 5 deg than the 0012 (about 0.9 against 0.7).
    assert!(history["cl"][0] > 0.8, "{}", history["cl"][0]);
}

/// A free-pitch equation of motion written in the Python master, coupled to the FMU through
/// its rigid-body inputs with the native coupling scheme (predictor 2 L^n - L^(n-1), corrector
/// with the loads at the end of the step), reproduces the native coupled response: the pitch
/// histories agree to the difference of the two structural integrators (RK4 with 64 sub-steps
/// against Dormand-Prince 8), far below the aerodynamic damping being measured, and so do the
/// frequency and damping ratio fitted to them. The scheme is the same on both sides, so the
/// coupling-scheme difference is nil; a master with another scheme (say, loads held from
/// the last step) would differ by that scheme's own error, first order in the step.
#[test]
fn fmpy_free_pitch_master_reproduces_the_native_response() {
    let dir = tempfile::tempdir().unwrap();
    let (native, fmu) = native_and_fmu(dir.path(), "free", &free_pitch_scenario(), None);
    let s = summary(&native);
    let dt = s["dt"].as_f64().unwrap();
    let steps = s["steps"].as_u64().unwrap() as usize;
    let section = RigidBodyModel::from_file(&rig_file()).unwrap().section(V);
    assert_eq!(section.pitch_damping, 0.0, "the master's rig is undamped");
    let out = dir.path().join("fmu.csv");
    let numbers = [
        section.inertia,
        section.pitch_stiffness,
        section.rest_angle,
        1.0f64.to_radians(),
        V,
        dt,
    ]
    .map(|x| x.to_string());
    let mut args: Vec<&str> = vec![path(&fmu)];
    args.extend(numbers.iter().map(String::as_str));
    let steps_text = steps.to_string();
    args.extend([steps_text.as_str(), path(&out)]);
    master("free-pitch", &args);

    let got = columns(&out);
    let history = columns(&native.join("history.csv"));
    let theta_fmu: Vec<f64> = got["theta"].iter().map(|x| x.to_degrees()).collect();
    let theta_native = &history["theta_deg"];
    assert_eq!(theta_fmu.len(), theta_native.len());
    let worst = theta_fmu
        .iter()
        .zip(theta_native)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("largest pitch difference, FMU master against native: {worst:.2e} deg");
    // RK4 at omega h = 2 pi / (32 x 64) has a global phase error near (omega h)^4 omega t,
    // 1e-9 of the 1 deg amplitude over two periods; Dop853's is far smaller.
    assert!(worst < 1e-9, "{worst}");

    let fit = |theta: &[f64]| fit_damped_modes(&history["t"], theta, 1).unwrap().modes[0];
    let (a, b) = (fit(&theta_fmu), fit(theta_native));
    let (d_omega, d_zeta) = (
        (a.frequency - b.frequency).abs() / b.frequency,
        (a.damping_ratio - b.damping_ratio).abs() / b.damping_ratio,
    );
    println!(
        "omega: FMU {:.6} native {:.6}; zeta: FMU {:.5} native {:.5} (+- {:.1e}); relative \
         differences {d_omega:.1e}, {d_zeta:.1e}",
        a.frequency, b.frequency, a.damping_ratio, b.damping_ratio, b.damping_ratio_std
    );
    assert!(
        b.damping_ratio > 0.01,
        "aerodynamic damping is measured: {b:?}"
    );
    // A pitch difference of 1e-9 of the amplitude moves the fit by as little.
    assert!(d_omega < 1e-8 && d_zeta < 1e-8, "{d_omega} {d_zeta}");
}

/// Bad calls through FMI return fmi2Error with a message in the master's logger and leave the
/// instance usable: a step before initialisation, unknown value references, a NaN input (not
/// stored), a parameter after initialisation, a step at a supersonic speed (the flow is put
/// back, the next step runs); a master that saves the FMU state, steps twice, restores (the
/// inputs come back too), sets the same input and steps again gets the same loads and
/// derivatives bit for bit, also through a serialized state, and bytes that are no state of
/// this FMU are refused; a step after terminate is refused.
#[test]
fn fmpy_bad_calls_return_errors_with_messages() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("pitch.toml");
    std::fs::write(&scenario, pitch_scenario()).unwrap();
    let fmu = package(dir.path(), &scenario, None);
    let stdout = master("errors", &[path(&fmu), "2.0"]);
    let checks: HashMap<String, serde_json::Value> = stdout
        .lines()
        .map(|line| {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            (v["check"].as_str().unwrap().to_owned(), v)
        })
        .collect();
    let expect_error = |check: &str, words: &str| {
        let c = &checks[check];
        assert_eq!(c["status"], "error", "{check}: {c}");
        let messages = c["messages"].to_string();
        assert!(messages.contains(words), "{check}: {messages}");
    };
    expect_error(
        "step before initialisation",
        "fmi2DoStep is not allowed now: the instance is instantiated, not yet initialised",
    );
    expect_error(
        "unknown value reference",
        "no variable has the value reference 9999",
    );
    expect_error("NaN input", "`alpha` = NaN: inputs must be finite");
    expect_error("unknown output", "no variable has the value reference 9999");
    expect_error("parameter after initialisation", "fixed once initialised");
    expect_error("supersonic speed", "V = 1.5");
    expect_error("step after terminate", "the instance is terminated");
    assert_eq!(checks["step after the failed one"]["status"], "ok");
    assert_eq!(
        checks["alpha kept"]["value"].as_f64().unwrap(),
        5.0f64.to_radians()
    );
    let redo = &checks["redo after restore"];
    assert_eq!(redo["first"], redo["again"], "{redo}");
    assert_eq!(redo["first"], redo["from_bytes"], "{redo}");
    println!("serialized FMU state: {} bytes", redo["serialized_bytes"]);
    expect_error(
        "foreign serialized state",
        "not a serialized state of this FMU",
    );
    // The saved state holds the inputs as they were set when it was taken.
    assert_eq!(redo["restored_alpha"], checks["alpha kept"]["value"]);
}

/// Without the shared library beside the executable, `aerosens fmu` says how to build it.
#[test]
fn missing_library_is_explained() {
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("aerosens");
    std::fs::copy(env!("CARGO_BIN_EXE_aerosens"), &exe).unwrap();
    let scenario = dir.path().join("pitch.toml");
    std::fs::write(&scenario, pitch_scenario()).unwrap();
    let output = Command::new(&exe)
        .args([
            "fmu",
            path(&scenario),
            "--out",
            path(&dir.path().join("x.fmu")),
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("libaerosens.so is missing"), "{stderr}");
    assert!(stderr.contains("cargo build --release"), "{stderr}");
}

/// The files a scenario references travel in `resources/` under fixed names, and the packaged
/// scenario names them so (not by the packaging machine's paths); an unreadable scenario or
/// model file is bad input (exit status 2) naming the file.
#[test]
fn referenced_files_are_packaged_and_bad_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("free.toml");
    std::fs::write(&scenario, free_pitch_scenario()).unwrap();
    let fmu = package(dir.path(), &scenario, None);
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut packaged = String::new();
    std::io::Read::read_to_string(
        &mut archive.by_name("resources/scenario.toml").unwrap(),
        &mut packaged,
    )
    .unwrap();
    assert!(
        packaged.contains("model = \"rigid_body_model.toml\""),
        "{packaged}"
    );
    assert!(
        !packaged.contains(&rig_file().display().to_string()),
        "{packaged}"
    );
    let mut rig = String::new();
    std::io::Read::read_to_string(
        &mut archive.by_name("resources/rigid_body_model.toml").unwrap(),
        &mut rig,
    )
    .unwrap();
    assert_eq!(rig, std::fs::read_to_string(rig_file()).unwrap());

    let out = dir.path().join("x.fmu");
    let missing = aerosens(&["fmu", "no_such.toml", "--out", path(&out)]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no_such.toml"));
    let bad_model = aerosens(&[
        "fmu",
        path(&scenario),
        "--out",
        path(&out),
        "--model",
        path(&scenario),
    ]);
    assert_eq!(bad_model.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad_model.stderr).contains("free.toml"));
    assert!(!out.exists(), "nothing is written on bad input");
}
