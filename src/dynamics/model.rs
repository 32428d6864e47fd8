//! Rigid-body model files (`models/*.toml`): a free-to-pitch rig in solver units, or a
//! pitch-plunge typical section in its classical non-dimensional parameters; read, validated
//! and turned into the [`Section`] the plants integrate.
//!
//! A file names its kind with `kind = "free_pitch"` or `kind = "pitch_plunge"`; unknown keys
//! are rejected. Errors name the file, the key and what is allowed.

use crate::kinematics::{MAX_REDUCED_FREQUENCY, MIN_MACH, MIN_REDUCED_FREQUENCY};
use crate::output::toml_float;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::section::{Plunge, Section};

/// A free-to-pitch wind-tunnel rig: the section turns about a fixed pivot against a torsional
/// spring and damper. Solver units (`rho_inf = 1`, `a_inf = 1`, `c = 1`, per unit span): the
/// undamped wind-off frequency is `omega = sqrt(stiffness / inertia)` rad per `c / a_inf`, the
/// reduced frequency at Mach `M` is `k = omega c / (2 M)`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreePitchRig {
    /// Free text: what the rig is and where its numbers come from (optional).
    #[serde(default)]
    pub description: String,
    /// Pitch inertia about the pivot, `rho_inf c^4` per unit span (required), from 1e-3 to
    /// 1e6.
    pub inertia: f64,
    /// Torsional spring stiffness, `rho_inf a_inf^2 c^2` per radian per unit span (required),
    /// such that the wind-off frequency `sqrt(stiffness / inertia)` lies in [2e-4, 20] rad per
    /// `c / a_inf` (a reduced frequency of 0.001 to 10 at M 0.1 to 1).
    pub stiffness: f64,
    /// Structural damping ratio `zeta = C / (2 sqrt(K I))` of the wind-off rig (default 0),
    /// in [0, 1].
    #[serde(default)]
    pub damping_ratio: f64,
    /// Pivot in chords from the leading edge (default the quarter chord `[0.25, 0.0]`).
    #[serde(default = "quarter_chord")]
    pub pivot: [f64; 2],
    /// Angle at which the spring is relaxed, degrees (default 0), `|angle| < 30`: the mean
    /// angle of attack of a free oscillation, less the aerodynamic moment's deflection.
    #[serde(default)]
    pub rest_angle_deg: f64,
    /// Angular stops `[min, max]` in degrees (optional), `min < rest_angle_deg < max`.
    pub stops_deg: Option<[f64; 2]>,
}

fn quarter_chord() -> [f64; 2] {
    [0.25, 0.0]
}

/// The classical pitch-plunge typical section (Bisplinghoff, Ashley and Halfman; Fung),
/// semi-chord `b = c / 2`, with the elastic axis at `a b` aft of mid-chord, that is at
/// `x = (1 + a) / 2` chords from the leading edge. Dimensional values in solver units follow
/// from the flight speed `V` (the Mach number):
///
/// ```text
/// m = mu pi rho b^2,  S = m x_alpha b,  I_alpha = m r_alpha^2 b^2,
/// omega_alpha = V / (b U*),  omega_h = (omega_h / omega_alpha) omega_alpha,
/// K_alpha = I_alpha omega_alpha^2,  K_h = m omega_h^2,
/// C_alpha = 2 zeta_alpha I_alpha omega_alpha,  C_h = 2 zeta_h m omega_h.
/// ```
///
/// Plunge `h` is positive **up** in this crate (the classical texts take it down).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TypicalSection {
    /// Free text: what the section is and where its numbers come from (optional).
    #[serde(default)]
    pub description: String,
    /// Mass ratio `mu = m / (pi rho b^2)` (required), from 0.1 to 1e5.
    pub mass_ratio: f64,
    /// Static unbalance `x_alpha`: centre of gravity aft of the elastic axis, semi-chords
    /// (required), finite, `|x_alpha| < r_alpha`.
    pub static_unbalance: f64,
    /// Radius of gyration about the elastic axis `r_alpha`, semi-chords (required), from 1e-3
    /// to 10.
    pub radius_of_gyration: f64,
    /// Elastic-axis position `a`, semi-chords aft of mid-chord (required), `-1 <= a <= 1`.
    pub elastic_axis: f64,
    /// Frequency ratio `omega_h / omega_alpha` of the uncoupled wind-off frequencies
    /// (required), such that the plunge mode's reduced frequency `frequency_ratio / U*` lies
    /// in [0.001, 10].
    pub frequency_ratio: f64,
    /// Reduced velocity `U* = V / (b omega_alpha)` (required), from 0.1 to 1000: the pitch
    /// mode's reduced frequency `1 / U*` in [0.001, 10].
    pub reduced_velocity: f64,
    /// Structural damping ratio of the plunge spring `zeta_h` (default 0), in [0, 1].
    #[serde(default)]
    pub damping_ratio_plunge: f64,
    /// Structural damping ratio of the pitch spring `zeta_alpha` (default 0), in [0, 1].
    #[serde(default)]
    pub damping_ratio_pitch: f64,
    /// Angle at which the pitch spring is relaxed, degrees (default 0), `|angle| < 30`.
    #[serde(default)]
    pub rest_angle_deg: f64,
}

