//! From the section's motion to the flow's [`Kinematics`], and from the flow's coefficients
//! back to the loads on the section (docs/design.md sections 3, 4 and 7).
//!
//! The section flies to the left (towards `-x`) at the constant speed `V_inf` while its pivot
//! plunges at `h_dot` (positive up). In inertial axes the undisturbed air moves past the pivot
//! at `(V_inf, -h_dot)`, at the flight-path angle `gamma = atan2(-h_dot, V_inf)`; rotated into
//! body axes (pitch `theta`, nose up) it is the relative wind `V w(alpha)` with
//!
//! ```text
//! alpha = theta + gamma,  V = sqrt(V_inf^2 + h_dot^2),  q = theta_dot,
//! gamma_dot = -V_inf h_ddot / V^2,
//! gamma_ddot = -V_inf (h_dddot V^2 - 2 h_dot h_ddot^2) / V^4,
//! V_dot = h_dot h_ddot / V.
//! ```
//!
//! so that plunging up lowers the angle of attack. With these, `Kinematics::frame_acceleration`
//! is the inertial acceleration of the pivot `(0, h_ddot)` expressed in body axes (a unit test
//! checks it). The loads on the section are the lift along `n_L` and the drag along `w`, both
//! in inertial axes at the angle `gamma`, and the moment `Cm q_inf c^2` about the pivot, with
//! `q_inf = V^2 / 2` (`rho_inf = 1`, `c = 1`).

use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;

use super::section::{SectionLoads, SectionState};

/// The motion of the section at one instant, to the derivatives the flow needs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SectionMotion {
    /// Plunge and pitch and their rates.
    pub state: SectionState,
    /// `d^2 h / dt^2`, from the equations of motion.
    pub h_ddot: f64,
    /// `d^3 h / dt^3`, enters only `alpha_ddot`.
    pub h_dddot: f64,
    /// `d^2 theta / dt^2 = dq/dt`, from the equations of motion.
    pub theta_ddot: f64,
}

impl SectionMotion {
    /// The exact kinematics of the body frame at flight speed `v_inf` (module docs).
    pub fn kinematics(&self, v_inf: f64) -> Kinematics {
        let SectionState {
            h_dot,
            theta,
            theta_dot,
            ..
        } = self.state;
        let (h_ddot, h_dddot) = (self.h_ddot, self.h_dddot);
        let v2 = v_inf * v_inf + h_dot * h_dot;
        let v = v2.sqrt();
        let gamma = (-h_dot).atan2(v_inf);
        let gamma_dot = -v_inf * h_ddot / v2;
        let gamma_ddot = -v_inf * (h_dddot * v2 - 2.0 * h_dot * h_ddot * h_ddot) / (v2 * v2);
        Kinematics {
            v,
            v_dot: h_dot * h_ddot / v,
            alpha: theta + gamma,
            alpha_dot: theta_dot + gamma_dot,
            alpha_ddot: self.theta_ddot + gamma_ddot,
            q: theta_dot,
            q_dot: self.theta_ddot,
        }
    }
}

