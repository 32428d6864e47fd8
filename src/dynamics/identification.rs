//! Frequency and damping ratio of a recorded free response, with their uncertainty.
//!
//! The response is modelled as a constant plus `m` damped oscillations,
//!
//! ```text
//! y(t) = c + sum_k exp(-sigma_k t) (A_k cos(omega_k t) + B_k sin(omega_k t)),
//! ```
//!
//! fitted by least squares (Levenberg-Marquardt on all `1 + 4 m` parameters), started from
//! Prony's method: a linear prediction of order `2 m` of the differenced samples, whose
//! characteristic roots are `exp((-sigma_k +- i omega_k) dt)`. Each mode's natural frequency
//! is `omega_n = sqrt(omega^2 + sigma^2)`, its damping ratio `zeta = sigma / omega_n`. The
//! uncertainties are the formal one-sigma standard errors of the fit: the covariance
//! `s^2 (J^T J)^-1` with `s^2` the residual variance, propagated to `omega_n` and `zeta`. They
//! include what the model leaves out (a start transient, aerodynamic memory that is not
//! exponential) only through the size of the residual.

use nalgebra::{DMatrix, DVector};

/// One identified mode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FittedMode {
    /// Undamped natural angular frequency `omega_n`, rad per time unit.
    pub frequency: f64,
    /// Its standard error.
    pub frequency_std: f64,
    /// Damping ratio `zeta = sigma / omega_n`.
    pub damping_ratio: f64,
    /// Its standard error.
    pub damping_ratio_std: f64,
    /// Amplitude at the first sample, `sqrt(A^2 + B^2)`.
    pub amplitude: f64,
}

/// A fitted response.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModalFit {
    /// The modes, by ascending frequency.
    pub modes: Vec<FittedMode>,
    /// The constant `c`: the equilibrium the response decays to.
    pub offset: f64,
    /// Root mean square of the residual.
    pub residual_rms: f64,
    /// Samples fitted.
    pub samples: usize,
}

/// Why a response could not be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Too few samples for the parameters.
    #[error("{samples} samples are too few to fit {modes} damped oscillation(s)")]
    TooFewSamples {
        /// Samples given.
        samples: usize,
        /// Modes asked for.
        modes: usize,
    },
    /// The samples do not oscillate (Prony's roots are real), or the fit is singular.
    #[error("the response does not show {modes} damped oscillation(s)")]
    NotOscillatory {
        /// Modes asked for.
        modes: usize,
    },
}

/// Iteration limit of the Levenberg-Marquardt refinement.
const MAX_ITERATIONS: usize = 200;

