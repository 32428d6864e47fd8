//! The one table of the FMU's variables: value references, names, types and causalities come
//! from [`variables`] alone, which both `modelDescription.xml` ([`super::description`]) and the
//! instance ([`super::instance`]) read, so the two cannot drift apart.
//!
//! The value reference of a variable is its position in the table.

use std::sync::OnceLock;

use crate::sensitivity::{Coefficient, Parameter};

/// The FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String`.
    String,
}

impl BaseType {
    /// The element name in `modelDescription.xml`.
    pub fn element(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

/// A parameter: fixed before `fmi2ExitInitializationMode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// `"cfd"` or `"rom"`: which aerodynamic model the FMU flies with.
    Fidelity,
    /// Read the rigid-body inputs (theta, h and their rates) instead of the motion inputs.
    RigidBodyInputs,
    /// CFD time steps per communication step (`>= 1`).
    StepsPerCommunicationStep,
    /// Largest number of pseudo-time iterations per CFD step.
    InnerIterations,
    /// Inner residual drop, orders of magnitude, that ends a CFD step.
    InnerDropOrders,
    /// Worker threads of the CFD, 0 for all cores.
    Threads,
}

/// A continuous input, interpolated over a communication step when the master gives its
/// derivative.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// Flight speed in units of `a_inf` (the Mach number); with the rigid-body inputs the
    /// speed of flight `V_inf`.
    V,
    /// Angle of attack, rad.
    Alpha,
    /// Its rate, rad per `c / a_inf`.
    AlphaDot,
    /// Pitch rate `q`, positive nose up.
    Q,
    /// `dq/dt`.
    QDot,
    /// Pitch angle, rad, nose up (rigid-body inputs).
    Theta,
    /// `d theta / dt`.
    ThetaDot,
    /// `d^2 theta / dt^2`.
    ThetaDdot,
    /// Plunge of the pivot, chords, up (rigid-body inputs).
    H,
    /// `dh/dt`.
    HDot,
    /// `d^2 h / dt^2`.
    HDdot,
}

impl Input {
    /// All inputs, in table order.
    pub const ALL: [Input; 11] = [
        Input::V,
        Input::Alpha,
        Input::AlphaDot,
        Input::Q,
        Input::QDot,
        Input::Theta,
        Input::ThetaDot,
        Input::ThetaDdot,
        Input::H,
        Input::HDot,
        Input::HDdot,
    ];

    /// Position in [`Input::ALL`], the index of the input's value.
    pub fn index(self) -> usize {
        self as usize
    }

    fn name(self) -> &'static str {
        match self {
            Input::V => "V",
            Input::Alpha => "alpha",
            Input::AlphaDot => "alpha_dot",
            Input::Q => "q",
            Input::QDot => "q_dot",
            Input::Theta => "theta",
            Input::ThetaDot => "theta_dot",
            Input::ThetaDdot => "theta_ddot",
            Input::H => "h",
            Input::HDot => "h_dot",
            Input::HDdot => "h_ddot",
        }
    }

    fn description(self) -> &'static str {
        match self {
            Input::V => {
                "flight speed, units of the free-stream speed of sound (the Mach number); V_inf \
                 with the rigid-body inputs"
            }
            Input::Alpha => "angle of attack, rad, nose up",
            Input::AlphaDot => "d alpha / dt, rad per c / a_inf",
            Input::Q => "pitch rate q = d theta / dt, rad per c / a_inf, nose up",
            Input::QDot => "dq / dt",
            Input::Theta => "rigid-body inputs: pitch angle, rad, nose up",
            Input::ThetaDot => "rigid-body inputs: d theta / dt",
            Input::ThetaDdot => "rigid-body inputs: d2 theta / dt2",
            Input::H => "rigid-body inputs: plunge of the pivot, chords, up",
            Input::HDot => "rigid-body inputs: dh / dt",
            Input::HDdot => "rigid-body inputs: d2 h / dt2",
        }
    }
}

/// An output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// Cl, Cd or Cm (about the pivot).
    Coefficient(Coefficient),
    /// A live stability derivative, per radian and per non-dimensional rate.
    Derivative(Coefficient, Parameter),
    /// The ROM-versus-CFD monitor: the linear model about the previous CFD step, with that
    /// step's live derivatives, predicting this step's coefficient, minus the CFD's.
    RomError(Coefficient),
}

/// What a variable is to the instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A parameter.
    Setting(Setting),
    /// An input.
    Input(Input),
    /// An output.
    Output(Output),
}

/// One variable of the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its value reference.
    pub value_reference: u32,
    /// Its name in `modelDescription.xml`.
    pub name: String,
    /// Its type.
    pub base_type: BaseType,
    /// What it is.
    pub role: Role,
    /// One line for `modelDescription.xml`.
    pub description: String,
}

/// Name in the field's words: `Cl`, `Cl_alpha`, `Cm_qdot`.
fn coefficient_name(c: Coefficient) -> &'static str {
    match c {
        Coefficient::Cl => "Cl",
        Coefficient::Cd => "Cd",
        Coefficient::Cm => "Cm",
    }
}

