//! Linear algebra the solvers share: restarted GMRES on flat vectors, real and complex.

pub mod gmres;

pub use gmres::{Gmres, KrylovReport};
