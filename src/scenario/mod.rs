//! Scenario files: the user's description of a run, as TOML, validated.
//!
//! A scenario is read in four steps, each reporting errors as one [`ScenarioError`] line that
//! names the origin, the dotted field and what is allowed:
//!
//! 1. parse the text into a [`toml::Table`] (syntax errors carry line and column);
//! 2. apply the `--set KEY=VALUE` overrides to that table, so an override goes through exactly
//!    the checks a value written in the file does;
//! 3. deserialize the table (unknown keys, missing keys, wrong types) and resolve the tables
//!    that depend on each other (`[time]` against `[motion]`: keys that do not fit the motion,
//!    defaults that depend on it);
//! 4. [`Scenario::validate`] the values (ranges, finiteness, consistency).
//!
//! The tables are `[case]`, `[flow]` (required) and `[geometry]`, `[grid]`, `[solver]`,
//! `[output]`, `[motion]`, `[time]`, `[dynamics]` (optional, see [`schema`] and
//! [`DynamicsConfig`] for each field's default and range). Without `[motion]` or `[dynamics]`
//! the run is steady and `[time]` is rejected; with `[motion]` (prescribed) or `[dynamics]` (a
//! free response; the two exclude each other) and without `[time]` the time stepping takes its
//! defaults. A new table is a new field of [`Scenario`] and of the file's raw form with its own
//! serde type, plus its checks in `validate`.

mod de;
mod error;
mod free_response;
pub mod limits;
mod ranges;
pub mod schema;
mod summary;
mod validate;

use std::fs;
use std::path::{Path, PathBuf};

use serde::Deserialize;

pub use error::{InvalidValue, Location, ScenarioError, ScenarioErrorKind};
pub use free_response::{AeroChoice, DynamicsConfig, FreeResponse, PlantBackend, RomKind};
pub use schema::{
    CaseConfig, FarFieldLift, FlowConfig, Flux, FrequencyResponseConfig, GeometryConfig,
    GridConfig, HarmonicMotion, HistoryMotion, MotionConfig, OGridSettings, OutputConfig,
    Preconditioner, RampMotion, Reconstruction, SectionChoice, SensitivityConfig, SolverConfig,
    SquareGridSettings, TimeConfig, TimeScheme, TimeSpan, TrailingEdge, Unsteady, WallGhost,
};

/// The default scenario (`scenarios/paper_k0814_coarse.toml`): the reference forced pitching
/// of NACA 0012 at M = 0.5, k = 0.0814, on a 64 x 24 O-grid, with the sensitivities, the
/// reconstruction and the plunge cross-check; about 5 s on two cores.
pub const EMBEDDED_DEFAULT_TOML: &str = include_str!("../../scenarios/paper_k0814_coarse.toml");

/// The origin named in errors about [`EMBEDDED_DEFAULT_TOML`].
pub const EMBEDDED_DEFAULT_ORIGIN: &str = "<embedded default>";

/// The file of a results folder that holds the scenario as run ([`Scenario::as_run_toml`]).
pub const SCENARIO_ECHO_FILE: &str = "scenario.toml";

