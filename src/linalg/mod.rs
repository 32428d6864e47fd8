//! Linear algebra the solvers share: the scalar of a linear system (real or complex) and
//! restarted GMRES on flat vectors of it.

pub mod gmres;

pub use gmres::{Gmres, KrylovReport, solve_batch};

use nalgebra::{Complex, ComplexField};

/// The scalar of a linear system: `f64` for the flow and the time-domain tangents,
/// `Complex<f64>` for the frequency-domain tangents `(i w A + J) U_hat = -R_g`. It is also a
/// scalar of faer, whose sparse LU factors the first-order Jacobian exactly
/// ([`JacobianLu`](crate::flow::jacobian::JacobianLu)); faer's `c64` is the same
/// `num_complex::Complex<f64>` as nalgebra's.
pub trait SystemScalar:
    ComplexField<RealField = f64> + faer::traits::ComplexField + Copy + Send + Sync
{
}

impl SystemScalar for f64 {}

impl SystemScalar for Complex<f64> {}
