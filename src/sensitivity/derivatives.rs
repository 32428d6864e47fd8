//! Stability derivatives in the flight-mechanics convention of docs/design.md section 3.
//!
//! The tangents give `dC/dg` in solver units (per radian, per `a_inf / c` for rates). Users
//! see them per radian and per non-dimensional rate: `q^ = q c / (2V)`,
//! `alpha_dot^ = alpha_dot c / (2V)`, `alpha_ddot^ = alpha_ddot (c / (2V))^2`,
//! `q_dot^ = q_dot (c / (2V))^2`, so `C_q = dC/dq * 2V / c` and so on (chord 1).

use serde::{Deserialize, Serialize};

use crate::kinematics::Kinematics;

/// The five motion parameters the sensitivities are taken with respect to, in the order of
/// the dual directions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Parameter {
    /// Angle of attack.
    Alpha,
    /// Rate of the angle of attack.
    AlphaDot,
    /// Its second rate.
    AlphaDdot,
    /// Pitch rate.
    Q,
    /// Pitch acceleration.
    QDot,
}

impl Parameter {
    /// All five, in the order of the dual directions.
    pub const ALL: [Parameter; 5] = [
        Parameter::Alpha,
        Parameter::AlphaDot,
        Parameter::AlphaDdot,
        Parameter::Q,
        Parameter::QDot,
    ];

    /// The suffix of the derivative names: `Cl_alpha`, `Cl_alphadot`, ...
    pub fn suffix(self) -> &'static str {
        match self {
            Parameter::Alpha => "alpha",
            Parameter::AlphaDot => "alphadot",
            Parameter::AlphaDdot => "alphaddot",
            Parameter::Q => "q",
            Parameter::QDot => "qdot",
        }
    }

    /// The index of the dual direction.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The factor from a derivative in solver units to one per non-dimensional parameter at
    /// speed `v` (chord 1): 1 for alpha, `2V` for the first rates, `(2V)^2` for the second.
    pub fn scale(self, v: f64) -> f64 {
        match self {
            Parameter::Alpha => 1.0,
            Parameter::AlphaDot | Parameter::Q => 2.0 * v,
            Parameter::AlphaDdot | Parameter::QDot => 4.0 * v * v,
        }
    }

    /// The parameter that makes it dynamic, whose tangent enters this one's equation as the
    /// lag term `- U_{g-1}` (docs/design.md section 5).
    pub fn lag(self) -> Option<Parameter> {
        match self {
            Parameter::Alpha | Parameter::Q => None,
            Parameter::AlphaDot => Some(Parameter::Alpha),
            Parameter::AlphaDdot => Some(Parameter::AlphaDot),
            Parameter::QDot => Some(Parameter::Q),
        }
    }
}

/// The five motion parameters made non-dimensional, indexed by [`Parameter::index`]:
/// `[alpha, alpha_dot^, alpha_ddot^, q^, q_dot^]`, each `g / Parameter::scale(V)` (chord 1), so
/// that `C_g^ g^ = (dC/dg) g` for a derivative `C_g^` from
/// [`StabilityDerivatives::from_solver_units`].
pub fn non_dimensional_parameters(kin: &Kinematics) -> [f64; 5] {
    let values = [kin.alpha, kin.alpha_dot, kin.alpha_ddot, kin.q, kin.q_dot];
    std::array::from_fn(|g| values[g] / Parameter::ALL[g].scale(kin.v))
}

/// Derivatives of Cl, Cd and Cm with respect to the five parameters, per radian and per
/// non-dimensional rate, indexed by [`Parameter::index`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StabilityDerivatives {
    /// `Cl_alpha, Cl_alphadot, Cl_alphaddot, Cl_q, Cl_qdot`.
    pub cl: [f64; 5],
    /// The same for Cd.
    pub cd: [f64; 5],
    /// The same for Cm about the pivot.
    pub cm: [f64; 5],
}

impl StabilityDerivatives {
    /// From derivatives in solver units at speed `v`.
    pub fn from_solver_units(cl: [f64; 5], cd: [f64; 5], cm: [f64; 5], v: f64) -> Self {
        let scale = |d: [f64; 5]| std::array::from_fn(|g| d[g] * Parameter::ALL[g].scale(v));
        Self {
            cl: scale(cl),
            cd: scale(cd),
            cm: scale(cm),
        }
    }

