//! Derived models written for other tools.

pub mod jsbsim;
