//! Model files: a [`Rom`](super::Rom)'s reference state and fifteen derivatives in TOML, with
//! where they came from (scenario, grid, code version, date) and where they hold (Mach number,
//! angle-of-attack range, reduced frequencies, pivot).
//!
//! ```toml
//! [provenance]
//! scenario = "paper_k0814"
//! ni = 300
//! nj = 100
//! code_version = "0.1.0"
//! git_commit = "1d9b67b0a1c2"
//! created_utc = "2026-12-13T01:16:00Z"
//! source = "cycle means of an unsteady run (pitch ...)"
//!
//! [validity]
//! mach = 0.5
//! alpha_deg_range = [4.8, 5.2]
//! reduced_frequency_range = [0.0814, 0.0814]   # optional
//! pivot = [0.25, 0.0]
//!
//! [reference]
//! alpha_deg = 5.0
//! alphadot_hat = 0.0    # reference rates, non-dimensional; optional, default 0
//! alphaddot_hat = 0.0
//! q_hat = 0.0
//! qdot_hat = 0.0
//! cl = 0.58
//! cd = 0.001
//! cm = 0.004
//!
//! [derivatives]          # all fifteen, per radian and per non-dimensional rate
//! cl_alpha = 7.2
//! cl_alphadot = ...      # cl_alphaddot, cl_q, cl_qdot, cd_..., cm_...
//! ```
//!
//! Loading checks every derivative is there, no key is unknown and every number is finite;
//! errors are one line naming the file and the key. Saving writes each `f64` so that it reads
//! back bit for bit.

use std::fmt;
use std::path::Path;
use std::time::SystemTime;

use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize};

use super::ReferenceState;
use crate::loads::ForceCoefficients;
use crate::scenario::{GridConfig, MotionConfig, Scenario};
use crate::sensitivity::{Coefficient, Parameter, StabilityDerivatives};

/// Where a model came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The scenario (case) name of the run the derivatives come from.
    pub scenario: String,
    /// Cells around the body of the run's grid.
    pub ni: usize,
    /// Cells outward.
    pub nj: usize,
    /// Version of aerosens that built the model file (`CARGO_PKG_VERSION`).
    pub code_version: String,
    /// Commit of the source tree aerosens was built from, read with `git rev-parse` when the
    /// model file is built, or `"unknown"`.
    pub git_commit: String,
    /// When the model file was built, UTC, RFC 3339 (`2026-12-13T01:16:00Z`).
    pub created_utc: String,
    /// Which derivatives: those of a steady run, or the cycle means of an unsteady one.
    pub source: String,
}

/// Where a model holds: the conditions of the run it was built from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Validity {
    /// Free-stream Mach number.
    pub mach: f64,
    /// Angles of attack the run covered, degrees, `[low, high]`.
    pub alpha_deg_range: [f64; 2],
    /// Reduced frequencies `k = omega c / (2V)` the run covered, `[low, high]`; absent when not
    /// recorded (a steady run, or a motion that is not harmonic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reduced_frequency_range: Option<[f64; 2]>,
    /// Moment reference point (pivot) `[x, y]`, chords from the leading edge: Cm and the
    /// rates are about it.
    pub pivot: [f64; 2],
}

/// The reference state as written in a model file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Reference angle of attack, degrees.
    pub alpha_deg: f64,
    /// Reference `alpha_dot^ = alpha_dot c / (2V)`; default 0.
    #[serde(default)]
    pub alphadot_hat: f64,
    /// Reference `alpha_ddot^ = alpha_ddot (c / (2V))^2`; default 0.
    #[serde(default)]
    pub alphaddot_hat: f64,
    /// Reference `q^ = q c / (2V)`; default 0.
    #[serde(default)]
    pub q_hat: f64,
    /// Reference `q_dot^ = q_dot (c / (2V))^2`; default 0.
    #[serde(default)]
    pub qdot_hat: f64,
    /// Lift coefficient at the reference state.
    pub cl: f64,
    /// Drag coefficient at the reference state.
    pub cd: f64,
    /// Pitching-moment coefficient about the pivot, positive nose up, at the reference state.
    pub cm: f64,
}

/// A model file: provenance, conditions of validity, reference state and the fifteen
/// derivatives `cl_alpha, ..., cm_qdot` (per radian and per non-dimensional rate).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelFile {
    /// Where the model came from.
    pub provenance: Provenance,
    /// Where it holds.
    pub validity: Validity,
    /// The state it is linear about.
    pub reference: Reference,
    /// The derivatives.
    pub derivatives: StabilityDerivatives,
}

