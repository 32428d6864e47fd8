//! Building a model file from a run's output folder ([`ModelFile::from_run_dir`]):
//!
//! - a frequency-response run (its folder holds `frequency_response.csv`): the lag model of
//!   section 6.1 of the design, each transfer function fitted by [`fit_transfer_function`]
//!   about the steady derivative of `summary.json`, and the Taylor derivatives of the fitted
//!   model's low-frequency series ([`LagModel::quasi_steady_derivatives`]) beside it;
//! - a steady or unsteady run: the Taylor derivatives of its `summary.json`
//!   ([`ModelFile::from_summary_json`]).
//!
//! What a run does not record (the pivot, the angle range, an unsteady run's mean angle)
//! comes from [`BuildOptions`], normally the run's `scenario.toml`.

use std::path::Path;
use std::time::SystemTime;

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use super::fit::{FitSettings, FrequencySample, fit_transfer_function};
use super::lag::{LagInput, LagModel};
use super::model_file::{
    LagCoefficient, LagFunction, LagSection, ModelError, ModelFile, Provenance, Reference,
    StaticCurve, Validity,
};
use crate::output::summary::{
    CycleMeans, DerivativeRecord, SteadyDerivatives, SteadyRecord, SteadyValues,
};
use crate::sensitivity::{Coefficient, StabilityDerivatives};

/// The table of a frequency-response run, one row per reduced frequency.
pub const FREQUENCY_RESPONSE_CSV: &str = "frequency_response.csv";

impl ModelFile {
    /// Builds a model from the run folder `run_dir`: from its frequency response if it holds
    /// [`FREQUENCY_RESPONSE_CSV`] ([`ModelFile::from_frequency_response`], fitted with
    /// `fit`), else from its `summary.json` ([`ModelFile::from_summary_json`]).
    pub fn from_run_dir(
        run_dir: &Path,
        options: &BuildOptions,
        fit: &FitSettings,
    ) -> Result<Self, ModelError> {
        if run_dir.join(FREQUENCY_RESPONSE_CSV).is_file() {
            Self::from_frequency_response(run_dir, options, fit)
        } else {
            Self::from_summary_json(run_dir.join("summary.json"), options)
        }
    }

    /// Builds a model from a run's `summary.json` at `path`, in either form the driver writes:
    ///
    /// - a steady run ([`SteadyRun`]): its [`SteadyRecord`] and the fifteen derivatives
    ///   `cl_alpha, ..., cm_qdot`;
    /// - an unsteady run ([`UnsteadyRun`], recognised by `cl_alpha_mean`): `case, mach,
    ///   motion`, the cycle means `cl_mean, cd_mean, cm_mean` and `cl_alpha_mean, ...,
    ///   cm_qdot_mean`.
    ///
    /// What the summary lacks (the pivot; for an unsteady run the reference angle of attack
    /// and the grid) comes from `options`; a steady run's own angle and grid take precedence.
    /// The reference rates are 0. Provenance is filled with this build's version, commit and
    /// date.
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
        let summary: serde_json::Value =
            serde_json::from_str(&text).map_err(|error| ModelError::Syntax {
                origin: origin.clone(),
                location: format!(":{}:{}", error.line(), error.column()),
                message: error.to_string(),
            })?;
        let invalid = |error: serde_json::Error| ModelError::Syntax {
            origin: origin.clone(),
            location: String::new(),
            message: error.to_string(),
        };
        let missing = |key: &str| ModelError::MissingKey {
            origin: origin.clone(),
            key: key.to_owned(),
            hint: ": give it, or the run's scenario".to_owned(),
        };
        let pivot = options.pivot.ok_or_else(|| missing("pivot"))?;
        let model = if summary.get("cl_alpha_mean").is_some() {
            let run: UnsteadyRun = serde_json::from_value(summary).map_err(invalid)?;
            let alpha_deg = options.alpha_ref_deg.ok_or_else(|| missing("alpha_deg"))?;
            let [ni, nj] = options.grid.ok_or_else(|| missing("ni"))?;
            Self::taylor(
                Provenance::of_build(
                    run.case,
                    [ni, nj],
                    format!("cycle means of an unsteady run ({})", run.motion),
                    options,
                ),
                Validity {
                    mach: run.mach,
                    alpha_deg_range: options.alpha_range_deg.unwrap_or([alpha_deg, alpha_deg]),
                    reduced_frequency_range: options.reduced_frequency_range,
                    pivot,
                },
                Reference::at_rest(alpha_deg, [run.cl_mean, run.cd_mean, run.cm_mean]),
                run.derivatives.derivatives,
            )
        } else {
            let run: SteadyRun = serde_json::from_value(summary).map_err(invalid)?;
            let s = run.steady;
            Self::taylor(
                Provenance::of_build(s.case, [s.ni, s.nj], "steady run".to_owned(), options),
                Validity {
                    mach: s.mach,
                    alpha_deg_range: options
                        .alpha_range_deg
                        .unwrap_or([s.alpha_deg, s.alpha_deg]),
                    reduced_frequency_range: options.reduced_frequency_range,
                    pivot,
                },
                Reference::at_rest(s.alpha_deg, [s.cl, s.cd, s.cm]),
                run.derivatives.derivatives,
            )
        };
        model.validate(&origin)?;
        Ok(model)
    }

    /// A model of the Taylor derivatives alone.
    fn taylor(
        provenance: Provenance,
        validity: Validity,
        reference: Reference,
        derivatives: StabilityDerivatives,
    ) -> Self {
        Self {
            provenance,
            validity,
            reference,
            derivatives,
            lag: None,
        }
    }
}