    /// One derivative by coefficient name (`"cl"`, `"cd"`, `"cm"`) and parameter.
    pub fn get(&self, coefficient: Coefficient, g: Parameter) -> f64 {
        match coefficient {
            Coefficient::Cl => self.cl[g.index()],
            Coefficient::Cd => self.cd[g.index()],
            Coefficient::Cm => self.cm[g.index()],
        }
    }

    /// Sets one derivative.
    pub fn set(&mut self, coefficient: Coefficient, g: Parameter, value: f64) {
        let row = match coefficient {
            Coefficient::Cl => &mut self.cl,
            Coefficient::Cd => &mut self.cd,
            Coefficient::Cm => &mut self.cm,
        };
        row[g.index()] = value;
    }

    /// `(name, value)` for all fifteen, named `cl_alpha`, ..., `cm_qdot`.
    pub fn named(&self) -> Vec<(String, f64)> {
        Coefficient::ALL
            .iter()
            .flat_map(|&c| {
                Parameter::ALL
                    .iter()
                    .map(move |&g| (format!("{}_{}", c.name(), g.suffix()), self.get(c, g)))
            })
            .collect()
    }
}

/// The loose theory guide of docs/design.md section 5.3 for a quarter-chord pivot: thin airfoil,
/// incompressible, with the Prandtl-Glauert factor `1 / sqrt(1 - M^2)` on the circulatory
/// `Cl_alpha = Cl_q = 2 pi`; apparent mass `Cl_alphadot = pi`, `Cl_qdot = pi / 2`;
/// `Cm_q = Cm_alphadot = -pi / 4`, `Cm_qdot = -3 pi / 16`, `Cm_alpha = 0`. `None` where the
/// guide gives nothing (drag, `alpha_ddot`). Thickness and compressibility move the values by
/// tens of percent: a check of signs and magnitudes only.
pub fn thin_airfoil_guide(coefficient: Coefficient, g: Parameter, mach: f64) -> Option<f64> {
    use std::f64::consts::PI;
    let beta = (1.0 - mach * mach).sqrt();
    match (coefficient, g) {
        (Coefficient::Cl, Parameter::Alpha | Parameter::Q) => Some(2.0 * PI / beta),
        (Coefficient::Cl, Parameter::AlphaDot) => Some(PI),
        (Coefficient::Cl, Parameter::QDot) => Some(PI / 2.0),
        (Coefficient::Cm, Parameter::Alpha) => Some(0.0),
        (Coefficient::Cm, Parameter::AlphaDot | Parameter::Q) => Some(-PI / 4.0),
        (Coefficient::Cm, Parameter::QDot) => Some(-3.0 * PI / 16.0),
        _ => None,
    }
}

/// The three force coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coefficient {
    /// Lift.
    Cl,
    /// Drag.
    Cd,
    /// Pitching moment.
    Cm,
}

impl Coefficient {
    /// All three.
    pub const ALL: [Coefficient; 3] = [Coefficient::Cl, Coefficient::Cd, Coefficient::Cm];

    /// Lower-case name, as in output keys.
    pub fn name(self) -> &'static str {
        match self {
            Coefficient::Cl => "cl",
            Coefficient::Cd => "cd",
            Coefficient::Cm => "cm",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pitch-rate derivative per `q^ = q c / (2V)` is `2V` times that per `q`.
    #[test]
    fn rates_are_made_non_dimensional_with_half_chord_over_speed() {
        let v = 0.5;
        let d = StabilityDerivatives::from_solver_units([1.0; 5], [0.0; 5], [2.0; 5], v);
        assert_eq!(d.cl, [1.0, 1.0, 1.0, 1.0, 1.0]);
        assert_eq!(d.get(Coefficient::Cm, Parameter::Alpha), 2.0);
        let v = 0.25;
        let d = StabilityDerivatives::from_solver_units([1.0; 5], [0.0; 5], [0.0; 5], v);
        assert_eq!(d.cl, [1.0, 0.5, 0.25, 0.5, 0.25]);
        assert_eq!(d.named()[3], ("cl_q".to_string(), 0.5));
    }
}
