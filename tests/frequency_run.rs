//! `aerosens run` of a `[frequency_response]` scenario on a coarse grid: the files it writes,
//! the summary's shape, agreement of the CSV with the summary, and bad input (exit status 2,
//! one line naming the file and the key).

use std::path::Path;
use std::process::Output;

mod common;
use common::{COARSE_GRID, aerosens, assert_bad_input, assert_success, run, summary};

const SCENARIO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/paper_frequency.toml"
);

fn run_coarse(out: &Path, extra: &[&str]) -> Output {
    run(SCENARIO, out, COARSE_GRID.iter().chain(extra))
}

/// A coarse frequency response writes its CSV, plot and summary; the summary holds the steady
/// derivatives and one entry per k in increasing order, each consistent with the CSV row
/// (pitch damping = plunge damping + C_q, the separation of docs/design.md section 5.1).
#[test]
fn frequency_response_run_writes_its_tables() {
    let dir = tempfile::tempdir().unwrap();
    let output = run_coarse(
        dir.path(),
        &[
            "frequency_response.k=[0.0814, 0.0407]",
            "frequency_response.taylor=false",
        ],
    );
    assert_success(&output);
    for file in [
        "frequency_response.csv",
        "frequency_response.png",
        "surface_response.csv",
        "summary.json",
        "history.csv",
    ] {
        assert!(dir.path().join(file).is_file(), "{file} missing");
    }
    let summary = summary(dir.path());
    let points = summary["frequency_response"].as_array().unwrap();
    let ks: Vec<f64> = points.iter().map(|p| p["k"].as_f64().unwrap()).collect();
    assert_eq!(ks, [0.0407, 0.0814]);
    assert!(summary["cl_alpha"].as_f64().unwrap() > 5.0);
    for p in points {
        let (pitch, plunge, separated) = (&p["pitch"], &p["plunge"], &p["separated"]);
        for c in ["cl", "cm"] {
            let f = |v: &serde_json::Value, key: &str| v[key].as_f64().unwrap();
            let split = f(plunge, &format!("{c}_damping")) + f(separated, &format!("{c}_q"));
            let pitch_damping = f(pitch, &format!("{c}_damping"));
            assert!(
                (split - pitch_damping).abs() < 1e-9 * pitch_damping.abs(),
                "{c}: {split} against {pitch_damping}"
            );
        }
    }
    let rows = read_rows(&dir.path().join("frequency_response.csv"));
    assert_eq!(rows.len(), 2);
    for (row, p) in rows.iter().zip(points) {
        let damping = p["pitch"]["cl_damping"].as_f64().unwrap();
        assert!((row["h_pitch_cl_im"] / row["k"] - damping).abs() < 1e-12 * damping.abs());
    }

    // The harmonic surface pressures integrate to the moment's transfer functions: Cm is the
    // pressure integral alone (Cl also turns with alpha), so the two agree to round-off.
    let faces = read_rows(&dir.path().join("surface_response.csv"));
    let cells_around = faces.len() / rows.len();
    assert_eq!(faces.len(), rows.len() * cells_around);
    for (row, chunk) in rows.iter().zip(faces.chunks(cells_around)) {
        for (motion, h) in [("plunge", "h_alpha"), ("pitch", "h_pitch")] {
            for part in ["re", "im"] {
                let integral: f64 = chunk
                    .iter()
                    .map(|f| {
                        assert_eq!(f["k"], row["k"]);
                        let arm = (f["x"] - 0.25) * f["ny"] - f["y"] * f["nx"];
                        f[format!("{motion}_cp_{part}").as_str()] * arm * f["ds"]
                    })
                    .sum();
                let expected = row[format!("{h}_cm_{part}").as_str()];
                assert!(
                    (integral - expected).abs() < 1e-9 * expected.abs(),
                    "{motion} {part}: {integral} against {expected}"
                );
            }
        }
    }
}

/// The rows of a CSV file of numbers, by column name.
fn read_rows(path: &Path) -> Vec<std::collections::HashMap<String, f64>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .zip(r.iter())
                .map(|(h, v)| (h.to_owned(), v.parse().unwrap()))
                .collect()
        })
        .collect()
}

/// The far-field vortex held at the steady lift (`far_field_lift = "steady"`, docs/design.md)
/// makes the pitch damping far less dependent on where the far field is: on 64 x 24 cells at
/// k = 0.0407 the Cl damping moves by 5.8 per radian from a far field at 20 chords to one at
/// 100 with the vortex of the current lift, by 1.6 with the steady lift held (measured); at
/// 100 chords, where the vortex is weak, both agree (0.3 %). The steady derivatives (k = 0)
/// keep the vortex of the current lift, as steady flow has it, and are the same.
#[test]
fn holding_the_steady_lift_makes_the_damping_independent_of_the_far_field() {
    let dir = tempfile::tempdir().unwrap();
    let run = |radius: u32, lift: &str| {
        let out = dir.path().join(format!("{lift}{radius}"));
        let output = run(
            SCENARIO,
            &out,
            [
                "grid.ni=64".to_owned(),
                "grid.nj=24".to_owned(),
                format!("grid.far_field_radius={radius}"),
                format!("frequency_response.far_field_lift=\"{lift}\""),
                "frequency_response.k=[0.0407]".to_owned(),
                "frequency_response.taylor=false".to_owned(),
            ],
        );
        assert_success(&output);
        let summary = summary(&out);
        let damping = summary["frequency_response"][0]["pitch"]["cl_damping"]
            .as_f64()
            .unwrap();
        (summary["cl_alpha"].as_f64().unwrap(), damping)
    };
    let (current_near, current_far) = (run(20, "current"), run(100, "current"));
    let (held_near, held_far) = (run(20, "steady"), run(100, "steady"));
    assert_eq!(current_near.0, held_near.0, "the steady Cl_alpha changed");
    let current_shift = (current_near.1 - current_far.1).abs();
    let held_shift = (held_near.1 - held_far.1).abs();
    assert!(
        held_shift < 0.5 * current_shift,
        "Cl damping from 20 to 100 chords: current lift {current_shift:.3}, held {held_shift:.3}"
    );
    assert!(
        (held_far.1 / current_far.1 - 1.0).abs() < 0.01,
        "at 100 chords: current {}, held {}",
        current_far.1,
        held_far.1
    );
}