/// A model file or run summary that cannot be used, as one line naming the file and the key.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{origin}: cannot read: {source}")]
    Read {
        /// The file.
        origin: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file could not be written.
    #[error("{origin}: cannot write: {source}")]
    Write {
        /// The file.
        origin: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not valid TOML or JSON, or a key of the wrong type.
    #[error("{origin}{location}: {message}")]
    Syntax {
        /// The file.
        origin: String,
        /// `:line:column` where known, else empty.
        location: String,
        /// What the parser says.
        message: String,
    },
    /// A required key is absent.
    #[error("{origin}: missing `{key}`{hint}")]
    MissingKey {
        /// The file.
        origin: String,
        /// The dotted key.
        key: String,
        /// Where it could come from instead, or empty.
        hint: String,
    },
    /// A key the schema does not have.
    #[error("{origin}: unknown key `{key}`, expected one of {expected}")]
    UnknownKey {
        /// The file.
        origin: String,
        /// The dotted key.
        key: String,
        /// The keys allowed there.
        expected: String,
    },
    /// A value that is not what the key needs.
    #[error("{origin}: `{key}` = {value}: {allowed}")]
    InvalidValue {
        /// The file.
        origin: String,
        /// The dotted key.
        key: String,
        /// The value as read.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The model's conditions of validity do not match those asked for.
    #[error("{origin}: {key} = {model} in the model, but {actual} in the scenario")]
    ConditionMismatch {
        /// The model file.
        origin: String,
        /// The dotted key of the condition.
        key: String,
        /// The model's value.
        model: String,
        /// The scenario's value.
        actual: String,
    },
}

/// The keys of the `[derivatives]` table, in the order of [`StabilityDerivatives::named`].
fn derivative_keys() -> Vec<String> {
    StabilityDerivatives::default()
        .named()
        .into_iter()
        .map(|(name, _)| name)
        .collect()
}

fn set_derivative(d: &mut StabilityDerivatives, index: usize, value: f64) {
    let (c, g) = (index / 5, index % 5);
    match Coefficient::ALL[c] {
        Coefficient::Cl => d.cl[g] = value,
        Coefficient::Cd => d.cd[g] = value,
        Coefficient::Cm => d.cm[g] = value,
    }
}

/// The `[derivatives]` table written in the order `cl_alpha, ..., cm_qdot`.
struct NamedDerivatives<'a>(&'a StabilityDerivatives);

impl Serialize for NamedDerivatives<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let named = self.0.named();
        let mut map = serializer.serialize_map(Some(named.len()))?;
        for (key, value) in &named {
            map.serialize_entry(key, value)?;
        }
        map.end()
    }
}

/// The document as in the file; `D` is the derivatives table.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Document<D> {
    provenance: Provenance,
    validity: Validity,
    reference: Reference,
    derivatives: D,
}

const HEADER: &str = "\
# aerosens reduced-order model: C = C_ref + sum_g C_g (g^ - g^_ref) for C = cl, cd, cm and
# g^ = alpha (rad), alphadot_hat = alpha_dot c/(2V), alphaddot_hat = alpha_ddot (c/(2V))^2,
# q_hat = q c/(2V), qdot_hat = q_dot (c/(2V))^2. Derivatives per radian and per non-dimensional
# rate; alpha and q positive nose up; cm about the pivot, positive nose up.
";

fn line_column(text: &str, offset: usize) -> String {
    let before = text.get(..offset).unwrap_or(text);
    let line_start = before.rfind('\n').map_or(0, |newline| newline + 1);
    format!(
        ":{}:{}",
        before.matches('\n').count() + 1,
        before[line_start..].chars().count() + 1
    )
}

