//! The unsteady reduced-order model with aerodynamic lag states (DESIGN.md section 6.1).
//!
//! Each coefficient `C` (Cl, Cd, Cm) responds to two inputs, `u = alpha - alpha_ref` (with `q`
//! held: plunge) and `u = q^ = q c / (2V)` (with `alpha` held), through a rational transfer
//! function of the non-dimensional Laplace variable `s = (c / 2V) d/dt`
//! ([`RationalFunction`]):
//!
//! ```text
//! H_u(s) = a0 + a1 s + a2 s^2 + sum_j r_j s / (s + b_j).
//! ```
//!
//! In time, with `'` = `d/ds` and `s = 2 V t / c` the chords travelled (times 2), the lag term
//! `X_j = r_j s / (s + b_j) U` satisfies `(s + b_j) X_j = r_j s U`, that is one state each,
//!
//! ```text
//! x_j' = -b_j x_j + r_j u',        C = C_ref + sum_u [a0 u + a1 u' + a2 u'' + sum_j x_j],
//! ```
//!
//! with `alpha' = alpha_dot^`, `alpha'' = alpha_ddot^`, `(q^)' = q_dot^` from the kinematics;
//! the kinematics carry no `q_ddot`, so `a2` of the `q^` input must be 0. At rest (`u' = 0`
//! since ever) the states are 0 and the model gives the steady `C_ref + a0 u`.
//!
//! A model with a static curve ([`StaticCurve`](super::StaticCurve)) adds the static remainder
//! `N(u_e) = c2 u_e^2 + c3 u_e^3` of the effective angle `u_e = L_Cl / Cl_alpha`, where `L_Cl`
//! is the linear part of the lift above (everything after `C_ref`) and `Cl_alpha` its `a0` of
//! alpha: the angle of attack the lift says the section sees. At rest `u_e = alpha -
//! alpha_ref`, so the model passes through the steady points; in motion the shock that makes
//! the steady curve bend follows the lift, with its lag, not the geometric angle
//! (docs/rom.md, the static curve).
//!
//! Over a step of `ds = (V0 + V1) dt / c` the states are advanced exactly for a rate `u'`
//! going linearly from its value at the start to that at the end,
//! `x(ds) = e^{-z} x(0) + r ds [(phi1(z) - phi2(z)) u'_0 + phi2(z) u'_1]`, `z = b ds`,
//! `phi1 = (1 - e^{-z}) / z`, `phi2 = (z - 1 + e^{-z}) / z^2`: second order in the step for
//! any input, exact for a rate linear in time.

use serde::{Deserialize, Serialize};

use super::ReferenceState;
use super::fit::{RationalFunction, static_remainder};
use super::positive_speed;
use crate::aero_model::{AeroError, AeroLoads, AeroModel};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::sensitivity::{Coefficient, Parameter, StabilityDerivatives};

/// The two inputs of the lag model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LagInput {
    /// `u = alpha - alpha_ref`, radians, with `q` held (plunge).
    Alpha,
    /// `u = q^ = q c / (2V)`, with `alpha` held.
    Q,
}

impl LagInput {
    /// Both, in the order of the model's tables.
    pub const ALL: [LagInput; 2] = [LagInput::Alpha, LagInput::Q];

    /// The name in model files and output keys: `alpha`, `q`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Alpha => "alpha",
            Self::Q => "q",
        }
    }

    /// Position in [`LagInput::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The lag model's coefficients: a reference state and one rational function per coefficient
/// (Cl, Cd, Cm, in the order of [`Coefficient::ALL`]) and input ([`LagInput::ALL`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LagModel {
    /// The steady state the model is linear about (its rates are 0).
    pub reference: ReferenceState,
    /// `functions[c][u]`.
    pub functions: [[RationalFunction; 2]; 3],
    /// The static remainder `[c2, c3]` of each coefficient: `c2 u^2 + c3 u^3` with
    /// `u = alpha - alpha_ref` is added to the model (zeros: the linear model;
    /// [`StaticCurve`](super::StaticCurve)).
    pub static_remainder: [[f64; 2]; 3],
}

impl LagModel {
    /// The transfer function of coefficient `c` to input `u`.
    pub fn function(&self, c: Coefficient, u: LagInput) -> &RationalFunction {
        &self.functions[coefficient_index(c)][u.index()]
    }

