//! The rational fit of a sampled transfer function (DESIGN.md section 6.1): for samples
//! `H(i k_m)` over a band of reduced frequencies, the real coefficients of Roger's form
//!
//! ```text
//! H(s) = a0 + a1 s + a2 s^2 + sum_j r_j s / (s + b_j),     s = i k,  b_j > 0,
//! ```
//!
//! with `a0 = H(0)` given (the steady derivative) and kept exactly: every other term vanishes
//! at `s = 0`.
//!
//! Method: variable projection. For fixed lag roots `b` the model is linear in
//! `(a1, a2, r_j)`, found by linear least squares on the real and imaginary parts of all
//! samples (SVD of the column-scaled matrix). The roots are then the minimisers of the
//! projected residual `|(I - P(b)) (H - a0)|^2`, `P(b)` the projector on the columns, found by
//! Levenberg-Marquardt in `ln b_j` (so every root stays positive) with Kaufman's approximation
//! of the projected Jacobian, `J_j = -(I - P) (dA/d ln b_j) c`. Several starts per lag count:
//! roots spaced logarithmically over the band, and the previous count's roots plus one placed
//! in each gap between them, beyond either end and at either end of the band; the best fit
//! is kept.
//!
//! Error: the relative RMS over the band, `e = sqrt(sum_m |H_fit - H_m|^2 / sum_m |H_m|^2)`.
//! Lag count: the smallest count in `[min_lags, max_lags]` with `e <= tolerance`; if none
//! reaches it, the count with the smallest `e` (the fewest on a tie). Only well-conditioned
//! fits are chosen: each lag term `r s / (s + b)` is at most `|r|` in size, so residues whose
//! magnitudes add up to far more than the function itself ([`CANCELLATION_LIMIT`] times its
//! largest sample) cancel one another: nearly coincident roots fitted to the samples' noise,
//! which a time integration of the states would amplify. The one-lag fit is always admitted.

use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// One sample of a transfer function: `H` at `s = i k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencySample {
    /// Reduced frequency `k = omega c / (2V)`, positive.
    pub k: f64,
    /// The transfer function there.
    pub h: Complex<f64>,
}

/// Roger's rational function `a0 + a1 s + a2 s^2 + sum_j r_j s / (s + b_j)` of the
/// non-dimensional Laplace variable `s = (c / 2V) d/dt`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RationalFunction {
    /// `H(0)`, the steady derivative.
    pub a0: f64,
    /// Coefficient of `s`.
    pub a1: f64,
    /// Coefficient of `s^2`.
    pub a2: f64,
    /// Lag roots `b_j > 0`, ascending.
    pub poles: Vec<f64>,
    /// Residues `r_j`, one per root.
    pub residues: Vec<f64>,
}

impl RationalFunction {
    /// The quasi-steady function `a0 + a1 s + a2 s^2` (no lags).
    #[must_use]
    pub fn polynomial(a0: f64, a1: f64, a2: f64) -> Self {
        Self {
            a0,
            a1,
            a2,
            poles: Vec::new(),
            residues: Vec::new(),
        }
    }

    /// `H(s)` at a complex `s`.
    pub fn evaluate(&self, s: Complex<f64>) -> Complex<f64> {
        let lags: Complex<f64> = self
            .poles
            .iter()
            .zip(&self.residues)
            .map(|(&b, &r)| s * r / (s + b))
            .sum();
        s * (s * self.a2 + self.a1) + self.a0 + lags
    }

    /// The Taylor coefficients of `H` at `s = 0`: `[H(0), H'(0), H''(0) / 2]`, that is
    /// `[a0, a1 + sum r_j / b_j, a2 - sum r_j / b_j^2]`, the quasi-steady derivatives the
    /// function reduces to at low frequency.
    pub fn taylor_coefficients(&self) -> [f64; 3] {
        let (d1, d2) = self
            .poles
            .iter()
            .zip(&self.residues)
            .fold((0.0, 0.0), |(d1, d2), (&b, &r)| {
                (d1 + r / b, d2 - r / (b * b))
            });
        [self.a0, self.a1 + d1, self.a2 + d2]
    }
}

