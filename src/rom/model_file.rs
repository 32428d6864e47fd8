//! Model files: a [`Rom`](super::Rom)'s reference state and fifteen derivatives in TOML, with
//! where they came from (scenario, section, grid, code version, date) and where they hold (Mach number,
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
//! section = "coordinate file /data/rae2822.dat (RAE 2822 ...)"   # optional
//! section_digest = "fnv1a128:..."   # optional: the file's digest, for a section from a file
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
//! A model built from a frequency-response run also has the lag model (section 6.1 of the
//! design, [`LagModel`]) beside the Taylor derivatives, about the same `[reference]` (the
//! steady state of the run):
//!
//! ```toml
//! [lag]
//! source = "rational fit of 24 samples of the frequency response, k in [0.01, 1]"
//! k_range = [0.01, 1.0]       # the band fitted
//! fit_tolerance = 0.001       # relative RMS error the lag count was chosen for
//!
//! [lag.cl.alpha]              # H of cl to alpha (q held); also cl.q, cd.alpha, ..., cm.q
//! a0 = 7.2                    # H(0), the steady derivative
//! a1 = 3.1
//! a2 = -0.4                   # 0 for the q input (the kinematics carry no q_ddot)
//! poles = [0.05, 0.3]         # b_j > 0
//! residues = [-2.0, -1.1]     # r_j, as many as poles
//! fit_error = 1.2e-4          # relative RMS error over the band
//! ```
//!
//! Loading checks every derivative is there, no key is unknown and every number is finite,
//! and that every lag root is positive with one residue each; errors are one line naming the
//! file and the key. Saving writes each `f64` so that it reads back bit for bit.

use std::fmt;
use std::path::Path;

use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize};

use super::ReferenceState;
use super::fit::{ROOT_BAND_MARGIN, RationalFunction, fit_static_remainders};
use super::lag::{LagInput, LagModel};
use crate::kinematics::{MAX_REDUCED_FREQUENCY, MIN_REDUCED_FREQUENCY};
use crate::loads::ForceCoefficients;
use crate::output::toml_float;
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
    /// The section: its NACA designation, or the file it was read from (a coordinate file with
    /// its name line, or a grid file); absent when the model was built without the run's
    /// scenario.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub section: Option<String>,
    /// [`content_digest`](crate::checkpoint::content_digest) of that file when the model was
    /// built; absent for a NACA section.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub section_digest: Option<String>,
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
    /// The lag model, where the model was built from a frequency response.
    pub lag: Option<LagSection>,
}

/// Largest magnitude of a lag function's `a0`, `a1` and `a2`. The residues have none: a pair
/// of nearly equal roots of a small coefficient's fit carries residues of millions that
/// cancel (measured: -6.9e6 in cd of the pitch-plunge frequency response).
const MAX_LAG_COEFFICIENT: f64 = 1e6;

/// One transfer function of the `[lag]` table: `H(s) = a0 + a1 s + a2 s^2 +
/// sum_j r_j s / (s + b_j)`, and its fit error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LagFunction {
    /// `H(0)`, the steady derivative.
    pub a0: f64,
    /// Coefficient of `s`.
    pub a1: f64,
    /// Coefficient of `s^2` (0 for the `q` input).
    pub a2: f64,
    /// Lag roots `b_j > 0`.
    pub poles: Vec<f64>,
    /// Residues `r_j`, one per root.
    pub residues: Vec<f64>,
    /// Relative RMS error of the fit over the band, `sqrt(sum |H_fit - H|^2 / sum |H|^2)`.
    pub fit_error: f64,
}

impl LagFunction {
    /// The rational function.
    pub fn function(&self) -> RationalFunction {
        RationalFunction {
            a0: self.a0,
            a1: self.a1,
            a2: self.a2,
            poles: self.poles.clone(),
            residues: self.residues.clone(),
        }
    }
}

/// The two transfer functions of one coefficient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LagCoefficient {
    /// To `alpha - alpha_ref`, `q` held (plunge), per radian.
    pub alpha: LagFunction,
    /// To `q^ = q c / (2V)`, `alpha` held.
    pub q: LagFunction,
}

