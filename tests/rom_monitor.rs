//! The live reduced-order model against the CFD in coupled free-pitch runs on the coarse grid
//! (issue 7): every step a model about the last step's state, with its live derivatives,
//! predicts the loads at the kinematics the coupling is about to advance the flow with, before
//! the CFD computes them (`rom_monitor.csv`, `summary.json` `rom_monitor`); and the swap to that
//! model after a CFD window continues the loads without a jump beyond the monitored error.

use std::collections::HashMap;
use std::path::Path;
use std::process::Output;

mod common;
use common::{COARSE_GRID, assert_success, columns, summary};

/// What these tests set besides the coarse grid.
const COARSE_EXTRA: [&str; 4] = [
    "output.vtk=false",
    "output.plots=false",
    "solver.threads=1",
    "sensitivities.enabled=true",
];

fn run(out: &Path, extra: &[&str]) -> Output {
    let output = common::run(
        "scenarios/free_pitch.toml",
        out,
        COARSE_GRID.iter().chain(&COARSE_EXTRA).chain(extra),
    );
    assert_success(&output);
    output
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Released 0.25 deg and 4 deg above rest (one wind-off period, 32 steps; on this grid the
/// equilibrium is 4.49 deg, so the swings are 0.76 and 4.5 deg): every step is monitored, the
/// CFD column is the load the coupling applied, and the summary's RMS and maximum are those of
/// the file. The live model carries real information: its one-step error is a fraction of the
/// step's change of the loads (what holding the last load would miss). The error grows with
/// the swing in absolute terms (measured: Cl 3.1 times, Cm 5.2 times for a swing 6 times
/// larger), not in percent of the peak-to-peak: most of it is the 2-D wake's memory the five
/// parameters do not hold, which is linear in the motion, and the nonlinearity of a larger
/// swing is re-linearised away every step. The largest error is the first step's, the onset
/// of the motion from the steady start.
#[test]
fn live_rom_predicts_each_step_and_its_error_grows_with_the_release() {
    let dir = tempfile::tempdir().unwrap();
    let mut absolute = Vec::new();
    for release in ["0.25", "4.0"] {
        let out = dir.path().join(release);
        let set = format!("dynamics.release_pitch_deg={release}");
        run(&out, &["time.periods=1", "time.steps_per_period=32", &set]);
        let m = columns(&out.join("rom_monitor.csv"));
        let h = columns(&out.join("history.csv"));
        let s = summary(&out);
        let monitor = &s["rom_monitor"];
        assert_eq!(m["step"].len(), 32);
        assert_eq!(monitor["steps"], 32);
        let mut ratios = Vec::new();
        for c in ["cl", "cd", "cm"] {
            let (rom, cfd, diff) = (
                &m[&format!("{c}_rom")],
                &m[&format!("{c}_cfd")],
                &m[&format!("{c}_difference")],
            );
            for i in 0..32 {
                assert_eq!(cfd[i], h[c][i + 1], "{c} at step {}", i + 1);
                assert!((rom[i] - cfd[i] - diff[i]).abs() <= 1e-15 * rom[i].abs().max(1.0));
            }
            let max = diff.iter().fold(0.0f64, |a, d| a.max(d.abs()));
            let reported = &monitor[c];
            assert!((reported["rms"].as_f64().unwrap() / rms(diff) - 1.0).abs() < 1e-12);
            assert_eq!(reported["max"].as_f64().unwrap(), max);
            let steps: Vec<f64> = h[c].windows(2).map(|w| w[1] - w[0]).collect();
            ratios.push(rms(diff) / rms(&steps));
            println!(
                "release {release} deg, {c}: RMS {:.3e} ({:.2} % of peak-to-peak {:.4}), max \
                 {max:.3e} ({:.2} %), one-step change RMS {:.3e}",
                rms(diff),
                reported["rms_pct"].as_f64().unwrap(),
                reported["peak_to_peak"].as_f64().unwrap(),
                reported["max_pct"].as_f64().unwrap(),
                rms(&steps)
            );
        }
        println!("monitor error over the one-step change (Cl, Cd, Cm): {ratios:.3?}");
        // The eigenvalues with the run's own mean live derivatives (last period) against the
        // mode fitted to its pitch history: the frequency agrees; the damping ratio is lower,
        // because the five-parameter model holds no odd rate beyond the first, so the phase
        // lag of the wake at the response's own reduced frequency (Theodorsen's C(k)) that
        // damps the CFD response is missing from it (measured: 0.0287 against 0.0356).
        let predicted = &s["linear_stability"]["modes"][0];
        let identified = &s["modes"][0];
        let value = |m: &serde_json::Value, k: &str| m[k].as_f64().unwrap();
        println!(
            "linear: omega {:.5}, zeta {:.4}; identified: omega {:.5}, zeta {:.4}",
            value(predicted, "frequency"),
            value(predicted, "damping_ratio"),
            value(identified, "frequency"),
            value(identified, "damping_ratio")
        );
        let omega_ratio = value(predicted, "frequency") / value(identified, "frequency");
        assert!((omega_ratio - 1.0).abs() < 0.01, "{s}");
        let zeta_ratio = value(predicted, "damping_ratio") / value(identified, "damping_ratio");
        assert!((0.5..1.0).contains(&zeta_ratio), "{s}");
        assert!(ratios[0] < 0.6 && ratios[2] < 0.35, "{ratios:?}");
        absolute.push([0, 2].map(|i| monitor[["cl", "cd", "cm"][i]]["rms"].as_f64().unwrap()));
    }
    println!("RMS error (Cl, Cm) at 0.25 and 4 deg: {absolute:?}");
    assert!(absolute[1][0] > 2.0 * absolute[0][0] && absolute[1][1] > 2.0 * absolute[0][1]);
}

/// The swap after half a period: up to it the run is the CFD run, step for step; the first
/// step of the reduced-order model gives the loads the monitor predicted for that step, so
/// they differ from the CFD's at the same step by exactly the monitored difference, which is
/// within the largest difference monitored; the loads' change over the swap step is no larger
/// than the CFD's change plus that error.
#[test]
fn swap_to_the_live_rom_continues_the_loads_within_the_monitored_error() {
    let dir = tempfile::tempdir().unwrap();
    let steps = "time.steps_per_period=32";
    let cfd = dir.path().join("cfd");
    // 17 steps: the CFD's own step after the swap.
    run(&cfd, &["time.periods=0.53125", steps]);
    let swapped = dir.path().join("swap");
    run(
        &swapped,
        &[
            "time.periods=1",
            steps,
            "dynamics.swap_to_rom_after_periods=0.5",
        ],
    );
    let s = summary(&swapped);
    assert_eq!(s["aero"], "cfd, then rom");
    assert_eq!(s["rom_monitor"]["steps"], 16);
    assert!(
        s["linear_stability_source"]
            .as_str()
            .unwrap()
            .contains("swap")
    );
    let (a, b) = (
        columns(&cfd.join("history.csv")),
        columns(&swapped.join("history.csv")),
    );
    assert_eq!(b["t"].len(), 33);
    assert_eq!(s["swap_time"].as_f64().unwrap(), b["t"][16]);
    let monitor = columns(&cfd.join("rom_monitor.csv"));
    for c in ["cl", "cd", "cm"] {
        assert_eq!(a[c][..17], b[c][..17], "{c}: the same run up to the swap");
        let jump = b[c][17] - a[c][17];
        let monitored = monitor[&format!("{c}_difference")][16];
        let largest = monitor[&format!("{c}_difference")][..16]
            .iter()
            .fold(0.0f64, |m, d| m.max(d.abs()));
        println!(
            "{c}: ROM - CFD at the first ROM step {jump:.3e}, monitored {monitored:.3e}, \
             largest monitored before {largest:.3e}"
        );
        assert!((jump - monitored).abs() <= 1e-12 * a[c][17].abs().max(1.0));
        assert!(jump.abs() <= largest, "{c}");
        let change = |h: &HashMap<String, Vec<f64>>| (h[c][17] - h[c][16]).abs();
        assert!(change(&b) <= change(&a) + largest, "{c}");
    }
}