    /// The Taylor model the lag model reduces to at low frequency (the series of each `H_u`
    /// at `s = 0`): `C_alpha = a0`, `C_alphadot = a1 + sum r_j / b_j`,
    /// `C_alphaddot = a2 - sum r_j / b_j^2` of `H_alpha`; `C_q = a0`,
    /// `C_qdot = a1 + sum r_j / b_j` of `H_q`.
    pub fn quasi_steady_derivatives(&self) -> StabilityDerivatives {
        let mut d = StabilityDerivatives::default();
        for (ci, row) in self.functions.iter().enumerate() {
            let [a, ad, add] = row[LagInput::Alpha.index()].taylor_coefficients();
            let [q, qd, _] = row[LagInput::Q.index()].taylor_coefficients();
            let values = [a, ad, add, q, qd];
            let target = match Coefficient::ALL[ci] {
                Coefficient::Cl => &mut d.cl,
                Coefficient::Cd => &mut d.cd,
                Coefficient::Cm => &mut d.cm,
            };
            *target = values;
        }
        d
    }

    /// The linear parts `L_C = sum_u [a0 u + a1 u' + a2 u'' + sum_j x_j]` of Cl, Cd and Cm
    /// at `inputs` ([`inputs`]) and the sums of the lag states `lags[c][u]`.
    pub(crate) fn linear_parts(&self, inputs: &[[f64; 3]; 2], lags: &[[f64; 2]; 3]) -> [f64; 3] {
        std::array::from_fn(|ci| {
            LagInput::ALL.iter().fold(0.0, |sum, &u| {
                let f = &self.functions[ci][u.index()];
                let [x, dx, ddx] = inputs[u.index()];
                sum + f.a0 * x + f.a1 * dx + f.a2 * ddx + lags[ci][u.index()]
            })
        })
    }

    /// The effective angle `u_e = L_Cl / Cl_alpha` of the linear parts `linear` (module
    /// docs); 0 for a model without a static curve.
    pub(crate) fn effective_angle(&self, linear: &[f64; 3]) -> f64 {
        if self.static_remainder == [[0.0; 2]; 3] {
            0.0
        } else {
            linear[0] / self.functions[0][LagInput::Alpha.index()].a0
        }
    }

    /// `C = C_ref + N(u_e) + L_C` of the linear parts `linear`.
    pub(crate) fn coefficients_of(&self, linear: &[f64; 3]) -> ForceCoefficients<f64> {
        let u_e = self.effective_angle(linear);
        let value = |ci: usize, c_ref: f64| {
            c_ref + static_remainder(self.static_remainder[ci], u_e) + linear[ci]
        };
        let r = &self.reference.coefficients;
        ForceCoefficients {
            cl: value(0, r.cl),
            cd: value(1, r.cd),
            cm: value(2, r.cm),
        }
    }

    /// The number of lag states, all coefficients and inputs.
    pub fn state_count(&self) -> usize {
        self.functions.iter().flatten().map(|f| f.poles.len()).sum()
    }
}

fn coefficient_index(c: Coefficient) -> usize {
    Coefficient::ALL
        .iter()
        .position(|&x| x == c)
        .expect("one of the three")
}

/// The inputs at one instant: `[u, u', u'']` of `alpha - alpha_ref` and `q^`, and the speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Inputs {
    v: f64,
    alpha: [f64; 3],
    q: [f64; 3],
}

/// The inputs `[u, u', u'']` of `alpha - alpha_ref` and of `q^` (in the order of
/// [`LagInput::ALL`]) at the kinematics `kin`, about `reference`.
pub(crate) fn inputs(kin: &Kinematics, reference: &ReferenceState) -> [[f64; 3]; 2] {
    let b = 1.0 / (2.0 * kin.v);
    let alpha_ref = reference.parameters[Parameter::Alpha.index()];
    let q_ref = reference.parameters[Parameter::Q.index()];
    [
        [
            kin.alpha - alpha_ref,
            kin.alpha_dot * b,
            kin.alpha_ddot * b * b,
        ],
        [kin.q * b - q_ref, kin.q_dot * b * b, 0.0],
    ]
}

impl Inputs {
    fn of(kin: &Kinematics, reference: &ReferenceState) -> Self {
        let [alpha, q] = inputs(kin, reference);
        Self { v: kin.v, alpha, q }
    }

    fn of_input(&self, u: LagInput) -> [f64; 3] {
        match u {
            LagInput::Alpha => self.alpha,
            LagInput::Q => self.q,
        }
    }
}