/// Each bad `[frequency_response]` is refused by `check` with its key and what is allowed.
#[test]
fn bad_frequency_response_input_is_refused() {
    let cases: [(&str, &[&str]); 11] = [
        (
            "frequency_response.k=[]",
            &["frequency_response.k", "at least one"],
        ),
        (
            "frequency_response.k=[0.1, -0.05]",
            &["frequency_response.k", "[0.001, 10]"],
        ),
        (
            "frequency_response.k=[nan]",
            &["frequency_response.k", "finite"],
        ),
        (
            "frequency_response.k=[1e300]",
            &["frequency_response.k", "[0.001, 10]"],
        ),
        (
            "frequency_response.time_discrete={steps_per_period = 2}",
            &["steps_per_period", "at least 4"],
        ),
        (
            "frequency_response.tolerance=0",
            &["frequency_response.tolerance"],
        ),
        (
            "frequency_response.far_field_lift=\"mean\"",
            &["frequency_response.far_field_lift", "current", "steady"],
        ),
        (
            "motion={kind = \"pitch\", alpha0_deg = 5.0, alpha1_deg = 0.2, k = 0.08}",
            &["motion", "[frequency_response]"],
        ),
        (
            "frequency_response.static_alpha_deg=[5.5]",
            &["frequency_response.static_alpha_deg", "at least two"],
        ),
        (
            "frequency_response.static_alpha_deg=[4.5, 5.0]",
            &[
                "frequency_response.static_alpha_deg",
                "differ from flow.alpha_deg",
            ],
        ),
        (
            "frequency_response.static_alpha_deg=[4.5, 45]",
            &["frequency_response.static_alpha_deg", "|alpha| < 30"],
        ),
    ];
    for (set, names) in cases {
        let output = aerosens(&["check", SCENARIO, "--set", set]);
        assert_bad_input(&output, &[names, &["paper_frequency.toml"]].concat());
    }
}

/// `time_domain` marks forced runs of the time-domain solver beside the frequency response:
/// each run's summary holds the first harmonic of its last cycle as in-phase and damping
/// derivatives, and the frequency run lists them. With the BDF2 symbol of the runs' step
/// (32 per period) and a small amplitude, the frequency-domain derivatives are the
/// small-amplitude limit of those runs' periodic state: on 48 x 16 at k = 0.0814 and
/// 0.01 deg the two agree to 3e-5 (measured; the largest, the pitch Cl damping, -8.23417
/// against -8.23394), what three periods leave of the start-up transient. A file that is not
/// there, or the summary of a run that is not a forced harmonic one, is refused by `run` and
/// by `check`.
#[test]
fn time_domain_points_are_the_first_harmonics_of_forced_runs() {
    let dir = tempfile::tempdir().unwrap();
    let forced = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper_k0814_coarse.toml"
    );
    let runs = ["pitch", "plunge"].map(|kind| {
        let out = dir.path().join(kind);
        let sets: Vec<String> = COARSE_GRID
            .iter()
            .map(|s| s.to_string())
            .chain([
                format!("motion.kind=\"{kind}\""),
                "motion.alpha1_deg=0.01".to_owned(),
                "sensitivities.enabled=false".to_owned(),
                "sensitivities.plunge_cross_check=false".to_owned(),
                "time.periods=3".to_owned(),
            ])
            .collect();
        assert_success(&run(forced, &out, &sets));
        out
    });
    let out = dir.path().join("frequency");
    let output = run_coarse(
        &out,
        &[
            "frequency_response.k=[0.0814]",
            "frequency_response.taylor=false",
            "frequency_response.time_discrete={steps_per_period = 32}",
            &format!(
                "frequency_response.time_domain=[{:?}, {:?}]",
                runs[0].display().to_string(),
                runs[1].join("summary.json").display().to_string()
            ),
        ],
    );
    assert_success(&output);
    let summary = summary(&out);
    let points = summary["time_domain"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    let frequency = &summary["frequency_response"][0];
    for (point, kind) in points.iter().zip(["pitch", "plunge"]) {
        assert_eq!(point["motion"], kind);
        assert_eq!(point["k"], 0.0814);
        for key in ["cl_in_phase", "cl_damping", "cm_in_phase", "cm_damping"] {
            let (measured, predicted) = (
                point[key].as_f64().unwrap(),
                frequency[kind][key].as_f64().unwrap(),
            );
            assert!(
                (measured - predicted).abs() < 1e-4 * predicted.abs(),
                "{kind} {key}: time domain {measured}, frequency domain {predicted}"
            );
        }
    }
    assert!(out.join("frequency_response.png").is_file());
    for (run, names) in [
        (dir.path().join("missing"), ["missing", "cannot read"]),
        (out.join("summary.json"), ["summary.json", "first_harmonic"]),
    ] {
        let set = format!(
            "frequency_response.time_domain=[{:?}]",
            run.display().to_string()
        );
        let names = [&names[..], &["frequency_response.time_domain"]].concat();
        assert_bad_input(&run_coarse(&dir.path().join("refused"), &[&set]), &names);
        assert_bad_input(&aerosens(&["check", SCENARIO, "--set", &set]), &names);
    }
}