impl ModelFile {
    /// Reads and validates the model file at `path` ([`ModelFile::from_toml_str`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Read {
            origin: origin.clone(),
            source,
        })?;
        Self::from_toml_str(&text, &origin)
    }

    /// Parses and validates a model file's text; `origin` names it in errors. Every one of
    /// the fifteen derivatives must be present, no key may be unknown, every number finite,
    /// and each range `[low, high]` ordered.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ModelError> {
        let document: Document<toml::Table> =
            toml::from_str(text).map_err(|error| ModelError::Syntax {
                origin: origin.to_owned(),
                location: error
                    .span()
                    .map_or_else(String::new, |span| line_column(text, span.start)),
                message: error.message().trim().to_owned(),
            })?;
        let keys = derivative_keys();
        let mut derivatives = StabilityDerivatives::default();
        for (index, key) in keys.iter().enumerate() {
            let value = match document.derivatives.get(key) {
                None => {
                    return Err(ModelError::MissingKey {
                        origin: origin.to_owned(),
                        key: format!("derivatives.{key}"),
                        hint: String::new(),
                    });
                }
                Some(toml::Value::Float(x)) => *x,
                Some(toml::Value::Integer(n)) => *n as f64,
                Some(other) => {
                    return Err(ModelError::InvalidValue {
                        origin: origin.to_owned(),
                        key: format!("derivatives.{key}"),
                        value: other.to_string(),
                        allowed: "a number is expected".to_owned(),
                    });
                }
            };
            set_derivative(&mut derivatives, index, value);
        }
        if let Some(key) = document.derivatives.keys().find(|k| !keys.contains(k)) {
            return Err(ModelError::UnknownKey {
                origin: origin.to_owned(),
                key: format!("derivatives.{key}"),
                expected: keys.join(", "),
            });
        }
        let model = Self {
            provenance: document.provenance,
            validity: document.validity,
            reference: document.reference,
            derivatives,
        };
        model.validate(origin)?;
        Ok(model)
    }

    /// Every number of the model with its dotted key.
    fn numbers(&self) -> Vec<(String, f64)> {
        let v = &self.validity;
        let r = &self.reference;
        let mut numbers = vec![
            ("validity.mach".to_owned(), v.mach),
            ("validity.alpha_deg_range".to_owned(), v.alpha_deg_range[0]),
            ("validity.alpha_deg_range".to_owned(), v.alpha_deg_range[1]),
            ("validity.pivot".to_owned(), v.pivot[0]),
            ("validity.pivot".to_owned(), v.pivot[1]),
            ("reference.alpha_deg".to_owned(), r.alpha_deg),
            ("reference.alphadot_hat".to_owned(), r.alphadot_hat),
            ("reference.alphaddot_hat".to_owned(), r.alphaddot_hat),
            ("reference.q_hat".to_owned(), r.q_hat),
            ("reference.qdot_hat".to_owned(), r.qdot_hat),
            ("reference.cl".to_owned(), r.cl),
            ("reference.cd".to_owned(), r.cd),
            ("reference.cm".to_owned(), r.cm),
        ];
        if let Some([lo, hi]) = v.reduced_frequency_range {
            let key = "validity.reduced_frequency_range".to_owned();
            numbers.extend([(key.clone(), lo), (key, hi)]);
        }
        numbers.extend(
            self.derivatives
                .named()
                .into_iter()
                .map(|(k, x)| (format!("derivatives.{k}"), x)),
        );
        numbers
    }

    fn validate(&self, origin: &str) -> Result<(), ModelError> {
        let invalid = |key: &str, value: String, allowed: &str| ModelError::InvalidValue {
            origin: origin.to_owned(),
            key: key.to_owned(),
            value,
            allowed: allowed.to_owned(),
        };
        if let Some((key, x)) = self.numbers().into_iter().find(|(_, x)| !x.is_finite()) {
            return Err(invalid(&key, x.to_string(), "must be a finite number"));
        }
        let v = &self.validity;
        if !(v.mach > 0.0 && v.mach < 1.0) {
            return Err(invalid(
                "validity.mach",
                v.mach.to_string(),
                "the Mach number must lie in (0, 1)",
            ));
        }
        let ranges = [
            ("validity.alpha_deg_range", Some(v.alpha_deg_range)),
            (
                "validity.reduced_frequency_range",
                v.reduced_frequency_range,
            ),
        ];
        for (key, range) in ranges {
            if let Some([lo, hi]) = range
                && lo > hi
            {
                return Err(invalid(key, format!("[{lo}, {hi}]"), "must be [low, high]"));
            }
        }
        Ok(())
    }

    /// The model file's text: a comment stating the model, then the four tables. Every `f64`
    /// is written in its shortest form that reads back to the same bits.
    pub fn to_toml_string(&self) -> String {
        let document = Document {
            provenance: self.provenance.clone(),
            validity: self.validity,
            reference: self.reference,
            derivatives: NamedDerivatives(&self.derivatives),
        };
        let body = toml::to_string(&document).expect("a model file serializes to TOML");
        format!("{HEADER}\n{body}")
    }

    /// Writes the model file to `path`.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ModelError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_toml_string()).map_err(|source| ModelError::Write {
            origin: path.display().to_string(),
            source,
        })
    }

    /// The reference state for [`Rom`](super::Rom): alpha in radians, the rates
    /// non-dimensional.
    pub fn reference_state(&self) -> ReferenceState {
        let r = &self.reference;
        let mut parameters = [0.0; 5];
        parameters[Parameter::Alpha.index()] = r.alpha_deg.to_radians();
        parameters[Parameter::AlphaDot.index()] = r.alphadot_hat;
        parameters[Parameter::AlphaDdot.index()] = r.alphaddot_hat;
        parameters[Parameter::Q.index()] = r.q_hat;
        parameters[Parameter::QDot.index()] = r.qdot_hat;
        ReferenceState {
            parameters,
            coefficients: ForceCoefficients {
                cl: r.cl,
                cd: r.cd,
                cm: r.cm,
            },
        }
    }

    /// Checks that a scenario at Mach `mach`, pivot `pivot` (chords) and angle of attack
    /// `alpha_deg` lies within the model's conditions of validity: the same Mach number and
    /// pivot (to 1e-12), `alpha_deg` within `validity.alpha_deg_range`. The error names the
    /// first condition that differs, with both values.
    pub fn check_conditions(
        &self,
        origin: &str,
        mach: f64,
        pivot: [f64; 2],
        alpha_deg: f64,
    ) -> Result<(), ModelError> {
        let v = &self.validity;
        let mismatch = |key: &str, model: String, actual: String| ModelError::ConditionMismatch {
            origin: origin.to_owned(),
            key: key.to_owned(),
            model,
            actual,
        };
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0);
        if !same(v.mach, mach) {
            return Err(mismatch(
                "validity.mach",
                v.mach.to_string(),
                mach.to_string(),
            ));
        }
        if !(same(v.pivot[0], pivot[0]) && same(v.pivot[1], pivot[1])) {
            return Err(mismatch(
                "validity.pivot",
                format!("{:?}", v.pivot),
                format!("{pivot:?}"),
            ));
        }
        let [lo, hi] = v.alpha_deg_range;
        if !(lo..=hi).contains(&alpha_deg) {
            return Err(mismatch(
                "validity.alpha_deg_range",
                format!("[{lo}, {hi}]"),
                format!("alpha = {alpha_deg} deg"),
            ));
        }
        Ok(())
    }

    /// Builds a model from a run's `summary.json` at `path`, in either form the driver writes:
    ///
    /// - a steady run: `case, mach, alpha_deg, ni, nj, cl, cd, cm` and the fifteen derivatives
    ///   `cl_alpha, ..., cm_qdot`;
    /// - an unsteady run: `case, mach, motion`, the cycle means `cl_mean, cd_mean, cm_mean` and
    ///   `cl_alpha_mean, ..., cm_qdot_mean` (recognised by `cl_alpha_mean`).
    ///
    /// What the summary lacks (the pivot; for an unsteady run the reference angle of attack
    /// and the grid) comes from `options`; the summary's own values take precedence. The
    /// reference rates are 0. Provenance is filled with this build's version, commit and date.
    pub fn from_summary_json(
        path: impl AsRef<Path>,
        options: &BuildOptions,
    ) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Read {
            origin: origin.clone(),
            source,
        })?;
        let summary: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&text)
            .map_err(|error| ModelError::Syntax {
                origin: origin.clone(),
                location: format!(":{}:{}", error.line(), error.column()),
                message: error.to_string(),
            })?;
        Summary {
            origin: &origin,
            map: &summary,
        }
        .model(options)
    }
}