/// The value of a key that names input files.
enum InputFiles<'a> {
    One(&'a mut PathBuf),
    List(&'a mut Vec<PathBuf>),
}

impl<'a> IntoIterator for InputFiles<'a> {
    type Item = &'a mut PathBuf;
    type IntoIter = std::vec::IntoIter<&'a mut PathBuf>;

    fn into_iter(self) -> Self::IntoIter {
        match self {
            InputFiles::One(file) => vec![file],
            InputFiles::List(files) => files.iter_mut().collect(),
        }
        .into_iter()
    }
}

/// A validated scenario: one field per table, except [`Scenario::unsteady`], which holds
/// `[motion]` and `[time]` together.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// `[case]` (required).
    pub case: CaseConfig,
    /// `[flow]` (required).
    pub flow: FlowConfig,
    /// `[geometry]`; default NACA 0012, sharp trailing edge, quarter-chord pivot.
    pub geometry: GeometryConfig,
    /// `[grid]`; default a generated 300 x 100 O-grid with the far field at 50 chords.
    pub grid: GridConfig,
    /// `[solver]`; defaults in [`SolverConfig`].
    pub solver: SolverConfig,
    /// `[output]`; default everything on.
    pub output: OutputConfig,
    /// `[sensitivities]`; default off.
    pub sensitivities: SensitivityConfig,
    /// `[motion]` with `[time]`; `None` (no `[motion]`) for a steady run.
    pub unsteady: Option<Unsteady>,
    /// `[dynamics]` with `[time]`: a free response; `None` without `[dynamics]`.
    pub free_response: Option<FreeResponse>,
    /// `[frequency_response]`: the linear frequency response about the steady flow; `None`
    /// without it.
    pub frequency_response: Option<FrequencyResponseConfig>,
    /// [`scenario_digest`](crate::checkpoint::scenario_digest) of the scenario table with the
    /// overrides applied: what a checkpoint records to refuse a resume of another scenario.
    pub digest: String,
    /// The scenario's table as run: the file's, with the overrides applied.
    table: toml::Table,
}

/// A scenario file as written: [`Scenario`] before `[time]` is resolved against `[motion]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    case: CaseConfig,
    flow: FlowConfig,
    #[serde(default)]
    geometry: GeometryConfig,
    #[serde(default)]
    grid: GridConfig,
    #[serde(default)]
    solver: SolverConfig,
    #[serde(default)]
    output: OutputConfig,
    #[serde(default)]
    sensitivities: SensitivityConfig,
    #[serde(default)]
    motion: Option<MotionConfig>,
    #[serde(default)]
    time: Option<schema::TimeTable>,
    #[serde(default)]
    dynamics: Option<DynamicsConfig>,
    #[serde(default)]
    frequency_response: Option<FrequencyResponseConfig>,
}

impl ScenarioFile {
    /// The scenario, with `[time]` checked against and completed for `[motion]`.
    fn resolve(self, digest: String, table: toml::Table) -> Result<Scenario, ScenarioErrorKind> {
        if self.frequency_response.is_some() {
            for (table, present) in [
                ("motion", self.motion.is_some()),
                ("dynamics", self.dynamics.is_some()),
                ("time", self.time.is_some()),
            ] {
                if present {
                    return Err(ScenarioErrorKind::Inapplicable {
                        path: table.to_owned(),
                        reason: "a [frequency_response] run linearises about the steady flow of \
                                 [flow] and takes no [motion], [dynamics] or [time]; a forced \
                                 pitching run reports the frequency-domain derivatives at its \
                                 own k by itself"
                            .to_owned(),
                    });
                }
            }
        }
        let (unsteady, free_response) = match self.dynamics {
            None => (validate::resolve_unsteady(self.motion, self.time)?, None),
            Some(dynamics) => (
                None,
                Some(free_response::resolve(dynamics, self.motion, self.time)?),
            ),
        };
        // Without an observer's model file the swap continues with the live derivatives.
        let swaps_to_live = free_response.as_ref().is_some_and(|f| {
            f.dynamics.swap_to_rom_after_periods.is_some() && f.dynamics.rom_model.is_none()
        });
        if swaps_to_live && !self.sensitivities.enabled {
            return Err(ScenarioErrorKind::Inapplicable {
                path: "dynamics.swap_to_rom_after_periods".to_owned(),
                reason: "the reduced-order model is built from the live derivatives: it needs \
                         sensitivities.enabled = true (or a lag model file, dynamics.rom_model)"
                    .to_owned(),
            });
        }
        Ok(Scenario {
            case: self.case,
            flow: self.flow,
            geometry: self.geometry,
            grid: self.grid,
            solver: self.solver,
            output: self.output,
            sensitivities: self.sensitivities,
            unsteady,
            free_response,
            frequency_response: self.frequency_response,
            digest,
            table,
        })
    }
}

