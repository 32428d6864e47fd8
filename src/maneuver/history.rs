//! A motion read from a CSV table of `alpha(t)`, `theta(t)` and optionally `V(t)`.

use std::fs::File;
use std::path::{Path, PathBuf};

use super::spline::NaturalSpline;
use super::{Maneuver, ManeuverError, require_speed};
use crate::kinematics::{Kinematics, MIN_MACH};

/// A prescribed history interpolated by natural cubic splines (C2 in time).
///
/// The CSV file has a header naming the columns `t` (units `c / a_inf`), `alpha_deg` and
/// `theta_deg` (pitch attitude, degrees), and optionally `v` (speed, Mach number, in
/// `[0.1, 1)`); other columns are ignored, cells are trimmed, lines starting with `#` are
/// comments. At least 3 rows, times strictly increasing, every value finite, `|alpha_deg| < 30`
/// and the speed in `[0.1, 1)` at the rows and on the splines between them. With `S_f` the
/// natural spline of column `f`:
///
/// ```text
/// alpha = S_alpha(t),  alpha_dot = S_alpha'(t),  alpha_ddot = S_alpha''(t)
/// q     = S_theta'(t), q_dot     = S_theta''(t)
/// V     = S_v(t),      V_dot     = S_v'(t)       (V constant, V_dot = 0, without a `v` column)
/// ```
///
/// Outside the table's time range the motion is held at the end values with all rates zero.
/// Unless the table starts and ends at rest, the rates jump there; [`check_covers`] checks
/// that a run stays inside the range. A natural spline has zero second derivative at its ends,
/// so near the ends it is only second-order accurate in `alpha` (first in `alpha_dot`) for data
/// whose second derivative does not vanish there.
///
/// [`check_covers`]: PrescribedHistory::check_covers
#[derive(Debug, Clone, PartialEq)]
pub struct PrescribedHistory {
    path: PathBuf,
    rows: usize,
    alpha: NaturalSpline,
    theta: NaturalSpline,
    speed: Speed,
}

#[derive(Debug, Clone, PartialEq)]
enum Speed {
    Constant(f64),
    History(NaturalSpline),
}

/// Columns of the history table.
const T: &str = "t";
const ALPHA: &str = "alpha_deg";
const THETA: &str = "theta_deg";
const V: &str = "v";
/// Bound of `|alpha_deg|`, the scenario's bound for every motion.
const MAX_ALPHA_DEG: f64 = 30.0;
const ALPHA_ALLOWED: &str =
    "the angle of attack must lie in (-30, 30) degrees, as for the pitch and plunge motions";
const SPEED_ALLOWED: &str = "the speed (Mach number) must lie in [0.1, 1), as flow.mach";

