//! Restart files: a save and load give back every float bit for bit, a failed save leaves the
//! previous checkpoint, and damaged, cut or foreign files are refused with an error that names
//! the file. The scenario digest is stable (pinned) and ignores what does not change the flow.

use std::fs;
use std::path::Path;

use aerosens::checkpoint::{Checkpoint, CheckpointError, FORMAT_VERSION, scenario_digest};

/// A small checkpoint whose floats include the awkward ones: signed zero, subnormals, the
/// extremes, infinities and a NaN with a payload.
fn sample() -> Checkpoint {
    let (ni, nj) = (4, 3);
    let special = [
        -0.0,
        f64::MIN_POSITIVE / 3.0,
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::from_bits(0x7ff8_0000_dead_beef),
        std::f64::consts::PI,
    ];
    let cell = |i: usize, shift: f64| {
        let x = i as f64;
        [
            1.0 + 0.1 * x.sin() + shift,
            0.5 * x.cos(),
            special[i % special.len()],
            1.0 / 1.4 / 0.4 + 1e-17 * x,
        ]
    };
    Checkpoint {
        step: 257,
        time: 154.987_654_321_012_34,
        state: (0..ni * nj).map(|i| cell(i, 0.0)).collect(),
        previous_state: (0..ni * nj).map(|i| cell(i, 1e-9)).collect(),
        tangents: (0..5)
            .map(|g| (0..ni * nj).map(|i| cell(i, g as f64)).collect())
            .collect(),
        previous_tangents: (0..5)
            .map(|g| (0..ni * nj).map(|i| cell(i, -(g as f64))).collect())
            .collect(),
        scenario_digest: scenario_digest("[case]\nname = \"x\"\n"),
        ni,
        nj,
    }
}

fn bits(states: &[[f64; 4]]) -> Vec<[u64; 4]> {
    states.iter().map(|cell| cell.map(f64::to_bits)).collect()
}

fn assert_identical(a: &Checkpoint, b: &Checkpoint) {
    assert_eq!((a.step, a.ni, a.nj), (b.step, b.ni, b.nj));
    assert_eq!(a.time.to_bits(), b.time.to_bits());
    assert_eq!(bits(&a.state), bits(&b.state));
    assert_eq!(bits(&a.previous_state), bits(&b.previous_state));
    for (x, y) in [
        (&a.tangents, &b.tangents),
        (&a.previous_tangents, &b.previous_tangents),
    ] {
        assert_eq!(x.len(), y.len());
        for (x, y) in x.iter().zip(y) {
            assert_eq!(bits(x), bits(y));
        }
    }
    assert_eq!(a.scenario_digest, b.scenario_digest);
}

fn saved_bytes(dir: &Path) -> (std::path::PathBuf, Vec<u8>) {
    let path = dir.join("run.ckpt");
    sample().save(&path).expect("save");
    let bytes = fs::read(&path).expect("read");
    (path, bytes)
}

fn load_error(path: &Path) -> CheckpointError {
    let error = Checkpoint::load(path).expect_err("the file is refused");
    let message = error.to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "the message names the file: {message}"
    );
    error
}

#[test]
fn round_trip_is_bit_identical() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.ckpt");
    let checkpoint = sample();
    checkpoint.save(&path).expect("save");
    assert_identical(&Checkpoint::load(&path).expect("load"), &checkpoint);
    assert!(
        !dir.path().join("run.ckpt.tmp").exists(),
        "no temporary file is left behind"
    );

    let first_step = Checkpoint {
        step: 0,
        time: 0.0,
        previous_state: Vec::new(),
        ..sample()
    };
    first_step
        .save(&path)
        .expect("save over the old checkpoint");
    assert_identical(&Checkpoint::load(&path).expect("load"), &first_step);
}

#[test]
fn failed_save_leaves_the_old_checkpoint() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, old) = saved_bytes(dir.path());
    // The temporary file cannot be created where a non-empty folder of its name stands (this
    // holds for root as well, unlike a read-only folder).
    let blocker = dir.path().join("run.ckpt.tmp");
    fs::create_dir(&blocker).expect("mkdir");
    fs::write(blocker.join("keep"), b"x").expect("write");
    let newer = Checkpoint {
        step: 300,
        ..sample()
    };
    let error = newer
        .save(&path)
        .expect_err("the temporary file cannot be created");
    assert!(matches!(error, CheckpointError::Io { .. }), "{error}");
    let message = error.to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    assert!(message.contains("run.ckpt.tmp"), "{message}");
    assert_eq!(
        fs::read(&path).expect("read"),
        old,
        "the old file is untouched"
    );
    assert_eq!(Checkpoint::load(&path).expect("load").step, 257);
}

#[test]
fn inconsistent_sizes_are_refused_before_writing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, old) = saved_bytes(dir.path());
    let mut short = sample();
    short.state.pop();
    let error = short.save(&path).expect_err("11 cells on a 4 x 3 grid");
    assert!(
        error
            .to_string()
            .contains("inconsistent checkpoint: state has 11 cells, the grid 4 x 3 has 12"),
        "{error}"
    );
    let mut previous = sample();
    previous.previous_state.truncate(5);
    let error = previous.save(&path).expect_err("5 previous cells");
    assert!(
        error.to_string().contains("previous_state has 5 cells"),
        "{error}"
    );
    assert_eq!(fs::read(&path).expect("read"), old);
}