/// A rigid-body model file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RigidBodyModel {
    /// `kind = "free_pitch"`.
    FreePitch(FreePitchRig),
    /// `kind = "pitch_plunge"`.
    PitchPlunge(TypicalSection),
}

/// A model file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{}: cannot read the rigid-body model: {source}", path.display())]
    Read {
        /// The model file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Not valid TOML, an unknown or missing key, a wrong type, an unknown kind.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The model file.
        path: PathBuf,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A value outside its allowed range.
    #[error("{}: {key} = {value}: {allowed}", path.display())]
    Invalid {
        /// The model file.
        path: PathBuf,
        /// The key.
        key: &'static str,
        /// The value as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
}

impl RigidBodyModel {
    /// Reads and validates the model file at `path`.
    pub fn from_file(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates model `text`; `path` is named in errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ModelError> {
        let model: Self = toml::from_str(text).map_err(|e: toml::de::Error| ModelError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
        model
            .validate()
            .map_err(|(key, value, allowed)| ModelError::Invalid {
                path: path.to_path_buf(),
                key,
                value: toml_float(value),
                allowed,
            })?;
        Ok(model)
    }

    /// The kind as written in a file.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::FreePitch(_) => "free_pitch",
            Self::PitchPlunge(_) => "pitch_plunge",
        }
    }

    /// The section in solver units at flight speed `v` (the Mach number; the typical
    /// section's frequencies follow from its reduced velocity at that speed).
    pub fn section(&self, v: f64) -> Section {
        match self {
            Self::FreePitch(rig) => Section {
                pivot: rig.pivot,
                inertia: rig.inertia,
                pitch_stiffness: rig.stiffness,
                pitch_damping: 2.0 * rig.damping_ratio * (rig.stiffness * rig.inertia).sqrt(),
                rest_angle: rig.rest_angle_deg.to_radians(),
                plunge: None,
                stops: rig
                    .stops_deg
                    .map(|[low, high]| [low.to_radians(), high.to_radians()]),
            },
            Self::PitchPlunge(ts) => {
                let b = 0.5;
                let mass = ts.mass_ratio * PI * b * b;
                let inertia = mass * (ts.radius_of_gyration * b).powi(2);
                let omega_alpha = v / (b * ts.reduced_velocity);
                let omega_h = ts.frequency_ratio * omega_alpha;
                Section {
                    pivot: [0.5 * (1.0 + ts.elastic_axis), 0.0],
                    inertia,
                    pitch_stiffness: inertia * omega_alpha * omega_alpha,
                    pitch_damping: 2.0 * ts.damping_ratio_pitch * inertia * omega_alpha,
                    rest_angle: ts.rest_angle_deg.to_radians(),
                    plunge: Some(Plunge {
                        mass,
                        static_moment: mass * ts.static_unbalance * b,
                        stiffness: mass * omega_h * omega_h,
                        damping: 2.0 * ts.damping_ratio_plunge * mass * omega_h,
                    }),
                    stops: None,
                }
            }
        }
    }

    /// The first violated range: key, value, what is allowed.
    fn validate(&self) -> Result<(), (&'static str, f64, String)> {
        match self {
            Self::FreePitch(rig) => {
                within(
                    "inertia",
                    rig.inertia,
                    INERTIA,
                    "the pitch inertia about the pivot (rho c^4 per unit span)",
                )?;
                positive(
                    "stiffness",
                    rig.stiffness,
                    "the torsional spring stiffness (rho a^2 c^2 per radian per unit span)",
                )?;
                let [lo, hi] = WIND_OFF_FREQUENCY.map(|omega| omega * omega * rig.inertia);
                check(
                    "stiffness",
                    rig.stiffness,
                    (lo..=hi).contains(&rig.stiffness),
                    &format!(
                        "the wind-off frequency sqrt(stiffness / inertia) must lie in [{}, {}] \
                         rad per c / a_inf (a reduced frequency in [{}, {}] at M 0.1 to 1, as \
                         motion.k), so with inertia = {} the stiffness must lie in [{}, {}]",
                        toml_float(WIND_OFF_FREQUENCY[0]),
                        toml_float(WIND_OFF_FREQUENCY[1]),
                        toml_float(MIN_REDUCED_FREQUENCY),
                        toml_float(MAX_REDUCED_FREQUENCY),
                        toml_float(rig.inertia),
                        toml_float(lo),
                        toml_float(hi)
                    ),
                )?;
                damping("damping_ratio", rig.damping_ratio)?;
                for x in rig.pivot {
                    check(
                        "pivot",
                        x,
                        true,
                        "the pivot coordinates (chords) must be finite",
                    )?;
                }
                rest_angle(rig.rest_angle_deg)?;
                if let Some([low, high]) = rig.stops_deg {
                    check(
                        "stops_deg",
                        low,
                        low < rig.rest_angle_deg,
                        &format!(
                            "the lower stop must lie below the rest angle {} deg",
                            rig.rest_angle_deg
                        ),
                    )?;
                    check(
                        "stops_deg",
                        high,
                        high > rig.rest_angle_deg,
                        &format!(
                            "the upper stop must lie above the rest angle {} deg",
                            rig.rest_angle_deg
                        ),
                    )?;
                }
                Ok(())
            }
            Self::PitchPlunge(ts) => {
                within(
                    "mass_ratio",
                    ts.mass_ratio,
                    MASS_RATIO,
                    "the mass ratio m / (pi rho b^2)",
                )?;
                within(
                    "radius_of_gyration",
                    ts.radius_of_gyration,
                    RADIUS_OF_GYRATION,
                    "the radius of gyration about the elastic axis (semi-chords)",
                )?;
                check(
                    "static_unbalance",
                    ts.static_unbalance,
                    ts.static_unbalance.abs() < ts.radius_of_gyration,
                    &format!(
                        "the static unbalance x_alpha (semi-chords) must satisfy |x_alpha| < \
                         r_alpha = {}, so that the inertia about the centre of gravity is \
                         positive",
                        ts.radius_of_gyration
                    ),
                )?;
                check(
                    "elastic_axis",
                    ts.elastic_axis,
                    (-1.0..=1.0).contains(&ts.elastic_axis),
                    "the elastic-axis position a (semi-chords aft of mid-chord) must lie in \
                     [-1, 1], on the chord",
                )?;
                // The pitch mode's reduced frequency is omega_alpha b / V = 1 / U*.
                within(
                    "reduced_velocity",
                    ts.reduced_velocity,
                    [1.0 / MAX_REDUCED_FREQUENCY, 1.0 / MIN_REDUCED_FREQUENCY],
                    "the reduced velocity V / (b omega_alpha), one over the pitch mode's \
                     reduced frequency (as motion.k),",
                )?;
                positive(
                    "frequency_ratio",
                    ts.frequency_ratio,
                    "the frequency ratio omega_h / omega_alpha",
                )?;
                let k_plunge = ts.frequency_ratio / ts.reduced_velocity;
                check(
                    "frequency_ratio",
                    ts.frequency_ratio,
                    (MIN_REDUCED_FREQUENCY..=MAX_REDUCED_FREQUENCY).contains(&k_plunge),
                    &format!(
                        "the plunge mode's reduced frequency omega_h b / V = frequency_ratio / \
                         reduced_velocity must lie in [{}, {}] (as motion.k), so with \
                         reduced_velocity = {} the ratio must lie in [{}, {}]",
                        toml_float(MIN_REDUCED_FREQUENCY),
                        toml_float(MAX_REDUCED_FREQUENCY),
                        toml_float(ts.reduced_velocity),
                        toml_float(MIN_REDUCED_FREQUENCY * ts.reduced_velocity),
                        toml_float(MAX_REDUCED_FREQUENCY * ts.reduced_velocity)
                    ),
                )?;
                damping("damping_ratio_plunge", ts.damping_ratio_plunge)?;
                damping("damping_ratio_pitch", ts.damping_ratio_pitch)?;
                rest_angle(ts.rest_angle_deg)
            }
        }
    }
}

/// `inertia` of a free-to-pitch rig, `rho c^4` per unit span: a typical section's
/// `mu pi r_alpha^2 / 16` spans 0.01 to a few thousand; lighter rigs make the coupled
/// equations stiff, and heavier ones do not respond to the air.
const INERTIA: [f64; 2] = [1e-3, 1e6];

/// The wind-off frequencies, rad per `c / a_inf`, of a reduced frequency in
/// [`MIN_REDUCED_FREQUENCY`, `MAX_REDUCED_FREQUENCY`] at a Mach number from 0.1 to 1:
/// `omega = 2 M k`.
const WIND_OFF_FREQUENCY: [f64; 2] = [
    2.0 * MIN_MACH * MIN_REDUCED_FREQUENCY,
    2.0 * MAX_REDUCED_FREQUENCY,
];

/// `mass_ratio` of a typical section: wings lie between about 5 and a few thousand; lighter
/// sections make the coupled equations stiff, and heavier ones do not respond to the air.
const MASS_RATIO: [f64; 2] = [0.1, 1e5];

/// `radius_of_gyration`, semi-chords: the section's mass lies on or near its chord.
const RADIUS_OF_GYRATION: [f64; 2] = [1e-3, 10.0];

/// Most structural damping a model may have: critical damping; structures have a few percent.
const MAX_DAMPING_RATIO: f64 = 1.0;

type Violation = (&'static str, f64, String);

fn check(key: &'static str, value: f64, in_range: bool, allowed: &str) -> Result<(), Violation> {
    if value.is_finite() && in_range {
        Ok(())
    } else if value.is_finite() {
        Err((key, value, allowed.to_owned()))
    } else {
        Err((key, value, format!("not a finite number; {allowed}")))
    }
}

fn positive(key: &'static str, value: f64, what: &str) -> Result<(), Violation> {
    check(key, value, value > 0.0, &format!("{what} must be > 0"))
}

fn within(key: &'static str, value: f64, [lo, hi]: [f64; 2], what: &str) -> Result<(), Violation> {
    check(
        key,
        value,
        (lo..=hi).contains(&value),
        &format!(
            "{what} must lie in [{}, {}]",
            toml_float(lo),
            toml_float(hi)
        ),
    )
}

fn damping(key: &'static str, value: f64) -> Result<(), Violation> {
    check(
        key,
        value,
        (0.0..=MAX_DAMPING_RATIO).contains(&value),
        "the structural damping ratio must lie in [0, 1]: at most critical damping",
    )
}

fn rest_angle(value: f64) -> Result<(), Violation> {
    check(
        "rest_angle_deg",
        value,
        value.abs() < 30.0,
        "the spring's rest angle must lie in (-30, 30) degrees",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const RIG: &str = "kind = \"free_pitch\"\ninertia = 40.0\nstiffness = 0.169\n\
                       rest_angle_deg = 5.0\nstops_deg = [-5.0, 15.0]\n";

    fn parse(text: &str) -> Result<RigidBodyModel, ModelError> {
        RigidBodyModel::from_toml_str(text, Path::new("rig.toml"))
    }

    #[test]
    fn free_pitch_rig_gives_its_wind_off_frequency() {
        let section = parse(RIG).unwrap().section(0.5);
        let omega = section.wind_off_frequencies()[0];
        assert!((omega - (0.169f64 / 40.0).sqrt()).abs() < 1e-15);
        assert_eq!(section.pitch_damping, 0.0);
        assert_eq!(section.pivot, [0.25, 0.0]);
    }

    /// The classical parameters reproduce the uncoupled frequencies: with zero static
    /// unbalance the two modes are pure plunge and pure pitch.
    #[test]
    fn typical_section_without_unbalance_has_the_uncoupled_frequencies() {
        let text = "kind = \"pitch_plunge\"\nmass_ratio = 100.0\nstatic_unbalance = 0.0\n\
                    radius_of_gyration = 0.5\nelastic_axis = -0.5\nfrequency_ratio = 0.5\n\
                    reduced_velocity = 3.0\n";
        let section = parse(text).unwrap().section(0.5);
        let omega_alpha = 0.5 / (0.5 * 3.0);
        let w = section.wind_off_frequencies();
        assert!((w[0] - 0.5 * omega_alpha).abs() < 1e-14, "{w:?}");
        assert!((w[1] - omega_alpha).abs() < 1e-14, "{w:?}");
        assert_eq!(section.pivot, [0.25, 0.0]);
    }

    #[test]
    fn bad_values_name_the_file_and_the_key() {
        for (text, key) in [
            (
                RIG.replace("inertia = 40.0", "inertia = 0.0"),
                "inertia = 0",
            ),
            (
                RIG.replace("stiffness = 0.169", "stiffness = -1.0"),
                "stiffness = -1",
            ),
            (format!("{RIG}damping_ratio = nan\n"), "damping_ratio = nan"),
            (RIG.replace("[-5.0, 15.0]", "[6.0, 15.0]"), "stops_deg = 6"),
        ] {
            let e = parse(&text).unwrap_err().to_string();
            assert!(e.starts_with("rig.toml: ") && e.contains(key), "{e}");
        }
        let e = parse(&format!("{RIG}mass = 1.0\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("rig.toml") && e.contains("mass"), "{e}");
    }
}