impl Scenario {
    /// Reads and validates the scenario file at `path`. A relative `geometry.coordinates`,
    /// `grid.file`, `motion.file`, `dynamics.model` or `frequency_response.time_domain` entry is resolved against the
    /// folder holding `path`.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        Self::from_file_with_overrides::<&str>(path, &[])
    }

    /// Like [`Scenario::from_file`], with `--set KEY=VALUE` overrides applied to the file's
    /// table before deserialization (a relative `grid.file` or `motion.file` given by an
    /// override is resolved against the scenario's folder as well).
    pub fn from_file_with_overrides<S: AsRef<str>>(
        path: impl AsRef<Path>,
        overrides: &[S],
    ) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = fs::read_to_string(path).map_err(|error| ScenarioError {
            origin: origin.clone(),
            location: Location::Unknown,
            kind: ScenarioErrorKind::Read(error),
        })?;
        let mut scenario = Self::from_toml_str_with_overrides(&text, &origin, overrides)?;
        if let Some(folder) = path.parent() {
            for (_, _, files) in scenario.input_files_mut() {
                for file in files {
                    *file = folder.join(&*file);
                }
            }
        }
        Ok(scenario)
    }

    /// Parses and validates scenario `text`; `origin` (a file name, or
    /// [`EMBEDDED_DEFAULT_ORIGIN`]) is named in errors. A relative `grid.file` or `motion.file`
    /// is left relative, that is, relative to the working directory.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Self::from_toml_str_with_overrides::<&str>(text, origin, &[])
    }

    /// Like [`Scenario::from_toml_str`], with `--set KEY=VALUE` overrides: each KEY is a dotted
    /// path (`flow.mach`, `grid.ni`), each VALUE a TOML value (`0.6`, `[0.3, 0.0]`, `true`) or,
    /// if it does not parse as one, a string (`hllc`).
    pub fn from_toml_str_with_overrides<S: AsRef<str>>(
        text: &str,
        origin: &str,
        overrides: &[S],
    ) -> Result<Self, ScenarioError> {
        let error = |location, kind| ScenarioError {
            origin: origin.to_owned(),
            location,
            kind,
        };
        let mut table: toml::Table = text.parse().map_err(|syntax: toml::de::Error| {
            let location = syntax.span().map_or(Location::Unknown, |span| {
                Location::in_text(text, span.start)
            });
            let message = syntax.message().trim().replace('\n', "; ");
            error(location, ScenarioErrorKind::Syntax(message))
        })?;
        let set_keys = overrides
            .iter()
            .map(|argument| apply_override(&mut table, argument.as_ref()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|kind| error(Location::CommandLine, kind))?;
        let digest = crate::checkpoint::scenario_digest(&table.to_string());
        de::from_table::<ScenarioFile>(&table)
            .map_err(ScenarioErrorKind::from)
            .and_then(|file| file.resolve(digest, table))
            .and_then(|scenario| scenario.validate().map(|()| scenario).map_err(Into::into))
            .map_err(|kind| error(locate(text, &set_keys, &kind), kind))
    }

    /// The scenario as run, as TOML that [`Scenario::from_file`] reads back from any folder
    /// into the same scenario: the table with the overrides applied, and every input file it
    /// names as an absolute path. A run writes it into its results folder
    /// ([`SCENARIO_ECHO_FILE`]), where `aerosens model build` finds it.
    pub fn as_run_toml(&self) -> String {
        let mut table = self.table.clone();
        let mut scenario = self.clone();
        for (section, key, files) in scenario.input_files_mut() {
            let absolute = |path: &mut PathBuf| {
                let path = std::path::absolute(&*path).unwrap_or_else(|_| path.clone());
                toml::Value::String(path.display().to_string())
            };
            let value = match files {
                InputFiles::One(file) => absolute(file),
                // An empty list stays as written (or absent), and the digest with it.
                InputFiles::List(files) if files.is_empty() => continue,
                InputFiles::List(files) => {
                    toml::Value::Array(files.iter_mut().map(absolute).collect())
                }
            };
            if let Some(toml::Value::Table(t)) = table.get_mut(section) {
                t.insert(key.to_owned(), value);
            }
        }
        format!(
            "# The scenario `{}` as run by aerosens {}: the overrides applied, the input files \
             named by absolute paths.\n\n{table}",
            self.case.name,
            env!("CARGO_PKG_VERSION")
        )
    }

    /// The input files the scenario names, each with the table and key that name it.
    fn input_files_mut(&mut self) -> Vec<(&'static str, &'static str, InputFiles<'_>)> {
        let mut files = Vec::new();
        if let Some(file) = &mut self.geometry.coordinates {
            files.push(("geometry", "coordinates", InputFiles::One(file)));
        }
        if let GridConfig::File(file) = &mut self.grid {
            files.push(("grid", "file", InputFiles::One(file)));
        }
        if let Some(Unsteady {
            motion: MotionConfig::History(history),
            ..
        }) = &mut self.unsteady
        {
            files.push(("motion", "file", InputFiles::One(&mut history.file)));
        }
        if let Some(frequency) = &mut self.frequency_response {
            let runs = InputFiles::List(&mut frequency.time_domain);
            files.push(("frequency_response", "time_domain", runs));
        }
        if let Some(free) = &mut self.free_response {
            files.push((
                "dynamics",
                "model",
                InputFiles::One(&mut free.dynamics.model),
            ));
            if let Some(rom) = &mut free.dynamics.rom_model {
                files.push(("dynamics", "rom_model", InputFiles::One(rom)));
            }
        }
        files
    }

    /// The embedded default scenario, [`EMBEDDED_DEFAULT_TOML`].
    pub fn embedded_default() -> Self {
        Self::from_toml_str(EMBEDDED_DEFAULT_TOML, EMBEDDED_DEFAULT_ORIGIN)
            .expect("the embedded default scenario is valid (checked by a test)")
    }
}

