//! The reduced-order aerodynamic model (docs/design.md section 6): Cl, Cd and Cm linear in the five
//! motion parameters about a reference state,
//!
//! ```text
//! C = C_ref + sum_g C_g (g^ - g^_ref),   g^ in (alpha, alpha_dot^, alpha_ddot^, q^, q_dot^)
//! ```
//!
//! with the derivatives `C_g` per radian and per non-dimensional rate (docs/design.md section 3,
//! chord 1): `alpha_dot^ = alpha_dot c / (2V)`, `q^ = q c / (2V)`,
//! `alpha_ddot^ = alpha_ddot (c / (2V))^2`, `q_dot^ = q_dot (c / (2V))^2`.
//!
//! The coefficients are constant (from a [`ModelFile`]) or replaced while a run goes on
//! ([`Rom::update`]), for example by the live derivatives of a coupled CFD run.
//!
//! Module map: [`fit`] (rational fit of a sampled transfer function), [`lag`] (the unsteady
//! model with aerodynamic lag states), [`free_pitch_ode`] (the lag model and a free-to-pitch
//! rig as one ODE), [`model_file`] (TOML files with provenance and
//! validity), [`build`] (a model file from a run's output folder), [`monitor`] (the live check
//! against the CFD), [`stability`] (eigenvalues of a section flying with the model, flutter
//! sweep).

pub mod build;
pub mod fit;
pub mod free_pitch_ode;
pub mod lag;
pub mod model_file;
pub mod monitor;
pub mod stability;

pub use build::{BuildOptions, FREQUENCY_RESPONSE_CSV, FrequencyResponseSummary, StaticPoint};
pub use fit::{FitReport, FitSettings, FrequencySample, RationalFunction};
pub use free_pitch_ode::FreePitchLagOde;
pub use lag::{LagInput, LagModel, LagRom, LagState};
pub use model_file::{
    LagCoefficient, LagFunction, LagSection, ModelError, ModelFile, Provenance, StaticCurve,
    Validity,
};
pub use monitor::{MonitorSample, MonitorSummary, Monitored, Observed, RomMonitor};
pub use stability::{
    FlutterPoint, FlutterSweep, LinearMode, LinearStability, flutter_sweep, linear_stability,
    linear_stability_lag,
};

use crate::aero_model::{AeroError, AeroLoads, AeroModel};
use crate::dynamics::Section;
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::sensitivity::{
    Coefficient, Parameter, StabilityDerivatives, non_dimensional_parameters,
};

/// Which reduced-order model of a model file is flown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RomKind {
    /// `"taylor"`: `C = C_ref + sum_g C_g (g^ - g^_ref)`, quasi-steady.
    Taylor,
    /// `"lag"`: the rational transfer functions with aerodynamic lag states.
    Lag,
}

/// The state the linear model is taken about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceState {
    /// `[alpha_ref (rad), alpha_dot^_ref, alpha_ddot^_ref, q^_ref, q_dot^_ref]`, indexed by
    /// [`Parameter::index`]; the rates are non-dimensional and usually 0.
    pub parameters: [f64; 5],
    /// `Cl, Cd, Cm` (about the pivot) at the reference state.
    pub coefficients: ForceCoefficients<f64>,
}

/// The linear reduced-order model: `C = C_ref + sum_g C_g (g^ - g^_ref)` for Cl, Cd and Cm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rom {
    reference: ReferenceState,
    derivatives: StabilityDerivatives,
}

impl Rom {
    /// The model about `reference` with the derivatives `derivatives` (per radian and per
    /// non-dimensional rate).
    #[must_use]
    pub fn new(reference: ReferenceState, derivatives: StabilityDerivatives) -> Self {
        Self {
            reference,
            derivatives,
        }
    }

    /// The model of a model file: its reference state and its fifteen derivatives.
    #[must_use]
    pub fn from_model_file(model: &ModelFile) -> Self {
        Self::new(model.reference_state(), model.derivatives)
    }

