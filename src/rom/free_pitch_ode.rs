//! The lag model and a free-to-pitch rig as one ODE, integrated by Dop853: the rig's pitch and
//! pitch rate and every lag state in one state vector, so the step size control sees the
//! aerodynamic lags as well as the structure and nothing is held over a step.
//!
//! With the pivot held, the kinematics are `alpha = theta`, `alpha_dot = q = theta_dot`,
//! `alpha_ddot = q_dot = theta_ddot` at the constant speed `V` (docs/rom.md). With
//! `b = c / (2V)` the model's inputs are `u = theta - alpha_ref`, `u' = b theta_dot`,
//! `u'' = b^2 theta_ddot` and `q^ = b theta_dot`, `(q^)' = b^2 theta_ddot`; per unit time
//! (`ds / dt = 2V / c`) each lag state moves as
//!
//! ```text
//! x_j_dot = (2V / c) (-b_j x_j + r_j u'),
//! I theta_ddot = q_inf Cm(theta, theta_dot, x, theta_ddot) - K (theta - theta_rest) - C theta_dot,
//! ```
//!
//! `q_inf = V^2 / 2`. The moment holds `theta_ddot` through the `a2` of alpha, the `a1` of
//! `q^` (the apparent inertia) and, in a model with a static curve, through the effective
//! angle of the lift ([`LagRom::coefficients`](super::LagRom::coefficients)). So the
//! acceleration is the root of a scalar equation, linear without a static curve, solved by
//! Newton's method at every evaluation. A section with a plunge is not this system: its
//! `alpha_ddot` holds the plunge's third derivative, which no first-order state carries, and
//! it flies with the step-by-step coupling (`crate::dynamics::coupling`).
//!
//! Stops are perfectly inelastic at the end of a step, as in `crate::dynamics::ode`.

use ode_solvers::{DVector, Dop853, OutputType, System};

use super::fit::static_remainder_slope;
use super::lag::{LagInput, LagModel, inputs};
use crate::aero_model::AeroError;
use crate::dynamics::motion::{SectionMotion, section_loads};
use crate::dynamics::{CoupledStep, CouplingError, PlantError, Section, SectionState};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;

/// Relative tolerance of each Dop853 integration.
const RTOL: f64 = 1e-11;
/// Absolute tolerance (radians, their rates, the lag states).
const ATOL: f64 = 1e-13;
/// Newton iterations on the acceleration at most; one suffices without a static curve.
const NEWTON_ITERATIONS: usize = 30;

/// The lag model flown by a free-to-pitch rig, and its state.
#[derive(Debug, Clone)]
pub struct FreePitchLagOde {
    equations: Equations,
    /// `(theta, theta_dot, x...)`, the lag states in the order of the model's tables.
    y: Vec<f64>,
    t: f64,
}

/// The right-hand side: the model, the rig and the speed.
#[derive(Debug, Clone)]
struct Equations {
    model: LagModel,
    section: Section,
    v: f64,
    /// The linear parts' rate to `theta_ddot` (they are linear in it): those of a unit
    /// acceleration alone.
    per_acceleration: [f64; 3],
}

/// The loads at one state, with the acceleration they give.
struct Evaluation {
    theta_ddot: f64,
    coefficients: ForceCoefficients<f64>,
}

impl Equations {
    fn b(&self) -> f64 {
        1.0 / (2.0 * self.v)
    }

    /// The coefficients at state `y` and acceleration `theta_ddot`, with the derivative of Cm
    /// to `theta_ddot`.
    fn coefficients(&self, y: &[f64], theta_ddot: f64) -> (ForceCoefficients<f64>, f64) {
        let m = &self.model;
        let kin = Kinematics {
            v: self.v,
            v_dot: 0.0,
            alpha: y[0],
            alpha_dot: y[1],
            alpha_ddot: theta_ddot,
            q: y[1],
            q_dot: theta_ddot,
        };
        let mut next = 2;
        let lags = m.functions.each_ref().map(|row| {
            row.each_ref().map(|f| {
                let sum = y[next..next + f.poles.len()].iter().sum();
                next += f.poles.len();
                sum
            })
        });
        let linear = m.linear_parts(&inputs(&kin, &m.reference), &lags);
        let per_acceleration = &self.per_acceleration;
        let slope = per_acceleration[2]
            + static_remainder_slope(m.static_remainder[2], m.effective_angle(&linear))
                * m.effective_angle(per_acceleration);
        (m.coefficients_of(&linear), slope)
    }

