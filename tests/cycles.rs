//! Per-cycle statistics on signals whose answer is known exactly: a sinusoid is recovered to
//! round-off, a decaying transient shows cycle-to-cycle changes that fall by the decay factor
//! per cycle, a second harmonic leaves the first-harmonic fit over whole cycles untouched, and
//! incomplete cycles, short or bad inputs are handled without panics.

use std::f64::consts::PI;

use aerosens::output::cycles::{
    CycleError, CycleStats, MIN_SAMPLES_PER_CYCLE, cycle_changes, cycle_statistics,
};

/// The period of the reference case at k = 0.0814, M = 0.5: `T = pi c / (V k)`.
const PERIOD: f64 = PI / (0.5 * 0.0814);

/// `n` samples per period from `t0` for `periods` periods, the end point included, as a run
/// writes them (`t_k = t0 + k T / n`).
fn times(t0: f64, n: usize, periods: f64) -> Vec<f64> {
    let steps = (periods * n as f64).round() as usize;
    (0..=steps)
        .map(|k| t0 + k as f64 * PERIOD / n as f64)
        .collect()
}

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}

fn stats_of(t: &[f64], signal: impl Fn(f64) -> f64) -> Vec<CycleStats> {
    let y: Vec<f64> = t.iter().map(|&time| signal(time)).collect();
    cycle_statistics(t, &y, PERIOD).expect("valid input")
}

#[test]
fn sinusoid_is_recovered_to_round_off() {
    let omega = 2.0 * PI / PERIOD;
    let (mean, amplitude, phase_deg) = (0.57, 0.031, 40.0f64);
    let signal = |t: f64| mean + amplitude * (omega * t + phase_deg.to_radians()).sin();
    // Cycles starting at t = 0 and elsewhere; 128 steps a period as in the paper's runs, and an
    // uneven count that does not divide the period.
    for (t0, n) in [(0.0, 128), (0.37 * PERIOD, 128), (3.1, 97)] {
        let stats = stats_of(&times(t0, n, 3.0), signal);
        assert_eq!(stats.len(), 3, "t0 = {t0}, n = {n}");
        for (c, cycle) in stats.iter().enumerate() {
            assert_eq!(cycle.cycle, c);
            assert_eq!(cycle.samples, n);
            assert!(close(cycle.t_start, t0 + c as f64 * PERIOD, 1e-12 * PERIOD));
            assert!(close(cycle.mean, mean, 1e-14), "{cycle:?}");
            assert!(close(cycle.amplitude, amplitude, 1e-14), "{cycle:?}");
            assert!(close(cycle.phase_deg, phase_deg, 1e-10), "{cycle:?}");
            assert!(cycle.min >= mean - amplitude && cycle.min < mean - 0.999 * amplitude);
            assert!(cycle.max <= mean + amplitude && cycle.max > mean + 0.999 * amplitude);
        }
        for change in cycle_changes(&stats) {
            assert!(change.mean_change.abs() < 1e-14, "{change:?}");
            let percent = change.amplitude_change_percent.expect("amplitude > 0");
            assert!(percent.abs() < 1e-10, "{change:?}");
            assert!(change.phase_change_deg.abs() < 1e-10, "{change:?}");
        }
    }
}

#[test]
fn phase_is_relative_to_sin_omega_t() {
    let omega = 2.0 * PI / PERIOD;
    let t = times(0.0, 64, 1.0);
    let cosine = stats_of(&t, |time| (omega * time).cos());
    assert!(close(cosine[0].phase_deg, 90.0, 1e-10), "{:?}", cosine[0]);
    let lagging = stats_of(&t, |time| -2.0 * (omega * time).sin());
    assert!(
        close(lagging[0].phase_deg, 180.0, 1e-10),
        "{:?}",
        lagging[0]
    );
    assert!(close(lagging[0].amplitude, 2.0, 1e-14));
}

/// A periodic response plus a transient `exp(-t / tau)`: the transient's share of cycle `c`
/// is `exp(-T / tau)` times its share of cycle `c - 1`, so the change of the mean between
/// cycles falls by exactly that factor, and the amplitude and phase changes fall too.
#[test]
fn decaying_transient_shows_falling_changes() {
    let omega = 2.0 * PI / PERIOD;
    let tau = 1.5 * PERIOD;
    let signal = |t: f64| 0.5 + 0.2 * (omega * t + 0.3).sin() + 0.1 * (-t / tau).exp();
    let stats = stats_of(&times(0.0, 128, 6.0), signal);
    assert_eq!(stats.len(), 6);
    let changes = cycle_changes(&stats);
    assert_eq!(changes.len(), 5);
    let decay = (-PERIOD / tau).exp();
    for pair in changes.windows(2) {
        let (before, after) = (&pair[0], &pair[1]);
        assert!(after.cycle == before.cycle + 1);
        assert!(before.mean_change < 0.0, "the transient decays: {before:?}");
        let ratio = after.mean_change / before.mean_change;
        assert!(close(ratio, decay, 1e-9), "{ratio} against {decay}");
        let percent = |change: &aerosens::output::cycles::CycleChange| {
            change
                .amplitude_change_percent
                .expect("amplitude > 0")
                .abs()
        };
        assert!(percent(after) < percent(before), "{before:?} {after:?}");
        assert!(
            after.phase_change_deg.abs() < before.phase_change_deg.abs(),
            "{before:?} {after:?}"
        );
    }
    let last = changes.last().expect("changes");
    assert!(last.mean_change.abs() < 0.1 * changes[0].mean_change.abs());
}