/// How the fit is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    /// Fewest lag roots tried; default 2.
    pub min_lags: usize,
    /// Most lag roots tried; default 6.
    pub max_lags: usize,
    /// Relative RMS error over the band that is good enough; default 1e-3.
    pub tolerance: f64,
    /// Whether `a2` is fitted (true, the default) or held at 0 (an input whose second rate
    /// the kinematics do not carry, such as `q^`).
    pub quadratic: bool,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            min_lags: 2,
            max_lags: 6,
            tolerance: 1e-3,
            quadratic: true,
        }
    }
}

/// A fit and its error over the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The fitted function.
    pub function: RationalFunction,
    /// Relative RMS error `sqrt(sum |H_fit - H|^2 / sum |H|^2)` over the samples.
    pub relative_rms: f64,
    /// Largest `|H_fit - H| / max |H|` over the samples.
    pub relative_max: f64,
}

/// The chosen fit and the error of every lag count tried.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// The fit of the chosen lag count.
    pub chosen: Fit,
    /// `(lags, relative RMS error)` for each count tried, ascending.
    pub errors_by_lags: Vec<(usize, f64)>,
}

/// Why a transfer function cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer real equations than unknowns.
    #[error("{samples} samples give {equations} real equations, too few for {unknowns} unknowns")]
    TooFewSamples {
        /// Samples given.
        samples: usize,
        /// Real equations (two per sample).
        equations: usize,
        /// Unknowns of the largest fit asked for.
        unknowns: usize,
    },
    /// A sample that is not at a positive, finite frequency or not finite.
    #[error("the sample at k = {k} is not usable: {reason}")]
    BadSample {
        /// Its reduced frequency.
        k: f64,
        /// What is wrong.
        reason: String,
    },
    /// The lag counts asked for are not `1 <= min_lags <= max_lags`.
    #[error("lag counts {min_lags}..={max_lags}: need 1 <= min_lags <= max_lags")]
    LagCounts {
        /// Fewest.
        min_lags: usize,
        /// Most.
        max_lags: usize,
    },
    /// The steady value is not finite.
    #[error("the steady value a0 = {0} is not finite")]
    SteadyValue(f64),
}

/// The least-squares problem for fixed roots: samples, the steady value, which terms.
struct Problem<'a> {
    samples: &'a [FrequencySample],
    a0: f64,
    quadratic: bool,
    /// `H_m - a0`, real parts then imaginary parts.
    target: DVector<f64>,
    /// `sum |H_m|^2`.
    norm2: f64,
}

/// The linear coefficients for fixed roots and what the projection needs.
struct Solution {
    /// `[a1, (a2), r_1 .. r_n]`.
    coefficients: DVector<f64>,
    /// `target - A c`.
    residual: DVector<f64>,
    /// Orthonormal basis of the columns of `A` (left singular vectors kept).
    basis: DMatrix<f64>,
}

impl<'a> Problem<'a> {
    fn new(samples: &'a [FrequencySample], a0: f64, quadratic: bool) -> Self {
        let m = samples.len();
        let target = DVector::from_fn(2 * m, |row, _| {
            let h = samples[row % m].h;
            if row < m { h.re - a0 } else { h.im }
        });
        let norm2 = samples.iter().map(|s| s.h.norm_sqr()).sum();
        Self {
            samples,
            a0,
            quadratic,
            target,
            norm2,
        }
    }

    fn polynomial_terms(&self) -> usize {
        if self.quadratic { 2 } else { 1 }
    }

    /// The real matrix of the basis functions at every sample, real parts over imaginary
    /// parts: `s`, (`s^2`), `s / (s + b_j)`.
    fn matrix(&self, poles: &[f64]) -> DMatrix<f64> {
        let m = self.samples.len();
        let p = self.polynomial_terms();
        DMatrix::from_fn(2 * m, p + poles.len(), |row, col| {
            let s = Complex::new(0.0, self.samples[row % m].k);
            let value = match col {
                0 => s,
                1 if p == 2 => s * s,
                _ => s / (s + poles[col - p]),
            };
            if row < m { value.re } else { value.im }
        })
    }