impl LagCoefficient {
    /// The function of input `u`.
    pub fn input_of(&self, u: LagInput) -> &LagFunction {
        match u {
            LagInput::Alpha => &self.alpha,
            LagInput::Q => &self.q,
        }
    }
}

/// The `[lag]` table: the lag model of a frequency-response run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LagSection {
    /// Where the fit came from.
    pub source: String,
    /// The band of reduced frequencies fitted, `[low, high]`.
    pub k_range: [f64; 2],
    /// The relative RMS error the lag count was chosen for.
    pub fit_tolerance: f64,
    /// Lift.
    pub cl: LagCoefficient,
    /// Drag.
    pub cd: LagCoefficient,
    /// Moment about the pivot.
    pub cm: LagCoefficient,
    /// The steady flow at further angles of attack, if the run converged it there: the
    /// static nonlinearity the model carries beside its linear dynamics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_curve: Option<StaticCurve>,
}

/// `[lag.static_curve]`: steady coefficients of the same grid at angles other than the
/// reference. The model adds to its linear `a0 (alpha - alpha_ref)` the remainder
/// `c2 u^2 + c3 u^3`, `u = alpha - alpha_ref`, fitted to these points by least squares
/// ([`fit_static_remainder`](super::fit::fit_static_remainder)): the steady curve through the
/// reference with the steady slope `a0` there, so the linear dynamics and the stability
/// analysis are those of the lag model without it. In motion `u` is the effective angle of
/// the linear lift ([`LagRom::coefficients`](super::LagRom::coefficients)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticCurve {
    /// Angles of attack, degrees, at least two, distinct and none the reference.
    pub alpha_deg: Vec<f64>,
    /// Steady lift at each.
    pub cl: Vec<f64>,
    /// Steady drag at each.
    pub cd: Vec<f64>,
    /// Steady moment about the pivot at each.
    pub cm: Vec<f64>,
}

impl StaticCurve {
    /// The steady values of coefficient `c`.
    pub fn values(&self, c: Coefficient) -> &[f64] {
        match c {
            Coefficient::Cl => &self.cl,
            Coefficient::Cd => &self.cd,
            Coefficient::Cm => &self.cm,
        }
    }
}

