//! Prescribed maneuvers: every rate a law reports is the time derivative of the quantity it
//! belongs to, pitching keeps the pivot at rest (`q = alpha_dot`, `a0 = 0`) while plunging
//! accelerates the frame along the lift direction (`q = 0`, `a0 = -V alpha_dot n_L`), the ramp
//! is C2 with exact end values, a spline history reproduces a sampled motion to a measured
//! tolerance, and every bad parameter or bad history file is one error line naming the field,
//! or the file with its line and column.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use aerosens::kinematics::Kinematics;
use aerosens::maneuver::{
    ForcedPitch, ForcedPlunge, Maneuver, ManeuverError, PrescribedHistory, Ramp,
};

/// The reference case of docs/design.md section 1: M = 0.5, alpha = 5 + 0.2 sin(omega t) deg, k =
/// 0.0814.
fn reference_pitch() -> ForcedPitch {
    ForcedPitch::new(0.5, 5.0, 0.2, 0.0814).expect("valid reference case")
}

/// Largest `|a - b|` over the samples divided by the largest `|b|` (or 1 when all `b` are 0, so
/// that a rate that must vanish is checked absolutely).
fn relative_error(pairs: &[(f64, f64)]) -> f64 {
    let scale = pairs.iter().fold(0.0f64, |s, &(_, b)| s.max(b.abs()));
    let scale = if scale > 0.0 { scale } else { 1.0 };
    pairs.iter().fold(0.0f64, |e, &(a, b)| e.max((a - b).abs())) / scale
}

/// One quantity of the kinematics.
type Field = fn(&Kinematics) -> f64;

/// Checks `alpha_dot`, `alpha_ddot`, `q_dot` and `V_dot` against central differences (step `h`)
/// of `alpha`, `alpha_dot`, `q` and `V` at `times`, to `tol` relative to each rate's largest
/// magnitude over the samples.
fn assert_rates_are_derivatives(maneuver: &dyn Maneuver, times: &[f64], h: f64, tol: f64) {
    let difference = |t: f64, f: Field| {
        (f(&maneuver.kinematics(t + h)) - f(&maneuver.kinematics(t - h))) / (2.0 * h)
    };
    let checks: [(&str, Field, Field); 4] = [
        ("alpha_dot", |k| k.alpha, |k| k.alpha_dot),
        ("alpha_ddot", |k| k.alpha_dot, |k| k.alpha_ddot),
        ("q_dot", |k| k.q, |k| k.q_dot),
        ("v_dot", |k| k.v, |k| k.v_dot),
    ];
    for (name, quantity, rate) in checks {
        let pairs: Vec<(f64, f64)> = times
            .iter()
            .map(|&t| (difference(t, quantity), rate(&maneuver.kinematics(t))))
            .collect();
        let error = relative_error(&pairs);
        assert!(
            error < tol,
            "{}: {name} differs from the central difference by {error:e} (relative)",
            maneuver.describe()
        );
    }
}

/// Pitching about the pivot: `q = alpha_dot`, `q_dot = alpha_ddot`, and no frame acceleration.
fn assert_pitching(maneuver: &dyn Maneuver, times: &[f64]) {
    for &t in times {
        let k = maneuver.kinematics(t);
        assert_eq!((k.q, k.q_dot), (k.alpha_dot, k.alpha_ddot), "t = {t}");
        assert_eq!(k.frame_acceleration(), [0.0, 0.0], "t = {t}");
    }
}

/// Pure plunge: `q = q_dot = 0` and `a0 = -V alpha_dot n_L`.
fn assert_plunging(maneuver: &dyn Maneuver, times: &[f64]) {
    for &t in times {
        let k = maneuver.kinematics(t);
        assert_eq!((k.q, k.q_dot), (0.0, 0.0), "t = {t}");
        let n = k.lift_direction();
        let expected = [-k.v * k.alpha_dot * n[0], -k.v * k.alpha_dot * n[1]];
        let a0 = k.frame_acceleration();
        let tol = 1e-15 * (k.v * k.alpha_dot).abs();
        assert!(
            (a0[0] - expected[0]).abs() <= tol && (a0[1] - expected[1]).abs() <= tol,
            "t = {t}: {a0:?} {expected:?}"
        );
    }
}