    fn solve(&self, poles: &[f64]) -> Solution {
        let a = self.matrix(poles);
        // Unit columns: s^2 and the lag terms differ by orders of magnitude over a band.
        let scales: Vec<f64> = a
            .column_iter()
            .map(|c| {
                let n = c.norm();
                if n > 0.0 { n } else { 1.0 }
            })
            .collect();
        let mut scaled = a.clone();
        for (mut c, s) in scaled.column_iter_mut().zip(&scales) {
            c /= *s;
        }
        let svd = scaled.svd(true, true);
        let largest = svd.singular_values.max();
        let cutoff = 1e-13 * largest;
        let scaled_solution = svd
            .solve(&self.target, cutoff)
            .expect("the SVD was computed with U and V");
        let coefficients = DVector::from_fn(scales.len(), |i, _| scaled_solution[i] / scales[i]);
        let residual = &self.target - &a * &coefficients;
        let u = svd.u.expect("computed with U");
        let kept: Vec<usize> = (0..svd.singular_values.len())
            .filter(|&i| svd.singular_values[i] > cutoff)
            .collect();
        let basis = DMatrix::from_fn(u.nrows(), kept.len(), |r, c| u[(r, kept[c])]);
        Solution {
            coefficients,
            residual,
            basis,
        }
    }

    /// Kaufman's approximation of the Jacobian of the projected residual in `ln b_j`.
    fn jacobian(&self, poles: &[f64], solution: &Solution) -> DMatrix<f64> {
        let m = self.samples.len();
        let p = self.polynomial_terms();
        let mut jacobian = DMatrix::zeros(2 * m, poles.len());
        for (j, &b) in poles.iter().enumerate() {
            let r = solution.coefficients[p + j];
            // d/d(ln b) of r s / (s + b) is -r b s / (s + b)^2.
            let v = DVector::from_fn(2 * m, |row, _| {
                let s = Complex::new(0.0, self.samples[row % m].k);
                let d = -s * (r * b) / ((s + b) * (s + b));
                if row < m { d.re } else { d.im }
            });
            let projected = &v - &solution.basis * (solution.basis.transpose() * &v);
            jacobian.set_column(j, &(-projected));
        }
        jacobian
    }

    fn cost(&self, poles: &[f64]) -> (f64, Solution) {
        let solution = self.solve(poles);
        (solution.residual.norm_squared(), solution)
    }

    /// Levenberg-Marquardt in `ln b` from `start`, each `ln b_j` kept in `bounds`.
    fn minimise(&self, start: &[f64], bounds: [f64; 2]) -> Vec<f64> {
        let clamp = |x: f64| x.clamp(bounds[0], bounds[1]);
        let mut theta: Vec<f64> = start.iter().map(|b| clamp(b.ln())).collect();
        let poles_of = |theta: &[f64]| theta.iter().map(|t| t.exp()).collect::<Vec<_>>();
        let (mut cost, mut solution) = self.cost(&poles_of(&theta));
        let mut lambda = 1e-3;
        for _ in 0..400 {
            if cost <= 1e-30 * self.norm2 {
                break;
            }
            let jacobian = self.jacobian(&poles_of(&theta), &solution);
            let gradient = jacobian.transpose() * &solution.residual;
            let normal = jacobian.transpose() * &jacobian;
            let mut improved = false;
            while lambda < 1e12 {
                let mut damped = normal.clone();
                for i in 0..theta.len() {
                    damped[(i, i)] += lambda * normal[(i, i)].max(1e-12);
                }
                let Some(step) = damped.lu().solve(&(-&gradient)) else {
                    lambda *= 4.0;
                    continue;
                };
                let trial: Vec<f64> = theta
                    .iter()
                    .zip(step.iter())
                    .map(|(t, d)| clamp(t + d))
                    .collect();
                let (trial_cost, trial_solution) = self.cost(&poles_of(&trial));
                if trial_cost < cost {
                    let relative = (cost - trial_cost) / cost;
                    let moved = step.amax();
                    theta = trial;
                    cost = trial_cost;
                    solution = trial_solution;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = relative > 1e-14 || moved > 1e-12;
                    break;
                }
                lambda *= 4.0;
            }
            if !improved {
                break;
            }
        }
        let mut poles = poles_of(&theta);
        poles.sort_by(f64::total_cmp);
        poles
    }