#[test]
fn second_harmonic_does_not_bias_the_first() {
    let omega = 2.0 * PI / PERIOD;
    let signal = |t: f64| {
        1.0 + 0.2 * (omega * t + 0.3).sin()
            + 0.1 * (2.0 * omega * t + 1.1).cos()
            + 0.05 * (3.0 * omega * t).sin()
    };
    for (t0, n) in [(0.0, 128), (11.0, 16), (0.0, MIN_SAMPLES_PER_CYCLE * 2)] {
        let stats = stats_of(&times(t0, n, 2.0), signal);
        assert_eq!(stats.len(), 2, "n = {n}");
        for cycle in &stats {
            assert!(close(cycle.mean, 1.0, 1e-14), "n = {n}: {cycle:?}");
            assert!(close(cycle.amplitude, 0.2, 1e-14), "n = {n}: {cycle:?}");
            assert!(
                close(cycle.phase_deg, 0.3f64.to_degrees(), 1e-10),
                "n = {n}: {cycle:?}"
            );
        }
    }
}

#[test]
fn incomplete_cycles_are_left_out() {
    let omega = 2.0 * PI / PERIOD;
    let signal = |t: f64| (omega * t).sin();
    let stats = stats_of(&times(0.0, 32, 2.5), signal);
    assert_eq!(
        stats.iter().map(|cycle| cycle.cycle).collect::<Vec<_>>(),
        [0, 1]
    );
    // Without the end point the last cycle still reaches within one step of its end.
    let mut t = times(0.0, 32, 3.0);
    t.pop();
    assert_eq!(stats_of(&t, signal).len(), 3);
    // Without the last two samples it does not.
    t.pop();
    assert_eq!(stats_of(&t, signal).len(), 2);
    // Samples starting one step late: each cycle starts at a sample, the last lacks its end.
    let late = times(PERIOD / 32.0, 32, 3.0);
    assert_eq!(stats_of(&late[..late.len() - 1], signal).len(), 3);
}

#[test]
fn too_few_samples_give_no_cycles() {
    assert!(
        cycle_statistics(&[], &[], PERIOD)
            .expect("valid")
            .is_empty()
    );
    assert!(
        cycle_statistics(&[0.0], &[1.0], PERIOD)
            .expect("valid")
            .is_empty()
    );
    // Three samples a period cannot be fitted on; the fourth makes the cycle usable.
    let t = times(0.0, 3, 2.0);
    assert!(stats_of(&t, f64::sin).is_empty());
    let t = times(0.0, 4, 2.0);
    assert_eq!(stats_of(&t, f64::sin).len(), 2);
    assert!(cycle_changes(&[]).is_empty());
}

#[test]
fn constant_signal_has_no_relative_amplitude_change() {
    let stats = stats_of(&times(0.0, 16, 2.0), |_| 0.25);
    assert_eq!(stats.len(), 2);
    assert!(stats.iter().all(|cycle| cycle.amplitude < 1e-15));
    let changes = cycle_changes(&stats);
    assert_eq!(changes.len(), 1);
    assert!(changes[0].mean_change.abs() < 1e-15);
    assert_eq!(
        changes[0].amplitude_change_percent, None,
        "a zero amplitude to round-off has no relative change"
    );
}

#[test]
fn phase_changes_wrap_across_180_degrees() {
    let base = CycleStats {
        cycle: 0,
        t_start: 0.0,
        t_end: PERIOD,
        samples: 8,
        mean: 0.0,
        amplitude: 1.0,
        phase_deg: 179.0,
        min: -1.0,
        max: 1.0,
    };
    let next = CycleStats {
        cycle: 1,
        phase_deg: -179.0,
        amplitude: 0.0,
        ..base
    };
    let after = CycleStats {
        cycle: 2,
        amplitude: 1.0,
        ..base
    };
    let changes = cycle_changes(&[base, next, after]);
    assert_eq!(changes.len(), 2);
    assert!(
        close(changes[0].phase_change_deg, 2.0, 1e-12),
        "{changes:?}"
    );
    assert_eq!(changes[0].amplitude_change_percent, Some(-100.0));
    assert_eq!(
        changes[1].amplitude_change_percent, None,
        "no relative change from zero"
    );
    // No change across a gap left by an unfitted cycle.
    let far = CycleStats { cycle: 5, ..base };
    assert!(cycle_changes(&[base, far]).is_empty());
}

#[test]
fn bad_inputs_are_errors() {
    let t = times(0.0, 8, 1.0);
    let y: Vec<f64> = t.iter().map(|time| time.sin()).collect();
    assert_eq!(
        cycle_statistics(&t, &y[1..], PERIOD),
        Err(CycleError::LengthMismatch { t: 9, y: 8 })
    );
    for period in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            cycle_statistics(&t, &y, period),
            Err(CycleError::Period(_))
        ));
    }
    let mut nan = y.clone();
    nan[3] = f64::NAN;
    let error = cycle_statistics(&t, &nan, PERIOD).expect_err("NaN value");
    assert!(
        matches!(error, CycleError::NonFinite { index: 3, .. }),
        "{error}"
    );
    assert!(
        error.to_string().starts_with("sample 3 is not finite"),
        "{error}"
    );
    let mut infinite = t.clone();
    infinite[8] = f64::INFINITY;
    assert!(matches!(
        cycle_statistics(&infinite, &y, PERIOD),
        Err(CycleError::NonFinite { index: 8, .. })
    ));
    let mut backwards = t.clone();
    backwards.swap(4, 5);
    assert!(matches!(
        cycle_statistics(&backwards, &y, PERIOD),
        Err(CycleError::NotIncreasing { index: 5, .. })
    ));
    let mut repeated = t.clone();
    repeated[2] = repeated[1];
    assert!(matches!(
        cycle_statistics(&repeated, &y, PERIOD),
        Err(CycleError::NotIncreasing { index: 2, .. })
    ));
}