impl PrescribedHistory {
    /// Reads the history in the CSV file `path` (`motion.file`); `v` (`motion.mach`, in
    /// `[0.1, 1)`) is the constant speed used when the file has no `v` column.
    pub fn from_csv(path: impl AsRef<Path>, v: f64) -> Result<Self, ManeuverError> {
        require_speed(v)?;
        let path = path.as_ref();
        let file = File::open(path).map_err(|source| ManeuverError::Read {
            path: path.to_owned(),
            source,
        })?;
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(file);
        let header = reader
            .headers()
            .map_err(|error| csv_error(path, error))?
            .clone();
        let column = |name: &'static str| {
            header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| ManeuverError::MissingColumn {
                    path: path.to_owned(),
                    column: name,
                    found: header.iter().map(str::to_owned).collect(),
                })
        };
        let (t_col, alpha_col, theta_col) = (column(T)?, column(ALPHA)?, column(THETA)?);
        let v_col = header.iter().position(|h| h == V);

        let (mut t, mut alpha, mut theta, mut speed) = (vec![], vec![], vec![], vec![]);
        for record in reader.records() {
            let record = record.map_err(|error| csv_error(path, error))?;
            let line = record.position().map_or(0, csv::Position::line);
            let value = |index: usize, name: &'static str| {
                let text = record.get(index).unwrap_or("");
                text.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| ManeuverError::InvalidValue {
                        path: path.to_owned(),
                        line,
                        column: name,
                        text: text.to_owned(),
                        allowed: "not a finite number",
                    })
            };
            let time = value(t_col, T)?;
            if let Some(&previous) = t.last()
                && time <= previous
            {
                return Err(ManeuverError::TimeNotIncreasing {
                    path: path.to_owned(),
                    line,
                    time,
                    previous,
                });
            }
            t.push(time);
            let alpha_deg = value(alpha_col, ALPHA)?;
            if alpha_deg.abs() >= MAX_ALPHA_DEG {
                return Err(ManeuverError::InvalidValue {
                    path: path.to_owned(),
                    line,
                    column: ALPHA,
                    text: record.get(alpha_col).unwrap_or("").to_owned(),
                    allowed: ALPHA_ALLOWED,
                });
            }
            alpha.push(alpha_deg.to_radians());
            theta.push(value(theta_col, THETA)?.to_radians());
            if let Some(index) = v_col {
                let v = value(index, V)?;
                if !(MIN_MACH..1.0).contains(&v) {
                    return Err(ManeuverError::InvalidValue {
                        path: path.to_owned(),
                        line,
                        column: V,
                        text: record.get(index).unwrap_or("").to_owned(),
                        allowed: SPEED_ALLOWED,
                    });
                }
                speed.push(v);
            }
        }
        if t.len() < 3 {
            return Err(ManeuverError::TooFewRows {
                path: path.to_owned(),
                rows: t.len(),
            });
        }
        let alpha = NaturalSpline::new(t.clone(), alpha);
        let [low, high] = alpha.extremes();
        for (time, radians) in [low, high] {
            let degrees = radians.to_degrees();
            if degrees.abs() >= MAX_ALPHA_DEG {
                return Err(between_rows(path, ALPHA, time, degrees, ALPHA_ALLOWED));
            }
        }
        let speed = if v_col.is_some() {
            let spline = NaturalSpline::new(t.clone(), speed);
            let [(t_low, low), (t_high, high)] = spline.extremes();
            if low < MIN_MACH {
                return Err(between_rows(path, V, t_low, low, SPEED_ALLOWED));
            }
            if high >= 1.0 {
                return Err(between_rows(path, V, t_high, high, SPEED_ALLOWED));
            }
            Speed::History(spline)
        } else {
            Speed::Constant(v)
        };
        Ok(Self {
            path: path.to_owned(),
            rows: t.len(),
            alpha,
            theta: NaturalSpline::new(t, theta),
            speed,
        })
    }

    /// The file the history was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The first and last time of the table.
    pub fn span(&self) -> (f64, f64) {
        (self.alpha.first(), self.alpha.last())
    }

    /// Ok when the table covers `start <= t <= end`, else [`ManeuverError::NotCovered`].
    pub fn check_covers(&self, start: f64, end: f64) -> Result<(), ManeuverError> {
        let (first, last) = self.span();
        if first <= start && end <= last {
            Ok(())
        } else {
            Err(ManeuverError::NotCovered {
                path: self.path.clone(),
                first,
                last,
                start,
                end,
            })
        }
    }
}

impl Maneuver for PrescribedHistory {
    /// The splines of `alpha`, `theta` and `V` and their derivatives at `t`, held at the end
    /// values with zero rates outside the table.
    fn kinematics(&self, t: f64) -> Kinematics<f64> {
        let [alpha, alpha_dot, alpha_ddot] = self.alpha.eval(t);
        let [_, q, q_dot] = self.theta.eval(t);
        let (v, v_dot) = match &self.speed {
            Speed::Constant(v) => (*v, 0.0),
            Speed::History(spline) => {
                let [v, v_dot, _] = spline.eval(t);
                (v, v_dot)
            }
        };
        Kinematics {
            v,
            v_dot,
            alpha,
            alpha_dot,
            alpha_ddot,
            q,
            q_dot,
        }
    }

    fn describe(&self) -> String {
        let (first, last) = self.span();
        let speed = match self.speed {
            Speed::Constant(v) => format!("M = {v}"),
            Speed::History(_) => "speed from column `v`".to_owned(),
        };
        format!(
            "prescribed history {}: {} rows, t = {first} to {last}, {speed} (natural cubic \
             splines, held at the ends)",
            self.path.display(),
            self.rows
        )
    }
}

/// A value of column `column`'s spline outside its range at `time`, between two rows.
fn between_rows(
    path: &Path,
    column: &'static str,
    time: f64,
    value: f64,
    allowed: &'static str,
) -> ManeuverError {
    ManeuverError::OutOfRangeBetweenRows {
        path: path.to_owned(),
        column,
        time,
        value,
        allowed,
    }
}

/// A CSV reading error as a [`ManeuverError`] naming the file and the line.
fn csv_error(path: &Path, error: csv::Error) -> ManeuverError {
    let path = path.to_owned();
    let line = error.position().map_or(0, csv::Position::line);
    let message = match error.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("{len} fields where the header has {expected_len}"),
        csv::ErrorKind::Utf8 { .. } => "the text is not valid UTF-8".to_owned(),
        _ => error.to_string(),
    };
    match error.into_kind() {
        csv::ErrorKind::Io(source) => ManeuverError::Read { path, source },
        _ => ManeuverError::Malformed {
            path,
            line,
            message,
        },
    }
}
