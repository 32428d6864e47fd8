//! The coupling of a structural plant to an aerodynamic model, one time step at a time
//! (docs/design.md section 7): predict the motion at `t + dt`, turn it into exact kinematics,
//! advance
//! the flow, apply its loads, correct the motion; optionally repeat the flow step from the
//! corrected motion until the motion stops changing.
//!
//! Within a step the loads on the structure go linearly from those at `t` to those at
//! `t + dt`. The predictor uses the loads extrapolated linearly from the two last steps,
//! `2 L^n - L^(n-1)` (held, `L^0`, on the first step), so the motion the flow sees is within
//! `O(dt^3)` of the corrected one and a second-order flow integrator keeps the coupled run
//! second order; the corrector uses the flow's loads at `t + dt`. The accelerations in the
//! kinematics come from the equations of motion under the loads at that instant, and the third
//! derivative of the plunge (only in `alpha_ddot`) from the change of `h_ddot` over the step.

use crate::aero_model::{AeroError, AeroModel};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;

use super::motion::{SectionMotion, section_loads};
use super::section::SectionLoads;
use super::{Plant, PlantError};

/// Sub-iteration settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingSettings {
    /// Largest number of repeated flow steps per time step; default 0 (predictor-corrector
    /// once).
    pub sub_iterations: usize,
    /// A step is converged when the corrected pitch (radians) and plunge (chords) differ from
    /// those the flow was advanced with by at most this; default 1e-8.
    pub tolerance: f64,
}

impl Default for CouplingSettings {
    fn default() -> Self {
        Self {
            sub_iterations: 0,
            tolerance: 1e-8,
        }
    }
}

/// What one coupled step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledStep {
    /// Time at the end of the step.
    pub t: f64,
    /// The corrected motion at `t`.
    pub motion: SectionMotion,
    /// The kinematics the flow was last advanced with.
    pub kinematics: Kinematics,
    /// The flow's coefficients at `t`.
    pub coefficients: ForceCoefficients<f64>,
    /// The loads on the section at `t`.
    pub loads: SectionLoads,
    /// Structural energy at `t`.
    pub energy: f64,
    /// Flow steps repeated after the first.
    pub sub_iterations: usize,
    /// Largest difference of pitch (radians) or plunge (chords) between the corrected motion and
    /// the one the flow was last advanced with.
    pub correction: f64,
}

/// A coupled step that failed.
#[derive(Debug, thiserror::Error)]
pub enum CouplingError {
    /// The structure could not be advanced.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The aerodynamic model could not be advanced.
    #[error("the aerodynamic step failed: {0}")]
    Aero(AeroError),
}

/// A plant and an aerodynamic model advanced together.
pub struct Coupling<A: AeroModel> {
    plant: Box<dyn Plant>,
    aero: A,
    v_inf: f64,
    settings: CouplingSettings,
    t: f64,
    motion: SectionMotion,
    coefficients: ForceCoefficients<f64>,
    loads: SectionLoads,
    previous_loads: Option<SectionLoads>,
}

impl<A: AeroModel> Coupling<A> {
    /// Couples `plant` (at its current state, time 0) to `aero`, whose coefficients at that
    /// state are `coefficients`, at flight speed `v_inf`.
    pub fn new(
        plant: Box<dyn Plant>,
        aero: A,
        v_inf: f64,
        coefficients: ForceCoefficients<f64>,
        settings: CouplingSettings,
    ) -> Self {
        let state = plant.state();
        // The loads depend on the state only (speed and flight-path angle), not on the rates.
        let at_rest = SectionMotion {
            state,
            ..SectionMotion::default()
        };
        let loads = section_loads(&coefficients, &at_rest.kinematics(v_inf), state.theta);
        let motion = plant.motion(&loads);
        Self {
            plant,
            aero,
            v_inf,
            settings,
            t: 0.0,
            motion,
            coefficients,
            loads,
            previous_loads: None,
        }
    }

    /// Time reached.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The motion at the time reached.
    pub fn motion(&self) -> &SectionMotion {
        &self.motion
    }

    /// The kinematics of the motion at the time reached.
    pub fn kinematics(&self) -> Kinematics {
        self.motion.kinematics(self.v_inf)
    }

    /// The coefficients at the time reached.
    pub fn coefficients(&self) -> ForceCoefficients<f64> {
        self.coefficients
    }

    /// The plant.
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }

    /// The aerodynamic model.
    pub fn aero(&self) -> &A {
        &self.aero
    }

    /// The aerodynamic model, to change it between steps (the swap from the CFD to the
    /// reduced-order model).
    pub fn aero_mut(&mut self) -> &mut A {
        &mut self.aero
    }

    /// The plant's motion under `loads`, with the plunge jerk from the change of `h_ddot`
    /// over the step `dt` since the current motion.
    fn plant_motion(&self, loads: &SectionLoads, dt: f64) -> SectionMotion {
        let motion = self.plant.motion(loads);
        SectionMotion {
            h_dddot: (motion.h_ddot - self.motion.h_ddot) / dt,
            ..motion
        }
    }

    /// One coupled time step of length `dt`.
    pub fn step(&mut self, dt: f64) -> Result<CoupledStep, CouplingError> {
        let start = self.motion.state;
        let start_loads = self.loads;
        // 2 L^n - L^(n-1), or L^n on the first step.
        let predicted_loads = self
            .previous_loads
            .map_or(start_loads, |previous| start_loads.lerp(&previous, -1.0));
        self.plant.step(&start_loads, &predicted_loads, dt)?;
        let mut flown = self.plant_motion(&predicted_loads, dt);
        let mut sub_iterations = 0;
        loop {
            let kin = flown.kinematics(self.v_inf);
            let c = self
                .aero
                .step(&kin, dt)
                .map_err(CouplingError::Aero)?
                .coefficients;
            let end_loads = section_loads(&c, &kin, flown.state.theta);
            self.plant.set_state(&start);
            self.plant.step(&start_loads, &end_loads, dt)?;
            let corrected = self.plant_motion(&end_loads, dt);
            let correction = (corrected.state.theta - flown.state.theta)
                .abs()
                .max((corrected.state.h - flown.state.h).abs());
            if correction > self.settings.tolerance && sub_iterations < self.settings.sub_iterations
            {
                self.aero.undo_step().map_err(CouplingError::Aero)?;
                flown = corrected;
                sub_iterations += 1;
                continue;
            }
            self.t += dt;
            self.motion = corrected;
            self.coefficients = c;
            self.previous_loads = Some(start_loads);
            self.loads = end_loads;
            return Ok(CoupledStep {
                t: self.t,
                motion: corrected,
                kinematics: kin,
                coefficients: c,
                loads: end_loads,
                energy: self.plant.section().energy(&corrected.state),
                sub_iterations,
                correction,
            });
        }
    }
}