    /// Replaces the reference state and the derivatives, for example with the live ones of a
    /// running CFD: the next [`step`](AeroModel::step) uses them.
    pub fn update(&mut self, reference: ReferenceState, derivatives: &StabilityDerivatives) {
        self.reference = reference;
        self.derivatives = *derivatives;
    }

    /// The reference state.
    pub fn reference(&self) -> &ReferenceState {
        &self.reference
    }

    /// The derivatives.
    pub fn derivatives(&self) -> &StabilityDerivatives {
        &self.derivatives
    }

    /// `C = C_ref + sum_g C_g (g^ - g^_ref)` for Cl, Cd and Cm at the kinematics `kin`; the
    /// speed `kin.v` must be positive and finite (it makes the rates non-dimensional).
    pub fn coefficients(&self, kin: &Kinematics) -> Result<ForceCoefficients<f64>, AeroError> {
        positive_speed(kin)?;
        let g = non_dimensional_parameters(kin);
        let linear = |c: Coefficient, c_ref: f64| {
            Parameter::ALL.iter().fold(c_ref, |sum, &p| {
                let i = p.index();
                sum + self.derivatives.get(c, p) * (g[i] - self.reference.parameters[i])
            })
        };
        let r = &self.reference.coefficients;
        Ok(ForceCoefficients {
            cl: linear(Coefficient::Cl, r.cl),
            cd: linear(Coefficient::Cd, r.cd),
            cm: linear(Coefficient::Cm, r.cm),
        })
    }
}

impl AeroModel for Rom {
    /// The loads at `kin` ([`Rom::coefficients`]) and the model's own derivatives. The model is
    /// algebraic, it has no state to advance: `dt` is ignored, and the loads depend on the
    /// kinematics of this instant only.
    fn step(&mut self, kin: &Kinematics, _dt: f64) -> Result<AeroLoads, AeroError> {
        Ok(AeroLoads {
            coefficients: self.coefficients(kin)?,
            derivatives: Some(self.derivatives),
        })
    }

    /// Nothing to undo: the next step depends on its own kinematics only.
    fn undo_step(&mut self) -> Result<(), AeroError> {
        Ok(())
    }
}

/// The speed a reduced-order model needs to make the rates non-dimensional: positive and
/// finite.
fn positive_speed(kin: &Kinematics) -> Result<(), AeroError> {
    if kin.v.is_finite() && kin.v > 0.0 {
        Ok(())
    } else {
        Err(AeroError::Input(format!(
            "the reduced-order model needs a positive, finite speed, got V = {}",
            kin.v
        )))
    }
}

/// The reduced-order model a model file is flown as: the quasi-steady Taylor model, or the
/// lag model with its states.
#[derive(Debug, Clone, PartialEq)]
pub enum ReducedModel {
    /// [`Rom`].
    Taylor(Rom),
    /// [`LagRom`].
    Lag(Box<LagRom>),
}

impl ReducedModel {
    /// The model of `model` (file `origin`) of kind `kind`, default the lag model where the
    /// file has a `[lag]` table, else the Taylor model; the lag model starts at rest at the
    /// kinematics `kin`. Asking for the lag model of a file without one is an error naming
    /// the file and the key.
    pub fn from_model_file(
        model: &ModelFile,
        kind: Option<RomKind>,
        kin: &Kinematics,
        origin: &str,
    ) -> Result<Self, ModelError> {
        match (kind, model.lag_model()) {
            (Some(RomKind::Taylor), _) | (None, None) => {
                Ok(Self::Taylor(Rom::from_model_file(model)))
            }
            (_, Some(lag)) => Ok(Self::Lag(Box::new(LagRom::at_rest(lag, kin)))),
            (Some(RomKind::Lag), None) => Err(ModelError::MissingKey {
                origin: origin.to_owned(),
                key: "lag".to_owned(),
                hint: " (dynamics.rom_kind = \"lag\" needs a model built from a frequency \
                       response)"
                    .to_owned(),
            }),
        }
    }

