//! Free responses flown with a reduced-order model alone (issue 7): no grid and no flow, so they
//! take milliseconds. The response the coupled time integration produces (exact nonlinear
//! kinematics, predictor-corrector coupling) decays at the frequency and damping ratio the
//! eigenvalues of the linearised system predict, for the free-to-pitch rig with the shipped
//! reference-grid model and for a typical section with the thin-airfoil model. Model files that
//! do not fit the scenario are bad input (exit status 2) naming the file and the key.

use std::path::Path;

mod common;
use common::{aerosens, assert_bad_input, assert_success, run, summary};
use std::process::Output;

/// `[frequency, damping ratio]` of `modes[i]` of `table` (`modes` or `linear_stability.modes`).
fn mode(table: &serde_json::Value, i: usize) -> [f64; 2] {
    let m = &table["modes"][i];
    ["frequency", "damping_ratio"].map(|k| m[k].as_f64().unwrap_or_else(|| panic!("{table}")))
}

/// The rig of `models/free_pitch_rig.toml` with the model of the reference run at k = 0.0814:
/// the pitch history decays at the linear prediction's frequency and damping ratio. The rig's
/// kinematics are linear (`alpha = theta`, `q = theta_dot`), so what separates the two is the
/// coupling's time discretisation: second order, so at 128 and 256 steps per period the
/// difference falls about fourfold.
#[test]
fn rom_free_pitch_decays_as_its_eigenvalues_predict() {
    let dir = tempfile::tempdir().unwrap();
    let mut differences = Vec::new();
    for steps in [128, 256] {
        let out = dir.path().join(format!("n{steps}"));
        let set = format!("time.steps_per_period={steps}");
        assert_success(&run(
            "scenarios/free_pitch_rom.toml",
            &out,
            [&set, "output.plots=false"],
        ));
        let s = summary(&out);
        assert_eq!(s["aero"], "rom");
        assert!(out.join("history.csv").is_file() && !out.join("rom_monitor.csv").exists());
        let [omega, zeta] = mode(&s, 0);
        let linear = &s["linear_stability"];
        let [omega_l, zeta_l] = mode(linear, 0);
        println!(
            "{steps} steps per period: identified omega {omega:.7}, zeta {zeta:.6}; linear omega \
             {omega_l:.7}, zeta {zeta_l:.6}; {} s",
            s["wall_seconds"]
        );
        // The aerodynamics shift the frequency and add damping (the rig has none).
        let wind_off = s["wind_off_frequencies"][0].as_f64().unwrap();
        assert!(
            (omega_l / wind_off - 1.0).abs() > 1e-4 && zeta_l > 0.03,
            "{linear}"
        );
        differences.push(((omega / omega_l - 1.0).abs(), (zeta / zeta_l - 1.0).abs()));
    }
    println!("relative differences: {differences:?}");
    let (omega_diff, zeta_diff) = differences[1];
    assert!(omega_diff < 1e-4 && zeta_diff < 1e-3, "{differences:?}");
    assert!(differences[0].1 > 2.5 * differences[1].1, "{differences:?}");
}

/// A typical section (the section of `models/pitch_plunge_section.toml` at U* = 2, below the
/// quasi-steady flutter speed; 24 steps per period of the faster mode, where the fit of two
/// modes to the pitch history works) with the thin-airfoil model: both identified modes are those of
/// the linearised system. This checks the linearisation of the plunge kinematics (`alpha =
/// theta - h_dot / V`, the flight-path angle in the vertical force) against the exact ones the
/// time integration uses. The shipped section at U* = 3 lies past the flutter speed the sweep
/// finds, which must therefore lie between 2 and 3.
#[test]
fn rom_typical_section_modes_are_the_linear_eigenvalues() {
    let dir = tempfile::tempdir().unwrap();
    let section = std::fs::read_to_string("models/pitch_plunge_section.toml")
        .unwrap()
        .replace("reduced_velocity = 3.0", "reduced_velocity = 2.0");
    std::fs::write(dir.path().join("section.toml"), section).unwrap();
    let scenario = std::fs::read_to_string("scenarios/pitch_plunge_rom.toml")
        .unwrap()
        .replace(
            "model = \"../models/pitch_plunge_section.toml\"",
            "model = \"section.toml\"",
        )
        .replace("../models/naca0012_m05_a0_lag.toml", "model.toml");
    std::fs::copy(
        "models/thin_airfoil_m05.toml",
        dir.path().join("model.toml"),
    )
    .unwrap();
    let path = dir.path().join("scenario.toml");
    std::fs::write(&path, scenario).unwrap();
    let out = dir.path().join("out");
    assert_success(&run(
        path.to_str().unwrap(),
        &out,
        [
            "time.periods=8",
            "time.steps_per_period=24",
            "output.plots=false",
        ],
    ));
    let s = summary(&out);
    let linear = &s["linear_stability"];
    for i in 0..2 {
        let ([omega, zeta], [omega_l, zeta_l]) = (mode(&s, i), mode(linear, i));
        println!("mode {i}: identified {omega:.7}, {zeta:.6}; linear {omega_l:.7}, {zeta_l:.6}");
        assert!((omega / omega_l - 1.0).abs() < 1e-3, "{s}");
        assert!((zeta / zeta_l - 1.0).abs() < 0.02, "{s}");
        assert!(zeta_l > 0.0, "{linear}");
    }
    let flutter = s["flutter"]["crossing"]["reduced_velocity"]
        .as_f64()
        .unwrap();
    println!("flutter at U* = {flutter}: {}", s["flutter"]);
    assert!((2.0..3.0).contains(&flutter), "{s}");
}

