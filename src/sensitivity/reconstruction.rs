//! Force histories rebuilt from the derivative histories (docs/design.md section 6, the source
//! paper's Eqs. 22 and 23), and the agreement measure the verification reports.
//!
//! Along a maneuver, with the non-dimensional parameters `p = (alpha, alpha_dot^,
//! alpha_ddot^, q^, q_dot^)` (rates per `c/(2V)` and `(c/(2V))^2`),
//!
//! ```text
//! C(t) ~ C(0) + sum_g int_0^t C_g(t') dp_g/dt'(t') dt'
//! ```
//!
//! and each term is that derivative's contribution to `C(t) - C(0)`. The integral is taken by
//! the trapezoidal rule over the time steps, so it is second order in the step.

use crate::maneuver::Maneuver;
use crate::sensitivity::{Coefficient, Parameter, StabilityDerivatives};

/// Time rates of the five non-dimensional parameters along `maneuver` at `t`. The rates of
/// `alpha_ddot` and `q_dot` (which no `Kinematics` holds) are central differences of the
/// maneuver over `h = 1e-4` time units, accurate to `h^2` times the fifth derivative.
pub fn parameter_rates(maneuver: &dyn Maneuver, t: f64) -> [f64; 5] {
    let h = 1e-4;
    let k = maneuver.kinematics(t);
    let (kp, km) = (maneuver.kinematics(t + h), maneuver.kinematics(t - h));
    let alpha_dddot = (kp.alpha_ddot - km.alpha_ddot) / (2.0 * h);
    let q_ddot = (kp.q_dot - km.q_dot) / (2.0 * h);
    let s = |g: Parameter| 1.0 / g.scale(k.v);
    [
        k.alpha_dot,
        k.alpha_ddot * s(Parameter::AlphaDot),
        alpha_dddot * s(Parameter::AlphaDdot),
        k.q_dot * s(Parameter::Q),
        q_ddot * s(Parameter::QDot),
    ]
}

/// A coefficient history rebuilt from derivatives, with each derivative's contribution.
#[derive(Debug, Clone, PartialEq)]
pub struct Rebuilt {
    /// `C(0) + sum of the contributions` at each time.
    pub value: Vec<f64>,
    /// The contribution of each parameter's derivative (order of [`Parameter::ALL`]).
    pub contributions: Vec<[f64; 5]>,
}

/// Rebuilds coefficient `c` at the times `t` from its value `c0` at `t[0]`, the derivatives
/// and the parameter rates at each time, by the trapezoidal rule. `jump` is a step of the
/// parameters at `t[0]` (the motion's parameters at its start less those of the flow it
/// starts from, such as the `alpha_dot` a steady start does not have), taken with the
/// derivatives at `t[0]`.
pub fn rebuild(
    coefficient: Coefficient,
    c0: f64,
    t: &[f64],
    derivatives: &[StabilityDerivatives],
    rates: &[[f64; 5]],
    jump: [f64; 5],
) -> Rebuilt {
    let integrand = |n: usize| -> [f64; 5] {
        std::array::from_fn(|g| derivatives[n].get(coefficient, Parameter::ALL[g]) * rates[n][g])
    };
    let mut contributions = Vec::with_capacity(t.len());
    let mut sum: [f64; 5] =
        std::array::from_fn(|g| derivatives[0].get(coefficient, Parameter::ALL[g]) * jump[g]);
    contributions.push(sum);
    for n in 1..t.len() {
        let (a, b) = (integrand(n - 1), integrand(n));
        let dt = t[n] - t[n - 1];
        for g in 0..5 {
            sum[g] += 0.5 * dt * (a[g] + b[g]);
        }
        contributions.push(sum);
    }
    let value = contributions
        .iter()
        .map(|c| c0 + c.iter().sum::<f64>())
        .collect();
    Rebuilt {
        value,
        contributions,
    }
}

