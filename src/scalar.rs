//! The scalar type the residual is generic over.
//!
//! The flow is evaluated with `f64`; the sensitivities with a forward-mode dual number carrying
//! the five tangent directions (`num_dual::DualSVec64<5>`). Both satisfy [`Real`], so the
//! residual, the boundary states and the force integration are written once.

use num_dual::{Dual64, DualNum, DualSVec64};

/// A real scalar for the residual: `f64` or a dual number over `f64`.
///
/// Everything the kernels need comes from `num_dual::DualNum` (arithmetic with `Self` and with
/// `f64`, `sqrt`, `powf`, `sin_cos`, ...). Comparisons that choose a branch (wave-speed minima,
/// upwinding) look at the real part only, [`Real::value`]; those are the non-differentiable
/// points of the scheme.
pub trait Real: DualNum<Primitive = f64> + Copy + Send + Sync {
    /// The real part.
    fn value(&self) -> f64 {
        self.re()
    }

    /// A constant (zero tangent).
    fn cst(x: f64) -> Self {
        Self::from(x)
    }

    /// Whether the value and every tangent are zero (a seeded zero is not).
    fn vanishes(&self) -> bool;
}

impl Real for f64 {
    fn vanishes(&self) -> bool {
        *self == 0.0
    }
}

impl Real for Dual64 {
    fn vanishes(&self) -> bool {
        self.re == 0.0 && self.eps == 0.0
    }
}

impl<const N: usize> Real for DualSVec64<N> {
    fn vanishes(&self) -> bool {
        self.re == 0.0 && self.eps.0.is_none_or(|e| e.iter().all(|x| *x == 0.0))
    }
}

/// The smaller of two scalars, chosen by real part.
#[inline]
pub fn min<T: Real>(a: T, b: T) -> T {
    if a.value() <= b.value() { a } else { b }
}

/// The larger of two scalars, chosen by real part.
#[inline]
pub fn max<T: Real>(a: T, b: T) -> T {
    if a.value() >= b.value() { a } else { b }
}
