//! A property of the scenario schema, over a fixed seed of random scenarios: every scenario
//! either runs on the coarse grid or is refused by `check` with exit status 2 and one line;
//! none panics, none that `check` accepts is refused by `run`, and no run writes a number
//! that is not finite into its tables. Each scenario is a steady, forced pitching or
//! frequency-response case with one to three keys set to values drawn from a list per key:
//! ordinary values, the ends of the range, values just outside it, extremes (`1e300`,
//! `nan`, `-inf`, a count of `1e12`) and values of the wrong type.

use std::path::Path;
use std::process::Output;

mod common;
use common::{COARSE_GRID, aerosens, assert_bad_input};

/// The scenarios drawn; about 0.05 s each on two cores (two in three are refused).
const CASES: usize = 200;

/// The seed of the draw: a failure names its case, which the same seed draws again.
const SEED: u64 = 0x5eed_0036;

const STEADY: &str = "[case]
name = \"property\"
[flow]
mach = 0.5
alpha_deg = 1.0
[solver]
max_iterations = 300
residual_drop_orders = 8.0
[output]
vtk = false
plots = false
";

const PITCH: &str = "[motion]
kind = \"pitch\"
alpha0_deg = 2.0
alpha1_deg = 0.5
k = 0.1
[time]
periods = 0.5
steps_per_period = 8
inner_iterations = 10
checkpoint_every = 0
";

const FREQUENCY: &str = "[frequency_response]
k = [0.1]
";

/// Keys any scenario has, each with the values drawn for it (as `--set` reads them).
const COMMON: &[(&str, &[&str])] = &[
    (
        "flow.mach",
        &[
            "0.5", "0.1", "0.95", "0.0999", "1.0", "-0.5", "1e300", "nan", "\"fast\"",
        ],
    ),
    (
        "flow.alpha_deg",
        &["0", "3", "-29.9", "30", "1e300", "nan", "-inf"],
    ),
    ("flow.gamma", &["1.4", "1.2", "1.0", "0.5", "inf"]),
    ("solver.cfl", &["10", "1", "0", "-1", "nan"]),
    ("solver.cfl_max", &["5000", "100", "0.5", "1e300"]),
    ("solver.cfl_growth", &["3", "1", "0.5", "inf"]),
    (
        "solver.max_iterations",
        &["300", "20", "0", "1000000000000", "-1"],
    ),
    (
        "solver.krylov_dimension",
        &["0", "5", "500", "501", "100000"],
    ),
    ("solver.threads", &["1", "2", "0", "100000", "1.5"]),
    ("solver.coarse_levels", &["0", "2", "16", "17"]),
    ("solver.residual_drop_orders", &["6", "0", "-1", "nan"]),
    ("solver.limiter_threshold", &["1", "0", "-1"]),
    (
        "solver.flux",
        &["\"hll\"", "\"hllc\"", "\"hllem\"", "\"roe\"", "3"],
    ),
    ("solver.vortex_correction", &["true", "false", "\"yes\""]),
    ("sensitivities.enabled", &["true", "false"]),
    ("sensitivities.tolerance", &["1e-6", "0", "1", "nan"]),
    ("sensitivities.krylov_dimension", &["30", "0", "501"]),
    ("sensitivities.max_cycles", &["5", "0", "1001"]),
    ("no_such.key", &["1"]),
];

/// Keys of the forced pitching motion and its time stepping.
const MOTION: &[(&str, &[&str])] = &[
    ("motion.alpha0_deg", &["2", "-5", "29.9", "30", "nan"]),
    ("motion.alpha1_deg", &["0.5", "0", "-0.5", "28", "1e300"]),
    (
        "motion.k",
        &["0.1", "0.001", "0.0009", "10", "11", "1e-300"],
    ),
    ("time.periods", &["0.5", "0.25", "0", "-1", "1e300", "nan"]),
    ("time.steps_per_period", &["8", "4", "3", "0", "100000000"]),
    ("time.inner_iterations", &["10", "1", "0", "1001"]),
    ("time.inner_drop_orders", &["2", "0", "-1"]),
    ("time.dt", &["0.1"]),
];