/// How far a model history is from a reference one: RMS and largest difference, each as a
/// percentage of the reference's peak-to-peak change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agreement {
    /// RMS difference, percent of the peak-to-peak change.
    pub rms_pct: f64,
    /// Largest difference, percent of the peak-to-peak change.
    pub max_pct: f64,
}

/// The agreement of `model` with `reference` over the same samples.
pub fn agreement(reference: &[f64], model: &[f64]) -> Agreement {
    let lo = reference.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = reference.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let range = hi - lo;
    let d: Vec<f64> = reference.iter().zip(model).map(|(r, m)| m - r).collect();
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
    let max = d.iter().map(|x| x.abs()).fold(0.0, f64::max);
    Agreement {
        rms_pct: 100.0 * rms / range,
        max_pct: 100.0 * max / range,
    }
}

/// The constant-coefficient linear model `C = C_ref + sum_g C_g (p_g - p_ref_g)` at the
/// non-dimensional parameters `p`.
pub fn linear_model(
    coefficient: Coefficient,
    c_ref: f64,
    p_ref: &[f64; 5],
    derivatives: &StabilityDerivatives,
    p: &[f64; 5],
) -> f64 {
    c_ref
        + Parameter::ALL
            .iter()
            .enumerate()
            .map(|(g, &param)| derivatives.get(coefficient, param) * (p[g] - p_ref[g]))
            .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maneuver::ForcedPitch;
    use crate::sensitivity::non_dimensional_parameters;

    /// A coefficient that is exactly linear in the parameters along the reference pitching
    /// motion is rebuilt from its (constant) derivatives with the trapezoidal rule's error,
    /// which falls at second order; its linear model is exact.
    #[test]
    fn a_linear_coefficient_is_rebuilt_at_second_order() {
        let m = ForcedPitch::new(0.5, 5.0, 0.2, 0.0814).unwrap();
        let d = StabilityDerivatives {
            cl: [7.0, -3.0, 2.0, 5.0, -1.5],
            cd: [0.0; 5],
            cm: [0.1, -0.5, 0.3, -1.0, 0.2],
        };
        let period = m.period().unwrap();
        let exact = |t: f64| {
            linear_model(
                Coefficient::Cl,
                0.5,
                &[0.0; 5],
                &d,
                &non_dimensional_parameters(&m.kinematics(t)),
            )
        };
        let error = |n: usize| {
            let t: Vec<f64> = (0..=n).map(|i| i as f64 * period / n as f64).collect();
            let rates: Vec<[f64; 5]> = t.iter().map(|&t| parameter_rates(&m, t)).collect();
            let r = rebuild(
                Coefficient::Cl,
                exact(0.0),
                &t,
                &vec![d; t.len()],
                &rates,
                [0.0; 5],
            );
            t.iter()
                .zip(&r.value)
                .map(|(&t, v)| (v - exact(t)).abs())
                .fold(0.0, f64::max)
        };
        let (e1, e2) = (error(64), error(128));
        let order = (e1 / e2).log2();
        assert!((order - 2.0).abs() < 0.05, "{e1} {e2} {order}");
        // Cl swings by about 7 x 2 x 0.2 deg = 0.049, and the trapezoidal rule's relative error
        // on a sinusoid sampled n times a period is (2 pi / n)^2 / 12, 2.0e-4 at n = 128.
        let bound = (2.0 * std::f64::consts::PI / 128.0).powi(2) / 12.0 * 0.049;
        assert!(e2 < bound, "{e2} against {bound}");
    }

    #[test]
    fn agreement_is_relative_to_the_peak_to_peak_change() {
        let a = agreement(&[0.0, 1.0, 2.0, 1.0], &[0.1, 1.0, 2.0, 0.9]);
        assert!((a.max_pct - 5.0).abs() < 1e-12);
        assert!((a.rms_pct - 100.0 * (0.02f64 / 4.0).sqrt() / 2.0).abs() < 1e-12);
    }
}
