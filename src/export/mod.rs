//! Derived models written for other tools.

pub mod jsbsim;
pub mod jsbsim_tables;
