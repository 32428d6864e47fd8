//! The flutter point of a typical section from the eigenvalues of its lag-state model, against
//! the coupled nonlinear CFD of the same grid (coarse, 48 x 16): the frequency response of
//! `scenarios/pitch_plunge_frequency.toml`, its lag model (`aerosens model build`), the flutter
//! reduced velocity of `scenarios/pitch_plunge_rom.toml` with it, then the section at 0.9 and
//! 1.1 times that speed released in the CFD (`scenarios/pitch_plunge.toml`).

use std::path::{Path, PathBuf};

mod common;
use common::{COARSE_GRID, aerosens, assert_success, run, summary};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn scenario(name: &str) -> String {
    format!("{ROOT}/scenarios/{name}")
}

/// `models/pitch_plunge_section.toml` at reduced velocity `u`, written into `dir`.
fn section_at(dir: &Path, u: f64) -> PathBuf {
    let text = std::fs::read_to_string(format!("{ROOT}/models/pitch_plunge_section.toml")).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("reduced_velocity"))
        .unwrap();
    let path = dir.join(format!("section_{u:.4}.toml"));
    std::fs::write(
        &path,
        text.replace(line, &format!("reduced_velocity = {u}")),
    )
    .unwrap();
    path
}

/// Frequency and damping ratio of the mode of `modes` nearest in frequency to `omega`.
fn mode_near(modes: &serde_json::Value, omega: f64) -> (f64, f64) {
    modes
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["frequency"].as_f64().unwrap(),
                m["damping_ratio"].as_f64().unwrap(),
            )
        })
        .min_by(|a, b| (a.0 - omega).abs().total_cmp(&(b.0 - omega).abs()))
        .unwrap()
}

fn quoted(path: &Path) -> String {
    format!("{:?}", path.display().to_string())
}

/// Measured: flutter at U* = 4.241 (omega 0.1461); at 0.9 U*_f the flutter mode decays,
/// zeta 0.0207 predicted and 0.0171 in the CFD, at 1.1 U*_f it grows, -0.0471 and -0.0546;
/// frequencies within 0.6 %. The zero of the CFD damping interpolated between the two runs,
/// U* = 4.02, is 5 % below the eigenvalue flutter speed (the issue allows 10 %). The damping
/// is allowed a quarter of its size: the CFD's comes from three cycles of a 1 deg release
/// with 64 steps per period of the faster wind-off mode.
#[test]
fn the_flutter_speed_of_the_lag_model_divides_decaying_from_growing_cfd() {
    let dir = tempfile::tempdir().unwrap();
    let frequency = dir.path().join("frequency");
    assert_success(&run(
        &scenario("pitch_plunge_frequency.toml"),
        &frequency,
        COARSE_GRID,
    ));
    let model = dir.path().join("model.toml");
    assert_success(&aerosens(&[
        "model",
        "build",
        frequency.to_str().unwrap(),
        "--scenario",
        &scenario("pitch_plunge_frequency.toml"),
        "--alpha-range-deg=-2,2",
        "--out",
        model.to_str().unwrap(),
    ]));
    let rom = |section: Option<&Path>, out: &str| {
        let out = dir.path().join(out);
        let mut sets = vec![format!("dynamics.rom_model={}", quoted(&model))];
        sets.extend(section.map(|s| format!("dynamics.model={}", quoted(s))));
        assert_success(&run(&scenario("pitch_plunge_rom.toml"), &out, &sets));
        summary(&out)
    };
    let flutter = rom(None, "rom")["flutter"]["crossing"].clone();
    let (u_f, omega_f) = (
        flutter["reduced_velocity"].as_f64().unwrap(),
        flutter["frequency"].as_f64().unwrap(),
    );
    let mut cfd_damping = vec![];
    for factor in [0.9, 1.1] {
        let section = section_at(dir.path(), factor * u_f);
        let predicted = mode_near(
            &rom(Some(&section), &format!("rom{factor}"))["linear_stability"]["modes"],
            omega_f,
        );
        let out = dir.path().join(format!("cfd{factor}"));
        let sets: Vec<String> = COARSE_GRID
            .iter()
            .map(|s| s.to_string())
            .chain([format!("dynamics.model={}", quoted(&section))])
            .collect();
        assert_success(&run(&scenario("pitch_plunge.toml"), &out, &sets));
        let cfd = mode_near(&summary(&out)["modes"], omega_f);
        let report = format!("{factor} U*_f: model {predicted:?}, CFD {cfd:?}");
        assert_eq!(cfd.1 > 0.0, factor < 1.0, "{report}");
        assert_eq!(predicted.1 > 0.0, factor < 1.0, "{report}");
        assert!((cfd.0 / predicted.0 - 1.0).abs() < 0.01, "{report}");
        assert!(
            (cfd.1 - predicted.1).abs() < 0.25 * predicted.1.abs(),
            "{report}"
        );
        cfd_damping.push((factor * u_f, cfd.1));
    }
    let [(u0, z0), (u1, z1)] = [cfd_damping[0], cfd_damping[1]];
    let u_cfd = u0 + z0 / (z0 - z1) * (u1 - u0);
    assert!(
        (u_cfd / u_f - 1.0).abs() < 0.1,
        "CFD flutter at U* = {u_cfd}, the model's at {u_f}"
    );
}