    /// The acceleration at state `y` (module docs) and the loads with it.
    fn evaluate(&self, y: &[f64]) -> Evaluation {
        let s = &self.section;
        let q_inf = 0.5 * self.v * self.v;
        let spring = s.pitch_stiffness * (y[0] - s.rest_angle) + s.pitch_damping * y[1];
        let mut theta_ddot = 0.0;
        let mut result = self.coefficients(y, theta_ddot);
        for _ in 0..NEWTON_ITERATIONS {
            let (c, slope) = result;
            let residual = s.inertia * theta_ddot - q_inf * c.cm + spring;
            let step = residual / (s.inertia - q_inf * slope);
            theta_ddot -= step;
            result = self.coefficients(y, theta_ddot);
            if step.abs() <= 1e-15 * theta_ddot.abs().max(1e-300) {
                break;
            }
        }
        Evaluation {
            theta_ddot,
            coefficients: result.0,
        }
    }
}

impl System<f64, DVector<f64>> for &Equations {
    fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let y = y.as_slice();
        let e = self.evaluate(y);
        let b = self.b();
        let rates = [b * y[1], b * b * e.theta_ddot];
        let per_time = 2.0 * self.v;
        dy[0] = y[1];
        dy[1] = e.theta_ddot;
        let mut next = 2;
        for row in &self.model.functions {
            for u in LagInput::ALL {
                let f = &row[u.index()];
                for (&pole, &residue) in f.poles.iter().zip(&f.residues) {
                    dy[next] = per_time * (-pole * y[next] + residue * rates[u.index()]);
                    next += 1;
                }
            }
        }
    }
}

impl FreePitchLagOde {
    /// The rig `section` (no plunge) released at `state` with the model at rest (its lag
    /// states 0, as after a steady history), at flight speed `v`.
    pub fn new(
        model: LagModel,
        section: Section,
        state: SectionState,
        v: f64,
    ) -> Result<Self, AeroError> {
        if section.plunge.is_some() {
            return Err(AeroError::Input(
                "a section with a plunge has the plunge's third derivative in alpha_ddot: \
                 it flies with the step-by-step coupling"
                    .to_owned(),
            ));
        }
        if !(v.is_finite() && v > 0.0) {
            return Err(AeroError::Input(format!(
                "the flight speed must be finite and > 0, got {v}"
            )));
        }
        let mut y = vec![0.0; 2 + model.state_count()];
        y[0] = state.theta;
        y[1] = state.theta_dot;
        let b2 = 1.0 / (4.0 * v * v);
        let per_acceleration =
            model.linear_parts(&[[0.0, 0.0, b2], [0.0, b2, 0.0]], &[[0.0; 2]; 3]);
        Ok(Self {
            equations: Equations {
                model,
                section,
                v,
                per_acceleration,
            },
            y,
            t: 0.0,
        })
    }

    /// The coupled state now: the motion, the kinematics and the loads.
    pub fn now(&self) -> CoupledStep {
        let e = self.equations.evaluate(&self.y);
        let state = SectionState {
            h: 0.0,
            h_dot: 0.0,
            theta: self.y[0],
            theta_dot: self.y[1],
        };
        let motion = SectionMotion {
            state,
            h_ddot: 0.0,
            h_dddot: 0.0,
            theta_ddot: e.theta_ddot,
        };
        let kinematics = motion.kinematics(self.equations.v);
        CoupledStep {
            t: self.t,
            motion,
            kinematics,
            coefficients: e.coefficients,
            loads: section_loads(&e.coefficients, &kinematics, state.theta),
            energy: self.equations.section.energy(&state),
            sub_iterations: 0,
            correction: 0.0,
        }
    }