/// The lag states and the inputs at the instant they belong to: what a checkpoint or an FMU
/// state must carry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LagState {
    /// `states[c][u][j]`, in the order of the model's tables.
    states: [[Vec<f64>; 2]; 3],
    inputs: Inputs,
}

/// `phi1(z) = (1 - e^{-z}) / z` and `phi2(z) = (z - 1 + e^{-z}) / z^2`, by their series for
/// small `z` (the closed forms cancel there).
fn phi(z: f64) -> (f64, f64) {
    if z < 1e-2 {
        let phi1 = 1.0 - z / 2.0 * (1.0 - z / 3.0 * (1.0 - z / 4.0 * (1.0 - z / 5.0)));
        let phi2 = 0.5 - z / 6.0 * (1.0 - z / 4.0 * (1.0 - z / 5.0 * (1.0 - z / 6.0)));
        (phi1, phi2)
    } else {
        let e = (-z).exp_m1();
        (-e / z, (z + e) / (z * z))
    }
}

/// The lag model with its states, an [`AeroModel`].
#[derive(Debug, Clone, PartialEq)]
pub struct LagRom {
    model: LagModel,
    state: LagState,
    before_last_step: Option<LagState>,
    quasi_steady: StabilityDerivatives,
}

impl LagRom {
    /// The model at rest at the kinematics `kin` (its rates are taken as the inputs' rates of
    /// the start of the first step): every lag state 0, as after a steady history.
    pub fn at_rest(model: LagModel, kin: &Kinematics) -> Self {
        let states = std::array::from_fn(|c| {
            std::array::from_fn(|u| vec![0.0; model.functions[c][u].poles.len()])
        });
        let state = LagState {
            states,
            inputs: Inputs::of(kin, &model.reference),
        };
        let quasi_steady = model.quasi_steady_derivatives();
        Self {
            model,
            state,
            before_last_step: None,
            quasi_steady,
        }
    }

    /// The model.
    pub fn model(&self) -> &LagModel {
        &self.model
    }

    /// The states now.
    pub fn state(&self) -> &LagState {
        &self.state
    }

    /// Replaces the states (an FMU state restored); it must be one of this model (the same
    /// number of states per function), else an error.
    pub fn set_state(&mut self, state: LagState) -> Result<(), AeroError> {
        let fits = state
            .states
            .iter()
            .flatten()
            .zip(self.model.functions.iter().flatten());
        for (x, f) in fits {
            if x.len() != f.poles.len() {
                return Err(AeroError::StateMismatch {
                    saved: x.len(),
                    roots: f.poles.len(),
                });
            }
        }
        self.state = state;
        self.before_last_step = None;
        Ok(())
    }

    /// `C = C_ref + N(u_e) + L_C` at the current states and the inputs they belong to:
    /// `L_C = sum_u [a0 u + a1 u' + a2 u'' + sum_j x_j]` the linear part, `N` the static
    /// remainder of the angle `u_e = L_Cl / Cl_alpha` (module docs).
    pub fn coefficients(&self) -> ForceCoefficients<f64> {
        let inputs = &self.state.inputs;
        let lags = self
            .state
            .states
            .each_ref()
            .map(|row| row.each_ref().map(|x| x.iter().sum()));
        let linear = self.model.linear_parts(&[inputs.alpha, inputs.q], &lags);
        self.model.coefficients_of(&linear)
    }

    /// Advances the states by `dt` to the instant of the kinematics `kin` (module docs).
    fn advance(&mut self, kin: &Kinematics, dt: f64) -> Result<(), AeroError> {
        positive_speed(kin)?;
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(AeroError::Input(format!(
                "the lag model's step must be finite and >= 0, got dt = {dt}"
            )));
        }
        let start = self.state.inputs;
        let end = Inputs::of(kin, &self.model.reference);
        let ds = (start.v + end.v) * dt;
        for (ci, row) in self.state.states.iter_mut().enumerate() {
            for &u in &LagInput::ALL {
                let f = &self.model.functions[ci][u.index()];
                let (rate0, rate1) = (start.of_input(u)[1], end.of_input(u)[1]);
                for ((x, &b), &r) in row[u.index()].iter_mut().zip(&f.poles).zip(&f.residues) {
                    let z = b * ds;
                    let (phi1, phi2) = phi(z);
                    *x = (-z).exp() * *x + r * ds * ((phi1 - phi2) * rate0 + phi2 * rate1);
                }
            }
        }
        self.state.inputs = end;
        Ok(())
    }
}