/// A reduced-order model that does not fit: another Mach number, a rest angle outside its
/// angle-of-attack range, a missing file, a non-finite derivative, no model for `aero = "rom"`,
/// a model for `aero = "cfd"`, an unknown aerodynamics, a swap without the live derivatives or
/// after the end of the run; each is exit status 2 from `run` and `check`, one line naming the
/// file (or scenario key) and what is allowed.
#[test]
fn reduced_order_models_that_do_not_fit_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let rig = std::fs::canonicalize("models/free_pitch_rig.toml").unwrap();
    let paper = std::fs::canonicalize("models/paper_k0814.toml").unwrap();
    let thin = std::fs::canonicalize("models/thin_airfoil_m05.toml").unwrap();
    let broken = dir.path().join("broken.toml");
    std::fs::write(
        &broken,
        std::fs::read_to_string(&paper)
            .unwrap()
            .replace("cm_q = ", "cm_q = nan\n# was "),
    )
    .unwrap();
    let base = |mach: f64, model: &Path, extra: &str| {
        format!(
            "[case]\nname = \"rom\"\n[flow]\nmach = {mach}\nalpha_deg = 5.0\n[dynamics]\nmodel = {:?}\n\
             release_pitch_deg = 1.0\n{extra}",
            rig.to_str().unwrap(),
        ) + &format!("rom_model = {:?}\n", model.to_str().unwrap())
    };
    let cases = [
        (
            base(0.6, &paper, "aero = \"rom\"\n"),
            vec!["paper_k0814.toml", "validity.mach = 0.5", "0.6"],
        ),
        (
            base(0.5, &thin, "aero = \"rom\"\n"),
            vec![
                "thin_airfoil_m05.toml",
                "alpha_deg_range = [-3, 3]",
                "alpha = 5",
            ],
        ),
        (
            base(0.5, Path::new("no_such_model.toml"), "aero = \"rom\"\n"),
            vec!["no_such_model.toml", "cannot read"],
        ),
        (
            base(0.5, &broken, "aero = \"rom\"\n"),
            vec!["broken.toml", "derivatives.cm_q", "finite"],
        ),
        (
            base(0.5, &paper, "aero = \"cfd\"\n"),
            vec!["paper_k0814.toml", "missing `lag`", "lag-state observer"],
        ),
        (
            base(0.5, &paper, "aero = \"panel\"\n"),
            vec!["dynamics.aero", "cfd", "rom"],
        ),
        (
            base(
                0.5,
                &paper,
                "aero = \"rom\"\nswap_to_rom_after_periods = 1.0\n",
            ),
            vec!["swap_to_rom_after_periods", "aero = \"cfd\""],
        ),
        (
            format!(
                "[case]\nname = \"rom\"\n[flow]\nmach = 0.5\nalpha_deg = 5.0\n[dynamics]\nmodel = {:?}\n\
                 aero = \"rom\"\n",
                rig.to_str().unwrap()
            ),
            vec!["dynamics", "rom_model"],
        ),
        (
            format!(
                "[case]\nname = \"rom\"\n[flow]\nmach = 0.5\nalpha_deg = 5.0\n[dynamics]\nmodel = {:?}\n\
                 swap_to_rom_after_periods = 1.0\n",
                rig.to_str().unwrap()
            ),
            vec!["swap_to_rom_after_periods", "sensitivities.enabled"],
        ),
        (
            format!(
                "[case]\nname = \"rom\"\n[flow]\nmach = 0.5\nalpha_deg = 5.0\n[dynamics]\n\
                 model = {:?}\nswap_to_rom_after_periods = 2.5\n[sensitivities]\n\
                 enabled = true\n[time]\nperiods = 2.0\n",
                rig.to_str().unwrap()
            ),
            vec!["swap_to_rom_after_periods = 2.5", "time.periods = 2"],
        ),
    ];
    for (text, names) in cases {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let out = dir.path().join("out");
        let output = run(path.to_str().unwrap(), &out, [""; 0]);
        assert_bad_input(&output, &names);
        assert!(!out.exists(), "nothing written: {text}");
        let check = aerosens(&["check", path.to_str().unwrap()]);
        assert_bad_input(&check, &names);
    }
}