/// `n` times spread over `[start, end]`, none on a simple fraction of the range.
fn spread(start: f64, end: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| start + (end - start) * (i as f64 + 0.37) / n as f64)
        .collect()
}

/// The forced pitch's rates are the derivatives of its angle, the pivot is at rest, and the
/// period is `pi c / (V k)` (77.19 time units in the reference case).
#[test]
fn forced_pitch_rates_are_derivatives_and_pivot_is_at_rest() {
    let pitch = reference_pitch();
    let period = pitch.period().expect("periodic");
    assert!(
        (period - PI / (0.5 * 0.0814)).abs() < 1e-12 * period,
        "{period}"
    );
    let times = spread(-0.5 * period, 2.0 * period, 41);
    assert_rates_are_derivatives(&pitch, &times, 1e-3, 1e-8);
    assert_pitching(&pitch, &times);

    let start = pitch.kinematics(0.0);
    assert!((start.alpha - 5f64.to_radians()).abs() < 1e-16);
    let omega = 2.0 * 0.5 * 0.0814;
    assert!((start.alpha_dot - 0.2f64.to_radians() * omega).abs() < 1e-18);
    let later = pitch.kinematics(0.3 + period);
    let now = pitch.kinematics(0.3);
    assert!((later.alpha - now.alpha).abs() < 1e-15 && (later.q - now.q).abs() < 1e-15);
}

/// The plunge has the pitch's angle of attack, no pitch rate, and accelerates the frame.
#[test]
fn forced_plunge_rates_are_derivatives_and_frame_accelerates() {
    let plunge = ForcedPlunge::new(0.5, 5.0, 0.2, 0.0814).expect("valid");
    let pitch = reference_pitch();
    assert_eq!(plunge.period(), pitch.period());
    let times = spread(0.0, 2.0 * plunge.period().expect("periodic"), 41);
    assert_rates_are_derivatives(&plunge, &times, 1e-3, 1e-8);
    assert_plunging(&plunge, &times);
    for &t in &times {
        let (a, b) = (plunge.kinematics(t), pitch.kinematics(t));
        assert_eq!(
            (a.alpha, a.alpha_dot, a.alpha_ddot),
            (b.alpha, b.alpha_dot, b.alpha_ddot)
        );
    }
    assert!(plunge.kinematics(0.0).frame_acceleration()[1] < 0.0);
}

/// Both ramps: rates are derivatives inside, before and after the ramp; pitch and plunge
/// relations hold; no period.
#[test]
fn ramp_rates_are_derivatives() {
    let pitch = Ramp::new(0.5, 2.0, 12.0, 40.0, true).expect("valid");
    let plunge = Ramp::new(0.5, 2.0, 12.0, 40.0, false).expect("valid");
    let times = spread(-10.0, 50.0, 61);
    for ramp in [pitch, plunge] {
        assert_eq!(ramp.period(), None);
        assert_rates_are_derivatives(&ramp, &times, 1e-4, 1e-8);
    }
    assert_pitching(&pitch, &times);
    assert_plunging(&plunge, &times);
}

/// The ramp is C2: value, first and second derivative agree on both sides of each end, its
/// rates vanish there, and the end values are exactly the given angles.
#[test]
fn ramp_is_c2_with_exact_end_values() {
    let (start, end, duration) = (-3.0f64, 7.5f64, 25.0);
    let ramp = Ramp::new(0.4, start, end, duration, true).expect("valid");
    for (t, alpha) in [(0.0, start.to_radians()), (duration, end.to_radians())] {
        let at = ramp.kinematics(t);
        assert_eq!(
            (at.alpha, at.alpha_dot, at.alpha_ddot),
            (alpha, 0.0, 0.0),
            "t = {t}"
        );
        let eps = 1e-6;
        let (before, after) = (ramp.kinematics(t - eps), ramp.kinematics(t + eps));
        // Across an end the value moves by O(eps^3), the slope by O(eps^2), the curvature by
        // O(eps): the jump in the third derivative, 60 |alpha_end - alpha_start| / T^3.
        let jump = 60.0 * (end - start).to_radians().abs() / duration.powi(3);
        assert!((after.alpha - before.alpha).abs() < 1e-15, "t = {t}");
        assert!(
            (after.alpha_dot - before.alpha_dot).abs() < 1e-15,
            "t = {t}"
        );
        assert!(
            (after.alpha_ddot - before.alpha_ddot).abs() < 1.01 * jump * eps,
            "t = {t}"
        );
    }
    let mid = ramp.kinematics(0.5 * duration);
    assert!((mid.alpha - 0.5 * (start + end).to_radians()).abs() < 1e-16);
    let peak = 1.875 * (end - start).to_radians() / duration; // S'(1/2) = 15/8
    assert!((mid.alpha_dot - peak).abs() < 1e-16 && mid.alpha_ddot.abs() < 1e-18);
}