    /// The function of the roots `poles` and its errors over the samples.
    fn fit_at(&self, poles: Vec<f64>) -> Fit {
        let solution = self.solve(&poles);
        let c = &solution.coefficients;
        let p = self.polynomial_terms();
        let function = RationalFunction {
            a0: self.a0,
            a1: c[0],
            a2: if self.quadratic { c[1] } else { 0.0 },
            residues: (0..poles.len()).map(|j| c[p + j]).collect(),
            poles,
        };
        let (mut sum, mut largest_error, mut largest_value) = (0.0, 0.0f64, 0.0f64);
        for s in self.samples {
            let e = (function.evaluate(Complex::new(0.0, s.k)) - s.h).norm();
            sum += e * e;
            largest_error = largest_error.max(e);
            largest_value = largest_value.max(s.h.norm());
        }
        let relative = |x: f64, norm: f64| if norm > 0.0 { x / norm } else { x };
        Fit {
            function,
            relative_rms: relative(sum.sqrt(), self.norm2.sqrt()),
            relative_max: relative(largest_error, largest_value),
        }
    }
}

fn check(samples: &[FrequencySample], a0: f64) -> Result<[f64; 2], FitError> {
    if !a0.is_finite() {
        return Err(FitError::SteadyValue(a0));
    }
    for s in samples {
        let reason = if !(s.k.is_finite() && s.k > 0.0) {
            "the reduced frequency must be positive and finite"
        } else if !(s.h.re.is_finite() && s.h.im.is_finite()) {
            "the transfer function is not finite"
        } else {
            continue;
        };
        return Err(FitError::BadSample {
            k: s.k,
            reason: reason.to_owned(),
        });
    }
    let k_min = samples.iter().map(|s| s.k).fold(f64::INFINITY, f64::min);
    let k_max = samples.iter().map(|s| s.k).fold(0.0, f64::max);
    Ok([k_min, k_max])
}

/// Roots spaced logarithmically over `[k_min, k_max]`.
fn spread(n: usize, [k_min, k_max]: [f64; 2]) -> Vec<f64> {
    if n == 1 {
        return vec![(k_min * k_max).sqrt()];
    }
    (0..n)
        .map(|j| k_min * (k_max / k_min).powf(j as f64 / (n - 1) as f64))
        .collect()
}

/// How far outside the fitted band of reduced frequencies a lag root may lie, as a factor:
/// roots far outside it are indistinguishable from `a1` (large b) or a constant (small b).
pub(super) const ROOT_BAND_MARGIN: f64 = 1e3;

/// The fit with exactly `lags` roots of the samples `samples` about the steady value `a0`,
/// from the best of several starts (module docs); `previous` are the roots of a fit with one
/// root fewer, if known.
fn fit_count(problem: &Problem, lags: usize, band: [f64; 2], previous: Option<&[f64]>) -> Fit {
    let bounds = [
        (band[0] / ROOT_BAND_MARGIN).ln(),
        (band[1] * ROOT_BAND_MARGIN).ln(),
    ];
    let mut starts = vec![spread(lags, band)];
    if let Some(previous) = previous {
        // The previous roots with one more: in each gap between them, or beyond either end.
        let mut places: Vec<f64> = previous.windows(2).map(|w| (w[0] * w[1]).sqrt()).collect();
        let (lowest, highest) = (previous[0], previous[previous.len() - 1]);
        places.extend([lowest / 5.0, highest * 5.0, band[0], band[1]]);
        for place in places {
            let mut start = previous.to_vec();
            start.push(place);
            starts.push(start);
        }
    }
    starts
        .into_iter()
        .map(|start| problem.fit_at(problem.minimise(&start, bounds)))
        .min_by(|a, b| a.relative_rms.total_cmp(&b.relative_rms))
        .expect("at least one start")
}

/// Fits exactly `lags` roots to `samples` about the steady value `a0` (`quadratic`: whether
/// `a2` is fitted).
pub fn fit_with_lags(
    samples: &[FrequencySample],
    a0: f64,
    lags: usize,
    quadratic: bool,
) -> Result<Fit, FitError> {
    let settings = FitSettings {
        min_lags: lags,
        max_lags: lags,
        tolerance: 0.0,
        quadratic,
    };
    fit_transfer_function(samples, a0, &settings).map(|report| report.chosen)
}