/// Conditions a run summary does not record, for [`ModelFile::from_summary_json`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BuildOptions {
    /// Pivot `[x, y]`, chords.
    pub pivot: Option<[f64; 2]>,
    /// Reference angle of attack, degrees (an unsteady run's mean angle).
    pub alpha_ref_deg: Option<f64>,
    /// Angles of attack the model holds for, degrees; default: the reference angle alone.
    pub alpha_range_deg: Option<[f64; 2]>,
    /// Grid cells `[ni, nj]`.
    pub grid: Option<[usize; 2]>,
    /// Reduced frequencies covered.
    pub reduced_frequency_range: Option<[f64; 2]>,
}

impl BuildOptions {
    /// What the run's scenario says: the pivot; the angle of attack (`flow.alpha_deg` for a
    /// steady run, `alpha0_deg` of a harmonic motion) and its range (`alpha0 -+ alpha1`, or
    /// the ends of a ramp); the cells of a generated grid; `[k, k]` of a harmonic motion.
    pub fn from_scenario(scenario: &Scenario) -> Self {
        let grid = match &scenario.grid {
            GridConfig::Generate(settings) => Some([settings.ni, settings.nj]),
            GridConfig::File(_) => None,
        };
        let (alpha_ref_deg, alpha_range_deg, reduced_frequency_range) =
            match scenario.unsteady.as_ref().map(|u| &u.motion) {
                None => {
                    let a = scenario.flow.alpha_deg;
                    (Some(a), Some([a, a]), None)
                }
                Some(MotionConfig::Pitch(h) | MotionConfig::Plunge(h)) => {
                    let amplitude = h.alpha1_deg.abs();
                    (
                        Some(h.alpha0_deg),
                        Some([h.alpha0_deg - amplitude, h.alpha0_deg + amplitude]),
                        Some([h.k, h.k]),
                    )
                }
                Some(MotionConfig::Ramp(r)) => (
                    None,
                    Some([
                        r.alpha_start_deg.min(r.alpha_end_deg),
                        r.alpha_start_deg.max(r.alpha_end_deg),
                    ]),
                    None,
                ),
                Some(MotionConfig::History(_)) => (None, None, None),
            };
        Self {
            pivot: Some(scenario.geometry.pivot),
            alpha_ref_deg,
            alpha_range_deg,
            grid,
            reduced_frequency_range,
        }
    }
}