/// Writes `text` as `history.csv` in `dir`.
fn history_file(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("history.csv");
    std::fs::write(&path, text).expect("write history");
    path
}

/// One period of the reference pitch sampled at `n` evenly spaced times, as a history table
/// with `theta = alpha - 1 deg` and a speed `v = 0.5 + 0.02 sin(omega t)`.
fn sampled_pitch_table(n: usize) -> (String, Vec<[f64; 3]>) {
    let pitch = reference_pitch();
    let (period, omega) = (pitch.period().expect("periodic"), pitch.law().omega());
    let mut text = "t, alpha_deg, theta_deg, v\n".to_owned();
    let mut rows = Vec::new();
    for i in 0..n {
        let t = period * i as f64 / (n - 1) as f64;
        let alpha_deg = pitch.kinematics(t).alpha.to_degrees();
        let v = 0.5 + 0.02 * (omega * t).sin();
        text.push_str(&format!("{t}, {alpha_deg}, {}, {v}\n", alpha_deg - 1.0));
        rows.push([t, alpha_deg, v]);
    }
    (text, rows)
}

/// A natural spline through 200 samples of one period of `sin` (whose second derivative
/// vanishes at both ends, as the natural spline's does) reproduces the sampled forced pitch:
/// measured relative errors 2.5e-9 (value), 2.5e-7 (rates `alpha_dot`, `q`, `V_dot`) and 7.6e-5
/// (second derivatives), the interpolation errors `h^4`, `h^3`, `h^2` with `omega h = 0.032`.
/// The tolerances below are about twice those. At the knots the spline returns the tabulated
/// values exactly.
#[test]
fn spline_history_reproduces_a_sampled_pitch() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (text, rows) = sampled_pitch_table(200);
    let path = history_file(dir.path(), &text);
    let history = PrescribedHistory::from_csv(&path, 0.5).expect("valid history");
    assert_eq!(history.period(), None);
    let (first, last) = history.span();
    assert_eq!((first, last), (rows[0][0], rows[199][0]));

    for &[t, alpha_deg, v] in &rows {
        let k = history.kinematics(t);
        assert_eq!((k.alpha, k.v), (alpha_deg.to_radians(), v), "knot t = {t}");
    }

    let pitch = reference_pitch();
    let law = *pitch.law();
    let omega = law.omega();
    let times = spread(first, last, 997);
    let compare = |f: Field, g: Field, a0: f64| {
        let pairs: Vec<(f64, f64)> = times
            .iter()
            .map(|&t| (f(&history.kinematics(t)) - a0, g(&pitch.kinematics(t)) - a0))
            .collect();
        relative_error(&pairs)
    };
    let alpha0 = law.alpha0();
    let errors = [
        compare(|k| k.alpha, |k| k.alpha, alpha0),
        compare(|k| k.alpha_dot, |k| k.alpha_dot, 0.0),
        compare(|k| k.alpha_ddot, |k| k.alpha_ddot, 0.0),
        compare(|k| k.q, |k| k.q, 0.0),
        compare(|k| k.q_dot, |k| k.q_dot, 0.0),
    ];
    let tolerances = [5e-9, 5e-7, 1.5e-4, 5e-7, 1.5e-4];
    for ((name, error), tol) in ["alpha", "alpha_dot", "alpha_ddot", "q", "q_dot"]
        .iter()
        .zip(errors)
        .zip(tolerances)
    {
        assert!(error < tol, "{name}: relative error {error:e} >= {tol:e}");
    }
    let v_dot_error = times
        .iter()
        .map(|&t| (history.kinematics(t).v_dot - 0.02 * omega * (omega * t).cos()).abs())
        .fold(0.0f64, f64::max)
        / (0.02 * omega);
    assert!(v_dot_error < 5e-7, "v_dot: relative error {v_dot_error:e}");
}