/// How far the residues of a chosen fit may add up beyond the largest sample, `sum |r_j| <=
/// CANCELLATION_LIMIT max |H_m|`.
pub const CANCELLATION_LIMIT: f64 = 100.0;

/// Fits `samples` about the steady value `a0` with each lag count of `settings` and chooses
/// one by the error criterion of the module docs.
pub fn fit_transfer_function(
    samples: &[FrequencySample],
    a0: f64,
    settings: &FitSettings,
) -> Result<FitReport, FitError> {
    let (min_lags, max_lags) = (settings.min_lags, settings.max_lags);
    if min_lags == 0 || min_lags > max_lags {
        return Err(FitError::LagCounts { min_lags, max_lags });
    }
    let band = check(samples, a0)?;
    // Roots and residues, a1 and perhaps a2.
    let unknowns = 2 * max_lags + if settings.quadratic { 2 } else { 1 };
    if 2 * samples.len() < unknowns {
        return Err(FitError::TooFewSamples {
            samples: samples.len(),
            equations: 2 * samples.len(),
            unknowns,
        });
    }
    let problem = Problem::new(samples, a0, settings.quadratic);
    let mut fits: Vec<Fit> = Vec::new();
    let mut previous: Option<Vec<f64>> = None;
    for lags in 1..=max_lags {
        // Counts below `min_lags` only seed the next start.
        let fit = fit_count(&problem, lags, band, previous.as_deref());
        previous = Some(fit.function.poles.clone());
        if lags >= min_lags {
            fits.push(fit);
        }
    }
    let errors_by_lags = fits
        .iter()
        .map(|f| (f.function.poles.len(), f.relative_rms))
        .collect();
    let size = samples.iter().map(|m| m.h.norm()).fold(0.0, f64::max);
    let first = fits[0].function.poles.len();
    fits.retain(|f| {
        let residues: f64 = f.function.residues.iter().map(|r| r.abs()).sum();
        f.function.poles.len() == first || residues <= CANCELLATION_LIMIT * size
    });
    let chosen = match fits
        .iter()
        .position(|f| f.relative_rms <= settings.tolerance)
    {
        Some(i) => fits.swap_remove(i),
        None => fits
            .into_iter()
            .reduce(|best, f| {
                if f.relative_rms < best.relative_rms {
                    f
                } else {
                    best
                }
            })
            .expect("at least one lag count"),
    };
    Ok(FitReport {
        chosen,
        errors_by_lags,
    })
}

/// The static remainder `N(u) = c2 u^2 + c3 u^3` through steady points `(u_i, N_i)`, `u` the
/// angle from the reference (radians) and `N` what the steady curve adds there to the linear
/// `a0 u`: least squares in the two coefficients, the columns scaled by the largest `|u|` so
/// that the normal equations stay well conditioned. `u` must hold at least two distinct
/// non-zero angles ([`StaticCurve`](super::StaticCurve) checks it).
pub fn fit_static_remainder(u: &[f64], remainder: &[f64]) -> [f64; 2] {
    let scale = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let a = DMatrix::from_fn(u.len(), 2, |i, j| (u[i] / scale).powi(j as i32 + 2));
    let b = DVector::from_column_slice(remainder);
    let x = a
        .svd(true, true)
        .solve(&b, 1e-14)
        .expect("the SVD was computed with both factors");
    [x[0] / scale.powi(2), x[1] / scale.powi(3)]
}

/// The static remainders `[c2, c3]` of Cl, Cd and Cm about the steady state `reference`
/// (its coefficients) at `alpha_ref_deg` with the steady slopes `slopes` (the `a0` of alpha),
/// fitted to the steady `points` `(alpha_deg, [cl, cd, cm])`
/// ([`fit_static_remainder`]).
pub fn fit_static_remainders(
    alpha_ref_deg: f64,
    reference: [f64; 3],
    slopes: [f64; 3],
    points: &[(f64, [f64; 3])],
) -> [[f64; 2]; 3] {
    let u: Vec<f64> = points
        .iter()
        .map(|(a, _)| (a - alpha_ref_deg).to_radians())
        .collect();
    std::array::from_fn(|ci| {
        let remainder: Vec<f64> = points
            .iter()
            .zip(&u)
            .map(|((_, values), u)| values[ci] - reference[ci] - slopes[ci] * u)
            .collect();
        fit_static_remainder(&u, &remainder)
    })
}