/// Conditions a run summary does not record, for [`ModelFile::from_summary_json`].
#[derive(Debug, Clone, Default, PartialEq)]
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
    /// The section, for the provenance ([`Provenance::section`]).
    pub section: Option<String>,
    /// The digest of its file ([`Provenance::section_digest`]).
    pub section_digest: Option<String>,
}

/// What a model takes from a steady run's `summary.json`.
#[derive(Debug, Deserialize)]
pub struct SteadyRun {
    /// Case, conditions, grid and loads.
    #[serde(flatten)]
    pub steady: SteadyRecord,
    /// The steady derivatives.
    #[serde(flatten)]
    pub derivatives: DerivativeRecord<SteadyValues>,
}

/// What a model takes from an unsteady run's `summary.json`.
#[derive(Debug, Deserialize)]
pub struct UnsteadyRun {
    /// Scenario name.
    pub case: String,
    /// Free-stream Mach number.
    pub mach: f64,
    /// The motion, in words.
    pub motion: String,
    /// Lift coefficient, mean of the last cycle.
    pub cl_mean: f64,
    /// Drag coefficient, mean of the last cycle.
    pub cd_mean: f64,
    /// Pitching-moment coefficient, mean of the last cycle.
    pub cm_mean: f64,
    /// The derivatives' last-cycle means.
    #[serde(flatten)]
    pub derivatives: DerivativeRecord<CycleMeans>,
}

impl Provenance {
    /// The provenance of a model this build makes now from a run of `scenario` on `grid`.
    fn of_build(
        scenario: String,
        grid: [usize; 2],
        source: String,
        options: &BuildOptions,
    ) -> Self {
        Self {
            section: options.section.clone(),
            section_digest: options.section_digest.clone(),
            scenario,
            ni: grid[0],
            nj: grid[1],
            code_version: env!("CARGO_PKG_VERSION").to_owned(),
            git_commit: git_commit(),
            created_utc: humantime::format_rfc3339_seconds(SystemTime::now()).to_string(),
            source,
        }
    }
}