/// The spline history's own rates are the derivatives of its values (between and across
/// knots), on uneven knots, with `q` from `theta` independent of `alpha`.
#[test]
fn spline_history_rates_are_derivatives() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = "# an uneven table\nt,theta_deg,alpha_deg,v,comment\n0,0,2,0.5,a\n1.5,1,3,0.52,b\n\
                2,1.5,2.5,0.55,c\n4,0.5,4,0.5,d\n4.2,0.2,4.5,0.48,e\n7,0,3,0.5,f\n";
    let path = history_file(dir.path(), text);
    let history = PrescribedHistory::from_csv(&path, 0.5).expect("valid history");
    let times = spread(0.0, 7.0, 53);
    // Central differences of a piecewise cubic: exact up to h^2 S''' / 6 and round-off.
    assert_rates_are_derivatives(&history, &times, 1e-5, 1e-7);
    let k = history.kinematics(3.0);
    assert!(k.q != k.alpha_dot && k.frame_acceleration() != [0.0, 0.0]);
}

/// Outside its table the history holds the end values with zero rates; `check_covers` says
/// whether a run stays inside.
#[test]
fn spline_history_is_held_outside_its_table() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = history_file(dir.path(), "t,alpha_deg,theta_deg\n1,2,0\n2,3,1\n3,5,4\n");
    let history = PrescribedHistory::from_csv(&path, 0.3).expect("valid history");
    let before = history.kinematics(0.0);
    assert_eq!(before, Kinematics::steady(0.3, 2f64.to_radians()));
    let after = history.kinematics(9.0);
    assert_eq!(after, Kinematics::steady(0.3, 5f64.to_radians()));
    assert!(history.check_covers(1.0, 3.0).is_ok());
    let message = history
        .check_covers(0.0, 3.0)
        .expect_err("t = 0 uncovered")
        .to_string();
    assert!(message.contains(&path.display().to_string()) && message.contains("1 to 3"));
}

/// The error for a bad history file: one line naming the file and each of `names`.
fn assert_history_rejected(text: &str, names: &[&str]) -> ManeuverError {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = history_file(dir.path(), text);
    let error = PrescribedHistory::from_csv(&path, 0.5).expect_err("invalid history");
    let message = error.to_string();
    assert_eq!(message.lines().count(), 1, "one line: {message}");
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    for name in names {
        assert!(message.contains(name), "`{name}` not in: {message}");
    }
    error
}

#[test]
fn history_without_a_required_column_is_rejected() {
    let error = assert_history_rejected("t,alpha_deg\n0,1\n1,2\n2,3\n", &["`theta_deg`"]);
    assert!(matches!(error, ManeuverError::MissingColumn { .. }));
    assert_history_rejected("", &["`t`", "no columns"]);
}

#[test]
fn history_with_a_non_numeric_value_is_rejected() {
    let text = "t,alpha_deg,theta_deg\n0,1,0\n1,2,0\n2,abc,0\n3,4,0\n";
    let error = assert_history_rejected(text, &[":4:", "`alpha_deg`", "`abc`"]);
    assert!(matches!(error, ManeuverError::InvalidValue { line: 4, .. }));
    assert_history_rejected(
        "t,alpha_deg,theta_deg\n0,1,\n1,2,0\n2,3,0\n",
        &[":2:", "theta_deg"],
    );
}

#[test]
fn history_with_a_non_finite_value_is_rejected() {
    let text = "t,alpha_deg,theta_deg\n0,1,0\n1,2,NaN\n2,3,0\n";
    assert_history_rejected(text, &[":3:", "`theta_deg`", "`NaN`", "finite"]);
    let text = "t,alpha_deg,theta_deg\n0,1,0\ninf,2,0\n";
    assert_history_rejected(text, &[":3:", "`t`", "`inf`"]);
}

