#![warn(missing_docs)]
//! # aerosens
//!
//! Static and dynamic stability derivatives of an airfoil section from the 2-D Euler equations
//! solved in a frame fixed to the moving body, together with their sensitivity equations.
//!
//! Data flow:
//!
//! ```text
//! scenario (TOML) -> geometry::Grid -> flow residual (generic over the scalar type)
//!                                   -> time integration (steady: Newton-GMRES with a line
//!                                      Gauss-Seidel preconditioner; unsteady: BDF2 dual time)
//!                                   -> loads (Cl, Cd, Cm, Cp) -> output (CSV, VTK, PNG, JSON)
//! ```
//!
//! Module map:
//! - [`scalar`]: the `Real` trait the residual is generic over;
//! - [`gas`]: ideal-gas parameters and variable conversions;
//! - [`geometry`]: sections, O-grid generation, Plot3D files, grid quality, metrics;
//! - [`flow`]: numerical fluxes, reconstruction, boundary states, the residual, its block
//!   Jacobian, the force integral;
//! - [`linalg`]: restarted GMRES, the Krylov solver of the flow, the tangents and the
//!   frequency-domain tangents;
//! - [`time`]: pseudo-time and physical-time integrators;
//! - [`kinematics`]: the motion of the body frame at one instant;
//! - [`maneuver`]: prescribed motions (pitch, plunge, ramps, CSV histories) -> `Kinematics`;
//! - [`loads`]: the result types: force and moment coefficients, surface pressure points;
//! - [`grid_convergence`]: observed order, Richardson extrapolate and grid-convergence index
//!   of a quantity over a grid family;
//! - [`sensitivity`]: tangents of the flow to the motion parameters, stability derivatives;
//! - [`aero_model`]: the `AeroModel` interface drivers fly with (CFD or reduced-order model);
//! - [`cfd_model`]: the CFD (BDF2 dual time stepping) behind that interface;
//! - [`dynamics`]: pitch-plane rigid-body dynamics, plant backends and their coupling to the flow;
//! - [`scenario`]: the user's input file, validated;
//! - [`driver`]: runs a scenario and writes its results: [`driver::setup`] (grid,
//!   discretisation, steady start, maneuver, model files: what every run, `check`, `fmu` and
//!   the FMU build from), then the steady, unsteady (forced) and free-response drivers, and
//!   the grid-convergence study;
//! - [`database`]: envelope databases (Mach x alpha x k sweeps) on the local cores or as a
//!   Slurm job array, collected into a CSV table and plots;
//! - [`checkpoint`]: restart files of unsteady runs;
//! - [`output`]: CSV tables, VTK fields, PNG plots, the records the JSON summaries share;
//! - [`rom`]: the reduced-order model linear in the five parameters, and its model files;
//! - [`export`]: derived models for other tools (the JSBSim aerodynamics section of a model
//!   file, and the JSBSim tables of a database);
//! - [`fmi`]: the aerodynamic model as an FMI 2.0 Co-Simulation FMU (this crate's `cdylib`).

pub mod aero_model;
pub mod cfd_model;
pub mod checkpoint;
pub mod database;
pub mod driver;
pub mod dynamics;
pub mod export;
pub mod flow;
pub mod fmi;
pub mod gas;
pub mod geometry;
pub mod grid_convergence;
pub mod kinematics;
pub mod linalg;
pub mod loads;
pub mod maneuver;
pub mod output;
pub mod rom;
pub mod scalar;
pub mod scenario;
pub mod sensitivity;
pub mod time;