impl Reference {
    /// The state at rest at `alpha_deg` with loads `[cl, cd, cm]`.
    fn at_rest(alpha_deg: f64, [cl, cd, cm]: [f64; 3]) -> Self {
        Self {
            alpha_deg,
            alphadot_hat: 0.0,
            alphaddot_hat: 0.0,
            q_hat: 0.0,
            qdot_hat: 0.0,
            cl,
            cd,
            cm,
        }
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

/// What a frequency-response run's `summary.json` holds that the model needs: the case, the
/// grid, the steady state and the steady derivatives `H(0)` (per radian and per `q^`). Other
/// keys are ignored.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct FrequencyResponseSummary {
    /// Case, conditions, grid and the steady loads.
    #[serde(flatten)]
    pub steady: SteadyRecord,
    /// `H_alpha(0)` and `H_q(0)` of the three coefficients.
    #[serde(flatten)]
    pub derivatives: SteadyDerivatives,
    /// Pivot `[x, y]`, chords, if recorded.
    #[serde(default)]
    pub pivot: Option<[f64; 2]>,
    /// The steady flow at the run's further angles of attack, if it has any.
    #[serde(default)]
    pub static_curve: Vec<StaticPoint>,
}

/// The steady flow at one angle of attack: an entry of a frequency-response run's
/// `static_curve` (`[frequency_response] static_alpha_deg`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticPoint {
    /// Angle of attack, degrees.
    pub alpha_deg: f64,
    /// Steady lift coefficient.
    pub cl: f64,
    /// Steady drag coefficient.
    pub cd: f64,
    /// Steady moment coefficient about the pivot.
    pub cm: f64,
    /// Whether the steady flow reached its residual drop.
    pub converged: bool,
}

impl FrequencyResponseSummary {
    /// Reads `summary.json` at `path`; a missing key or a value of the wrong type (JSON
    /// writes NaN as `null`) is named with its line and column.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Read {
            origin: origin.clone(),
            source,
        })?;
        let summary: Self = serde_json::from_str(&text).map_err(|error| ModelError::Syntax {
            origin: origin.clone(),
            location: format!(":{}:{}", error.line(), error.column()),
            message: error.to_string(),
        })?;
        let r = &summary.steady;
        let numbers = [
            ("mach", r.mach),
            ("alpha_deg", r.alpha_deg),
            ("cl", r.cl),
            ("cd", r.cd),
            ("cm", r.cm),
        ];
        for (key, x) in numbers.into_iter().chain(summary.steady_derivatives()) {
            if !x.is_finite() {
                return Err(ModelError::InvalidValue {
                    origin,
                    key: key.to_owned(),
                    value: x.to_string(),
                    allowed: "must be a finite number".to_owned(),
                });
            }
        }
        Ok(summary)
    }

    fn steady_derivatives(&self) -> [(&'static str, f64); 6] {
        let d = &self.derivatives;
        [
            ("cl_alpha", d.cl_alpha),
            ("cd_alpha", d.cd_alpha),
            ("cm_alpha", d.cm_alpha),
            ("cl_q", d.cl_q),
            ("cd_q", d.cd_q),
            ("cm_q", d.cm_q),
        ]
    }

    /// `H_u(0)` of coefficient `c`.
    pub fn steady_derivative(&self, c: Coefficient, u: LagInput) -> f64 {
        let d = &self.derivatives;
        match (c, u) {
            (Coefficient::Cl, LagInput::Alpha) => d.cl_alpha,
            (Coefficient::Cd, LagInput::Alpha) => d.cd_alpha,
            (Coefficient::Cm, LagInput::Alpha) => d.cm_alpha,
            (Coefficient::Cl, LagInput::Q) => d.cl_q,
            (Coefficient::Cd, LagInput::Q) => d.cd_q,
            (Coefficient::Cm, LagInput::Q) => d.cm_q,
        }
    }
}

/// The sampled transfer functions of `frequency_response.csv`: `H_alpha` and `H_q` of Cl, Cd
/// and Cm at each reduced frequency `k > 0` (rows at `k = 0` are the steady state, which the
/// summary gives; they are skipped).
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponseTable {
    /// `samples[c][u]`, in the order of [`Coefficient::ALL`] and [`LagInput::ALL`].
    pub samples: [[Vec<FrequencySample>; 2]; 3],
}