#[test]
fn history_with_a_speed_out_of_range_is_rejected() {
    let text = "t,alpha_deg,theta_deg,v\n0,1,0,0.5\n1,2,0,1.2\n2,3,0,0.5\n";
    assert_history_rejected(text, &[":3:", "`v`", "`1.2`", "[0.1, 1)"]);
}

#[test]
fn history_with_fewer_than_three_rows_is_rejected() {
    let error = assert_history_rejected("t,alpha_deg,theta_deg\n0,1,0\n1,2,0\n", &["2 data rows"]);
    assert!(matches!(error, ManeuverError::TooFewRows { rows: 2, .. }));
}

#[test]
fn history_with_times_not_increasing_is_rejected() {
    let text = "t,alpha_deg,theta_deg\n0,1,0\n1,2,0\n1,3,0\n2,4,0\n";
    let error = assert_history_rejected(text, &[":4:", "`t`", "strictly"]);
    assert!(matches!(
        error,
        ManeuverError::TimeNotIncreasing { line: 4, .. }
    ));
}

#[test]
fn history_with_a_ragged_row_is_rejected() {
    let text = "t,alpha_deg,theta_deg\n0,1,0\n1,2\n2,3,0\n";
    let error = assert_history_rejected(text, &[":3:", "2 fields", "header has 3"]);
    assert!(matches!(error, ManeuverError::Malformed { line: 3, .. }));
}

#[test]
fn unreadable_history_file_is_rejected() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("absent.csv");
    let message = PrescribedHistory::from_csv(&path, 0.5)
        .expect_err("no file")
        .to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    assert!(
        message.contains("motion.file") && message.lines().count() == 1,
        "{message}"
    );
}

/// Each out-of-range parameter is reported under its scenario field name.
#[test]
fn invalid_parameters_name_the_scenario_field() {
    let cases: [(Result<(), ManeuverError>, &str); 12] = [
        (
            ForcedPitch::new(1.0, 5.0, 0.2, 0.08).map(drop),
            "motion.mach = 1",
        ),
        (
            ForcedPitch::new(0.0, 5.0, 0.2, 0.08).map(drop),
            "motion.mach = 0",
        ),
        (
            ForcedPitch::new(0.5, f64::NAN, 0.2, 0.08).map(drop),
            "motion.alpha0_deg = NaN",
        ),
        (
            ForcedPitch::new(0.5, 5.0, f64::INFINITY, 0.08).map(drop),
            "motion.alpha1_deg = inf",
        ),
        (
            ForcedPitch::new(0.5, 5.0, 0.2, 0.0).map(drop),
            "motion.k = 0",
        ),
        (
            ForcedPlunge::new(0.5, 5.0, 0.2, f64::NAN).map(drop),
            "motion.k = NaN",
        ),
        (
            ForcedPlunge::new(f64::NAN, 5.0, 0.2, 0.1).map(drop),
            "motion.mach = NaN",
        ),
        (
            Ramp::new(0.5, f64::NAN, 1.0, 1.0, true).map(drop),
            "motion.alpha_start_deg",
        ),
        (
            Ramp::new(0.5, 0.0, f64::NEG_INFINITY, 1.0, false).map(drop),
            "motion.alpha_end_deg",
        ),
        (
            Ramp::new(0.5, 0.0, 1.0, 0.0, true).map(drop),
            "motion.duration = 0",
        ),
        (
            Ramp::new(0.5, 0.0, 1.0, f64::INFINITY, true).map(drop),
            "motion.duration = inf",
        ),
        (
            PrescribedHistory::from_csv("absent.csv", 1.5).map(drop),
            "motion.mach = 1.5",
        ),
    ];
    for (result, expected) in cases {
        let message = result.expect_err(expected).to_string();
        assert!(message.starts_with(expected), "{message}");
        assert_eq!(message.lines().count(), 1, "{message}");
    }
}

/// `describe` is one line with the parameters in the user's units.
#[test]
fn descriptions_state_the_parameters() {
    let text = reference_pitch().describe();
    assert!(text.contains("pitch") && text.contains("0.0814") && text.contains("M = 0.5"));
    let text = Ramp::new(0.5, 0.0, 10.0, 30.0, false)
        .expect("valid")
        .describe();
    assert!(
        text.contains("plunge ramp") && text.contains("to 10 deg"),
        "{text}"
    );
}