    /// Advances by `dt` (one adaptive Dop853 integration) and returns the state at its end.
    pub fn step(&mut self, dt: f64) -> Result<CoupledStep, CouplingError> {
        let failure = |time: f64, message: String| {
            CouplingError::Plant(PlantError::Integration { time, message })
        };
        let y0 = DVector::from_vec(self.y.clone());
        let mut solver = Dop853::new(&self.equations, 0.0, dt, dt, y0, RTOL, ATOL);
        solver.set_output(OutputType::Sparse);
        solver
            .integrate()
            .map_err(|e| failure(self.t, e.to_string()))?;
        let reached = solver.x_out().last().copied().unwrap_or(0.0);
        let y = match solver.y_out().last() {
            Some(y) if (reached - dt).abs() <= 1e-12 * dt => y.as_slice().to_vec(),
            _ => {
                return Err(failure(
                    self.t + reached,
                    "the integration stopped short of the step's end".into(),
                ));
            }
        };
        if let Some(x) = y.iter().find(|x| !x.is_finite()) {
            return Err(failure(
                self.t + dt,
                format!("the state is no longer finite ({x})"),
            ));
        }
        self.y = y;
        if let Some([low, high]) = self.equations.section.stops {
            if self.y[0] < low {
                self.y[0] = low;
                self.y[1] = self.y[1].max(0.0);
            } else if self.y[0] > high {
                self.y[0] = high;
                self.y[1] = self.y[1].min(0.0);
            }
        }
        self.t += dt;
        Ok(self.now())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero_model::AeroModel;
    use crate::dynamics::ode::OdePlant;
    use crate::dynamics::{Coupling, CouplingSettings};
    use crate::rom::LagRom;

    const V: f64 = 0.5;

    /// The test model of `lag.rs` with a static curve on every coefficient, so the
    /// acceleration is the root of a nonlinear equation (test values, not a fit).
    fn model() -> LagModel {
        let mut m = crate::rom::lag::tests::model();
        m.static_remainder = [[5.0, -40.0], [0.5, 2.0], [2.0, 30.0]];
        m
    }

    /// The rig of the stability tests, at rest at the model's reference angle.
    fn rig() -> Section {
        Section {
            rest_angle: 0.087,
            ..crate::rom::stability::tests::rig(0.002)
        }
    }

    fn release() -> SectionState {
        SectionState {
            theta: 0.087 + 1.5_f64.to_radians(),
            ..SectionState::default()
        }
    }

    /// `theta` at the ends of `steps` steps of `dt` of the one ODE.
    fn one_ode(dt: f64, steps: usize) -> Vec<f64> {
        let mut ode = FreePitchLagOde::new(model(), rig(), release(), V).unwrap();
        (0..steps)
            .map(|_| ode.step(dt).unwrap().motion.state.theta)
            .collect()
    }

    /// The same with the step-by-step coupling: the lag states advanced exactly for a rate
    /// linear over each step, the structure by `OdePlant` under the loads' ramp.
    fn coupled(dt: f64, steps: usize) -> Vec<f64> {
        let start = SectionMotion {
            state: release(),
            ..SectionMotion::default()
        };
        let kin = start.kinematics(V);
        let mut rom = LagRom::at_rest(model(), &kin);
        let c0 = rom.clone().step(&kin, 0.0).unwrap().coefficients;
        rom = LagRom::at_rest(rom.model().clone(), &kin);
        let plant = Box::new(OdePlant::new(rig(), release()));
        let mut coupling = Coupling::new(plant, rom, V, c0, CouplingSettings::default());
        (0..steps)
            .map(|_| coupling.step(dt).unwrap().motion.state.theta)
            .collect()
    }

    /// Two independent integrations of the same equations: the one ODE does not depend on
    /// its output step (Dop853 controls its own), and the coupling's second-order scheme
    /// converges to it at second order, the static curve's effective angle and the apparent
    /// inertia included.
    #[test]
    fn coupled_steps_converge_to_the_one_ode_at_second_order() {
        let period = 2.0 * std::f64::consts::PI / (0.169f64 / 40.0).sqrt();
        let duration = 2.0 * period;
        let reference = one_ode(duration / 32.0, 32);
        let finer = one_ode(duration / 256.0, 256);
        let swing = 1.5_f64.to_radians();
        let own: f64 = (0..32)
            .map(|i| (finer[8 * i + 7] - reference[i]).abs())
            .fold(0.0, f64::max);
        assert!(
            own < 1e-9 * swing,
            "one ODE against its finer output: {own}"
        );
        let errors: Vec<f64> = [64, 128, 256]
            .iter()
            .map(|&n| {
                let theta = coupled(duration / n as f64, n);
                let every = n / 32;
                (0..32)
                    .map(|i| (theta[every * i + every - 1] - reference[i]).abs())
                    .fold(0.0, f64::max)
                    / swing
            })
            .collect();
        eprintln!("coupled against the one ODE, largest over the swing: {errors:?}");
        // Measured: 2.6e-3, 6.2e-4, 1.5e-4 (ratios 4.2, 4.2).
        assert!(
            errors[0] / errors[1] > 3.5 && errors[1] / errors[2] > 3.5,
            "{errors:?}"
        );
        assert!(errors[2] < 1e-3, "{errors:?}");
    }

    /// A section with a plunge is refused with the reason.
    #[test]
    fn a_plunging_section_is_not_this_system() {
        let mut section = rig();
        section.plunge = Some(crate::dynamics::Plunge {
            mass: 78.5,
            static_moment: 9.8,
            stiffness: 2.2,
            damping: 0.0,
        });
        let error = FreePitchLagOde::new(model(), section, release(), V).unwrap_err();
        assert!(error.to_string().contains("third derivative"), "{error}");
    }
}