fn build() -> Vec<Variable> {
    let mut table: Vec<(String, BaseType, Role, String)> = vec![];
    let settings = [
        (
            Setting::Fidelity,
            "fidelity",
            BaseType::String,
            "aerodynamic model: \"cfd\" (the Euler solver with its sensitivities) or \"rom\" \
             (the linear reduced-order model of the packaged model file)",
        ),
        (
            Setting::RigidBodyInputs,
            "rigid_body_inputs",
            BaseType::Boolean,
            "read theta, theta_dot, theta_ddot, h, h_dot, h_ddot and V_inf, and form the exact \
             kinematics from them, instead of alpha, alpha_dot, q, q_dot and V",
        ),
        (
            Setting::StepsPerCommunicationStep,
            "steps_per_communication_step",
            BaseType::Integer,
            "CFD time steps per communication step (>= 1); the communication step must stay \
             constant (BDF2)",
        ),
        (
            Setting::InnerIterations,
            "inner_iterations",
            BaseType::Integer,
            "largest number of pseudo-time iterations per CFD step (time.inner_iterations)",
        ),
        (
            Setting::InnerDropOrders,
            "inner_drop_orders",
            BaseType::Real,
            "inner residual drop, orders of magnitude, that ends a CFD step \
             (time.inner_drop_orders)",
        ),
        (
            Setting::Threads,
            "threads",
            BaseType::Integer,
            "worker threads of the CFD, 0 for all cores (solver.threads)",
        ),
    ];
    for (s, name, t, d) in settings {
        table.push((name.into(), t, Role::Setting(s), d.into()));
    }
    for i in Input::ALL {
        table.push((
            i.name().into(),
            BaseType::Real,
            Role::Input(i),
            i.description().into(),
        ));
    }
    for c in Coefficient::ALL {
        table.push((
            coefficient_name(c).into(),
            BaseType::Real,
            Role::Output(Output::Coefficient(c)),
            format!(
                "{} coefficient{}",
                match c {
                    Coefficient::Cl => "lift",
                    Coefficient::Cd => "drag",
                    Coefficient::Cm => "pitching-moment",
                },
                if c == Coefficient::Cm {
                    " about the pivot, nose up"
                } else {
                    ""
                }
            ),
        ));
    }
    for c in Coefficient::ALL {
        for g in Parameter::ALL {
            table.push((
                format!("{}_{}", coefficient_name(c), g.suffix()),
                BaseType::Real,
                Role::Output(Output::Derivative(c, g)),
                format!(
                    "live stability derivative d{}/d{}, per {}",
                    coefficient_name(c),
                    g.suffix(),
                    match g {
                        Parameter::Alpha => "radian",
                        Parameter::AlphaDot | Parameter::Q => "rate times c/(2V)",
                        Parameter::AlphaDdot | Parameter::QDot => "rate times (c/(2V))^2",
                    }
                ),
            ));
        }
    }
    for c in Coefficient::ALL {
        table.push((
            format!("rom_error_{}", coefficient_name(c)),
            BaseType::Real,
            Role::Output(Output::RomError(c)),
            format!(
                "the linear model about the previous CFD step (its live derivatives) predicting \
                 this step's {0}, minus the CFD's {0}; 0 with fidelity = rom",
                coefficient_name(c)
            ),
        ));
    }
    table
        .into_iter()
        .enumerate()
        .map(|(i, (name, base_type, role, description))| Variable {
            value_reference: u32::try_from(i).expect("a short table"),
            name,
            base_type,
            role,
            description,
        })
        .collect()
}

/// The FMU's variables, in value-reference order.
pub fn variables() -> &'static [Variable] {
    static TABLE: OnceLock<Vec<Variable>> = OnceLock::new();
    TABLE.get_or_init(build)
}

/// The variable of value reference `vr`.
pub fn variable(vr: u32) -> Option<&'static Variable> {
    variables().get(vr as usize)
}

/// The value reference of a role (every role is in the table).
pub fn value_reference(role: Role) -> u32 {
    variables()
        .iter()
        .find(|v| v.role == role)
        .map(|v| v.value_reference)
        .expect("every role has a variable")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Value references are positions, names are unique, every output of the issue is there:
    /// Cl, Cd, Cm, the fifteen derivatives and the three monitor errors.
    #[test]
    fn table_is_consistent() {
        let table = variables();
        for (i, v) in table.iter().enumerate() {
            assert_eq!(v.value_reference as usize, i);
            assert_eq!(variable(v.value_reference), Some(v));
            assert_eq!(value_reference(v.role), v.value_reference);
        }
        let mut names: Vec<&str> = table.iter().map(|v| v.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), table.len());
        let outputs = table
            .iter()
            .filter(|v| matches!(v.role, Role::Output(_)))
            .count();
        assert_eq!(outputs, 3 + 15 + 3);
        assert!(names.contains(&"Cm_alphadot") && names.contains(&"rom_error_Cm"));
    }
}