#[test]
fn truncated_files_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, bytes) = saved_bytes(dir.path());
    let full = bytes.len() as u64;
    for len in [0, 5, 10, 16, 20, 21, bytes.len() / 2, bytes.len() - 1] {
        fs::write(&path, &bytes[..len]).expect("write");
        match load_error(&path) {
            CheckpointError::Truncated {
                len: found,
                expected,
                ..
            } => {
                assert_eq!(found, len as u64);
                let expected_len = if len < 20 { 20 } else { full };
                assert_eq!(expected, expected_len, "cut at {len}");
            }
            other => panic!("cut at {len}: {other}"),
        }
    }
}

#[test]
fn corrupt_files_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, bytes) = saved_bytes(dir.path());

    for offset in [20, bytes.len() / 2, bytes.len() - 17, bytes.len() - 1] {
        let mut damaged = bytes.clone();
        damaged[offset] ^= 0x10;
        fs::write(&path, &damaged).expect("write");
        let error = load_error(&path);
        assert!(
            matches!(&error, CheckpointError::Corrupt { reason, .. } if reason.contains("checksum")),
            "flipped bit at {offset}: {error}"
        );
    }

    let mut longer = bytes.clone();
    longer.extend_from_slice(b"junk");
    fs::write(&path, &longer).expect("write");
    let error = load_error(&path);
    assert!(
        error
            .to_string()
            .contains("corrupt checkpoint: 4 bytes after the end"),
        "{error}"
    );

    let mut foreign = bytes.clone();
    foreign[0] = b'X';
    fs::write(&path, &foreign).expect("write");
    assert!(matches!(
        load_error(&path),
        CheckpointError::NotACheckpoint { .. }
    ));
    fs::write(&path, "[case]\nname = \"not a checkpoint\"\n").expect("write");
    assert!(matches!(
        load_error(&path),
        CheckpointError::NotACheckpoint { .. }
    ));
}

#[test]
fn other_format_versions_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, mut bytes) = saved_bytes(dir.path());
    bytes[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    fs::write(&path, &bytes).expect("write");
    let error = load_error(&path);
    assert!(
        matches!(error, CheckpointError::UnsupportedVersion { found, supported, .. }
            if found == FORMAT_VERSION + 1 && supported == FORMAT_VERSION),
        "{error}"
    );
    assert!(
        error.to_string().ends_with(&format!(
            "checkpoint format version {}, but this build reads version {} only",
            FORMAT_VERSION + 1,
            FORMAT_VERSION
        )),
        "{error}"
    );
}

#[test]
fn missing_file_is_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    let error = load_error(&dir.path().join("absent.ckpt"));
    assert!(matches!(error, CheckpointError::Io { .. }), "{error}");
}

#[test]
fn scenario_digest_is_stable() {
    // Pinned (and recomputed independently from the documented encoding): the digest must not
    // change between builds, or old checkpoints stop resuming.
    assert_eq!(
        scenario_digest("[case]\nname = \"x\"\n[flow]\nmach = 0.5\nalpha_deg = 1.25\n"),
        "fnv1a128:f1ac12e44cf51f9eb2f21dcc94b12a5b"
    );
}

#[test]
fn scenario_digest_ignores_layout_and_keeps_values() {
    let base = "[case]\nname = \"x\"\n[flow]\nmach = 0.5\nalpha_deg = 1.25\n";
    let digest = scenario_digest(base);
    let relaid = "# comment\n[flow]\nalpha_deg = 1.25   # deg\nmach = 0.5\n\n[case]\nname = 'x'\n";
    assert_eq!(scenario_digest(relaid), digest);

    for changed in [
        base.replace("0.5", "0.5000000000000001"),
        base.replace("1.25", "-1.25"),
        base.replace("\"x\"", "\"y\""),
        format!("{base}[grid]\nni = 64\n"),
        base.replace("mach = 0.5", "mach = 0.5\ngamma = 1.4"),
    ] {
        assert_ne!(scenario_digest(&changed), digest, "{changed}");
    }
    assert_ne!(scenario_digest("not = = toml"), digest);
}

#[test]
fn scenario_digest_ignores_what_cannot_change_the_flow() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_k0814.toml");
    let text = fs::read_to_string(path).expect("read");
    let digest = scenario_digest(&text);
    let longer = text
        .replace("periods = 3.0", "periods = 5.0")
        .replace("checkpoint_every = 50", "checkpoint_every = 10")
        .replace("vtk_every = 0", "vtk_every = 8");
    let with_outputs = format!("{longer}[output]\nvtk = false\n");
    assert_eq!(scenario_digest(&with_outputs), digest);
    assert_ne!(
        scenario_digest(&text.replace("steps_per_period = 128", "steps_per_period = 64")),
        digest
    );
    assert_ne!(scenario_digest(&text.replace("0.0814", "0.0407")), digest);
}