impl From<de::DeError> for ScenarioErrorKind {
    fn from(error: de::DeError) -> Self {
        let path = error.path.join(".");
        match error.kind {
            de::DeErrorKind::UnknownField {
                field,
                expected,
                variant: Some(kind),
            } => Self::Inapplicable {
                path: if path.is_empty() {
                    field
                } else {
                    format!("{path}.{field}")
                },
                reason: if expected.is_empty() {
                    format!("kind = \"{kind}\" has no fields")
                } else {
                    format!(
                        "not a field of kind = \"{kind}\", which has {}",
                        expected.join(", ")
                    )
                },
            },
            de::DeErrorKind::UnknownField {
                field,
                expected,
                variant: None,
            } => Self::UnknownField {
                table: path,
                field,
                expected: expected.iter().map(|&name| name.to_owned()).collect(),
            },
            de::DeErrorKind::MissingField(field) => Self::MissingField {
                table: path,
                field: field.to_owned(),
            },
            de::DeErrorKind::Invalid(message) => Self::Invalid { path, message },
        }
    }
}

/// Inserts one `KEY=VALUE` override into `table`; returns the dotted key.
fn apply_override(table: &mut toml::Table, argument: &str) -> Result<String, ScenarioErrorKind> {
    let malformed = |reason| ScenarioErrorKind::MalformedOverride {
        argument: argument.to_owned(),
        reason,
    };
    let (key, value) = argument
        .split_once('=')
        .ok_or_else(|| malformed("expected KEY=VALUE, such as flow.mach=0.6"))?;
    let segments: Vec<&str> = key.split('.').map(str::trim).collect();
    let Some((last, parents)) = segments
        .split_last()
        .filter(|_| segments.iter().all(|segment| !segment.is_empty()))
    else {
        return Err(malformed(
            "the key must be a dotted path of non-empty names, such as flow.mach",
        ));
    };
    let value = value.trim();
    let value = value
        .parse::<toml::Value>()
        .unwrap_or_else(|_| toml::Value::String(value.to_owned()));
    let mut current = table;
    for (depth, segment) in parents.iter().enumerate() {
        let entry = current
            .entry(*segment)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(inner) => inner,
            _ => {
                return Err(ScenarioErrorKind::Invalid {
                    path: segments[..=depth].join("."),
                    message: format!("is not a table, so `{key}` cannot be set", key = key.trim()),
                });
            }
        };
    }
    current.insert((*last).to_owned(), value);
    Ok(segments.join("."))
}

