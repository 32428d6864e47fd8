//! The equations of motion of a rigid section in the pitch plane, in solver units (docs/design.md
//! section 7): the one set of equations both plant backends integrate, and from which the
//! coupling takes the accelerations that enter the flow's kinematics.
//!
//! Units: `rho_inf = 1`, `a_inf = 1`, chord `c = 1`, time `c / a_inf`, everything per unit span.
//! Axes: `x` aft, `y` up, inertial axes moving with the undisturbed flight path. The pivot (the
//! elastic axis of a typical section) is the origin of the body axes. Coordinates:
//!
//! - `h`: plunge of the pivot, chords, **positive up**;
//! - `theta`: pitch angle, radians, positive nose up.
//!
//! With the centre of gravity a distance `d` aft of the pivot (static moment `S = m d`), the
//! kinetic energy is `T = m h_dot^2 / 2 - S h_dot theta_dot cos(theta) + I_p theta_dot^2 / 2`
//! (`I_p` about the pivot), and Lagrange's equations give the exact
//!
//! ```text
//! m h_ddot - S cos(theta) theta_ddot = F - K_h h - C_h h_dot - S theta_dot^2 sin(theta)
//! -S cos(theta) h_ddot + I_p theta_ddot = M - K_theta (theta - theta_rest) - C_theta theta_dot
//! ```
//!
//! with `F` the vertical (inertial `y`) aerodynamic force and `M` the aerodynamic moment about
//! the pivot, nose up. Linearised about rest they are the classical typical-section equations
//! (written with `h` positive up, so the coupling terms carry a minus sign). A free-to-pitch rig
//! is the same section with the pivot held (`h = 0`): `I_p theta_ddot = M - K (theta -
//! theta_rest) - C theta_dot`.

/// The state of the section: plunge and pitch and their rates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SectionState {
    /// Plunge of the pivot `h`, chords, positive up (0 for a free-to-pitch rig).
    pub h: f64,
    /// `dh/dt`.
    pub h_dot: f64,
    /// Pitch angle `theta`, radians, positive nose up.
    pub theta: f64,
    /// Pitch rate `q = d theta / dt`.
    pub theta_dot: f64,
}

/// Loads applied to the section: the vertical force and the moment about the pivot, in solver
/// units per unit span (force `rho_inf a_inf^2 c`, moment `rho_inf a_inf^2 c^2`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SectionLoads {
    /// Force along the inertial `y` axis (up).
    pub force: f64,
    /// Moment about the pivot, positive nose up.
    pub moment: f64,
}

impl SectionLoads {
    /// `self + s (other - self)`: the load a fraction `s` of the way to `other`.
    pub fn lerp(&self, other: &Self, s: f64) -> Self {
        Self {
            force: self.force + s * (other.force - self.force),
            moment: self.moment + s * (other.moment - self.moment),
        }
    }
}

/// The plunge degree of freedom of a typical section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plunge {
    /// Section mass `m`.
    pub mass: f64,
    /// Static moment `S = m d` about the pivot, `d` the distance of the centre of gravity aft
    /// of the pivot.
    pub static_moment: f64,
    /// Plunge spring stiffness `K_h`.
    pub stiffness: f64,
    /// Plunge damper coefficient `C_h`.
    pub damping: f64,
}

/// A rigid section on its mounting, in solver units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Pivot (elastic axis) in chords from the leading edge: the body-axes origin and the
    /// moment reference of the aerodynamics.
    pub pivot: [f64; 2],
    /// Pitch inertia about the pivot `I_p`.
    pub inertia: f64,
    /// Torsional spring stiffness `K_theta`.
    pub pitch_stiffness: f64,
    /// Torsional damper coefficient `C_theta`.
    pub pitch_damping: f64,
    /// Angle at which the torsional spring is relaxed, radians.
    pub rest_angle: f64,
    /// The plunge degree of freedom; `None` for a free-to-pitch rig (pivot held).
    pub plunge: Option<Plunge>,
    /// Angular stops `[theta_min, theta_max]`, radians, if any.
    pub stops: Option<[f64; 2]>,
}

impl Section {
    /// `[h_ddot, theta_ddot]` from the equations of motion (module docs) at `state` under
    /// `loads`.
    pub fn acceleration(&self, state: &SectionState, loads: &SectionLoads) -> [f64; 2] {
        let moment = loads.moment
            - self.pitch_stiffness * (state.theta - self.rest_angle)
            - self.pitch_damping * state.theta_dot;
        let Some(p) = &self.plunge else {
            return [0.0, moment / self.inertia];
        };
        let (sin, cos) = state.theta.sin_cos();
        let force = loads.force
            - p.stiffness * state.h
            - p.damping * state.h_dot
            - p.static_moment * state.theta_dot * state.theta_dot * sin;
        // [m, c; c, I_p] [h_ddot, theta_ddot] = [force, moment], c = -S cos(theta).
        let c = -p.static_moment * cos;
        let det = p.mass * self.inertia - c * c;
        [
            (self.inertia * force - c * moment) / det,
            (p.mass * moment - c * force) / det,
        ]
    }