/// A run's `summary.json`, read key by key.
struct Summary<'a> {
    origin: &'a str,
    map: &'a serde_json::Map<String, serde_json::Value>,
}

impl Summary<'_> {
    fn missing(&self, key: &str, hint: &str) -> ModelError {
        ModelError::MissingKey {
            origin: self.origin.to_owned(),
            key: key.to_owned(),
            hint: hint.to_owned(),
        }
    }

    fn number(&self, key: &str) -> Result<Option<f64>, ModelError> {
        match self.map.get(key) {
            None => Ok(None),
            Some(value) => match value.as_f64() {
                Some(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(ModelError::InvalidValue {
                    origin: self.origin.to_owned(),
                    key: key.to_owned(),
                    value: value.to_string(),
                    allowed: "must be a finite number (JSON writes NaN and infinity as null)"
                        .to_owned(),
                }),
            },
        }
    }

    fn required(&self, key: &str, hint: &str) -> Result<f64, ModelError> {
        self.number(key)?.ok_or_else(|| self.missing(key, hint))
    }

    fn count(&self, key: &str) -> Option<usize> {
        self.map
            .get(key)
            .and_then(serde_json::Value::as_u64)
            .and_then(|n| usize::try_from(n).ok())
    }

    fn text(&self, key: &str) -> Option<&str> {
        self.map.get(key).and_then(serde_json::Value::as_str)
    }

    fn model(&self, options: &BuildOptions) -> Result<ModelFile, ModelError> {
        let unsteady = self.map.contains_key("cl_alpha_mean");
        let (suffix, form) = if unsteady {
            ("_mean", " (an unsteady run's cycle mean)")
        } else {
            ("", " (a steady run's value)")
        };
        let mut derivatives = StabilityDerivatives::default();
        for (index, key) in derivative_keys().iter().enumerate() {
            let value = self.required(&format!("{key}{suffix}"), form)?;
            set_derivative(&mut derivatives, index, value);
        }
        let coefficient = |name: &str| self.required(&format!("{name}{suffix}"), form);
        let (cl, cd, cm) = (coefficient("cl")?, coefficient("cd")?, coefficient("cm")?);
        let scenario_hint = ": give it, or the run's scenario";
        let alpha_deg = match self.number("alpha_deg")?.or(options.alpha_ref_deg) {
            Some(a) => a,
            None => return Err(self.missing("alpha_deg", scenario_hint)),
        };
        let grid = match (self.count("ni"), self.count("nj")) {
            (Some(ni), Some(nj)) => [ni, nj],
            _ => options
                .grid
                .ok_or_else(|| self.missing("ni", scenario_hint))?,
        };
        let pivot = match self.map.get("pivot") {
            Some(value) => serde_json::from_value::<[f64; 2]>(value.clone()).map_err(|_| {
                ModelError::InvalidValue {
                    origin: self.origin.to_owned(),
                    key: "pivot".to_owned(),
                    value: value.to_string(),
                    allowed: "must be [x, y] in chords".to_owned(),
                }
            })?,
            None => options
                .pivot
                .ok_or_else(|| self.missing("pivot", scenario_hint))?,
        };
        let source = if unsteady {
            format!(
                "cycle means of an unsteady run ({})",
                self.text("motion").unwrap_or("motion not recorded")
            )
        } else {
            "steady run".to_owned()
        };
        let model = ModelFile {
            provenance: Provenance {
                scenario: self
                    .text("case")
                    .ok_or_else(|| self.missing("case", ""))?
                    .to_owned(),
                ni: grid[0],
                nj: grid[1],
                code_version: env!("CARGO_PKG_VERSION").to_owned(),
                git_commit: git_commit(),
                created_utc: humantime::format_rfc3339_seconds(SystemTime::now()).to_string(),
                source,
            },
            validity: Validity {
                mach: self.required("mach", "")?,
                alpha_deg_range: options.alpha_range_deg.unwrap_or([alpha_deg, alpha_deg]),
                reduced_frequency_range: options.reduced_frequency_range,
                pivot,
            },
            reference: Reference {
                alpha_deg,
                alphadot_hat: 0.0,
                alphaddot_hat: 0.0,
                q_hat: 0.0,
                qdot_hat: 0.0,
                cl,
                cd,
                cm,
            },
            derivatives,
        };
        model.validate(self.origin)?;
        Ok(model)
    }
}

