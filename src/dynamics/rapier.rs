//! The multibody plant: the section as a rapier2d (double precision) rigid body on a joint to a
//! fixed ground body, a revolute joint for a free-to-pitch rig (its angular stops are the
//! joint's limits) or a pin-slot joint for a typical section (plunge along `y` and pitch free).
//!
//! Springs, dampers and aerodynamic loads enter as external forces and torques evaluated at the
//! start of each step (the aerodynamic load as the mean of its ramp), with one solver
//! iteration and no substeps: joint motors used as springs add strong numerical damping, and
//! substeps with held loads gain energy. Gravity is off (a pitch-plane section in a wind
//! tunnel). Rapier integrates by symplectic Euler (velocity first), so this plant is first
//! order in time; its damping follows the explicit damper force and is first order too.
//!
//! World axes as the crate's: `x` aft, `y` up. Rapier's angles are counter-clockwise, so its
//! body angle is `-theta` and its torque is minus the nose-up moment. The body's origin is the
//! pivot; its centre of mass lies `S / m` aft of it.

use rapier2d_f64::prelude::*;

use super::section::{Section, SectionLoads, SectionState};
use super::{Plant, PlantError, check_finite};

/// Mass given to a free-to-pitch section, whose pivot is held: it only sets the size of the
/// joint's reaction, not the motion.
const HELD_PIVOT_MASS: f64 = 1.0;

/// The rapier backend.
pub struct RapierPlant {
    section: Section,
    world: PhysicsWorld,
    body: RigidBodyHandle,
}

impl RapierPlant {
    /// Builds the ground, the section body and its joint, and starts at `state`.
    pub fn new(section: Section, state: SectionState) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.num_solver_iterations = 1;
        let ground = world.bodies.insert(RigidBodyBuilder::fixed());
        let (mass, centre) = match &section.plunge {
            Some(p) => (p.mass, p.static_moment / p.mass),
            None => (HELD_PIVOT_MASS, 0.0),
        };
        // Inertia about the centre of gravity, I_cg = I_p - m d^2.
        let inertia_cg = section.inertia - mass * centre * centre;
        let body = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(MassProperties::new(
                    Vector::new(centre, 0.0),
                    mass,
                    inertia_cg,
                ))
                .can_sleep(false),
        );
        let joint: GenericJoint = match (&section.plunge, section.stops) {
            (Some(_), _) => PinSlotJoint::new(Vector::Y).into(),
            (None, None) => RevoluteJointBuilder::new().build().into(),
            // Rapier's angle is -theta: the stops swap and change sign.
            (None, Some([low, high])) => RevoluteJointBuilder::new()
                .limits([-high, -low])
                .build()
                .into(),
        };
        world.impulse_joints.insert(ground, body, joint, true);
        let mut plant = Self {
            section,
            world,
            body,
        };
        plant.set_state(&state);
        plant
    }

    fn centre_offset(&self) -> f64 {
        self.section
            .plunge
            .as_ref()
            .map_or(0.0, |p| p.static_moment / p.mass)
    }
}

impl Plant for RapierPlant {
    fn section(&self) -> &Section {
        &self.section
    }

    fn state(&self) -> SectionState {
        let body = &self.world.bodies[self.body];
        let pivot = body.translation();
        let omega = body.angvel();
        SectionState {
            h: pivot.y,
            h_dot: body.velocity_at_point(pivot).y,
            theta: -body.rotation().angle(),
            theta_dot: -omega,
        }
    }

    fn set_state(&mut self, state: &SectionState) {
        let d = self.centre_offset();
        let body = &mut self.world.bodies[self.body];
        let angle = -state.theta;
        body.set_translation(Vector::new(0.0, state.h), true);
        body.set_rotation(Rotation::new(angle), true);
        let omega = -state.theta_dot;
        // Velocity of the centre of mass: pivot velocity plus omega z x r, r = d (cos, sin).
        let r = Vector::new(d * angle.cos(), d * angle.sin());
        body.set_linvel(Vector::new(-omega * r.y, state.h_dot + omega * r.x), true);
        body.set_angvel(omega, true);
    }

    fn step(
        &mut self,
        start: &SectionLoads,
        end: &SectionLoads,
        dt: f64,
    ) -> Result<(), PlantError> {
        let s = self.state();
        let aero = start.lerp(end, 0.5);
        let section = &self.section;
        let moment = aero.moment
            - section.pitch_stiffness * (s.theta - section.rest_angle)
            - section.pitch_damping * s.theta_dot;
        let force = aero.force
            - section
                .plunge
                .as_ref()
                .map_or(0.0, |p| p.stiffness * s.h + p.damping * s.h_dot);
        let body = &mut self.world.bodies[self.body];
        body.reset_forces(true);
        body.reset_torques(true);
        let pivot = body.translation();
        body.add_force_at_point(Vector::new(0.0, force), pivot, true);
        body.add_torque(-moment, true);
        self.world.integration_parameters.dt = dt;
        self.world.step();
        check_finite(self.state()).map(|_| ())
    }
}
