//! Sensitivities of the flow to the five motion parameters and the stability derivatives they
//! give (DESIGN.md sections 5 and 6).

pub mod derivatives;

pub use derivatives::{Coefficient, Parameter, StabilityDerivatives};