impl LagSection {
    /// The table of coefficient `c`.
    pub fn coefficient(&self, c: Coefficient) -> &LagCoefficient {
        match c {
            Coefficient::Cl => &self.cl,
            Coefficient::Cd => &self.cd,
            Coefficient::Cm => &self.cm,
        }
    }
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
    /// A transfer function of a frequency response that cannot be fitted.
    #[error("{origin}: `{key}`: {error}")]
    Fit {
        /// The frequency-response table.
        origin: String,
        /// The transfer function (`h_alpha_cl`, ...).
        key: String,
        /// Why.
        error: super::fit::FitError,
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
pub(super) fn derivative_keys() -> Vec<String> {
    StabilityDerivatives::default()
        .named()
        .into_iter()
        .map(|(name, _)| name)
        .collect()
}

pub(super) fn set_derivative(d: &mut StabilityDerivatives, index: usize, value: f64) {
    d.set(
        Coefficient::ALL[index / 5],
        Parameter::ALL[index % 5],
        value,
    );
}

/// Every function of a `[lag]` table with its dotted key, `lag.cl.alpha` to `lag.cm.q`.
fn lag_functions(lag: &LagSection) -> Vec<(String, &LagFunction)> {
    Coefficient::ALL
        .iter()
        .flat_map(|&c| {
            LagInput::ALL.iter().map(move |&u| {
                (
                    format!("lag.{}.{}", c.name(), u.name()),
                    lag.coefficient(c).input_of(u),
                )
            })
        })
        .collect()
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    lag: Option<LagSection>,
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
            lag: document.lag,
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
        if let Some(lag) = &self.lag {
            numbers.push(("lag.k_range".to_owned(), lag.k_range[0]));
            numbers.push(("lag.k_range".to_owned(), lag.k_range[1]));
            numbers.push(("lag.fit_tolerance".to_owned(), lag.fit_tolerance));
            for (key, f) in lag_functions(lag) {
                let values = [
                    ("a0", f.a0),
                    ("a1", f.a1),
                    ("a2", f.a2),
                    ("fit_error", f.fit_error),
                ];
                for (name, x) in values {
                    numbers.push((format!("{key}.{name}"), x));
                }
                for (name, list) in [("poles", &f.poles), ("residues", &f.residues)] {
                    numbers.extend(list.iter().map(|&x| (format!("{key}.{name}"), x)));
                }
            }
            if let Some(curve) = &lag.static_curve {
                let lists = [
                    ("alpha_deg", &curve.alpha_deg),
                    ("cl", &curve.cl),
                    ("cd", &curve.cd),
                    ("cm", &curve.cm),
                ];
                for (name, list) in lists {
                    let key = format!("lag.static_curve.{name}");
                    numbers.extend(list.iter().map(|&x| (key.clone(), x)));
                }
            }
        }
        numbers
    }

    pub(super) fn validate(&self, origin: &str) -> Result<(), ModelError> {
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
                toml_float(v.mach),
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
        if let Some(lag) = &self.lag {
            self.validate_lag(lag, origin)?;
        }
        Ok(())
    }

    /// A lag model must be stable and well formed: every root `b_j > 0`, one residue per
    /// root, `a2 = 0` for the `q` input, a positive band, non-negative errors, and a steady
    /// reference (its rates 0: the lag inputs are `alpha - alpha_ref` and `q^`).
    fn validate_lag(&self, lag: &LagSection, origin: &str) -> Result<(), ModelError> {
        let invalid = |key: String, value: String, allowed: &str| ModelError::InvalidValue {
            origin: origin.to_owned(),
            key,
            value,
            allowed: allowed.to_owned(),
        };
        if let Some(curve) = &lag.static_curve {
            self.validate_static_curve(curve, origin)?;
        }
        let [lo, hi] = lag.k_range;
        let k_limits = MIN_REDUCED_FREQUENCY..=MAX_REDUCED_FREQUENCY;
        if !(lo <= hi && k_limits.contains(&lo) && k_limits.contains(&hi)) {
            return Err(invalid(
                "lag.k_range".to_owned(),
                format!("[{}, {}]", toml_float(lo), toml_float(hi)),
                &format!(
                    "must be [low, high] within [{}, {}], the reduced frequencies a frequency \
                     response may have",
                    toml_float(MIN_REDUCED_FREQUENCY),
                    toml_float(MAX_REDUCED_FREQUENCY)
                ),
            ));
        }
        let roots = [lo / ROOT_BAND_MARGIN, hi * ROOT_BAND_MARGIN];
        let r = &self.reference;
        for (key, x) in [
            ("reference.alphadot_hat", r.alphadot_hat),
            ("reference.alphaddot_hat", r.alphaddot_hat),
            ("reference.q_hat", r.q_hat),
            ("reference.qdot_hat", r.qdot_hat),
        ] {
            if x != 0.0 {
                return Err(invalid(
                    key.to_owned(),
                    toml_float(x),
                    "a model with a [lag] table is about a steady state: the rate must be 0",
                ));
            }
        }
        for (key, f) in lag_functions(lag) {
            if f.poles.len() != f.residues.len() {
                return Err(invalid(
                    format!("{key}.residues"),
                    format!("{:?}", f.residues),
                    &format!("needs one residue per pole, {} of them", f.poles.len()),
                ));
            }
            if let Some(b) = f.poles.iter().find(|&&b| b <= 0.0) {
                return Err(invalid(
                    format!("{key}.poles"),
                    toml_float(*b),
                    "a lag root must be > 0 (a stable lag)",
                ));
            }
            if let Some(b) = f
                .poles
                .iter()
                .find(|&&b| !(roots[0]..=roots[1]).contains(&b))
            {
                return Err(invalid(
                    format!("{key}.poles"),
                    toml_float(*b),
                    &format!(
                        "a lag root must lie in [{}, {}], three decades about lag.k_range, \
                         where the fit looks for them: further out it is a constant or a1",
                        toml_float(roots[0]),
                        toml_float(roots[1])
                    ),
                ));
            }
            for (name, x) in [("a0", f.a0), ("a1", f.a1), ("a2", f.a2)] {
                if x.abs() > MAX_LAG_COEFFICIENT {
                    return Err(invalid(
                        format!("{key}.{name}"),
                        toml_float(x),
                        &format!(
                            "must lie in [-{0}, {0}]: thin-airfoil derivatives are of order 1 \
                             to 10 per radian and per non-dimensional rate",
                            toml_float(MAX_LAG_COEFFICIENT)
                        ),
                    ));
                }
            }
            if f.fit_error < 0.0 {
                return Err(invalid(
                    format!("{key}.fit_error"),
                    toml_float(f.fit_error),
                    "must be >= 0",
                ));
            }
            if key.ends_with(".q") && f.a2 != 0.0 {
                return Err(invalid(
                    format!("{key}.a2"),
                    toml_float(f.a2),
                    "must be 0: the kinematics carry no q_ddot",
                ));
            }
        }
        Ok(())
    }

    /// `[lag.static_curve]`: one value of each coefficient per angle, at least two angles,
    /// distinct, none the reference.
    fn validate_static_curve(&self, curve: &StaticCurve, origin: &str) -> Result<(), ModelError> {
        let invalid = |key: &str, value: String, allowed: &str| ModelError::InvalidValue {
            origin: origin.to_owned(),
            key: format!("lag.static_curve.{key}"),
            value,
            allowed: allowed.to_owned(),
        };
        let n = curve.alpha_deg.len();
        if n < 2 {
            return Err(invalid(
                "alpha_deg",
                format!("{:?}", curve.alpha_deg),
                "needs at least two angles (the remainder has two coefficients)",
            ));
        }
        for (name, list) in [("cl", &curve.cl), ("cd", &curve.cd), ("cm", &curve.cm)] {
            if list.len() != n {
                return Err(invalid(
                    name,
                    format!("{} values", list.len()),
                    &format!("needs one value per angle of alpha_deg ({n})"),
                ));
            }
        }
        let lift_slope = self.lag.as_ref().map_or(0.0, |lag| lag.cl.alpha.a0);
        if lift_slope == 0.0 {
            return Err(ModelError::InvalidValue {
                origin: origin.to_owned(),
                key: "lag.cl.alpha.a0".to_owned(),
                value: toml_float(lift_slope),
                allowed: "must not be 0 in a model with a static curve: the remainder's angle \
                          is the linear lift over it"
                    .to_owned(),
            });
        }
        for (i, &a) in curve.alpha_deg.iter().enumerate() {
            let repeated = curve.alpha_deg[..i].contains(&a);
            if repeated || a == self.reference.alpha_deg {
                return Err(invalid(
                    "alpha_deg",
                    toml_float(a),
                    "each angle must appear once and differ from reference.alpha_deg",
                ));
            }
        }
        Ok(())
    }

    /// The lag model of the `[lag]` table about the reference state, if there is one.
    pub fn lag_model(&self) -> Option<LagModel> {
        let lag = self.lag.as_ref()?;
        let functions = Coefficient::ALL
            .map(|c| LagInput::ALL.map(|u| lag.coefficient(c).input_of(u).function()));
        let static_remainder = match &lag.static_curve {
            None => [[0.0; 2]; 3],
            Some(curve) => {
                let points: Vec<(f64, [f64; 3])> = curve
                    .alpha_deg
                    .iter()
                    .enumerate()
                    .map(|(i, &a)| (a, [curve.cl[i], curve.cd[i], curve.cm[i]]))
                    .collect();
                let r = &self.reference;
                let slopes = functions.each_ref().map(|f| f[LagInput::Alpha.index()].a0);
                fit_static_remainders(r.alpha_deg, [r.cl, r.cd, r.cm], slopes, &points)
            }
        };
        Some(LagModel {
            reference: self.reference_state(),
            functions,
            static_remainder,
        })
    }

    /// The model file's text: a comment stating the model, then the four tables. Every `f64`
    /// is written in its shortest form that reads back to the same bits.
    pub fn to_toml_string(&self) -> String {
        let document = Document {
            provenance: self.provenance.clone(),
            validity: self.validity,
            reference: self.reference,
            derivatives: NamedDerivatives(&self.derivatives),
            lag: self.lag.clone(),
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
        if let Some(section) = &p.section {
            write!(f, "section      {section}")?;
            if let Some(digest) = &p.section_digest {
                write!(f, " ({digest})")?;
            }
            writeln!(f)?;
        }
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
        if let Some(lag) = &self.lag {
            write!(
                f,
                "\nlag model    {}; k in [{}, {}], lag count for a relative RMS error <= {}",
                lag.source, lag.k_range[0], lag.k_range[1], lag.fit_tolerance
            )?;
            write!(
                f,
                "\n  H(s) = a0 + a1 s + a2 s^2 + sum_j r_j s / (s + b_j), s = (c/2V) d/dt"
            )?;
            for (key, h) in lag_functions(lag) {
                write!(
                    f,
                    "\n  {:<13} a0 {:>11.6} a1 {:>11.6} a2 {:>11.6}  fit error {:.2e}",
                    &key[4..],
                    h.a0,
                    h.a1,
                    h.a2,
                    h.fit_error
                )?;
                for (b, r) in h.poles.iter().zip(&h.residues) {
                    write!(f, "\n      b = {b:<12.6} r = {r:.6}")?;
                }
            }
            if let (Some(curve), Some(model)) = (&lag.static_curve, self.lag_model()) {
                write!(
                    f,
                    "\nstatic curve steady points beside the linear a0 u, u = alpha - alpha_ref; \
                     remainder c2 u^2 + c3 u^3, in motion of the lift's effective angle"
                )?;
                write!(f, "\n  alpha_deg  ")?;
                for a in &curve.alpha_deg {
                    write!(f, " {a:>11}")?;
                }
                for (ci, c) in Coefficient::ALL.into_iter().enumerate() {
                    write!(f, "\n  {:<10} ", c.name())?;
                    for x in curve.values(c) {
                        write!(f, " {x:>11.6}")?;
                    }
                    let [c2, c3] = model.static_remainder[ci];
                    write!(f, "   c2 {c2:.6} c3 {c3:.6}")?;
                }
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
                section: Some("NACA 0012, sharp trailing edge".to_owned()),
                section_digest: None,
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
            lag: None,
        }
    }

    /// The model with a lag table, about a steady reference.
    fn with_lag() -> ModelFile {
        let mut m = model();
        m.reference.alphaddot_hat = 0.0;
        m.reference.qdot_hat = 0.0;
        m.lag = Some(lag_section());
        m
    }

    fn lag_section() -> LagSection {
        let f = |a0: f64, a2: f64, poles: &[f64], residues: &[f64]| LagFunction {
            a0,
            a1: -1.0 / 7.0,
            a2,
            poles: poles.to_vec(),
            residues: residues.to_vec(),
            fit_error: 3.3e-5,
        };
        let both = |a0: f64| LagCoefficient {
            alpha: f(a0, 0.1 + 0.2, &[0.05, 0.31, 1.7], &[-2.0, 1e-300, 0.7]),
            q: f(-a0, 0.0, &[0.2], &[-0.0]),
        };
        LagSection {
            source: "hand-written test values, not a physical result".to_owned(),
            k_range: [0.01, 1.0],
            fit_tolerance: 1e-3,
            cl: both(7.25),
            cd: both(0.01),
            cm: both(-0.3),
            static_curve: Some(StaticCurve {
                alpha_deg: vec![4.8, 5.2, 5.5],
                cl: vec![0.687224031057396, 0.7454298695404681, 0.1 + 0.2],
                cd: vec![0.0010671404244794735, -0.0, 1e-300],
                cm: vec![-0.004358474951208412, -0.004172384276004795, 5e-324],
            }),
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
        assert!(!original.to_toml_string().contains("[lag"));
        let lag = with_lag();
        lag.save(&path).unwrap();
        let back = ModelFile::load(&path).unwrap();
        assert_eq!(back, lag);
        assert_eq!(bits(&back), bits(&lag));
    }

    /// Unstable or ill-formed lag models are refused, naming the file and the key.
    #[test]
    fn bad_lag_models_name_the_key() {
        let refuse = |edit: &dyn Fn(&mut LagSection), expected: &str| {
            let mut m = with_lag();
            edit(m.lag.as_mut().unwrap());
            let error = ModelFile::from_toml_str(&m.to_toml_string(), "m.toml").unwrap_err();
            assert!(error.to_string().starts_with("m.toml: "), "{error}");
            assert!(error.to_string().contains(expected), "{error} / {expected}");
            assert_eq!(error.to_string().lines().count(), 1);
        };
        refuse(
            &|l| l.cm.alpha.poles[1] = -0.31,
            "`lag.cm.alpha.poles` = -0.31: a lag root must be > 0",
        );
        refuse(&|l| l.cl.q.poles[0] = 0.0, "`lag.cl.q.poles` = 0");
        refuse(
            &|l| l.cm.alpha.poles[2] = 1e300,
            "`lag.cm.alpha.poles` = 1e300: a lag root must lie in [1e-5, 1000]",
        );
        refuse(
            &|l| l.cl.alpha.a1 = 1e308,
            "`lag.cl.alpha.a1` = 1e308: must lie in [-1e6, 1e6]",
        );
        refuse(
            &|l| l.k_range = [0.01, 1e3],
            "`lag.k_range` = [0.01, 1000]: must be [low, high] within [0.001, 10]",
        );
        refuse(
            &|l| l.cd.alpha.residues.pop().map_or((), |_| ()),
            "`lag.cd.alpha.residues`",
        );
        refuse(
            &|l| l.cl.alpha.residues[0] = f64::NAN,
            "`lag.cl.alpha.residues` = NaN: must be a finite",
        );
        refuse(&|l| l.cl.q.a2 = 0.5, "`lag.cl.q.a2` = 0.5: must be 0");
        refuse(&|l| l.k_range = [0.0, 1.0], "`lag.k_range`");
        refuse(
            &|l| l.cm.q.fit_error = f64::INFINITY,
            "`lag.cm.q.fit_error` = inf",
        );
        let curve = |l: &mut LagSection| l.static_curve.as_mut().unwrap().clone();
        refuse(
            &|l| {
                let mut c = curve(l);
                c.cm.pop();
                l.static_curve = Some(c);
            },
            "`lag.static_curve.cm` = 2 values: needs one value per angle",
        );
        refuse(
            &|l| {
                let mut c = curve(l);
                c.alpha_deg[1] = 5.0;
                l.static_curve = Some(c);
            },
            "`lag.static_curve.alpha_deg` = 5: each angle must appear once",
        );
        refuse(
            &|l| {
                let mut c = curve(l);
                for list in [&mut c.alpha_deg, &mut c.cl, &mut c.cd, &mut c.cm] {
                    list.truncate(1);
                }
                l.static_curve = Some(c);
            },
            "`lag.static_curve.alpha_deg` = [4.8]: needs at least two angles",
        );
        refuse(
            &|l| l.cl.alpha.a0 = 0.0,
            "`lag.cl.alpha.a0` = 0: must not be 0 in a model with a static curve",
        );
        let text = with_lag()
            .to_toml_string()
            .replace("fit_tolerance = ", "fit_tol = 1\nfit_tolerance = ");
        let error = ModelFile::from_toml_str(&text, "m.toml").unwrap_err();
        assert!(error.to_string().contains("fit_tol"), "{error}");
        // The lag inputs are alpha - alpha_ref and q^ itself: a reference pitch rate would be
        // counted twice.
        for (key, set) in [
            (
                "q_hat",
                (|m: &mut ModelFile| m.reference.q_hat = 0.1) as fn(&mut ModelFile),
            ),
            ("qdot_hat", |m: &mut ModelFile| m.reference.qdot_hat = 0.1),
        ] {
            let mut m = with_lag();
            set(&mut m);
            let error = ModelFile::from_toml_str(&m.to_toml_string(), "m.toml").unwrap_err();
            assert!(
                error
                    .to_string()
                    .contains(&format!("`reference.{key}` = 0.1")),
                "{error}"
            );
        }
    }

    /// The lag model of the file holds its functions about its reference state.
    #[test]
    fn lag_model_is_read_from_the_table() {
        let m = with_lag();
        let lag = m.lag_model().unwrap();
        assert_eq!(lag.reference, m.reference_state());
        let f = lag.function(Coefficient::Cm, LagInput::Alpha);
        assert_eq!(f.poles, vec![0.05, 0.31, 1.7]);
        assert_eq!(f.a0, -0.3);
        assert!(ModelFile { lag: None, ..m }.lag_model().is_none());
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
}