/// The commit of the source tree this binary was built from (`git rev-parse --short=12 HEAD`
/// in the package folder), or `"unknown"` where git or the repository is not there.
fn git_commit() -> String {
    std::process::Command::new("git")
        .args([
            "-C",
            env!("CARGO_MANIFEST_DIR"),
            "rev-parse",
            "--short=12",
            "HEAD",
        ])
        .output()
        .ok()
        .filter(|output| output.status.success())
        .and_then(|output| String::from_utf8(output.stdout).ok())
        .map(|commit| commit.trim().to_owned())
        .filter(|commit| !commit.is_empty())
        .unwrap_or_else(|| "unknown".to_owned())
}

impl fmt::Display for ModelFile {
    /// Provenance, validity, the reference state and a table of the derivatives.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.provenance;
        let v = &self.validity;
        let r = &self.reference;
        writeln!(
            f,
            "scenario     {}, grid {} x {}; {}",
            p.scenario, p.ni, p.nj, p.source
        )?;
        writeln!(
            f,
            "built        {} by aerosens {} (commit {})",
            p.created_utc, p.code_version, p.git_commit
        )?;
        write!(
            f,
            "valid for    M = {}, alpha in [{}, {}] deg",
            v.mach, v.alpha_deg_range[0], v.alpha_deg_range[1]
        )?;
        if let Some([lo, hi]) = v.reduced_frequency_range {
            write!(f, ", k in [{lo}, {hi}]")?;
        }
        writeln!(f, ", pivot ({}, {}) chords", v.pivot[0], v.pivot[1])?;
        writeln!(
            f,
            "reference    alpha = {} deg, alpha_dot^ = {}, alpha_ddot^ = {}, q^ = {}, q_dot^ = {}",
            r.alpha_deg, r.alphadot_hat, r.alphaddot_hat, r.q_hat, r.qdot_hat
        )?;
        writeln!(
            f,
            "             Cl = {}, Cd = {}, Cm = {} (about the pivot)",
            r.cl, r.cd, r.cm
        )?;
        write!(f, "derivatives ")?;
        for g in Parameter::ALL {
            write!(f, " {:>13}", g.suffix())?;
        }
        for c in Coefficient::ALL {
            write!(f, "\n  {:<10}", c.name())?;
            for g in Parameter::ALL {
                write!(f, " {:>13.6}", self.derivatives.get(c, g))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> ModelFile {
        let mut derivatives = StabilityDerivatives::default();
        // Values chosen to stress the round trip: not short decimals, tiny, huge, negative
        // zero, subnormal.
        let awkward = [
            0.1 + 0.2,
            -std::f64::consts::PI / 4.0,
            1e-300,
            -0.0,
            5e-324,
            f64::MAX,
            7.25690827361,
            -1.0 / 3.0,
            2.0f64.sqrt(),
            123456789.0123,
            -2.5e-17,
            1.0,
            0.0,
            std::f64::consts::E,
            -9.13,
        ];
        for (i, x) in awkward.into_iter().enumerate() {
            set_derivative(&mut derivatives, i, x);
        }
        ModelFile {
            provenance: Provenance {
                scenario: "fixture".to_owned(),
                ni: 300,
                nj: 100,
                code_version: "0.1.0".to_owned(),
                git_commit: "unknown".to_owned(),
                created_utc: "2026-12-13T01:16:00Z".to_owned(),
                source: "hand-written test values, not a physical result".to_owned(),
            },
            validity: Validity {
                mach: 0.5,
                alpha_deg_range: [4.8, 5.2],
                reduced_frequency_range: Some([0.0407, 0.0814]),
                pivot: [0.25, 0.0],
            },
            reference: Reference {
                alpha_deg: 5.0,
                alphadot_hat: 0.0,
                alphaddot_hat: 1e-7,
                q_hat: -0.0,
                qdot_hat: 0.3,
                cl: 0.5801234567890123,
                cd: 1.1e-3,
                cm: -0.004,
            },
            derivatives,
        }
    }

    fn bits(model: &ModelFile) -> Vec<(String, u64)> {
        model
            .numbers()
            .into_iter()
            .map(|(k, x)| (k, x.to_bits()))
            .collect()
    }

    /// Save, load: the same model, every `f64` bit for bit (negative zero and subnormals
    /// included).
    #[test]
    fn model_file_round_trips_exactly() {
        let original = model();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.toml");
        original.save(&path).unwrap();
        let back = ModelFile::load(&path).unwrap();
        assert_eq!(back, original);
        assert_eq!(bits(&back), bits(&original));
        assert_eq!(back.to_toml_string(), original.to_toml_string());
    }

    fn without_line(text: &str, start: &str) -> String {
        text.lines()
            .filter(|line| !line.starts_with(start))
            .map(|line| format!("{line}\n"))
            .collect()
    }

    #[test]
    fn missing_derivative_names_the_file_and_the_key() {
        let text = without_line(&model().to_toml_string(), "cm_q =");
        let error = ModelFile::from_toml_str(&text, "models/x.toml").unwrap_err();
        assert_eq!(
            error.to_string(),
            "models/x.toml: missing `derivatives.cm_q`"
        );
    }

    #[test]
    fn non_finite_value_names_the_key() {
        let text = model()
            .to_toml_string()
            .replace("cl_qdot = ", "cl_qdot = nan\n# was ");
        let error = ModelFile::from_toml_str(&text, "m.toml").unwrap_err();
        assert_eq!(
            error.to_string(),
            "m.toml: `derivatives.cl_qdot` = NaN: must be a finite number"
        );
        let text = model().to_toml_string().replace("mach = 0.5", "mach = inf");
        let error = ModelFile::from_toml_str(&text, "m.toml").unwrap_err();
        assert!(
            error.to_string().contains("`validity.mach` = inf"),
            "{error}"
        );
    }

    #[test]
    fn unknown_derivative_is_rejected() {
        let text = model()
            .to_toml_string()
            .replace("cl_alpha = ", "cl_beta = 1.0\ncl_alpha = ");
        let error = ModelFile::from_toml_str(&text, "m.toml").unwrap_err();
        assert!(
            error
                .to_string()
                .starts_with("m.toml: unknown key `derivatives.cl_beta`, expected one of cl_alpha"),
            "{error}"
        );
    }

    #[test]
    fn missing_table_and_wrong_types_name_the_line() {
        let text = model()
            .to_toml_string()
            .replace("mach = 0.5", "mach = \"fast\"");
        let error = ModelFile::from_toml_str(&text, "m.toml").unwrap_err();
        let message = error.to_string();
        assert!(message.starts_with("m.toml:"), "{message}");
        assert_eq!(message.lines().count(), 1, "{message}");
        let mach_line = text.lines().position(|l| l.starts_with("mach")).unwrap() + 1;
        assert!(message.contains(&format!(":{mach_line}:")), "{message}");
        let text = without_line(&model().to_toml_string(), "pivot =");
        let error = ModelFile::from_toml_str(&text, "m.toml").unwrap_err();
        assert!(error.to_string().contains("pivot"), "{error}");
    }

    #[test]
    fn conditions_that_differ_are_named() {
        let m = model();
        m.check_conditions("m.toml", 0.5, [0.25, 0.0], 5.0).unwrap();
        let e = m
            .check_conditions("m.toml", 0.6, [0.25, 0.0], 5.0)
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.toml: validity.mach = 0.5 in the model, but 0.6 in the scenario"
        );
        let e = m
            .check_conditions("m.toml", 0.5, [0.5, 0.0], 5.0)
            .unwrap_err();
        assert!(
            e.to_string().contains("validity.pivot = [0.25, 0.0]"),
            "{e}"
        );
        let e = m
            .check_conditions("m.toml", 0.5, [0.25, 0.0], 6.0)
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("validity.alpha_deg_range = [4.8, 5.2] in the model, but alpha = 6 deg"),
            "{e}"
        );
    }