/// Fits `modes` damped oscillations and a constant to the samples `y` at the uniformly spaced
/// times `t`.
pub fn fit_damped_modes(t: &[f64], y: &[f64], modes: usize) -> Result<ModalFit, FitError> {
    let n = t.len().min(y.len());
    let parameters = 1 + 4 * modes;
    if modes == 0 || n < 2 * parameters + 2 {
        return Err(FitError::TooFewSamples { samples: n, modes });
    }
    let not_oscillatory = FitError::NotOscillatory { modes };
    let t0 = t[0];
    let tau: Vec<f64> = t[..n].iter().map(|x| x - t0).collect();
    let dt = tau[1];
    let roots = prony(&y[..n], dt, modes).ok_or(not_oscillatory.clone())?;
    let mut p = linear_amplitudes(&tau, &y[..n], &roots).ok_or(not_oscillatory.clone())?;

    let target = DVector::from_column_slice(&y[..n]);
    let mut ssr = (&target - model(&tau, &p)).norm_squared();
    let mut lambda = 1e-3;
    for _ in 0..MAX_ITERATIONS {
        let j = jacobian(&tau, &p);
        let r = &target - model(&tau, &p);
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        let mut improved = false;
        for _ in 0..20 {
            let mut a = jtj.clone();
            for i in 0..parameters {
                a[(i, i)] += lambda * jtj[(i, i)].max(1e-300);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&g)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = &p + &step;
            let trial_ssr = (&target - model(&tau, &trial)).norm_squared();
            if trial_ssr <= ssr {
                let done = ssr - trial_ssr <= 1e-15 * ssr || step.norm() <= 1e-14 * trial.norm();
                p = trial;
                ssr = trial_ssr;
                lambda = (lambda / 10.0).max(1e-12);
                improved = !done;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }

    let j = jacobian(&tau, &p);
    let covariance = (j.transpose() * &j)
        .try_inverse()
        .ok_or(not_oscillatory.clone())?;
    let variance = ssr / (n - parameters) as f64;
    let mut fitted: Vec<FittedMode> = (0..modes)
        .map(|k| {
            let i = 1 + 4 * k;
            let (sigma, omega) = (p[i], p[i + 1]);
            let wn = sigma.hypot(omega);
            // Gradients of omega_n and zeta with respect to (sigma, omega).
            let d_wn = [sigma / wn, omega / wn];
            let d_zeta = [omega * omega / wn.powi(3), -sigma * omega / wn.powi(3)];
            let spread = |d: [f64; 2]| {
                let c = |a: usize, b: usize| covariance[(i + a, i + b)];
                (variance
                    * (d[0] * d[0] * c(0, 0) + 2.0 * d[0] * d[1] * c(0, 1) + d[1] * d[1] * c(1, 1)))
                .max(0.0)
                .sqrt()
            };
            FittedMode {
                frequency: wn,
                frequency_std: spread(d_wn),
                damping_ratio: sigma / wn,
                damping_ratio_std: spread(d_zeta),
                amplitude: p[i + 2].hypot(p[i + 3]),
            }
        })
        .collect();
    if fitted.iter().any(|m| !m.frequency.is_finite()) {
        return Err(not_oscillatory);
    }
    fitted.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    Ok(ModalFit {
        modes: fitted,
        offset: p[0],
        residual_rms: (ssr / n as f64).sqrt(),
        samples: n,
    })
}

/// Prony's method on the differences `y[i+1] - y[i]` (which removes the constant): the
/// `(sigma, omega)` of the `modes` complex root pairs of the least-squares linear prediction of
/// order `2 modes`, or `None` if they are not all oscillatory.
fn prony(y: &[f64], dt: f64, modes: usize) -> Option<Vec<(f64, f64)>> {
    let d: Vec<f64> = y.windows(2).map(|w| w[1] - w[0]).collect();
    let order = 2 * modes;
    let rows = d.len().checked_sub(order)?;
    let a = DMatrix::from_fn(rows, order, |r, c| d[r + order - 1 - c]);
    let b = DVector::from_fn(rows, |r, _| d[r + order]);
    let coefficients = a.svd(true, true).solve(&b, 1e-14).ok()?;
    // Companion matrix of z^order - a_1 z^(order-1) - ... - a_order.
    let companion = DMatrix::from_fn(order, order, |r, c| {
        if r == 0 {
            coefficients[c]
        } else if c + 1 == r {
            1.0
        } else {
            0.0
        }
    });
    let roots: Vec<(f64, f64)> = companion
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im > 0.0)
        .map(|z| {
            let s = z.ln() / dt;
            (-s.re, s.im)
        })
        .collect();
    (roots.len() == modes).then_some(roots)
}

/// The parameter vector with the constant and amplitudes from linear least squares at the
/// given `(sigma, omega)`.
fn linear_amplitudes(tau: &[f64], y: &[f64], roots: &[(f64, f64)]) -> Option<DVector<f64>> {
    let columns = 1 + 2 * roots.len();
    let a = DMatrix::from_fn(tau.len(), columns, |r, c| {
        if c == 0 {
            return 1.0;
        }
        let (sigma, omega) = roots[(c - 1) / 2];
        let decay = (-sigma * tau[r]).exp();
        if (c - 1) % 2 == 0 {
            decay * (omega * tau[r]).cos()
        } else {
            decay * (omega * tau[r]).sin()
        }
    });
    let b = DVector::from_column_slice(y);
    let linear = a.svd(true, true).solve(&b, 1e-14).ok()?;
    let mut p = DVector::zeros(1 + 4 * roots.len());
    p[0] = linear[0];
    for (k, (sigma, omega)) in roots.iter().enumerate() {
        p[1 + 4 * k] = *sigma;
        p[2 + 4 * k] = *omega;
        p[3 + 4 * k] = linear[1 + 2 * k];
        p[4 + 4 * k] = linear[2 + 2 * k];
    }
    Some(p)
}

/// The model `y(tau)` at parameters `p = (c, sigma_1, omega_1, A_1, B_1, ...)`.
fn model(tau: &[f64], p: &DVector<f64>) -> DVector<f64> {
    let modes = (p.len() - 1) / 4;
    DVector::from_fn(tau.len(), |r, _| {
        let t = tau[r];
        p[0] + (0..modes)
            .map(|k| {
                let i = 1 + 4 * k;
                let (s, c) = (p[i + 1] * t).sin_cos();
                (-p[i] * t).exp() * (p[i + 2] * c + p[i + 3] * s)
            })
            .sum::<f64>()
    })
}

/// `d y / d p` of [`model`].
fn jacobian(tau: &[f64], p: &DVector<f64>) -> DMatrix<f64> {
    let modes = (p.len() - 1) / 4;
    let mut j = DMatrix::zeros(tau.len(), p.len());
    for (r, &t) in tau.iter().enumerate() {
        j[(r, 0)] = 1.0;
        for k in 0..modes {
            let i = 1 + 4 * k;
            let (sigma, omega, a, b) = (p[i], p[i + 1], p[i + 2], p[i + 3]);
            let (s, c) = (omega * t).sin_cos();
            let e = (-sigma * t).exp();
            j[(r, i)] = -t * e * (a * c + b * s);
            j[(r, i + 1)] = t * e * (-a * s + b * c);
            j[(r, i + 2)] = e * c;
            j[(r, i + 3)] = e * s;
        }
    }
    j
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exact damped oscillation is identified to round-off, with a vanishing uncertainty.
    #[test]
    fn exact_damped_oscillation_is_recovered() {
        let (wn, zeta): (f64, f64) = (0.065, 0.04);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 1.5).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 0.08 + 0.017 * (-zeta * wn * t).exp() * (wd * t + 0.3).cos())
            .collect();
        let fit = fit_damped_modes(&t, &y, 1).unwrap();
        let m = fit.modes[0];
        assert!((m.frequency / wn - 1.0).abs() < 1e-10, "{fit:?}");
        assert!((m.damping_ratio / zeta - 1.0).abs() < 1e-8, "{fit:?}");
        assert!(
            (fit.offset - 0.08).abs() < 1e-12 && m.frequency_std < 1e-10,
            "{fit:?}"
        );
    }

    /// Two modes in one signal are separated.
    #[test]
    fn two_modes_are_separated() {
        let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.25).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                0.7 * (-0.01 * t).exp() * (0.16 * t).cos()
                    + 0.3 * (-0.02 * t).exp() * (0.4 * t).sin()
            })
            .collect();
        let fit = fit_damped_modes(&t, &y, 2).unwrap();
        let expected = [0.01f64.hypot(0.16), 0.02f64.hypot(0.4)];
        for (m, w) in fit.modes.iter().zip(expected) {
            assert!((m.frequency / w - 1.0).abs() < 1e-9, "{fit:?}");
        }
    }

    /// Noise gives a standard error of the size of the scatter of repeated fits, and the
    /// truth lies within a few standard errors.
    #[test]
    fn uncertainty_reflects_noise() {
        let (wn, zeta): (f64, f64) = (0.1, 0.05);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let t: Vec<f64> = (0..300).map(|i| i as f64).collect();
        // A deterministic pseudo-random sequence in [-0.5, 0.5).
        let mut state = 12345u64;
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let noise = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                (-zeta * wn * t).exp() * (wd * t).cos() + 1e-3 * noise
            })
            .collect();
        let m = fit_damped_modes(&t, &y, 1).unwrap().modes[0];
        assert!(m.frequency_std > 0.0 && m.damping_ratio_std > 0.0);
        assert!((m.frequency - wn).abs() < 4.0 * m.frequency_std, "{m:?}");
        assert!(
            (m.damping_ratio - zeta).abs() < 4.0 * m.damping_ratio_std,
            "{m:?}"
        );
        assert!(
            m.frequency_std < 1e-4 && m.damping_ratio_std < 1e-3,
            "{m:?}"
        );
    }
}
