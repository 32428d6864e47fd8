//! Pitch-plane rigid-body dynamics coupled to the aerodynamics (docs/design.md section 7): a
//! free-to-pitch rig or a pitch-plunge typical section, integrated by one of two plant backends
//! and coupled every time step to an [`AeroModel`](crate::aero_model::AeroModel).
//!
//! Module map:
//! - [`section`]: the equations of motion in solver units, energy, wind-off frequencies;
//! - [`model`]: the model files of `models/` (free-to-pitch rig, typical section);
//! - [`ode`]: the smooth-ODE backend (Dormand-Prince 8(5,3) over each macro step);
//! - [`rapier`]: the multibody backend (rapier2d, bodies and joints, symplectic Euler);
//! - [`motion`]: the section's motion turned into the flow's exact [`Kinematics`], and the
//!   flow's coefficients turned into the loads on the section;
//! - [`coupling`]: the predictor-corrector loop between a plant and an aerodynamic model;
//! - [`identification`]: frequency and damping ratio of a recorded response, with their
//!   uncertainty.
//!
//! [`Kinematics`]: crate::kinematics::Kinematics

pub mod coupling;
pub mod identification;
pub mod model;
pub mod motion;
pub mod ode;
pub mod rapier;
pub mod section;

pub use coupling::{CoupledStep, Coupling, CouplingError, CouplingSettings};
pub use model::{FreePitchRig, ModelError, RigidBodyModel, TypicalSection};
pub use section::{Plunge, Section, SectionLoads, SectionState};

/// A structural integrator: holds the state of a [`Section`], advances it under applied loads
/// one macro (flow) step at a time, and gives the motion (hence the kinematics) it is in.
///
/// Within a step the loads vary linearly from `start` to `end`; a backend that holds the load
/// constant over its step applies the mean, which gives the exact impulse of that ramp.
pub trait Plant {
    /// The section being integrated.
    fn section(&self) -> &Section;

    /// The current state.
    fn state(&self) -> SectionState;

    /// Replaces the current state (the coupling restarts each corrector from the state at the
    /// start of the step).
    fn set_state(&mut self, state: &SectionState);

    /// Advances by `dt` under loads going linearly from `start` to `end`.
    fn step(&mut self, start: &SectionLoads, end: &SectionLoads, dt: f64)
    -> Result<(), PlantError>;

    /// The motion at the current state under `loads`: the accelerations from the equations
    /// of motion, the plunge jerk left 0 (a state does not hold it; the coupling supplies it).
    /// Its [`SectionMotion::kinematics`](motion::SectionMotion::kinematics) is what the flow
    /// is advanced with.
    fn motion(&self, loads: &SectionLoads) -> motion::SectionMotion {
        let state = self.state();
        let [h_ddot, theta_ddot] = self.section().acceleration(&state, loads);
        motion::SectionMotion {
            state,
            h_ddot,
            h_dddot: 0.0,
            theta_ddot,
        }
    }
}

/// Which plant backend integrates the section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// [`ode::OdePlant`]: accurate smooth integration; stops are inelastic clamps.
    Ode,
    /// [`rapier::RapierPlant`]: bodies and joints (the stops are joint limits); first order.
    Rapier,
}

impl Backend {
    /// A plant of this backend for `section`, starting at `state`.
    pub fn plant(self, section: Section, state: SectionState) -> Box<dyn Plant> {
        match self {
            Self::Ode => Box::new(ode::OdePlant::new(section, state)),
            Self::Rapier => Box::new(rapier::RapierPlant::new(section, state)),
        }
    }
}

/// A structural step that could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// The ODE integrator gave up.
    #[error("the structural ODE integration failed at t = {time}: {message}")]
    Integration {
        /// Local time within the step.
        time: f64,
        /// The integrator's reason.
        message: String,
    },
    /// The state is no longer finite.
    #[error("the structural state became non-finite: {state:?}")]
    NonFinite {
        /// The state reached.
        state: SectionState,
    },
}

/// Fails with [`PlantError::NonFinite`] unless every component of `state` is finite.
fn check_finite(state: SectionState) -> Result<SectionState, PlantError> {
    let finite = [state.h, state.h_dot, state.theta, state.theta_dot]
        .iter()
        .all(|x| x.is_finite());
    if finite {
        Ok(state)
    } else {
        Err(PlantError::NonFinite { state })
    }
}