impl FrequencyResponseTable {
    /// Reads the columns `k`, `h_{alpha,q}_{cl,cd,cm}_{re,im}` of the CSV file at `path`
    /// (other columns are ignored). A missing column or a value that is not a finite number
    /// is named with its row.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let origin = path.display().to_string();
        let syntax = |message: String| ModelError::Syntax {
            origin: origin.clone(),
            location: String::new(),
            message,
        };
        let mut reader = csv::Reader::from_path(path).map_err(|e| syntax(e.to_string()))?;
        let headers = reader.headers().map_err(|e| syntax(e.to_string()))?.clone();
        let column = |name: &str| {
            headers
                .iter()
                .position(|h| h.trim() == name)
                .ok_or_else(|| ModelError::MissingKey {
                    origin: origin.clone(),
                    key: name.to_owned(),
                    hint: " (a column of the frequency response)".to_owned(),
                })
        };
        let k_column = column("k")?;
        let mut columns = Vec::new();
        for c in Coefficient::ALL {
            for u in LagInput::ALL {
                let name = format!("h_{}_{}", u.name(), c.name());
                columns.push((
                    column(&format!("{name}_re"))?,
                    column(&format!("{name}_im"))?,
                ));
            }
        }
        let mut samples: [[Vec<FrequencySample>; 2]; 3] = Default::default();
        for (row, record) in reader.records().enumerate() {
            let record = record.map_err(|e| syntax(e.to_string()))?;
            let number = |index: usize| -> Result<f64, ModelError> {
                let text = record.get(index).unwrap_or("").trim();
                match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(ModelError::InvalidValue {
                        origin: origin.clone(),
                        key: format!("{} (data row {})", &headers[index], row + 1),
                        value: format!("{text:?}"),
                        allowed: "must be a finite number".to_owned(),
                    }),
                }
            };
            let k = number(k_column)?;
            if k < 0.0 {
                return Err(ModelError::InvalidValue {
                    origin: origin.clone(),
                    key: format!("k (data row {})", row + 1),
                    value: k.to_string(),
                    allowed: "a reduced frequency is >= 0".to_owned(),
                });
            }
            if k == 0.0 {
                continue;
            }
            for (i, &(re, im)) in columns.iter().enumerate() {
                samples[i / 2][i % 2].push(FrequencySample {
                    k,
                    h: Complex::new(number(re)?, number(im)?),
                });
            }
        }
        Ok(Self { samples })
    }
}

