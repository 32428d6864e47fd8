//! Sensitivities of the flow to the five motion parameters and the stability derivatives they
//! give (DESIGN.md sections 5 and 6).

pub mod derivatives;
pub mod reconstruction;
pub mod tangent;

pub use derivatives::{
    Coefficient, Parameter, StabilityDerivatives, non_dimensional_parameters, thin_airfoil_guide,
};
pub use tangent::{TangentReport, TangentSettings, TangentSolver, TangentTime};
