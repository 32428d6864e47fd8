//! Sensitivities of the flow to the five motion parameters and the stability derivatives they
//! give (docs/design.md sections 5 and 6): in the time domain ([`tangent`]) and in the frequency
//! domain ([`frequency`], with the transfer functions of the loads in [`transfer`]).

pub mod derivatives;
pub mod frequency;
pub mod reconstruction;
pub mod tangent;
pub mod transfer;

pub use derivatives::{
    Coefficient, Parameter, StabilityDerivatives, non_dimensional_parameters, thin_airfoil_guide,
};
pub use frequency::{
    FrequencyPreconditioner, FrequencySettings, FrequencySolver, HarmonicResponse, TimeSymbol,
};
pub use tangent::{TangentReport, TangentSeconds, TangentSettings, TangentSolver, TangentTime};
pub use transfer::{
    HarmonicKind, MotionDerivatives, Motions, SeparatedDerivatives, TimeDomainPoint,
    TransferFunctions,
};
