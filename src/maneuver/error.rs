//! Errors of the maneuver layer: one line naming the field, or the file with its line and
//! column, and what is allowed.

use std::path::PathBuf;

/// A maneuver that cannot be built.
///
/// File errors read `<file>[:<line>]: <what is wrong>`, the line being the 1-based line of the
/// CSV file (the header is line 1), for example
/// `run/alpha.csv:7: column \`alpha_deg\` = \`abc\`: not a finite number`.
#[derive(Debug, thiserror::Error)]
pub enum ManeuverError {
    /// A parameter of a motion law outside its range.
    #[error("{field} = {value}: {allowed}")]
    InvalidParameter {
        /// The scenario field, `motion.<name>`.
        field: &'static str,
        /// The offending value, in the field's units (degrees for `*_deg`).
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The history file could not be opened or read.
    #[error("{}: cannot read the motion history (motion.file): {source}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The history file is not well-formed CSV (a row with the wrong number of fields, text
    /// that is not UTF-8).
    #[error("{}:{line}: {message}", .path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// 1-based line in the file.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A required column is absent from the header.
    #[error(
        "{}: no column `{column}` in the header (found {}); the columns are t, alpha_deg, \
         theta_deg and optionally v",
        .path.display(),
        found_list(.found)
    )]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The missing column.
        column: &'static str,
        /// The header's columns.
        found: Vec<String>,
    },
    /// A value that is not a finite number, or outside its column's range.
    #[error("{}:{line}: column `{column}` = `{text}`: {allowed}", .path.display())]
    InvalidValue {
        /// The file.
        path: PathBuf,
        /// 1-based line in the file.
        line: u64,
        /// The column.
        column: &'static str,
        /// The value as written.
        text: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The spline through a column's rows leaves the column's range between two rows.
    #[error(
        "{}: column `{column}` reaches {value:.4} at t = {time:.4} between the rows (on the \
         natural cubic spline through them): {allowed}; add rows where it changes fast",
        .path.display()
    )]
    OutOfRangeBetweenRows {
        /// The file.
        path: PathBuf,
        /// The column.
        column: &'static str,
        /// Where the spline leaves the range.
        time: f64,
        /// The spline's value there, in the column's units.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// Fewer data rows than a cubic spline needs.
    #[error("{}: {rows} data rows; the motion history needs at least 3", .path.display())]
    TooFewRows {
        /// The file.
        path: PathBuf,
        /// The number of data rows.
        rows: usize,
    },
    /// A time not greater than the one before it.
    #[error(
        "{}:{line}: column `t` = {time} does not exceed the previous time {previous}; times \
         must increase strictly",
        .path.display()
    )]
    TimeNotIncreasing {
        /// The file.
        path: PathBuf,
        /// 1-based line in the file.
        line: u64,
        /// The time on that line.
        time: f64,
        /// The time on the line before.
        previous: f64,
    },
    /// The history does not cover the requested time span.
    #[error(
        "{}: the motion history covers t = {first} to {last}, not the requested {start} to {end}",
        .path.display()
    )]
    NotCovered {
        /// The file.
        path: PathBuf,
        /// The first time in the file.
        first: f64,
        /// The last time in the file.
        last: f64,
        /// Start of the requested span.
        start: f64,
        /// End of the requested span.
        end: f64,
    },
}

/// The header's column names, quoted, or `no columns`.
fn found_list(found: &[String]) -> String {
    if found.is_empty() {
        "no columns".to_owned()
    } else {
        found
            .iter()
            .map(|name| format!("`{name}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}