/// The loads on the section from the flow's coefficients at kinematics `kin` and pitch `theta`:
/// vertical force `q_inf (Cl cos gamma + Cd sin gamma)` with `gamma = alpha - theta`, moment
/// `q_inf Cm` about the pivot.
pub fn section_loads(c: &ForceCoefficients<f64>, kin: &Kinematics, theta: f64) -> SectionLoads {
    let q_inf = 0.5 * kin.v * kin.v;
    let (sin, cos) = (kin.alpha - theta).sin_cos();
    SectionLoads {
        force: q_inf * (c.cl * cos + c.cd * sin),
        moment: q_inf * c.cm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plunging and pitching motion with its exact derivatives.
    fn motion_at(t: f64) -> SectionMotion {
        let (a, w) = (0.05, 0.7);
        let (b, u) = (0.1, 0.4);
        SectionMotion {
            state: SectionState {
                h: a * (w * t).sin(),
                h_dot: a * w * (w * t).cos(),
                theta: 0.08 + b * (u * t).sin(),
                theta_dot: b * u * (u * t).cos(),
            },
            h_ddot: -a * w * w * (w * t).sin(),
            h_dddot: -a * w * w * w * (w * t).cos(),
            theta_ddot: -b * u * u * (u * t).sin(),
        }
    }

    const V_INF: f64 = 0.5;

    /// `a0 = -V_dot w - V (alpha_dot - q) n_L` of the kinematics built from the motion is the
    /// inertial acceleration of the pivot, `(0, h_ddot)`, in body axes `(-h_ddot sin theta,
    /// h_ddot cos theta)`.
    #[test]
    fn frame_acceleration_is_the_pivot_acceleration_in_body_axes() {
        for t in [0.0, 0.9, 2.3, 4.1] {
            let m = motion_at(t);
            let a0 = m.kinematics(V_INF).frame_acceleration();
            let theta = m.state.theta;
            let expected = [-m.h_ddot * theta.sin(), m.h_ddot * theta.cos()];
            assert!((a0[0] - expected[0]).abs() < 1e-15, "{a0:?} {expected:?}");
            assert!((a0[1] - expected[1]).abs() < 1e-15, "{a0:?} {expected:?}");
        }
    }

    /// The relative wind `V w(alpha)` is the inertial `(V_inf, -h_dot)` rotated into body
    /// axes, whose `x` axis is `(cos theta, -sin theta)` and `y` axis `(sin theta, cos theta)`.
    #[test]
    fn relative_wind_is_the_rotated_inertial_wind() {
        let m = motion_at(1.7);
        let w = m.kinematics(V_INF).relative_wind();
        let (s, c) = m.state.theta.sin_cos();
        let inertial = [V_INF, -m.state.h_dot];
        let expected = [
            inertial[0] * c - inertial[1] * s,
            inertial[0] * s + inertial[1] * c,
        ];
        assert!((w[0] - expected[0]).abs() < 1e-15 && (w[1] - expected[1]).abs() < 1e-15);
        assert!(m.state.h_dot > 0.0 && m.kinematics(V_INF).alpha < m.state.theta);
    }

    /// The rates in the kinematics are the time derivatives of the angle of attack, its rate
    /// and the speed along the motion (central differences).
    #[test]
    fn rates_are_the_derivatives_along_the_motion() {
        let (t, e) = (1.3, 1e-5);
        let k = motion_at(t).kinematics(V_INF);
        let (kp, km) = (
            motion_at(t + e).kinematics(V_INF),
            motion_at(t - e).kinematics(V_INF),
        );
        let d = |f: fn(&Kinematics) -> f64| (f(&kp) - f(&km)) / (2.0 * e);
        assert!((d(|k| k.alpha) - k.alpha_dot).abs() < 1e-10);
        assert!((d(|k| k.alpha_dot) - k.alpha_ddot).abs() < 1e-10);
        assert!((d(|k| k.v) - k.v_dot).abs() < 1e-10);
        assert!((d(|k| k.q) - k.q_dot).abs() < 1e-10);
    }

    /// Lift normal to the inertial wind: at a flight-path angle gamma the vertical force is
    /// `q_inf Cl cos gamma` (drag adds `q_inf Cd sin gamma`).
    #[test]
    fn vertical_force_is_lift_and_drag_projected_on_the_vertical() {
        let m = motion_at(0.4);
        let k = m.kinematics(V_INF);
        let c = ForceCoefficients {
            cl: 0.6,
            cd: 0.01,
            cm: -0.02,
        };
        let loads = section_loads(&c, &k, m.state.theta);
        let gamma = (-m.state.h_dot / V_INF).atan();
        let q = 0.5 * (V_INF * V_INF + m.state.h_dot.powi(2));
        let expected = q * (0.6 * gamma.cos() + 0.01 * gamma.sin());
        assert!((loads.force - expected).abs() < 1e-15);
        assert!((loads.moment - q * -0.02).abs() < 1e-16);
    }
}
