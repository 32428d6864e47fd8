//! The reduced-order model against the CFD for the same free response (issue 7): the rig of
//! `models/free_pitch_rig.toml` released 1 deg above rest, 4 wind-off periods of 32 steps, flown
//! once with the CFD on the coarse grid (48 x 16, flow only, so that it runs in seconds) and
//! and with the two reduced-order models, the quasi-steady Taylor model of
//! `models/paper_k0814.toml` and the lag model of `models/naca0012_m05_a5_lag.toml`, all through
//! the same driver (`driver::run`, history and summary written, no plots). Prints the wall
//! times and their ratios, measured in this run, and the coupled loop of each model alone (no
//! output). Run with `cargo bench --bench rom`; `cargo bench --bench rom -- 300 100` flies the
//! CFD on the reference grid instead (both threads), the grid the models were fitted on.

use std::path::Path;
use std::time::Instant;

use aerosens::aero_model::AeroModel;
use aerosens::driver::{RunOptions, run};
use aerosens::dynamics::motion::SectionMotion;
use aerosens::dynamics::{Backend, Coupling, CouplingSettings, RigidBodyModel, SectionState};
use aerosens::rom::{ModelFile, ReducedModel};
use aerosens::scenario::Scenario;

#[path = "../tests/common/mod.rs"]
mod common;
use common::COARSE_GRID;

const TIME: [&str; 3] = [
    "time.periods=4",
    "time.steps_per_period=32",
    "output.plots=false",
];

/// What the CFD run sets besides the coarse grid.
const COARSE_EXTRA: [&str; 2] = ["output.vtk=false", "solver.threads=1"];

/// Wall time of `driver::run` on `scenario` with `overrides`, seconds, and its headline.
fn timed(scenario: &str, overrides: &[&str], out: &Path) -> (f64, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(scenario);
    let scenario = Scenario::from_file_with_overrides(path, overrides).expect("valid scenario");
    let options = RunOptions {
        progress: false,
        resume: false,
    };
    let start = Instant::now();
    let summary = run(&scenario, out, &options).expect("the run succeeds");
    (start.elapsed().as_secs_f64(), summary.headline())
}

fn main() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    // `-- NI NJ`: the CFD on that grid with both threads (the scenario's far field and
    // spacings), instead of the coarse grid on one.
    let grid: Vec<String> = match (args.first(), args.get(1)) {
        (Some(ni), Some(nj)) => vec![format!("grid.ni={ni}"), format!("grid.nj={nj}")],
        _ => COARSE_GRID
            .iter()
            .chain(&COARSE_EXTRA)
            .map(|s| s.to_string())
            .collect(),
    };
    let cfd_overrides: Vec<&str> = grid.iter().map(String::as_str).chain(TIME).collect();
    let (cfd, cfd_line) = timed(
        "scenarios/free_pitch.toml",
        &cfd_overrides,
        &dir.path().join("cfd"),
    );
    println!("CFD ({}):  {cfd:9.4} s  {cfd_line}", grid[..2].join(", "));
    for (name, scenario, model) in [
        (
            "Taylor model",
            "scenarios/free_pitch_rom.toml",
            "models/paper_k0814.toml",
        ),
        (
            "lag model",
            "scenarios/free_pitch_lag.toml",
            "models/naca0012_m05_a5_lag.toml",
        ),
    ] {
        // The model runs are short: the best of several, so that one slow start does not
        // count.
        let rom = (0..20)
            .map(|i| timed(scenario, &TIME, &dir.path().join(format!("{name}{i}"))))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("runs");
        println!("{name:<24} {:9.6} s  {}", rom.0, rom.1);
        println!(
            "  speed-up over the CFD, same free response: {:.3e}",
            cfd / rom.0
        );
        let loop_only = (0..20)
            .map(|_| rom_loop(model))
            .fold(f64::INFINITY, f64::min);
        println!(
            "  the model's coupled loop alone (128 steps, no output): {loop_only:.3e} s, {:.3e} \
             times faster than the CFD run",
            cfd / loop_only
        );
    }
}

/// Wall time of the 128 coupled steps of the same release with the model file `model` (its
/// lag model where it has one), no output.
fn rom_loop(model: &str) -> f64 {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rig = RigidBodyModel::from_file(&root.join("models/free_pitch_rig.toml")).expect("rig");
    let file = ModelFile::load(root.join(model)).expect("model");
    let v = 0.5;
    let section = rig.section(v);
    let release = SectionState {
        theta: section.rest_angle + 1f64.to_radians(),
        ..SectionState::default()
    };
    let start = SectionMotion {
        state: release,
        ..SectionMotion::default()
    }
    .kinematics(v);
    let dt = 2.0 * std::f64::consts::PI / section.wind_off_frequencies()[0] / 32.0;
    let t0 = Instant::now();
    let mut rom = ReducedModel::from_model_file(&file, None, &start, model).expect("model");
    let c0 = rom.step(&start, 0.0).expect("loads").coefficients;
    let mut coupling = Coupling::new(
        Backend::Ode.plant(section, release),
        rom,
        v,
        c0,
        CouplingSettings::default(),
    );
    for _ in 0..128 {
        coupling.step(dt).expect("step");
    }
    t0.elapsed().as_secs_f64()
}
