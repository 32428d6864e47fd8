//! Grid-convergence estimates of a quantity computed on a grid family refined by a constant
//! ratio: observed order, Richardson extrapolate and Roache's grid-convergence index.
//!
//! With `f1, f2, f3` the values on the finest, middle and coarsest of three grids and `r` the
//! refinement ratio (2 for a family whose coarser grid is every other line of the finer):
//!
//! ```text
//! p     = ln((f3 - f2) / (f2 - f1)) / ln r
//! f_ext = f1 + (f1 - f2) / (r^p - 1)
//! GCI   = 1.25 |(f2 - f1) / f1| / (r^p - 1)
//! ```
//!
//! (P. J. Roache, "Quantification of uncertainty in computational fluid dynamics", Annu. Rev.
//! Fluid Mech. 29, 1997; the factor 1.25 is his safety factor for three-grid studies.) The
//! formulas hold only where the error behaves like `C h^p`: the differences must have one
//! sign (monotone convergence). Oscillatory or stalled convergence has no observed order, and
//! then no error bar is given; an order far from the scheme's means the grids are not in the
//! asymptotic range, and the index is then no error bar either (docs/numerics.md, grid
//! convergence).

use serde::Serialize;

/// The Richardson estimate of one quantity from its three finest grids.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The observed order `p`; `None` where the differences change sign or vanish.
    pub observed_order: Option<f64>,
    /// The Richardson extrapolate `f_ext`.
    pub extrapolated: Option<f64>,
    /// The grid-convergence index of the finest grid, as a fraction of its value.
    pub gci_fine: Option<f64>,
    /// How the three values converge.
    pub behaviour: Behaviour,
}

/// How three values on successively finer grids approach their limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Behaviour {
    /// The differences have one sign and shrink: the estimate applies.
    Monotone,
    /// The differences have one sign and grow: the grids diverge from each other.
    Diverging,
    /// The differences change sign.
    Oscillatory,
    /// The two finest grids agree to round-off: nothing to extrapolate.
    Converged,
}

/// The estimate from `values`, ordered from the coarsest grid to the finest (at least three;
/// the three finest are used), with refinement ratio `ratio > 1` between neighbours.
///
/// # Panics
///
/// With fewer than three values or a ratio not above one: a caller's error, not the data's.
pub fn estimate(values: &[f64], ratio: f64) -> Estimate {
    assert!(
        values.len() >= 3,
        "three grids are needed, got {}",
        values.len()
    );
    assert!(
        ratio > 1.0,
        "the refinement ratio must exceed one, got {ratio}"
    );
    let n = values.len();
    let (f3, f2, f1) = (values[n - 3], values[n - 2], values[n - 1]);
    let (coarse_step, fine_step) = (f3 - f2, f2 - f1);
    let none = |behaviour| Estimate {
        observed_order: None,
        extrapolated: None,
        gci_fine: None,
        behaviour,
    };
    if fine_step.abs() <= 4.0 * f64::EPSILON * f1.abs().max(f2.abs()) {
        return Estimate {
            extrapolated: Some(f1),
            gci_fine: Some(0.0),
            ..none(Behaviour::Converged)
        };
    }
    let quotient = coarse_step / fine_step;
    if quotient <= 0.0 {
        return none(Behaviour::Oscillatory);
    }
    let p = quotient.ln() / ratio.ln();
    if p <= 0.0 {
        return Estimate {
            observed_order: Some(p),
            ..none(Behaviour::Diverging)
        };
    }
    let denominator = ratio.powf(p) - 1.0;
    Estimate {
        observed_order: Some(p),
        extrapolated: Some(f1 + (f1 - f2) / denominator),
        gci_fine: (f1 != 0.0).then(|| 1.25 * (fine_step / f1).abs() / denominator),
        behaviour: Behaviour::Monotone,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values of an exact power law `f(h) = f0 + C h^p` on `h = 1, 1/2, 1/4, 1/8` give back
    /// `p`, `f0` and the index `1.25 |C h1^p| (2^p - 1) / (2^p - 1) / |f1|` exactly.
    #[test]
    fn an_exact_power_law_gives_back_its_order_and_limit() {
        for (p, c) in [(2.0, 0.3), (1.0, -0.05), (0.5, 0.2)] {
            let f = |h: f64| 0.18 + c * h.powf(p);
            let values: Vec<f64> = [1.0, 0.5, 0.25, 0.125].into_iter().map(f).collect();
            let e = estimate(&values, 2.0);
            assert_eq!(e.behaviour, Behaviour::Monotone);
            assert!((e.observed_order.unwrap() - p).abs() < 1e-10, "{e:?}");
            assert!((e.extrapolated.unwrap() - 0.18).abs() < 1e-12, "{e:?}");
            let error = (f(0.125) - 0.18).abs() / f(0.125);
            assert!((e.gci_fine.unwrap() - 1.25 * error).abs() < 1e-12, "{e:?}");
        }
    }

    /// Differences of alternating sign have no order; growing ones diverge.
    #[test]
    fn oscillating_and_diverging_sequences_get_no_error_bar() {
        let e = estimate(&[1.0, 1.1, 1.05], 2.0);
        assert_eq!(e.behaviour, Behaviour::Oscillatory);
        assert!(e.gci_fine.is_none() && e.extrapolated.is_none());
        let e = estimate(&[1.0, 1.01, 1.03], 2.0);
        assert_eq!(e.behaviour, Behaviour::Diverging);
        assert!(e.observed_order.unwrap() < 0.0 && e.gci_fine.is_none());
    }

    /// Two finest grids that agree exactly are converged, with a zero index.
    #[test]
    fn agreeing_fine_grids_are_converged() {
        let e = estimate(&[0.9, 1.0, 1.0], 2.0);
        assert_eq!(e.behaviour, Behaviour::Converged);
        assert_eq!(e.gci_fine, Some(0.0));
    }
}