impl ModelFile {
    /// Builds the lag model of the frequency-response run in `run_dir`: each of the six
    /// transfer functions of [`FREQUENCY_RESPONSE_CSV`] fitted (`fit`, with `a2` held at 0 for
    /// the `q` input) about its steady derivative from `summary.json`, the lag count chosen
    /// per function; the `[derivatives]` are the fitted model's low-frequency series, the
    /// `[reference]` the run's steady state. The pivot comes from the summary or `options`.
    pub fn from_frequency_response(
        run_dir: &Path,
        options: &BuildOptions,
        fit: &FitSettings,
    ) -> Result<Self, ModelError> {
        let summary_path = run_dir.join("summary.json");
        let table_path = run_dir.join(FREQUENCY_RESPONSE_CSV);
        let summary = FrequencyResponseSummary::load(&summary_path)?;
        let table = FrequencyResponseTable::load(&table_path)?;
        let table_origin = table_path.display().to_string();
        let mut functions: [[Option<LagFunction>; 2]; 3] = Default::default();
        let mut band = [f64::INFINITY, 0.0f64];
        let mut count = 0;
        for (ci, c) in Coefficient::ALL.into_iter().enumerate() {
            for u in LagInput::ALL {
                let samples = &table.samples[ci][u.index()];
                count = samples.len();
                for s in samples {
                    band = [band[0].min(s.k), band[1].max(s.k)];
                }
                // No `a2` for q (the kinematics carry no second rate of q), nor for the lift's
                // alpha: in a plunge alpha = -h_dot/V, so a lift in alpha_ddot would act on the
                // plunge jerk and make the plunge equation third order. Fitted, the reference
                // grid's a2 (-0.76) put a real root at s = +683 on the typical section of
                // scenarios/pitch_plunge_rom.toml. Thin-airfoil theory has no such term either
                // (its apparent-mass lift in plunge goes with h_ddot, an alpha_dot term).
                let settings = FitSettings {
                    quadratic: u == LagInput::Alpha && c != Coefficient::Cl,
                    ..*fit
                };
                let a0 = summary.steady_derivative(c, u);
                let report = fit_transfer_function(samples, a0, &settings).map_err(|error| {
                    ModelError::Fit {
                        origin: table_origin.clone(),
                        key: format!("h_{}_{}", u.name(), c.name()),
                        error,
                    }
                })?;
                let f = report.chosen.function;
                functions[ci][u.index()] = Some(LagFunction {
                    a0: f.a0,
                    a1: f.a1,
                    a2: f.a2,
                    poles: f.poles,
                    residues: f.residues,
                    fit_error: report.chosen.relative_rms,
                });
            }
        }
        let [cl, cd, cm] = functions.map(|[alpha, q]| LagCoefficient {
            alpha: alpha.expect("fitted"),
            q: q.expect("fitted"),
        });
        let lag = LagSection {
            source: format!(
                "rational fit of {count} samples of the frequency response, k in [{}, {}]",
                band[0], band[1]
            ),
            k_range: band,
            fit_tolerance: fit.tolerance,
            cl,
            cd,
            cm,
            static_curve: static_curve(&summary, &summary_path)?,
        };
        let alpha_deg = summary.steady.alpha_deg;
        let pivot = summary
            .pivot
            .or(options.pivot)
            .ok_or_else(|| ModelError::MissingKey {
                origin: summary_path.display().to_string(),
                key: "pivot".to_owned(),
                hint: ": give it, or the run's scenario".to_owned(),
            })?;
        let reference = Reference::at_rest(
            alpha_deg,
            [summary.steady.cl, summary.steady.cd, summary.steady.cm],
        );
        let mut model = ModelFile {
            provenance: Provenance::of_build(
                summary.steady.case.clone(),
                [summary.steady.ni, summary.steady.nj],
                "frequency-response run: lag model, and the Taylor derivatives of its \
                 low-frequency series"
                    .to_owned(),
                options,
            ),
            validity: Validity {
                mach: summary.steady.mach,
                alpha_deg_range: options.alpha_range_deg.unwrap_or_else(|| {
                    // The steady points span the angles the model has seen.
                    summary
                        .static_curve
                        .iter()
                        .fold([alpha_deg, alpha_deg], |[lo, hi], p| {
                            [lo.min(p.alpha_deg), hi.max(p.alpha_deg)]
                        })
                }),
                reduced_frequency_range: Some(band),
                pivot,
            },
            reference,
            derivatives: StabilityDerivatives::default(),
            lag: Some(lag),
        };
        let lag_model: LagModel = model.lag_model().expect("the lag table was just set");
        model.derivatives = lag_model.quasi_steady_derivatives();
        model.validate(&table_origin)?;
        Ok(model)
    }
}