    /// Structural energy: kinetic energy plus the energy stored in the springs (the stops and
    /// the aerodynamics excluded). Constant in a free, undamped motion.
    pub fn energy(&self, state: &SectionState) -> f64 {
        let pitch = 0.5 * self.inertia * state.theta_dot * state.theta_dot
            + 0.5 * self.pitch_stiffness * (state.theta - self.rest_angle).powi(2);
        match &self.plunge {
            None => pitch,
            Some(p) => {
                pitch + 0.5 * p.mass * state.h_dot * state.h_dot
                    - p.static_moment * state.h_dot * state.theta_dot * state.theta.cos()
                    + 0.5 * p.stiffness * state.h * state.h
            }
        }
    }

    /// Undamped natural angular frequencies with the aerodynamics off, linearised about rest,
    /// ascending: `sqrt(K_theta / I_p)` for a free-to-pitch rig; for a typical section the roots
    /// of `det(K - omega^2 M) = 0` with `M = [m, -S; -S, I_p]`, `K = diag(K_h, K_theta)`,
    /// `(m I_p - S^2) w^4 - (m K_theta + I_p K_h) w^2 + K_h K_theta = 0` (w = omega).
    pub fn wind_off_frequencies(&self) -> Vec<f64> {
        let Some(p) = &self.plunge else {
            return vec![(self.pitch_stiffness / self.inertia).sqrt()];
        };
        let a = p.mass * self.inertia - p.static_moment * p.static_moment;
        let b = p.mass * self.pitch_stiffness + self.inertia * p.stiffness;
        let c = p.stiffness * self.pitch_stiffness;
        let root = (b * b - 4.0 * a * c).max(0.0).sqrt();
        // The smaller root without cancellation: w1^2 w2^2 = c / a.
        let high = (b + root) / (2.0 * a);
        vec![(c / (a * high)).sqrt(), high.sqrt()]
    }

    /// Whether `theta` lies within the stops (always, without stops).
    pub fn within_stops(&self, theta: f64) -> bool {
        self.stops
            .is_none_or(|[low, high]| (low..=high).contains(&theta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn typical_section() -> Section {
        Section {
            pivot: [0.25, 0.0],
            inertia: 2.0,
            pitch_stiffness: 3.0,
            pitch_damping: 0.0,
            rest_angle: 0.0,
            plunge: Some(Plunge {
                mass: 5.0,
                static_moment: 1.5,
                stiffness: 4.0,
                damping: 0.0,
            }),
            stops: None,
        }
    }

    /// The two wind-off frequencies make `K - omega^2 M` singular.
    #[test]
    fn wind_off_frequencies_are_the_roots_of_the_frequency_equation() {
        let s = typical_section();
        let p = s.plunge.unwrap();
        for w in s.wind_off_frequencies() {
            let w2 = w * w;
            let det = (p.stiffness - w2 * p.mass) * (s.pitch_stiffness - w2 * s.inertia)
                - (w2 * p.static_moment).powi(2);
            assert!(det.abs() < 1e-12, "omega {w}: det {det}");
        }
    }

    /// Energy is conserved along the exact equations (undamped, unloaded): its rate, from the
    /// accelerations, vanishes at an arbitrary state.
    #[test]
    fn energy_rate_vanishes_without_damping_and_loads() {
        let s = typical_section();
        let x = SectionState {
            h: 0.03,
            h_dot: -0.2,
            theta: 0.4,
            theta_dot: 0.7,
        };
        let [h_ddot, theta_ddot] = s.acceleration(&x, &SectionLoads::default());
        let eps = 1e-6;
        let advanced = SectionState {
            h: x.h + eps * x.h_dot,
            h_dot: x.h_dot + eps * h_ddot,
            theta: x.theta + eps * x.theta_dot,
            theta_dot: x.theta_dot + eps * theta_ddot,
        };
        let back = SectionState {
            h: x.h - eps * x.h_dot,
            h_dot: x.h_dot - eps * h_ddot,
            theta: x.theta - eps * x.theta_dot,
            theta_dot: x.theta_dot - eps * theta_ddot,
        };
        let rate = (s.energy(&advanced) - s.energy(&back)) / (2.0 * eps);
        assert!(rate.abs() < 1e-8, "dE/dt = {rate}");
    }
}
