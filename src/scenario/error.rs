//! Errors of the scenario layer: one line naming the origin, the field and what is allowed.

use std::fmt;

/// A scenario that cannot be used, rendered as one line
/// `<origin>[:line:column]: <what is wrong>`, for example
/// `scenarios/x.toml:4:8: flow.mach = 1.5: the Mach number must lie in [0.1, 1): ...`.
#[derive(Debug, thiserror::Error)]
#[error("{origin}{location}: {kind}")]
pub struct ScenarioError {
    /// The scenario's file name, or [`EMBEDDED_DEFAULT_ORIGIN`](super::EMBEDDED_DEFAULT_ORIGIN).
    pub origin: String,
    /// Where in the input the offending key or value was written.
    pub location: Location,
    /// What is wrong.
    pub kind: ScenarioErrorKind,
}

/// Where an error's key or value came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// Not written anywhere (a default, a missing key) or not known.
    Unknown,
    /// Written in the scenario text at this 1-based line and column.
    Line {
        /// 1-based line.
        line: usize,
        /// 1-based column, in characters.
        column: usize,
    },
    /// Given on the command line by `--set`.
    CommandLine,
}

impl Location {
    /// The line and column of byte `offset` in `text`.
    pub(super) fn in_text(text: &str, offset: usize) -> Self {
        let before = text.get(..offset).unwrap_or(text);
        let line_start = before.rfind('\n').map_or(0, |newline| newline + 1);
        Self::Line {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unknown => Ok(()),
            Self::Line { line, column } => write!(f, ":{line}:{column}"),
            Self::CommandLine => f.write_str(" (--set)"),
        }
    }
}

/// The kinds of scenario error.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioErrorKind {
    /// The scenario file could not be read.
    #[error("cannot read the scenario file: {0}")]
    Read(#[source] std::io::Error),
    /// The text is not valid TOML.
    #[error("invalid TOML: {0}")]
    Syntax(String),
    /// A key the schema does not have.
    #[error(
        "unknown field `{field}` {}, expected one of {}",
        table_label(.table),
        .expected.join(", ")
    )]
    UnknownField {
        /// Dotted path of the table holding the key, empty for the top level.
        table: String,
        /// The unknown key.
        field: String,
        /// The keys the table accepts.
        expected: Vec<String>,
    },
    /// A required key or table is absent.
    #[error("missing {}", missing_label(.table, .field))]
    MissingField {
        /// Dotted path of the table that lacks the key, empty for the top level.
        table: String,
        /// The missing key.
        field: String,
    },
    /// A value of the wrong type, an unknown enum variant, or an unparsable value.
    #[error("{path}: {message}")]
    Invalid {
        /// Dotted path of the value.
        path: String,
        /// What is wrong, as the deserializer says it.
        message: String,
    },
    /// A key or table that does not fit the rest of the scenario, such as `time.dt` for a
    /// periodic motion, `motion.k` for a ramp, or `[time]` without `[motion]`.
    #[error("{path}: {reason}")]
    Inapplicable {
        /// Dotted path of the key or table.
        path: String,
        /// Why it does not apply and what applies instead.
        reason: String,
    },
    /// A value outside its allowed range.
    #[error(transparent)]
    Value(#[from] InvalidValue),
    /// A `--set` argument that is not `KEY=VALUE` with a dotted key.
    #[error("--set `{argument}`: {reason}")]
    MalformedOverride {
        /// The argument as given.
        argument: String,
        /// What is wrong with it.
        reason: &'static str,
    },
}

impl ScenarioErrorKind {
    /// Dotted path of the key this error is about, if it names one.
    pub(super) fn path(&self) -> Option<String> {
        match self {
            Self::UnknownField { table, field, .. } | Self::MissingField { table, field } => {
                Some(join_path(table, field))
            }
            Self::Invalid { path, .. } | Self::Inapplicable { path, .. } => Some(path.clone()),
            Self::Value(invalid) => Some(invalid.path.to_owned()),
            Self::Read(_) | Self::Syntax(_) | Self::MalformedOverride { .. } => None,
        }
    }
}

/// A deserialized value that lies outside its allowed range, found by
/// [`Scenario::validate`](super::Scenario::validate).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path} = {value}: {allowed}")]
pub struct InvalidValue {
    /// Dotted path of the field, such as `flow.mach`.
    pub path: &'static str,
    /// The value, formatted as in TOML.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

fn join_path(table: &str, field: &str) -> String {
    if table.is_empty() {
        field.to_owned()
    } else {
        format!("{table}.{field}")
    }
}

fn table_label(table: &str) -> String {
    if table.is_empty() {
        "at the top level".to_owned()
    } else {
        format!("in [{table}]")
    }
}

fn missing_label(table: &str, field: &str) -> String {
    if table.is_empty() {
        format!("table [{field}]")
    } else {
        format!("field {table}.{field}")
    }
}