/// The `[lag.static_curve]` of a run's steady points, none if it has none; a point whose
/// steady flow did not converge is refused, naming it.
fn static_curve(
    summary: &FrequencyResponseSummary,
    path: &Path,
) -> Result<Option<StaticCurve>, ModelError> {
    if summary.static_curve.is_empty() {
        return Ok(None);
    }
    if let Some(p) = summary.static_curve.iter().find(|p| !p.converged) {
        return Err(ModelError::InvalidValue {
            origin: path.display().to_string(),
            key: "static_curve.converged".to_owned(),
            value: format!("false at alpha = {} deg", p.alpha_deg),
            allowed: "every steady point of the static curve must have converged".to_owned(),
        });
    }
    let list = |f: fn(&StaticPoint) -> f64| summary.static_curve.iter().map(f).collect();
    Ok(Some(StaticCurve {
        alpha_deg: list(|p| p.alpha_deg),
        cl: list(|p| p.cl),
        cd: list(|p| p.cd),
        cm: list(|p| p.cm),
    }))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::model_file::derivative_keys;
    use super::*;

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
            section: Some("NACA 2412, sharp trailing edge".to_owned()),
            section_digest: None,
        };
        let m = ModelFile::from_summary_json(&path, &options).unwrap();
        assert_eq!(
            m.provenance.section.as_deref(),
            Some("NACA 2412, sharp trailing edge")
        );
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

    /// The transfer functions of the frequency-response fixture: Cl with the `k ln k` of a
    /// wake (`-2 s ln(1 + 1/s)`, a continuum of lag roots) on a steady value and an
    /// apparent-mass term; Cd and Cm exactly rational with two known roots each (test
    /// functions, not a CFD result).
    pub(crate) fn fixture_function(c: Coefficient, u: LagInput, s: Complex<f64>) -> Complex<f64> {
        // s ln(1 + 1/s) -> 0 as s -> 0.
        let wake = if s.norm() == 0.0 {
            Complex::new(0.0, 0.0)
        } else {
            s * (Complex::new(1.0, 0.0) + s.inv()).ln() * -2.0
        };
        let lag = |r: f64, b: f64| s * r / (s + b);
        match (c, u) {
            (Coefficient::Cl, LagInput::Alpha) => wake + s * std::f64::consts::PI + 7.2,
            (Coefficient::Cl, LagInput::Q) => wake + s * 1.57 + 7.6,
            (Coefficient::Cd, LagInput::Alpha) => {
                s * 0.01 + lag(0.02, 0.2) + lag(-0.01, 1.1) + 0.05
            }
            (Coefficient::Cd, LagInput::Q) => lag(0.005, 0.3) + lag(0.003, 2.0) + 0.02,
            (Coefficient::Cm, LagInput::Alpha) => {
                s * -0.8 + s * s * 0.1 + lag(0.3, 0.1) + lag(-0.2, 0.9) - 0.02
            }
            (Coefficient::Cm, LagInput::Q) => s * -0.6 + lag(0.25, 0.15) + lag(0.1, 0.6) - 0.9,
        }
    }

    /// Writes a frequency-response run folder of [`fixture_function`]: 32 reduced frequencies
    /// from 0.005 to 1.5 and the steady row `k = 0`, with an extra column the builder ignores.
    pub(crate) fn write_fixture(dir: &Path) {
        let mut header = vec!["k".to_owned(), "cl_amplitude".to_owned()];
        for c in Coefficient::ALL {
            for u in LagInput::ALL {
                for part in ["re", "im"] {
                    header.push(format!("h_{}_{}_{part}", u.name(), c.name()));
                }
            }
        }
        let mut text = header.join(",") + "\n";
        let ks = std::iter::once(0.0)
            .chain((0..32).map(|i| 0.005 * (1.5f64 / 0.005).powf(i as f64 / 31.0)));
        for k in ks {
            let mut row = vec![format!("{k}"), "1.0".to_owned()];
            for c in Coefficient::ALL {
                for u in LagInput::ALL {
                    let h = fixture_function(c, u, Complex::new(0.0, k));
                    row.push(format!("{}", h.re));
                    row.push(format!("{}", h.im));
                }
            }
            text += &(row.join(",") + "\n");
        }
        std::fs::write(dir.join(FREQUENCY_RESPONSE_CSV), text).unwrap();
        let steady = |c, u| fixture_function(c, u, Complex::new(0.0, 0.0)).re;
        let summary = serde_json::json!({
            "case": "fixture_frequency", "mach": 0.5, "alpha_deg": 5.0, "ni": 64, "nj": 32,
            "cl": 0.58, "cd": 0.002, "cm": 0.004,
            "cl_alpha": steady(Coefficient::Cl, LagInput::Alpha),
            "cd_alpha": steady(Coefficient::Cd, LagInput::Alpha),
            "cm_alpha": steady(Coefficient::Cm, LagInput::Alpha),
            "cl_q": steady(Coefficient::Cl, LagInput::Q),
            "cd_q": steady(Coefficient::Cd, LagInput::Q),
            "cm_q": steady(Coefficient::Cm, LagInput::Q),
            "frequency_response": [], "wall_seconds": 1.0,
        });
        std::fs::write(dir.join("summary.json"), summary.to_string()).unwrap();
    }

    /// A frequency-response folder gives the lag model: `a0` is the summary's steady
    /// derivative exactly, the rational functions' roots come back to 1e-8, the wake
    /// function is fitted within the tolerance, the Taylor derivatives are the fit's series,
    /// and the model file reads back the same.
    #[test]
    fn lag_model_is_built_from_a_frequency_response_run() {
        let dir = tempfile::tempdir().unwrap();
        write_fixture(dir.path());
        let options = BuildOptions {
            pivot: Some([0.25, 0.0]),
            ..BuildOptions::default()
        };
        let m = ModelFile::from_run_dir(dir.path(), &options, &FitSettings::default()).unwrap();
        let lag = m.lag.as_ref().unwrap();
        let [lo, hi] = lag.k_range;
        assert!(
            (lo - 0.005).abs() < 1e-15 && (hi - 1.5).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert_eq!(m.validity.reduced_frequency_range, Some(lag.k_range));
        for c in Coefficient::ALL {
            for u in LagInput::ALL {
                let f = lag.coefficient(c).input_of(u);
                let steady = fixture_function(c, u, Complex::new(0.0, 0.0)).re;
                assert_eq!(f.a0.to_bits(), steady.to_bits(), "{c:?} {u:?}");
                assert!(f.fit_error <= 1e-3, "{c:?} {u:?}: {f:?}");
                println!(
                    "{c:?} {u:?}: {} roots, fit error {:.2e}",
                    f.poles.len(),
                    f.fit_error
                );
            }
        }
        let cm = &lag.cm.alpha;
        assert_eq!(cm.poles.len(), 2, "{cm:?}");
        assert!((cm.poles[0] / 0.1 - 1.0).abs() < 1e-8 && (cm.poles[1] / 0.9 - 1.0).abs() < 1e-8);
        assert!((cm.residues[0] / 0.3 - 1.0).abs() < 1e-8, "{cm:?}");
        assert_eq!(lag.cl.q.a2, 0.0);
        let d = m.lag_model().unwrap().quasi_steady_derivatives();
        assert_eq!(m.derivatives, d);
        assert_eq!((m.reference.cl, m.reference.alpha_deg), (0.58, 5.0));
        let path = dir.path().join("m.toml");
        m.save(&path).unwrap();
        assert_eq!(ModelFile::load(&path).unwrap(), m);
    }

    /// A missing column, a bad number and a summary without a steady derivative are named.
    #[test]
    fn bad_frequency_response_names_the_file_and_the_key() {
        let dir = tempfile::tempdir().unwrap();
        write_fixture(dir.path());
        let options = BuildOptions {
            pivot: Some([0.25, 0.0]),
            ..BuildOptions::default()
        };
        let build = || ModelFile::from_run_dir(dir.path(), &options, &FitSettings::default());
        let csv_path = dir.path().join(FREQUENCY_RESPONSE_CSV);
        let text = std::fs::read_to_string(&csv_path).unwrap();
        std::fs::write(&csv_path, text.replace("h_q_cm_im", "h_q_cm_imag")).unwrap();
        let e = build().unwrap_err().to_string();
        assert!(
            e.contains("frequency_response.csv: missing `h_q_cm_im`"),
            "{e}"
        );
        let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
        lines[3] = lines[3].replacen(",1.0,", ",1.0,NaN,", 1);
        lines[3] = lines[3].rsplit_once(',').unwrap().0.to_owned();
        std::fs::write(&csv_path, lines.join("\n")).unwrap();
        let e = build().unwrap_err().to_string();
        assert!(e.contains("`h_alpha_cl_re (data row 3)` = \"NaN\""), "{e}");
        std::fs::write(&csv_path, &text).unwrap();
        let summary = dir.path().join("summary.json");
        let json = std::fs::read_to_string(&summary).unwrap();
        std::fs::write(&summary, json.replace("\"cm_q\"", "\"cm_qq\"")).unwrap();
        let e = build().unwrap_err().to_string();
        assert!(
            e.contains("summary.json:1:") && e.contains("missing field `cm_q`"),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1);
    }
}