    /// `taylor` or `lag`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Taylor(_) => "taylor",
            Self::Lag(_) => "lag",
        }
    }

    /// The eigenvalues of `section` flying with this model at speed `v`
    /// ([`linear_stability`] or [`linear_stability_lag`]).
    pub fn linear_stability(
        &self,
        section: &Section,
        v: f64,
    ) -> Result<LinearStability, stability::StabilityError> {
        match self {
            Self::Taylor(rom) => linear_stability(section, rom, v),
            Self::Lag(lag) => linear_stability_lag(section, lag.model(), v),
        }
    }
}

impl AeroModel for ReducedModel {
    fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<AeroLoads, AeroError> {
        match self {
            Self::Taylor(rom) => rom.step(kin, dt),
            Self::Lag(lag) => lag.step(kin, dt),
        }
    }

    fn undo_step(&mut self) -> Result<(), AeroError> {
        match self {
            Self::Taylor(rom) => rom.undo_step(),
            Self::Lag(lag) => lag.undo_step(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinematics(v: f64) -> Kinematics {
        Kinematics {
            v,
            v_dot: 0.0,
            alpha: 0.1,
            alpha_dot: 0.02,
            alpha_ddot: -0.003,
            q: 0.015,
            q_dot: 0.004,
        }
    }

    fn derivatives() -> StabilityDerivatives {
        StabilityDerivatives {
            cl: [7.1, 3.2, 1.3, 6.4, 1.6],
            cd: [0.05, -0.01, 0.002, 0.03, 0.001],
            cm: [-0.02, -0.8, -0.1, -0.7, -0.6],
        }
    }

    fn reference() -> ReferenceState {
        ReferenceState {
            parameters: [0.05, 0.0, 0.0, 0.0, 0.0],
            coefficients: ForceCoefficients {
                cl: 0.4,
                cd: 0.001,
                cm: -0.01,
            },
        }
    }

    /// Each derivative alone moves its coefficient by `C_g (g^ - g^_ref)` and nothing else:
    /// the response is exactly linear and separable, term by term written out.
    #[test]
    fn response_is_linear_in_each_parameter() {
        let v = 0.5;
        let kin = kinematics(v);
        let g_hat = [
            kin.alpha,
            kin.alpha_dot / (2.0 * v),
            kin.alpha_ddot / (4.0 * v * v),
            kin.q / (2.0 * v),
            kin.q_dot / (4.0 * v * v),
        ];
        for p in Parameter::ALL {
            let i = p.index();
            let mut d = StabilityDerivatives::default();
            d.cl[i] = 2.5;
            d.cd[i] = -0.5;
            d.cm[i] = 0.75;
            let c = Rom::new(reference(), d).coefficients(&kin).unwrap();
            let dg = g_hat[i] - reference().parameters[i];
            assert!((c.cl - (0.4 + 2.5 * dg)).abs() < 1e-15, "{p:?}: {c:?}");
            assert!((c.cd - (0.001 - 0.5 * dg)).abs() < 1e-15, "{p:?}: {c:?}");
            assert!((c.cm - (-0.01 + 0.75 * dg)).abs() < 1e-15, "{p:?}: {c:?}");
        }
        // Doubling the distance from the reference doubles the change: linear, not affine in g.
        let rom = Rom::new(reference(), derivatives());
        let at = |s: f64| {
            let k = kinematics(v);
            let c = rom
                .coefficients(&Kinematics {
                    alpha: 0.05 + s * (k.alpha - 0.05),
                    alpha_dot: s * k.alpha_dot,
                    alpha_ddot: s * k.alpha_ddot,
                    q: s * k.q,
                    q_dot: s * k.q_dot,
                    ..k
                })
                .unwrap();
            c.cl - 0.4
        };
        assert!((at(2.0) - 2.0 * at(1.0)).abs() < 1e-14);
        assert!(at(1.0).abs() > 1e-3);
    }

    /// A derivative per `q^ = q c / (2V)` applied to the dimensional `q` gives
    /// `C_q q c / (2V)`: at half the speed the same `q` moves Cl twice as much; the second rates
    /// scale with `(c / (2V))^2`.
    #[test]
    fn rates_are_made_non_dimensional_with_the_speed() {
        let q = 0.02;
        let mut d = StabilityDerivatives::default();
        d.cl[Parameter::Q.index()] = 6.0;
        d.cm[Parameter::QDot.index()] = -0.6;
        let rom = Rom::new(
            ReferenceState {
                parameters: [0.0; 5],
                coefficients: ForceCoefficients::default(),
            },
            d,
        );
        for v in [0.5, 0.25] {
            let kin = Kinematics {
                q,
                q_dot: 0.01,
                ..Kinematics::steady(v, 0.0)
            };
            let c = rom.coefficients(&kin).unwrap();
            assert!((c.cl - 6.0 * q * 1.0 / (2.0 * v)).abs() < 1e-15, "{c:?}");
            assert!(
                (c.cm - (-0.6) * 0.01 / (2.0 * v).powi(2)).abs() < 1e-15,
                "{c:?}"
            );
        }
    }

    /// Derivatives in solver units converted by `StabilityDerivatives::from_solver_units` and
    /// applied by the model to dimensional rates give back `sum_g (dC/dg) (g - g_ref)`: the
    /// model and the derivative type agree on the scaling.
    #[test]
    fn model_is_consistent_with_the_derivative_scaling() {
        let v = 0.4;
        let per_solver_unit = (
            [7.0, 2.0, 0.5, 5.0, 0.3],
            [0.0; 5],
            [-0.1, -0.6, -0.2, -0.9, -0.4],
        );
        let d = StabilityDerivatives::from_solver_units(
            per_solver_unit.0,
            per_solver_unit.1,
            per_solver_unit.2,
            v,
        );
        let rom = Rom::new(
            ReferenceState {
                parameters: [0.0; 5],
                coefficients: ForceCoefficients::default(),
            },
            d,
        );
        let kin = kinematics(v);
        let g = [kin.alpha, kin.alpha_dot, kin.alpha_ddot, kin.q, kin.q_dot];
        let dimensional = |dc: [f64; 5]| (0..5).map(|i| dc[i] * g[i]).sum::<f64>();
        let c = rom.coefficients(&kin).unwrap();
        assert!(
            (c.cl - dimensional(per_solver_unit.0)).abs() < 1e-14,
            "{c:?}"
        );
        assert!(
            (c.cm - dimensional(per_solver_unit.2)).abs() < 1e-14,
            "{c:?}"
        );
    }

    /// `update` replaces the coefficients for the next step; `step` ignores `dt` and returns the
    /// model's derivatives with the loads.
    #[test]
    fn update_replaces_the_coefficients_live() {
        let mut rom = Rom::new(reference(), StabilityDerivatives::default());
        let kin = kinematics(0.5);
        let before = rom.step(&kin, 0.1).unwrap();
        assert_eq!(before.coefficients, reference().coefficients);
        let new_reference = ReferenceState {
            parameters: [0.1, 0.0, 0.0, 0.0, 0.0],
            coefficients: ForceCoefficients {
                cl: 0.8,
                cd: 0.002,
                cm: -0.02,
            },
        };
        rom.update(new_reference, &derivatives());
        let after = rom.step(&kin, 0.1).unwrap();
        assert_eq!(after.derivatives, Some(derivatives()));
        let expected = Rom::new(new_reference, derivatives())
            .coefficients(&kin)
            .unwrap();
        assert_eq!(after.coefficients, expected);
        assert_eq!(rom.step(&kin, 7.0).unwrap(), after, "dt is ignored");
        assert_ne!(after.coefficients, before.coefficients);
    }

    /// The rates are divided by the speed: a model asked for loads at rest fails clearly.
    #[test]
    fn zero_speed_is_an_error() {
        let mut rom = Rom::new(reference(), derivatives());
        let error = rom.step(&Kinematics::steady(0.0, 0.1), 0.1).unwrap_err();
        assert!(error.to_string().contains("V = 0"), "{error}");
    }
}