impl AeroModel for LagRom {
    /// Advances the lag states over `dt` to the instant of `kin` and returns the loads there,
    /// with the model's quasi-steady derivatives ([`LagModel::quasi_steady_derivatives`]).
    fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<AeroLoads, AeroError> {
        let before = self.state.clone();
        self.advance(kin, dt)?;
        self.before_last_step = Some(before);
        Ok(AeroLoads {
            coefficients: self.coefficients(),
            derivatives: Some(self.quasi_steady),
        })
    }

    /// Back to the states before the last step (one level).
    fn undo_step(&mut self) -> Result<(), AeroError> {
        let Some(before) = self.before_last_step.take() else {
            return Err(AeroError::NoStepToUndo("the lag model"));
        };
        self.state = before;
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::Complex;

    /// A lag model with distinct functions for every coefficient and input (test values,
    /// not a physical result): roots spread over a decade and a half, residues of both signs.
    pub(crate) fn model() -> LagModel {
        let f = |a0: f64, a1: f64, a2: f64, poles: &[f64], residues: &[f64]| RationalFunction {
            a0,
            a1,
            a2,
            poles: poles.to_vec(),
            residues: residues.to_vec(),
        };
        LagModel {
            reference: ReferenceState {
                parameters: [0.087, 0.0, 0.0, 0.0, 0.0],
                coefficients: ForceCoefficients {
                    cl: 0.6,
                    cd: 0.002,
                    cm: 0.004,
                },
            },
            functions: [
                [
                    f(7.3, 3.1, -0.4, &[0.05, 0.3], &[-2.0, -1.1]),
                    f(7.7, 1.6, 0.0, &[0.08, 0.6], &[-1.5, 0.7]),
                ],
                [
                    f(0.05, 0.01, 0.0, &[0.2], &[-0.01]),
                    f(0.02, 0.0, 0.0, &[], &[]),
                ],
                [
                    f(0.03, -0.9, 0.2, &[0.1, 0.9], &[0.3, -0.2]),
                    f(-0.8, -0.6, 0.0, &[0.15], &[0.25]),
                ],
            ],
            static_remainder: [[0.0; 2]; 3],
        }
    }

    const V: f64 = 0.5;

    /// Kinematics of `u = amplitude sin(k s)`, `s = 2 V t`, on the input `input`, the other
    /// held at its reference.
    fn harmonic(input: LagInput, k: f64, amplitude: f64, t: f64) -> Kinematics {
        let w = 2.0 * V * k;
        let (sin, cos) = (w * t).sin_cos();
        let alpha_ref = model().reference.parameters[0];
        match input {
            LagInput::Alpha => Kinematics {
                v: V,
                v_dot: 0.0,
                alpha: alpha_ref + amplitude * sin,
                alpha_dot: amplitude * w * cos,
                alpha_ddot: -amplitude * w * w * sin,
                q: 0.0,
                q_dot: 0.0,
            },
            // q^ = q / (2V) = amplitude sin: q = 2 V amplitude sin.
            LagInput::Q => Kinematics {
                v: V,
                v_dot: 0.0,
                alpha: alpha_ref,
                alpha_dot: 0.0,
                alpha_ddot: 0.0,
                q: 2.0 * V * amplitude * sin,
                q_dot: 2.0 * V * amplitude * w * cos,
            },
        }
    }

    /// The largest difference over the last period between the model's `C - C_ref`, integrated
    /// from rest for long enough that the start has decayed, and the harmonic response
    /// `amplitude Im(H(i k) e^{i k s})` of each coefficient, relative to `amplitude |H(i k)|`.
    fn harmonic_error(input: LagInput, k: f64, steps_per_period: usize) -> f64 {
        let m = model();
        let amplitude = 0.01;
        let w = 2.0 * V * k;
        let dt = 2.0 * std::f64::consts::PI / w / steps_per_period as f64;
        // The slowest root decays as e^{-b s}: 1e-12 of it left.
        let b_min = 0.05;
        let periods = ((28.0 / b_min) * k / (2.0 * std::f64::consts::PI)).ceil() as usize + 1;
        let mut rom = LagRom::at_rest(m.clone(), &harmonic(input, k, amplitude, 0.0));
        let mut worst = 0.0f64;
        let n = periods * steps_per_period;
        for step in 1..=n {
            let t = step as f64 * dt;
            let c = rom
                .step(&harmonic(input, k, amplitude, t), dt)
                .unwrap()
                .coefficients;
            if step + steps_per_period > n {
                let phase = Complex::new(0.0, k * 2.0 * V * t).exp();
                let r = &m.reference.coefficients;
                for (ci, (value, c_ref)) in [(c.cl, r.cl), (c.cd, r.cd), (c.cm, r.cm)]
                    .into_iter()
                    .enumerate()
                {
                    let h = m.functions[ci][input.index()].evaluate(Complex::new(0.0, k));
                    let expected = amplitude * (h * phase).im;
                    worst = worst.max((value - c_ref - expected).abs() / (amplitude * h.norm()));
                }
            }
        }
        worst
    }

    /// The state-space system driven by `u = sin(k s)` settles on `Im(H(i k) e^{i k s})` for
    /// each coefficient and input at several k: its transfer function is `H`. The error
    /// (relative to `|H|`) falls at second order with the step; it is below `0.5 (2 pi / N)^2`
    /// at N = 400 steps per period (measured at most 2.2e-5 = 0.09 (2 pi / N)^2, input alpha at k = 0.1).
    #[test]
    fn harmonic_response_is_the_transfer_function() {
        for input in LagInput::ALL {
            for k in [0.02, 0.1, 0.5] {
                let coarse = harmonic_error(input, k, 200);
                let fine = harmonic_error(input, k, 400);
                println!("{input:?} k = {k}: {coarse:.3e} -> {fine:.3e}");
                assert!(
                    fine < 0.5 * (2.0 * std::f64::consts::PI / 400.0).powi(2),
                    "{input:?} k = {k}: {fine}"
                );
                let order = (coarse / fine).log2();
                assert!(
                    (order - 2.0).abs() < 0.1,
                    "{input:?} k = {k}: order {order}"
                );
            }
        }
    }

    /// Without roots the lag model is the Taylor model of its quasi-steady derivatives at
    /// every instant, and its states do not change.
    #[test]
    fn model_without_roots_is_the_taylor_model() {
        let mut m = model();
        for f in m.functions.iter_mut().flatten() {
            f.poles.clear();
            f.residues.clear();
        }
        let taylor = super::super::Rom::new(m.reference, m.quasi_steady_derivatives());
        let mut rom = LagRom::at_rest(m, &harmonic(LagInput::Alpha, 0.1, 0.01, 0.0));
        for step in 1..50 {
            let t = step as f64 * 0.7;
            let kin = Kinematics {
                q: 0.003 * (0.2 * t).cos(),
                q_dot: -0.0006 * (0.2 * t).sin(),
                ..harmonic(LagInput::Alpha, 0.1, 0.01, t)
            };
            let lag = rom.step(&kin, 0.7).unwrap().coefficients;
            let expected = taylor.coefficients(&kin).unwrap();
            for (a, b) in [
                (lag.cl, expected.cl),
                (lag.cd, expected.cd),
                (lag.cm, expected.cm),
            ] {
                assert!((a - b).abs() < 1e-15, "{a} {b}");
            }
        }
    }

    /// The low-frequency Taylor model of the lag model is the series of its transfer
    /// functions: `H_alpha(i k) = C_alpha + i k C_alphadot - k^2 C_alphaddot + O(k^3)`.
    #[test]
    fn quasi_steady_derivatives_are_the_low_frequency_series() {
        let m = model();
        let d = m.quasi_steady_derivatives();
        let k = 1e-4;
        let h = m
            .function(Coefficient::Cm, LagInput::Alpha)
            .evaluate(Complex::new(0.0, k));
        let series = Complex::new(d.cm[0] - k * k * d.cm[2], k * d.cm[1]);
        assert!((h - series).norm() < 1e-9, "{h} {series}");
    }

    /// A repeated step gives the same loads; undo goes back one level only.
    #[test]
    fn undo_restores_the_states() {
        let mut rom = LagRom::at_rest(model(), &harmonic(LagInput::Q, 0.1, 0.01, 0.0));
        let first = rom
            .step(&harmonic(LagInput::Q, 0.1, 0.01, 1.0), 1.0)
            .unwrap();
        let state = rom.state().clone();
        rom.undo_step().unwrap();
        assert!(rom.undo_step().is_err());
        assert_eq!(
            rom.step(&harmonic(LagInput::Q, 0.1, 0.01, 1.0), 1.0)
                .unwrap(),
            first
        );
        assert_eq!(rom.state(), &state);
        assert!(rom.step(&Kinematics::steady(0.0, 0.1), 1.0).is_err());
    }
}