fn stability(args: &[&str]) -> Output {
    aerosens(&[&["stability"][..], args].concat())
}

/// `aerosens stability` prints the eigenvalues a run of the same scenario reports, without
/// running; a scenario flying the CFD is bad input. The typical section flown with the
/// reference-grid model (its spring relaxed at the model's 5 deg) is unstable already at the
/// lowest reduced velocity of the sweep: the model's Cl_alphaddot = 1445 lies far past the
/// Routh boundary of the plunge (263 for this section at U* = 3).
#[test]
fn stability_command_reports_the_linear_analysis() {
    let output = stability(&["scenarios/free_pitch_rom.toml"]);
    assert_eq!(output.status.code(), Some(0));
    let text = String::from_utf8_lossy(&output.stdout).to_string();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    assert_success(&run(
        "scenarios/free_pitch_rom.toml",
        &out,
        ["output.plots=false"],
    ));
    let [omega, zeta] = mode(&summary(&out)["linear_stability"], 0);
    println!("{text}");
    assert!(
        text.contains(&format!("omega = {omega:.7}"))
            && text.contains(&format!("zeta = {zeta:.6}")),
        "{text}"
    );
    assert_bad_input(
        &stability(&["scenarios/free_pitch.toml"]),
        &["free_pitch", "aero = \"rom\""],
    );

    let section = std::fs::read_to_string("models/pitch_plunge_section.toml")
        .unwrap()
        .replace("rest_angle_deg = 0.0", "rest_angle_deg = 5.0");
    std::fs::write(dir.path().join("section.toml"), section).unwrap();
    std::fs::copy("models/paper_k0814.toml", dir.path().join("paper.toml")).unwrap();
    let scenario = std::fs::read_to_string("scenarios/pitch_plunge_rom.toml")
        .unwrap()
        .replace("../models/pitch_plunge_section.toml", "section.toml")
        .replace("../models/naca0012_m05_a0_lag.toml", "paper.toml");
    let path = dir.path().join("scenario.toml");
    std::fs::write(&path, scenario).unwrap();
    let output = stability(&[path.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&output.stdout).to_string();
    println!("{text}");
    assert_eq!(output.status.code(), Some(0), "{text}");
    assert!(text.contains("unstable already at U* = 0.5"), "{text}");
    assert!(text.contains("zeta = -"), "{text}");
}

/// The shipped reference-grid model with a `[lag]` table added: its Taylor derivatives as the
/// polynomial terms and, on `Cm_alpha`, one lag root `b = 1` with residue `r = -0.3` (a test
/// model, not a fit of a CFD response).
fn lag_model_file(dir: &Path) -> String {
    use aerosens::rom::{LagCoefficient, LagFunction, LagSection, ModelFile};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut model = ModelFile::load(root.join("models/paper_k0814.toml")).unwrap();
    let d = model.derivatives;
    let function = |a0: f64, a1: f64, a2: f64| LagFunction {
        a0,
        a1,
        a2,
        poles: Vec::new(),
        residues: Vec::new(),
        fit_error: 0.0,
    };
    let coefficient = |c: [f64; 5]| LagCoefficient {
        alpha: function(c[0], c[1], c[2]),
        q: function(c[3], c[4], 0.0),
    };
    let mut cm = coefficient(d.cm);
    cm.alpha.poles = vec![1.0];
    cm.alpha.residues = vec![-0.3];
    model.lag = Some(LagSection {
        source: "test model: the Taylor derivatives and one lag root on Cm_alpha".to_owned(),
        k_range: [0.01, 1.0],
        fit_tolerance: 1e-3,
        cl: coefficient(d.cl),
        cd: coefficient(d.cd),
        cm,
        static_curve: None,
    });
    let path = dir.join("lag.toml");
    model.save(&path).unwrap();
    path.to_str().unwrap().to_owned()
}

/// The free-to-pitch rig flying the lag model (the default kind of a file with a `[lag]`
/// table) on the ODE backend: rig and lag states are one ODE (src/rom/free_pitch_ode.rs), and
/// the response decays at the frequency and damping ratio of the eigenvalues of rigid body and
/// lag state together (an independent computation: a descriptor eigenproblem), whatever the
/// output step, and differently from the same file's Taylor model (`rom_kind = "taylor"`),
/// which ignores the lag. The root is fast against the pitch mode (its real eigenvalue decays
/// within a few steps), so the fit of one damped mode to the history is not biased by it: with
/// `b = 0.1` the identified damping ratio stayed 1 % off the eigenvalue at 128 and 256 steps
/// per period alike, the real mode's transient being outside the fitted form. Asking a
/// Taylor-only file for its lag model is bad input naming the key.
#[test]
fn rom_free_pitch_with_lag_states_decays_as_its_eigenvalues_predict() {
    let dir = tempfile::tempdir().unwrap();
    let model = lag_model_file(dir.path());
    let rom_model = format!("dynamics.rom_model={model}");
    let mut differences = Vec::new();
    for steps in [128, 256] {
        let out = dir.path().join(format!("lag{steps}"));
        let set = format!("time.steps_per_period={steps}");
        assert_success(&run(
            "scenarios/free_pitch_rom.toml",
            &out,
            [&set, &rom_model, "output.plots=false"],
        ));
        let s = summary(&out);
        assert_eq!(s["rom_kind"], "lag", "{s}");
        assert_eq!(s["integration"], "one ODE", "{s}");
        let [omega, zeta] = mode(&s, 0);
        let [omega_l, zeta_l] = mode(&s["linear_stability"], 0);
        println!(
            "lag, {steps} steps per period: identified omega {omega:.7}, zeta {zeta:.6}; \
             linear omega {omega_l:.7}, zeta {zeta_l:.6}"
        );
        differences.push(((omega / omega_l - 1.0).abs(), (zeta / zeta_l - 1.0).abs()));
    }
    println!("relative differences: {differences:?}");
    // Measured: omega 3.0e-9 and 2.4e-9, zeta 3.0e-7 and 2.6e-7, whatever the output step
    // (the step-by-step coupling converges to the one ODE at second order: the unit test of
    // src/rom/free_pitch_ode.rs).
    for (omega, zeta) in &differences {
        assert!(*omega < 1e-8 && *zeta < 1e-6, "{differences:?}");
    }
    let taylor = dir.path().join("taylor");
    assert_success(&run(
        "scenarios/free_pitch_rom.toml",
        &taylor,
        [
            &rom_model,
            "dynamics.rom_kind=\"taylor\"",
            "output.plots=false",
        ],
    ));
    let s = summary(&taylor);
    assert_eq!(s["rom_kind"], "taylor");
    let [_, zeta_taylor] = mode(&s["linear_stability"], 0);
    let lag = summary(&dir.path().join("lag256"));
    let [_, zeta_lag] = mode(&lag["linear_stability"], 0);
    println!("damping ratio: Taylor {zeta_taylor:.6}, lag {zeta_lag:.6}");
    assert!(
        (zeta_lag / zeta_taylor - 1.0).abs() > 1e-2,
        "{zeta_lag} {zeta_taylor}"
    );
    let refused = run(
        "scenarios/free_pitch_rom.toml",
        &dir.path().join("refused"),
        ["dynamics.rom_kind=\"lag\""],
    );
    assert_bad_input(&refused, &["paper_k0814.toml", "missing `lag`"]);
}

/// The shipped lag model of the reference-grid frequency response flies the free-pitch rig at
/// the frequency and damping of the coupled CFD of the same release on the same grid (measured
/// once, 1508 s: omega = 0.06474, zeta = 0.0482; docs/results.md section 2.6), within 0.5 %
/// and 3 %, where the reference run's Taylor model (free_pitch_rom.toml) over-damps by 13 %.
#[test]
fn the_reference_lag_model_flies_free_pitch_at_the_cfd_frequency_and_damping() {
    const CFD: [f64; 2] = [0.06474, 0.0482];
    let dir = tempfile::tempdir().unwrap();
    let fly = |scenario: &str| {
        let out = dir.path().join(scenario);
        assert_success(&run(
            &format!("scenarios/{scenario}.toml"),
            &out,
            ["output.plots=false"],
        ));
        let s = summary(&out);
        let identified = mode(&s, 0);
        let linear = mode(&s["linear_stability"], 0);
        println!(
            "{scenario} ({}): identified {identified:?}, eigenvalue {linear:?}",
            s["rom_kind"]
        );
        [0, 1].map(|i| identified[i] / CFD[i] - 1.0)
    };
    let [omega, zeta] = fly("free_pitch_lag");
    assert!(
        omega.abs() < 0.005 && zeta.abs() < 0.03,
        "{omega:+.4} {zeta:+.4}"
    );
    let [_, zeta_taylor] = fly("free_pitch_rom");
    assert!(zeta_taylor > 0.1, "{zeta_taylor:+.4}");
}