/// Keys of the frequency response.
const FREQUENCY_KEYS: &[(&str, &[&str])] = &[
    (
        "frequency_response.k",
        &[
            "[0.1]",
            "[0.001, 10]",
            "[1e-300]",
            "[0.1, 0.1]",
            "[]",
            "[11]",
            "0.1",
        ],
    ),
    ("frequency_response.tolerance", &["1e-6", "0", "1"]),
    ("frequency_response.krylov_dimension", &["40", "0", "501"]),
    (
        "frequency_response.far_field_lift",
        &["\"steady\"", "\"current\"", "\"none\""],
    ),
];

/// SplitMix64: a fixed, portable sequence from `SEED`.
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// The tokens of a CSV table that are not finite numbers.
fn non_finite_cells(text: &str) -> Vec<String> {
    text.split([',', '\n'])
        .map(str::trim)
        .filter(|cell| cell.parse::<f64>().is_ok_and(|x| !x.is_finite()))
        .map(str::to_owned)
        .collect()
}

/// Every `.csv` table under `dir` with a cell that is not a finite number.
fn tables_with_non_finite_numbers(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return found;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            found.extend(tables_with_non_finite_numbers(&path));
        } else if path.extension().is_some_and(|e| e == "csv") {
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            let cells = non_finite_cells(&text);
            if !cells.is_empty() {
                found.push(format!(
                    "{}: {:?}",
                    path.display(),
                    &cells[..cells.len().min(3)]
                ));
            }
        }
    }
    found
}

fn describe(output: &Output) -> String {
    format!(
        "status {:?}\nstdout: {}\nstderr: {}",
        output.status.code(),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

#[test]
fn every_scenario_runs_or_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut draw = Draw(SEED);
    let (mut refused, mut ran, mut failed) = (0, 0, 0);
    for case in 0..CASES {
        let (kind, text, keys) = match draw.below(3) {
            0 => ("steady", STEADY.to_owned(), [COMMON].concat()),
            1 => (
                "pitch",
                format!("{STEADY}{PITCH}"),
                [COMMON, MOTION].concat(),
            ),
            _ => (
                "frequency",
                format!("{STEADY}{FREQUENCY}"),
                [COMMON, FREQUENCY_KEYS].concat(),
            ),
        };
        let scenario = dir.path().join(format!("case_{case}.toml"));
        std::fs::write(&scenario, &text).unwrap();
        let mut sets: Vec<String> = COARSE_GRID.iter().map(|s| s.to_string()).collect();
        for _ in 0..1 + draw.below(3) {
            let (key, values) = draw.pick(&keys);
            sets.push(format!("{key}={}", draw.pick(values)));
        }
        let label = format!("case {case}: {kind} with {:?}", &sets[COARSE_GRID.len()..]);
        let with_sets = |command: &[&str]| {
            let mut args: Vec<&str> = command.to_vec();
            for set in &sets {
                args.extend(["--set", set.as_str()]);
            }
            aerosens(&args)
        };

        let check = with_sets(&["check", scenario.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&check.stderr).into_owned();
        assert!(
            !stderr.contains("panicked"),
            "{label}: {}",
            describe(&check)
        );
        match check.status.code() {
            Some(2) => {
                assert_bad_input(&check, &[]);
                refused += 1;
                continue;
            }
            Some(0) => {}
            _ => panic!(
                "{label}: check neither accepts nor refuses: {}",
                describe(&check)
            ),
        }

        let out = dir.path().join(format!("out_{case}"));
        let run = with_sets(&[
            "run",
            scenario.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
        assert!(!stderr.contains("panicked"), "{label}: {}", describe(&run));
        match run.status.code() {
            Some(0) => ran += 1,
            // A run that fails (a divergence, an unconverged start) says so in one line.
            Some(1) => {
                assert_eq!(stderr.lines().count(), 1, "{label}: {}", describe(&run));
                assert!(stderr.starts_with("error: "), "{label}: {}", describe(&run));
                failed += 1;
            }
            _ => panic!("{label}: accepted by check, not by run: {}", describe(&run)),
        }
        let non_finite = tables_with_non_finite_numbers(&out);
        assert!(non_finite.is_empty(), "{label}: {non_finite:?}");
    }
    println!(
        "{CASES} scenarios: {refused} refused by check, {ran} ran, {failed} failed at run time"
    );
    assert!(refused > 0 && ran > 0, "the draw covers both outcomes");
}