    fn write_json(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    /// The fifteen derivative keys with values `base + index / 100`, as JSON members.
    fn derivative_members(suffix: &str, base: f64) -> String {
        derivative_keys()
            .iter()
            .enumerate()
            .map(|(i, k)| format!("\"{k}{suffix}\": {}", base + i as f64 / 100.0))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// A hand-written steady summary (test values, not a physical result): every key lands
    /// where it belongs.
    #[test]
    fn model_is_built_from_a_steady_summary() {
        let text = format!(
            "{{\"case\": \"fixture_steady\", \"mach\": 0.5, \"alpha_deg\": 1.25, \"ni\": 64, \
             \"nj\": 32, \"cl\": 0.2, \"cd\": 0.0004, \"cm\": -0.003, \"iterations\": 10, {}}}",
            derivative_members("", 1.0)
        );
        let (_dir, path) = write_json(&text);
        let options = BuildOptions {
            pivot: Some([0.25, 0.0]),
            ..BuildOptions::default()
        };
        let m = ModelFile::from_summary_json(&path, &options).unwrap();
        assert_eq!(m.provenance.scenario, "fixture_steady");
        assert_eq!((m.provenance.ni, m.provenance.nj), (64, 32));
        assert_eq!(m.provenance.source, "steady run");
        assert_eq!(m.provenance.code_version, env!("CARGO_PKG_VERSION"));
        assert_eq!(m.validity.mach, 0.5);
        assert_eq!(m.validity.alpha_deg_range, [1.25, 1.25]);
        assert_eq!(m.validity.pivot, [0.25, 0.0]);
        assert_eq!(
            (
                m.reference.alpha_deg,
                m.reference.cl,
                m.reference.cd,
                m.reference.cm
            ),
            (1.25, 0.2, 0.0004, -0.003)
        );
        // The values `derivative_members` wrote, parsed back exactly.
        assert_eq!(m.derivatives.cl[0], 1.0); // cl_alpha
        assert_eq!(m.derivatives.cl[3], 1.0 + 3.0 / 100.0); // cl_q
        assert_eq!(m.derivatives.cd[1], 1.0 + 6.0 / 100.0); // cd_alphadot
        assert_eq!(m.derivatives.cm[4], 1.0 + 14.0 / 100.0); // cm_qdot
        // Without a pivot from anywhere the build says where it could come from.
        let error = ModelFile::from_summary_json(&path, &BuildOptions::default()).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("summary.json: missing `pivot`: give it"),
            "{error}"
        );
    }

    /// A hand-written unsteady summary (test values, not a physical result): the cycle means
    /// are used, and the final-time values beside them are not.
    #[test]
    fn model_is_built_from_an_unsteady_summary() {
        let text = format!(
            "{{\"case\": \"fixture_pitch\", \"mach\": 0.5, \"motion\": \"pitch, k = 0.0814\", \
             \"cl\": 9.0, \"cd\": 9.0, \"cm\": 9.0, \"cl_mean\": 0.55, \"cd_mean\": 0.002, \
             \"cm_mean\": 0.004, \"cl_alpha\": 99.0, {}, {}}}",
            derivative_members("_mean", 2.0),
            derivative_members("_max", 50.0)
        );
        let (_dir, path) = write_json(&text);
        let options = BuildOptions {
            pivot: Some([0.25, 0.0]),
            alpha_ref_deg: Some(5.0),
            alpha_range_deg: Some([4.8, 5.2]),
            grid: Some([300, 100]),
            reduced_frequency_range: Some([0.0814, 0.0814]),
        };
        let m = ModelFile::from_summary_json(&path, &options).unwrap();
        assert_eq!(
            m.provenance.source,
            "cycle means of an unsteady run (pitch, k = 0.0814)"
        );
        assert_eq!((m.provenance.ni, m.provenance.nj), (300, 100));
        assert_eq!(m.reference.alpha_deg, 5.0);
        assert_eq!(
            (m.reference.cl, m.reference.cd, m.reference.cm),
            (0.55, 0.002, 0.004)
        );
        assert_eq!(m.derivatives.cl[0], 2.0);
        assert_eq!(m.derivatives.cm[4], 2.14);
        assert_eq!(m.validity.reduced_frequency_range, Some([0.0814, 0.0814]));
        // Without the mean angle the build fails naming the key.
        let options = BuildOptions {
            alpha_ref_deg: None,
            ..options
        };
        let error = ModelFile::from_summary_json(&path, &options).unwrap_err();
        assert!(error.to_string().contains("missing `alpha_deg`"), "{error}");
        // A missing cycle mean is named with its form.
        let (_dir, path) = write_json(&text.replace("\"cm_q_mean\"", "\"cm_q_other\""));
        let error = ModelFile::from_summary_json(&path, &options).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("missing `cm_q_mean` (an unsteady run's cycle mean)"),
            "{error}"
        );
    }