/// Where the key an error is about was written: on the command line if an override set it
/// (or a table holding it), else at the deepest part of its path found in `text`.
fn locate(text: &str, set_keys: &[String], kind: &ScenarioErrorKind) -> Location {
    let Some(path) = kind.path() else {
        return Location::Unknown;
    };
    let overridden = set_keys.iter().any(|key| {
        path.strip_prefix(key.as_str())
            .is_some_and(|rest| rest.is_empty() || rest.starts_with('.'))
    });
    if overridden {
        return Location::CommandLine;
    }
    let Ok(root) = toml::de::DeTable::parse(text) else {
        return Location::Unknown;
    };
    let mut table = root.get_ref();
    let mut found = None;
    for segment in path.split('.') {
        let Some((key, value)) = table.get_key_value(segment) else {
            break;
        };
        found = Some(key.span().start);
        match value.get_ref() {
            toml::de::DeValue::Table(inner) => table = inner,
            _ => break,
        }
    }
    found.map_or(Location::Unknown, |offset| Location::in_text(text, offset))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion_file(scenario: &Scenario) -> &Path {
        match &scenario.unsteady {
            Some(Unsteady {
                motion: MotionConfig::History(history),
                ..
            }) => &history.file,
            _ => panic!("a tabulated motion"),
        }
    }

    /// The scenario as run reads back, from another folder, as the same scenario: the
    /// overrides kept, a relative input file found, and without input files even the same
    /// digest, so that a resume accepts it.
    #[test]
    fn the_scenario_as_run_reads_back_as_the_same_scenario() {
        let dir = tempfile::tempdir().unwrap();
        let echo = dir.path().join(SCENARIO_ECHO_FILE);
        let overrides = ["grid.ni=64", "solver.flux=hllc", "time.dt=0.25"];

        let original =
            Scenario::from_file_with_overrides("scenarios/naca0012_multisine.toml", &overrides)
                .unwrap();
        assert!(motion_file(&original).is_relative());
        fs::write(&echo, original.as_run_toml()).unwrap();
        let back = Scenario::from_file(&echo).unwrap();
        assert_eq!(
            fs::read(motion_file(&back)).unwrap(),
            fs::read(motion_file(&original)).unwrap()
        );
        let mut expected = original.clone();
        if let Some(Unsteady {
            motion: MotionConfig::History(history),
            ..
        }) = &mut expected.unsteady
        {
            history.file = std::path::absolute(&history.file).unwrap();
        }
        expected.digest.clone_from(&back.digest);
        expected.table.clone_from(&back.table);
        assert_eq!(back, expected);

        let original =
            Scenario::from_file_with_overrides("scenarios/naca0012_steady.toml", &overrides[..2])
                .unwrap();
        fs::write(&echo, original.as_run_toml()).unwrap();
        assert_eq!(Scenario::from_file(&echo).unwrap(), original);

        let original = Scenario::from_file("scenarios/pitch_plunge_frequency.toml").unwrap();
        fs::write(&echo, original.as_run_toml()).unwrap();
        assert_eq!(Scenario::from_file(&echo).unwrap(), original);
    }
}