/// `N(u) = c2 u^2 + c3 u^3` of the remainder `[c2, c3]`.
pub fn static_remainder([c2, c3]: [f64; 2], u: f64) -> f64 {
    u * u * (c2 + c3 * u)
}

/// `dN/du = 2 c2 u + 3 c3 u^2` of the remainder `[c2, c3]`.
pub fn static_remainder_slope([c2, c3]: [f64; 2], u: f64) -> f64 {
    u * (2.0 * c2 + 3.0 * c3 * u)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn band(n: usize, k_min: f64, k_max: f64) -> Vec<f64> {
        (0..n)
            .map(|i| k_min * (k_max / k_min).powf(i as f64 / (n - 1) as f64))
            .collect()
    }

    fn sample(f: impl Fn(Complex<f64>) -> Complex<f64>, ks: &[f64]) -> Vec<FrequencySample> {
        ks.iter()
            .map(|&k| FrequencySample {
                k,
                h: f(Complex::new(0.0, k)),
            })
            .collect()
    }

    fn exact() -> RationalFunction {
        RationalFunction {
            a0: 6.9,
            a1: 2.4,
            a2: -0.35,
            poles: vec![0.04, 0.27, 1.3],
            residues: vec![-1.7, 0.9, -0.6],
        }
    }

    /// Samples of an exactly rational function with three known roots are fitted by three
    /// roots that are the known ones, the linear coefficients too, to round-off of the
    /// least squares; the criterion (tolerance 1e-9) passes over two roots and picks three.
    #[test]
    fn exact_rational_function_is_recovered() {
        let truth = exact();
        let samples = sample(|s| truth.evaluate(s), &band(40, 0.005, 3.0));
        let report = fit_transfer_function(
            &samples,
            truth.a0,
            &FitSettings {
                tolerance: 1e-9,
                ..FitSettings::default()
            },
        )
        .unwrap();
        let f = &report.chosen.function;
        assert_eq!(f.poles.len(), 3, "{report:?}");
        assert!(report.errors_by_lags[0].1 > 1e-4, "{report:?}");
        for (b, expected) in f.poles.iter().zip(&truth.poles) {
            assert!((b / expected - 1.0).abs() < 1e-10, "{f:?}");
        }
        for (r, expected) in f.residues.iter().zip(&truth.residues) {
            assert!((r / expected - 1.0).abs() < 1e-10, "{f:?}");
        }
        assert!((f.a1 - truth.a1).abs() < 1e-10 && (f.a2 - truth.a2).abs() < 1e-10);
        assert!(report.chosen.relative_rms < 1e-12, "{report:?}");
        println!("exact rational: {:?}", report.errors_by_lags);
    }

    /// `a0` is the given steady value, bit for bit, whatever the samples say: `H(0)` of the
    /// fit is it.
    #[test]
    fn steady_value_is_kept_exactly() {
        let truth = exact();
        // Samples of a function whose own H(0) is 7.1, fitted about 6.9.
        let shifted = |s: Complex<f64>| truth.evaluate(s) + 0.2;
        let samples = sample(shifted, &band(30, 0.01, 2.0));
        let f = fit_with_lags(&samples, truth.a0, 3, true).unwrap().function;
        assert_eq!(f.a0.to_bits(), truth.a0.to_bits());
        assert_eq!(
            f.evaluate(Complex::new(0.0, 0.0)),
            Complex::new(truth.a0, 0.0)
        );
    }

    /// `H(s) = a0 + A s ln(1 + 1/s) = a0 + A int_0^1 s / (s + b) db`: a continuum of lag
    /// roots with a branch point at `s = 0` (`-A s ln s`, the `k ln k` of Theodorsen's
    /// function) and at `s = -1`. No finite sum is exact; the error over
    /// `k in [0.01, 1]` falls by more than half with every root added, below 1 % with two and
    /// below 1e-4 with six (measured 5.9e-3, 1.4e-3, 3.3e-4, 7.4e-5, 1.6e-5 for 2 to 6).
    #[test]
    fn branch_point_function_error_falls_with_the_lag_count() {
        let a = -3.0;
        let h = |s: Complex<f64>| s * (Complex::new(1.0, 0.0) + s.inv()).ln() * a + 5.0;
        let samples = sample(h, &band(48, 0.01, 1.0));
        let report = fit_transfer_function(
            &samples,
            5.0,
            &FitSettings {
                tolerance: 0.0,
                ..FitSettings::default()
            },
        )
        .unwrap();
        println!("s ln(1 + 1/s): {:?}", report.errors_by_lags);
        let errors: Vec<f64> = report.errors_by_lags.iter().map(|e| e.1).collect();
        for pair in errors.windows(2) {
            assert!(pair[1] < 0.5 * pair[0], "{errors:?}");
        }
        assert!(errors[0] < 1e-2, "{errors:?}");
        assert!(errors[errors.len() - 1] < 1e-4, "{errors:?}");
        let f = &report.chosen.function;
        assert!(f.poles.iter().all(|&b| b > 0.0), "{f:?}");
        // Held a2 = 0 (as for the q input), the fit is still good: the function has no s^2.
        let held = fit_with_lags(&samples, 5.0, 4, false).unwrap();
        assert_eq!(held.function.a2, 0.0);
        assert!(held.relative_rms < 1e-3, "{held:?}");
    }

    /// The Taylor coefficients at 0 are those of the series of each term:
    /// `r s / (s + b) = r s / b - r s^2 / b^2 + ...`.
    #[test]
    fn taylor_coefficients_are_the_series_at_zero() {
        let f = exact();
        let [c0, c1, c2] = f.taylor_coefficients();
        let at = |x: f64| f.evaluate(Complex::new(x, 0.0)).re;
        assert_eq!(c0, f.a0);
        let e = 1e-6;
        let d1 = (at(e) - at(-e)) / (2.0 * e);
        assert!((c1 / d1 - 1.0).abs() < 1e-6, "{c1} {d1}");
        let e = 1e-5;
        let d2 = (at(e) - 2.0 * at(0.0) + at(-e)) / (2.0 * e * e);
        assert!((c2 / d2 - 1.0).abs() < 1e-5, "{c2} {d2}");
    }

    #[test]
    fn unusable_samples_are_refused() {
        let mut samples = sample(|s| exact().evaluate(s), &band(20, 0.01, 1.0));
        samples[3].h.im = f64::NAN;
        let e = fit_with_lags(&samples, 6.9, 2, true).unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
        samples[3].h.im = 0.0;
        samples[4].k = 0.0;
        let e = fit_with_lags(&samples, 6.9, 2, true).unwrap_err();
        assert!(e.to_string().contains("positive"), "{e}");
        let few = sample(|s| exact().evaluate(s), &band(4, 0.01, 1.0));
        let e = fit_with_lags(&few, 6.9, 6, true).unwrap_err();
        assert!(matches!(e, FitError::TooFewSamples { .. }), "{e}");
    }

    /// A remainder that is a cubic is found exactly; the linear part is not in it.
    #[test]
    fn static_remainder_of_a_cubic_is_exact() {
        let u: Vec<f64> = [-1.0f64, -0.5, 0.25, 0.5, 1.0]
            .iter()
            .map(|d| d.to_radians())
            .collect();
        let remainder: Vec<f64> = u.iter().map(|u| 1.9 * u * u + 28.0 * u * u * u).collect();
        let [c2, c3] = fit_static_remainder(&u, &remainder);
        assert!((c2 - 1.9).abs() < 1e-10 * 1.9, "{c2}");
        assert!((c3 - 28.0).abs() < 1e-10 * 28.0, "{c3}");
        let [c2, c3] = fit_static_remainder(&u[1..4], &remainder[1..4]);
        assert!((c2 - 1.9).abs() < 1e-10 * 1.9 && (c3 - 28.0).abs() < 1e-10 * 28.0);
    }
}