    /// The reference pitching scenario gives what its unsteady summary lacks: the mean angle,
    /// its range alpha0 -+ alpha1, the reduced frequency, the pivot and the grid.
    #[test]
    fn conditions_of_the_reference_pitching_scenario() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_k0814.toml");
        let options = BuildOptions::from_scenario(&Scenario::from_file(path).unwrap());
        assert_eq!(options.alpha_ref_deg, Some(5.0));
        let [lo, hi] = options.alpha_range_deg.unwrap();
        assert!(
            (lo - 4.8).abs() < 1e-12 && (hi - 5.2).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert_eq!(options.reduced_frequency_range, Some([0.0814, 0.0814]));
        assert_eq!(options.pivot, Some([0.25, 0.0]));
        assert_eq!(options.grid, Some([300, 100]));
    }

    #[test]
    fn non_finite_summary_value_names_the_key() {
        let text = format!(
            "{{\"case\": \"c\", \"mach\": 0.5, \"alpha_deg\": 1.0, \"ni\": 4, \"nj\": 4, \
             \"cl\": 0.1, \"cd\": 0.0, \"cm\": 0.0, {}}}",
            derivative_members("", 0.0).replace("\"cl_q\": 0.03", "\"cl_q\": null")
        );
        let (_dir, path) = write_json(&text);
        let options = BuildOptions {
            pivot: Some([0.25, 0.0]),
            ..BuildOptions::default()
        };
        let error = ModelFile::from_summary_json(&path, &options).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("`cl_q` = null: must be a finite number"),
            "{error}"
        );
        let (_dir, path) = write_json(&text.replace("\"cl_q\": null", "\"cl_q\": \"x\""));
        let error = ModelFile::from_summary_json(&path, &options).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("`cl_q` = \"x\": must be a finite"),
            "{error}"
        );
    }
}
