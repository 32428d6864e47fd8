//! Linear stability of a section flying with a reduced-order model (issue 7): the eigenvalues
//! of the equations of motion linearised about their equilibrium, with the model's loads
//! linearised along the same motion.
//!
//! About the equilibrium (plunge `h_e`, pitch `theta_e`, at rest) the kinematics of
//! [`SectionMotion::kinematics`](crate::dynamics::motion::SectionMotion::kinematics) are, to
//! first order, `alpha = theta - h_dot / V`, `alpha_dot = theta_dot - h_ddot / V`,
//! `alpha_ddot = theta_ddot - h_dddot / V`, `q = theta_dot`, `q_dot = theta_ddot`, the speed
//! stays `V` and the flight-path angle is `-h_dot / V`. With `b = c / (2V)`, `q_inf = V^2 / 2`:
//!
//! ```text
//! F = q_inf [Cl_a (dtheta - h'/V) + Cl_ad b (theta' - h''/V) + Cl_add b^2 (theta'' - h'''/V)
//!            + Cl_q b theta' + Cl_qd b^2 theta'' - Cd_e h'/V]
//! M = q_inf [the same with the Cm derivatives, no drag term]
//! m h'' - S cos(theta_e) theta'' + C_h h' + K_h h = F
//! -S cos(theta_e) h'' + I theta'' + C_t theta' + K_t dtheta = M
//! ```
//!
//! Moving the loads to the left gives `P(s) x = 0` with `P(s) = A0 + A1 s + A2 s^2 + A3 s^3`
//! (the `h'''` term, from `Cl_alphaddot` through the plunge, makes it cubic); the eigenvalues
//! are the roots of `det P(s)`, found as the eigenvalues of its companion matrix. A free-to-pitch
//! rig is the pitch row and column alone. Each complex pair `s = sigma +- i omega_d` is a mode
//! of natural frequency `|s|` and damping ratio `-sigma / |s|`, the quantities the
//! identification of a recorded response reports.
//!
//! With the lag model ([`linear_stability_lag`]) each lag term `r s / (s + b)` of a transfer
//! function is written `r - r b / (s + b)`: a state `y' = -b y + u` (in chords `s`) driven by
//! the input itself, `u = dtheta - h'/V` or `u = theta' c / (2V)`, never by its rate. The
//! loads are then the polynomial terms above, with `a0 + sum r_j` in place of `a0`, plus
//! `-sum r_j b_j y_j`. The structure, its derivatives up to the second (and the plunge's
//! third, through `a2` of `H_alpha`) and the lag states form one first-order descriptor system
//! `E z' = A z`, `z = (x, x', x'', y)`, `x = (h, theta)` or `(theta)`; its finite eigenvalues
//! are found from the ordinary eigenvalues `mu` of `(A - sigma E)^{-1} E` (Schur form, shift
//! `sigma` off the spectrum) as `lambda = sigma + 1 / mu`, those with `|lambda|` beyond `1e6`
//! times the fastest structural or lag rate being the infinite eigenvalues of the algebraic
//! rows. No iteration on the frequency (no p-k method).

use crate::aero_model::AeroError;
use nalgebra::DMatrix;
use serde::Serialize;

use super::lag::{LagInput, LagModel};
use super::{ReferenceState, Rom};
use crate::dynamics::Section;
use crate::kinematics::Kinematics;
use crate::sensitivity::{Coefficient, Parameter};

/// A damped mode of the linearised system.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinearMode {
    /// Natural angular frequency `|s|`, rad per `c / a_inf`.
    pub frequency: f64,
    /// Reduced frequency `k = |s| c / (2V)`.
    pub reduced_frequency: f64,
    /// Damping ratio `-Re(s) / |s|` (negative: the mode grows).
    pub damping_ratio: f64,
}

/// The eigenvalues of the linearised coupled system.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearStability {
    /// Equilibrium pitch, degrees.
    pub equilibrium_theta_deg: f64,
    /// Equilibrium plunge, chords (0 for a free-to-pitch rig).
    pub equilibrium_h: f64,
    /// The oscillatory modes (complex pairs), ascending in frequency.
    pub modes: Vec<LinearMode>,
    /// The real eigenvalues, ascending (a positive one is a static divergence).
    pub real_eigenvalues: Vec<f64>,
}

/// Why the linear analysis could not be made.
#[derive(Debug, thiserror::Error)]
pub enum StabilityError {
    /// The model's loads at the equilibrium could not be evaluated.
    #[error("the reduced-order model cannot be evaluated at the equilibrium: {0}")]
    Model(AeroError),
    /// The aerodynamic stiffness cancels the spring: no equilibrium.
    #[error("no equilibrium: the aerodynamic stiffness q_inf Cm_alpha = {0} cancels the spring")]
    NoEquilibrium(f64),
    /// The characteristic polynomial vanishes identically.
    #[error("the characteristic polynomial of the linearised system vanishes identically")]
    Degenerate,
}

/// A polynomial in `s`, coefficients ascending.
type Polynomial = Vec<f64>;

fn multiply(a: &[f64], b: &[f64]) -> Polynomial {
    let mut product = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            product[i + j] += x * y;
        }
    }
    product
}

fn subtract(a: &[f64], b: &[f64]) -> Polynomial {
    (0..a.len().max(b.len()))
        .map(|i| a.get(i).unwrap_or(&0.0) - b.get(i).unwrap_or(&0.0))
        .collect()
}

/// The roots of `p` (ascending coefficients), as `(re, im)`. Coefficients below `1e-13` of the
/// largest at the top are dropped (round-off of a cancelled leading term); `s` is scaled by
/// `scale` so that the companion matrix is well balanced for roots near `scale`.
fn roots(p: &[f64], scale: f64) -> Result<Vec<(f64, f64)>, StabilityError> {
    let scaled: Vec<f64> = p
        .iter()
        .enumerate()
        .map(|(k, c)| c * scale.powi(k as i32))
        .collect();
    let largest = scaled.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if largest == 0.0 || !largest.is_finite() {
        return Err(StabilityError::Degenerate);
    }
    let degree = scaled
        .iter()
        .rposition(|c| c.abs() > 1e-13 * largest)
        .expect("a coefficient is the largest");
    if degree == 0 {
        return Ok(Vec::new());
    }
    let lead = scaled[degree];
    let companion = DMatrix::from_fn(degree, degree, |i, j| {
        if i == 0 {
            -scaled[degree - 1 - j] / lead
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    Ok(companion
        .complex_eigenvalues()
        .iter()
        .map(|z| (z.re * scale, z.im * scale))
        .collect())
}

/// Eigenvalues of `section` flying at speed `v` with the loads of `rom`, linearised about the
/// equilibrium the two reach together (module docs).
pub fn linear_stability(
    section: &Section,
    rom: &Rom,
    v: f64,
) -> Result<LinearStability, StabilityError> {
    let q_inf = 0.5 * v * v;
    let b = 1.0 / (2.0 * v);
    let d = rom.derivatives();
    let g = |c: Coefficient, p: Parameter| d.get(c, p);
    let at_rest = |theta: f64| {
        rom.coefficients(&Kinematics::steady(v, theta))
            .map_err(StabilityError::Model)
    };
    // The model is linear in theta: the spring balances the moment at one angle.
    let pitch_stiffness = section.pitch_stiffness - q_inf * g(Coefficient::Cm, Parameter::Alpha);
    if pitch_stiffness.abs() <= 1e-12 * section.pitch_stiffness {
        return Err(StabilityError::NoEquilibrium(
            q_inf * g(Coefficient::Cm, Parameter::Alpha),
        ));
    }
    let theta_e = section.rest_angle + q_inf * at_rest(section.rest_angle)?.cm / pitch_stiffness;
    let c_e = at_rest(theta_e)?;

    // Pitch row and column: I theta'' + C theta' + K theta = M.
    let [cm_a, cm_ad, cm_add, cm_q, cm_qd] = Parameter::ALL.map(|p| g(Coefficient::Cm, p));
    let pitch = vec![
        pitch_stiffness,
        section.pitch_damping - q_inf * b * (cm_ad + cm_q),
        section.inertia - q_inf * b * b * (cm_add + cm_qd),
    ];
    let scale = section
        .wind_off_frequencies()
        .into_iter()
        .fold(0.0, f64::max);
    let (characteristic, h_e) = match &section.plunge {
        None => (pitch, 0.0),
        Some(p) => {
            let [cl_a, cl_ad, cl_add, cl_q, cl_qd] = Parameter::ALL.map(|p| g(Coefficient::Cl, p));
            let coupling = p.static_moment * theta_e.cos();
            // P(s) entries, ascending in s: [[hh, ht], [th, tt]].
            let hh = vec![
                p.stiffness,
                p.damping + q_inf * (cl_a + c_e.cd) / v,
                p.mass + q_inf * b * cl_ad / v,
                q_inf * b * b * cl_add / v,
            ];
            let ht = vec![
                -q_inf * cl_a,
                -q_inf * b * (cl_ad + cl_q),
                -coupling - q_inf * b * b * (cl_add + cl_qd),
            ];
            let th = vec![
                0.0,
                q_inf * cm_a / v,
                -coupling + q_inf * b * cm_ad / v,
                q_inf * b * b * cm_add / v,
            ];
            (
                subtract(&multiply(&hh, &pitch), &multiply(&ht, &th)),
                q_inf * c_e.cl / p.stiffness,
            )
        }
    };
    Ok(classify(
        roots(&characteristic, scale)?,
        scale,
        b,
        theta_e,
        h_e,
    ))
}

/// The equilibrium of `section` at speed `v` under a model that is linear in theta with the
/// steady pitch stiffness `q_inf Cm_alpha` and the loads of `rom` at rest: the pitch there,
/// the loads there and the plunge.
fn equilibrium(
    section: &Section,
    rom: &Rom,
    v: f64,
) -> Result<(f64, crate::loads::ForceCoefficients<f64>, f64), StabilityError> {
    let q_inf = 0.5 * v * v;
    let cm_alpha = rom.derivatives().get(Coefficient::Cm, Parameter::Alpha);
    let at_rest = |theta: f64| {
        rom.coefficients(&Kinematics::steady(v, theta))
            .map_err(StabilityError::Model)
    };
    let pitch_stiffness = section.pitch_stiffness - q_inf * cm_alpha;
    if pitch_stiffness.abs() <= 1e-12 * section.pitch_stiffness {
        return Err(StabilityError::NoEquilibrium(q_inf * cm_alpha));
    }
    let theta_e = section.rest_angle + q_inf * at_rest(section.rest_angle)?.cm / pitch_stiffness;
    let c_e = at_rest(theta_e)?;
    let h_e = section.plunge.map_or(0.0, |p| q_inf * c_e.cl / p.stiffness);
    Ok((theta_e, c_e, h_e))
}

/// A polynomial in `d/dt` acting on each degree of freedom `(h, theta)`, ascending.
type Operator = [[f64; 4]; 2];

/// `[u, u', u'']` of an input as operators on `(h, theta)` (module docs), `u'` per chord
/// `c / 2`: `b = c / (2V)`.
fn input_operators(u: LagInput, v: f64) -> [Operator; 3] {
    let b = 1.0 / (2.0 * v);
    match u {
        LagInput::Alpha => [
            [[0.0, -1.0 / v, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]],
            [[0.0, 0.0, -b / v, 0.0], [0.0, b, 0.0, 0.0]],
            [[0.0, 0.0, 0.0, -b * b / v], [0.0, 0.0, b * b, 0.0]],
        ],
        LagInput::Q => [
            [[0.0; 4], [0.0, b, 0.0, 0.0]],
            [[0.0; 4], [0.0, 0.0, b * b, 0.0]],
            [[0.0; 4]; 2],
        ],
    }
}

/// Eigenvalues of `section` flying at speed `v` with the lag model `model`, rigid body and lag
/// states together as one linear system (module docs). The equilibrium is that of the steady
/// model, `C_ref + a0 (alpha - alpha_ref)`. Without lag roots the eigenvalues are those of
/// [`linear_stability`] with the model's quasi-steady derivatives.
pub fn linear_stability_lag(
    section: &Section,
    model: &LagModel,
    v: f64,
) -> Result<LinearStability, StabilityError> {
    let q_inf = 0.5 * v * v;
    let steady = Rom::new(
        ReferenceState {
            parameters: model.reference.parameters,
            coefficients: model.reference.coefficients,
        },
        model.quasi_steady_derivatives(),
    );
    let (theta_e, c_e, h_e) = equilibrium(section, &steady, v)?;
    // Degrees of freedom: (h, theta) of a typical section, (theta) of a rig.
    let dofs: Vec<usize> = if section.plunge.is_some() {
        vec![0, 1]
    } else {
        vec![1]
    };
    let n = dofs.len();
    // Which coefficient drives each degree of freedom: Cl the plunge, Cm the pitch.
    let driving = [Coefficient::Cl, Coefficient::Cm];
    // Left-hand side operators N[row][col], ascending in d/dt up to the third power.
    let mut operators = [[0.0f64; 4]; 4];
    let entry = |row: usize, col: usize| row * 2 + col;
    let coupling = section
        .plunge
        .map_or(0.0, |p| p.static_moment * theta_e.cos());
    if let Some(p) = &section.plunge {
        operators[entry(0, 0)] = [p.stiffness, p.damping + q_inf * c_e.cd / v, p.mass, 0.0];
        operators[entry(0, 1)][2] = -coupling;
        operators[entry(1, 0)][2] = -coupling;
    }
    operators[entry(1, 1)] = [
        section.pitch_stiffness,
        section.pitch_damping,
        section.inertia,
        0.0,
    ];
    // Lag states: (row of the equation, input, root, residue).
    let mut lags: Vec<(usize, LagInput, f64, f64)> = Vec::new();
    for (row, &c) in driving.iter().enumerate() {
        if !dofs.contains(&row) {
            continue;
        }
        for u in LagInput::ALL {
            let f = model.function(c, u);
            let lag_sum: f64 = f.residues.iter().sum();
            let weights = [f.a0 + lag_sum, f.a1, f.a2];
            for (weight, operator) in weights.iter().zip(input_operators(u, v)) {
                for col in 0..2 {
                    for (power, x) in operator[col].iter().enumerate() {
                        operators[entry(row, col)][power] -= q_inf * weight * x;
                    }
                }
            }
            for (&b, &r) in f.poles.iter().zip(&f.residues) {
                lags.push((row, u, b, r));
            }
        }
    }
    let m = lags.len();
    let size = 3 * n + m;
    let mut e = DMatrix::<f64>::zeros(size, size);
    let mut a = DMatrix::<f64>::zeros(size, size);
    for i in 0..2 * n {
        e[(i, i)] = 1.0;
        a[(i, i + n)] = 1.0;
    }
    for (i, &row) in dofs.iter().enumerate() {
        for (j, &col) in dofs.iter().enumerate() {
            let op = operators[entry(row, col)];
            e[(2 * n + i, 2 * n + j)] = op[3];
            for power in 0..3 {
                a[(2 * n + i, power * n + j)] = -op[power];
            }
        }
    }
    let mut fastest_lag = 0.0f64;
    for (k, &(row, u, b, r)) in lags.iter().enumerate() {
        let i = dofs
            .iter()
            .position(|&d| d == row)
            .expect("a driven degree of freedom");
        // The loads' -q_inf (-r b y) moved to the left.
        a[(2 * n + i, 3 * n + k)] = -q_inf * r * b;
        let z = 3 * n + k;
        e[(z, z)] = 1.0;
        // dy/dt = 2V (-b y + u), u = U0 x + U1 x'.
        a[(z, z)] = -2.0 * v * b;
        let [u0, _, _] = input_operators(u, v);
        for (j, &col) in dofs.iter().enumerate() {
            a[(z, j)] = 2.0 * v * u0[col][0];
            a[(z, n + j)] = 2.0 * v * u0[col][1];
        }
        fastest_lag = fastest_lag.max(2.0 * v * b);
    }
    let scale = section
        .wind_off_frequencies()
        .into_iter()
        .fold(fastest_lag, f64::max);
    let eigenvalues = descriptor_eigenvalues(&e, &a, scale)?;
    let b = 1.0 / (2.0 * v);
    Ok(classify(eigenvalues, scale, b, theta_e, h_e))
}

/// The linear stability of eigenvalues `(re, im)` about the equilibrium `(theta_e, h_e)`: the
/// complex pairs as modes (frequency, reduced frequency with semi-chord `b`, damping ratio),
/// ascending, and the real eigenvalues (imaginary part below 1e-9 of `scale`), ascending.
fn classify(
    eigenvalues: impl IntoIterator<Item = (f64, f64)>,
    scale: f64,
    b: f64,
    theta_e: f64,
    h_e: f64,
) -> LinearStability {
    let mut modes = Vec::new();
    let mut real_eigenvalues = Vec::new();
    for (re, im) in eigenvalues {
        if im.abs() <= 1e-9 * re.hypot(im).max(scale) {
            real_eigenvalues.push(re);
        } else if im > 0.0 {
            let frequency = re.hypot(im);
            modes.push(LinearMode {
                frequency,
                reduced_frequency: frequency * b,
                damping_ratio: -re / frequency,
            });
        }
    }
    modes.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    real_eigenvalues.sort_by(f64::total_cmp);
    LinearStability {
        equilibrium_theta_deg: theta_e.to_degrees(),
        equilibrium_h: h_e,
        modes,
        real_eigenvalues,
    }
}

/// The finite eigenvalues `(re, im)` of `E z' = A z` by shift and invert (module docs);
/// `scale` is the size of the eigenvalues expected.
fn descriptor_eigenvalues(
    e: &DMatrix<f64>,
    a: &DMatrix<f64>,
    scale: f64,
) -> Result<Vec<(f64, f64)>, StabilityError> {
    // A shift on the unstable real axis, off any eigenvalue a real model would have exactly.
    for sigma in [
        0.6180339887 * scale,
        std::f64::consts::SQRT_2 * scale,
        std::f64::consts::E * scale,
    ] {
        let Some(inverse) = (a - e * sigma).lu().solve(e) else {
            continue;
        };
        if !inverse.iter().all(|x| x.is_finite()) {
            continue;
        }
        let limit = 1e6 * scale;
        return Ok(inverse
            .complex_eigenvalues()
            .iter()
            .filter(|mu| mu.norm() * limit > 1.0)
            .map(|mu| {
                let lambda = mu.inv() + sigma;
                (lambda.re, lambda.im)
            })
            .filter(|(re, im)| re.hypot(*im) < limit)
            .collect());
    }
    Err(StabilityError::Degenerate)
}

/// The lowest speed of a sweep at which the section loses stability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlutterPoint {
    /// The swept parameter (a typical section's reduced velocity `U* = V / (b omega_alpha)`)
    /// at which the least damped mode's damping ratio crosses zero.
    pub reduced_velocity: f64,
    /// Frequency of the mode there, rad per `c / a_inf`.
    pub frequency: f64,
    /// Its reduced frequency `k = omega c / (2V)`.
    pub reduced_frequency: f64,
}

/// The smallest damping ratio of the oscillatory modes, or `-inf` with a positive real
/// eigenvalue (divergence).
fn least_damping(s: &LinearStability) -> f64 {
    if s.real_eigenvalues.iter().any(|&x| x > 0.0) {
        return f64::NEG_INFINITY;
    }
    s.modes
        .iter()
        .map(|m| m.damping_ratio)
        .fold(f64::INFINITY, f64::min)
}

/// What a sweep of the reduced velocity found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlutterSweep {
    /// Every point of the sweep is stable.
    Stable,
    /// The first point of the sweep is already unstable: no flutter speed within it.
    UnstableThroughout,
    /// The least damped mode loses its damping here.
    Crossing(FlutterPoint),
}

/// Sweeps `reduced_velocities` (ascending) through `analysis` (the linear stability at one
/// reduced velocity) and refines the first crossing of the least damping ratio through zero
/// by bisection to `1e-8` relative.
pub fn flutter_sweep(
    reduced_velocities: &[f64],
    analysis: impl Fn(f64) -> Result<LinearStability, StabilityError>,
) -> Result<FlutterSweep, StabilityError> {
    let mut previous: Option<(f64, f64)> = None;
    for &u in reduced_velocities {
        let zeta = least_damping(&analysis(u)?);
        if previous.is_none() && zeta <= 0.0 {
            return Ok(FlutterSweep::UnstableThroughout);
        }
        if let Some((u0, zeta0)) = previous
            && zeta0 > 0.0
            && zeta <= 0.0
        {
            let (mut lo, mut hi) = (u0, u);
            while hi - lo > 1e-8 * hi {
                let mid = 0.5 * (lo + hi);
                if least_damping(&analysis(mid)?) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let at = analysis(hi)?;
            let mode = at
                .modes
                .iter()
                .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
                .copied();
            return Ok(FlutterSweep::Crossing(FlutterPoint {
                reduced_velocity: hi,
                frequency: mode.map_or(0.0, |m| m.frequency),
                reduced_frequency: mode.map_or(0.0, |m| m.reduced_frequency),
            }));
        }
        previous = Some((u, zeta));
    }
    Ok(FlutterSweep::Stable)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::dynamics::Plunge;
    use crate::loads::ForceCoefficients;
    use crate::rom::ReferenceState;
    use crate::sensitivity::StabilityDerivatives;

    const V: f64 = 0.5;

    fn rom(derivatives: StabilityDerivatives) -> Rom {
        Rom::new(
            ReferenceState {
                parameters: [0.0; 5],
                coefficients: ForceCoefficients::default(),
            },
            derivatives,
        )
    }

    /// A free-to-pitch rig with the pitch damping `damping`, at rest at 0 (test values).
    pub(crate) fn rig(damping: f64) -> Section {
        Section {
            pivot: [0.25, 0.0],
            inertia: 40.0,
            pitch_stiffness: 0.169,
            pitch_damping: damping,
            rest_angle: 0.0,
            plunge: None,
            stops: None,
        }
    }

    fn typical_section() -> Section {
        Section {
            plunge: Some(Plunge {
                mass: 78.54,
                static_moment: 9.817,
                stiffness: 2.182,
                damping: 0.0,
            }),
            inertia: 4.909,
            pitch_stiffness: 0.5454,
            ..rig(0.0)
        }
    }

    /// Without aerodynamic loads the eigenvalues are the wind-off ones: `+- i sqrt(K/I)` for the
    /// rig, the two roots of the frequency equation for the typical section, and the damped
    /// rig's `omega_n` and `zeta` are those of its damper.
    #[test]
    fn zero_aerodynamics_gives_the_wind_off_eigenvalues() {
        let none = rom(StabilityDerivatives::default());
        for section in [rig(0.0), typical_section()] {
            let s = linear_stability(&section, &none, V).unwrap();
            let expected = section.wind_off_frequencies();
            assert_eq!(s.modes.len(), expected.len(), "{s:?}");
            assert!(s.real_eigenvalues.is_empty(), "{s:?}");
            for (m, w) in s.modes.iter().zip(&expected) {
                assert!((m.frequency / w - 1.0).abs() < 1e-12, "{m:?} vs {w}");
                assert!(m.damping_ratio.abs() < 1e-12, "{m:?}");
            }
        }
        let damped = rig(2.0 * 0.03 * (0.169f64 * 40.0).sqrt());
        let m = linear_stability(&damped, &none, V).unwrap().modes[0];
        assert!(
            (m.frequency - (0.169f64 / 40.0).sqrt()).abs() < 1e-14,
            "{m:?}"
        );
        assert!((m.damping_ratio - 0.03).abs() < 1e-13, "{m:?}");
    }

    /// The rig with the pitch-damping derivative alone, `Cm_q`: the moment `q_inf Cm_q q c/(2V)`
    /// is a damper `C = -q_inf Cm_q / (2V)`, so `zeta = C / (2 sqrt(K I))` and the natural
    /// frequency stays `sqrt(K/I)`; `Cm_alpha` adds `-q_inf Cm_alpha` to the stiffness, the
    /// second rates `-q_inf (Cm_alphaddot + Cm_qdot) / (2V)^2` to the inertia.
    #[test]
    fn pitch_damping_derivative_gives_the_closed_form_damping() {
        let q_inf = 0.5 * V * V;
        let (k, i): (f64, f64) = (0.169, 40.0);
        let mut d = StabilityDerivatives::default();
        d.cm[Parameter::Q.index()] = -std::f64::consts::FRAC_PI_2;
        let m = linear_stability(&rig(0.0), &rom(d), V).unwrap().modes[0];
        let c = q_inf * std::f64::consts::FRAC_PI_2 / (2.0 * V);
        assert!((m.frequency - (k / i).sqrt()).abs() < 1e-14, "{m:?}");
        assert!((m.damping_ratio - c / (2.0 * (k * i).sqrt())).abs() < 1e-14);
        d.cm[Parameter::Alpha.index()] = -0.3;
        d.cm[Parameter::AlphaDdot.index()] = 7.6;
        d.cm[Parameter::QDot.index()] = -0.9;
        let m = linear_stability(&rig(0.0), &rom(d), V).unwrap().modes[0];
        let (k, i) = (k + q_inf * 0.3, i - q_inf * 6.7 / (4.0 * V * V));
        assert!((m.frequency - (k / i).sqrt()).abs() < 1e-14, "{m:?}");
        assert!((m.damping_ratio - c / (2.0 * (k * i).sqrt())).abs() < 1e-14);
    }

    /// A rig whose damper `C = 1 - u` loses its damping at `u = 1`: the sweep finds the
    /// crossing there to the bisection's tolerance with the undamped frequency `sqrt(K/I)`; a
    /// sweep starting past it is unstable throughout, one ending before it stable.
    #[test]
    fn flutter_sweep_finds_the_loss_of_damping() {
        let none = rom(StabilityDerivatives::default());
        let analysis = |u: f64| linear_stability(&rig(1.0 - u), &none, V);
        let sweep: Vec<f64> = (0..=40).map(|i| 0.05 * i as f64).collect();
        let FlutterSweep::Crossing(f) = flutter_sweep(&sweep, analysis).unwrap() else {
            panic!("no crossing");
        };
        assert!((f.reduced_velocity - 1.0).abs() < 2e-8, "{f:?}");
        assert!(
            (f.frequency - (0.169f64 / 40.0).sqrt()).abs() < 1e-9,
            "{f:?}"
        );
        assert_eq!(
            flutter_sweep(&[1.5, 2.0], analysis).unwrap(),
            FlutterSweep::UnstableThroughout
        );
        assert_eq!(
            flutter_sweep(&[0.2, 0.5, 0.9], analysis).unwrap(),
            FlutterSweep::Stable
        );
    }

    /// The plunge alone (no static unbalance, no moment derivatives) with lift from alpha and
    /// alpha_ddot: `a3 s^3 + a2 s^2 + a1 s + a0` with `a3 = q_inf Cl_alphaddot b^2 / V` (the
    /// plunge jerk in alpha_ddot), `a2 = m`, `a1 = q_inf Cl_alpha / V`, `a0 = K_h`. Routh: it is
    /// stable while `a2 a1 > a3 a0`; on the boundary its roots are `+- i sqrt(a0 / a2)` and
    /// `-a2 / a3`. A positive `Cl_alphaddot` large enough (the CFD's 1445 is) destabilises the
    /// plunge, whatever the pitch does.
    #[test]
    fn plunge_jerk_term_destabilises_past_the_routh_boundary() {
        let q_inf = 0.5 * V * V;
        let b = 1.0 / (2.0 * V);
        let mut section = typical_section();
        let p = section.plunge.as_mut().unwrap();
        p.static_moment = 0.0;
        let (m, k_h) = (p.mass, p.stiffness);
        let cl_alpha = 7.3;
        let (a2, a1, a0) = (m, q_inf * cl_alpha / V, k_h);
        let boundary = a2 * a1 / a0 / (q_inf * b * b / V);
        let plunge_mode = |cl_alphaddot: f64| {
            let mut d = StabilityDerivatives::default();
            d.cl[Parameter::Alpha.index()] = cl_alpha;
            d.cl[Parameter::AlphaDdot.index()] = cl_alphaddot;
            let s = linear_stability(&section, &rom(d), V).unwrap();
            let pitch = (section.pitch_stiffness / section.inertia).sqrt();
            let plunge: Vec<_> = s
                .modes
                .iter()
                .filter(|m| (m.frequency / pitch - 1.0).abs() > 1e-9)
                .copied()
                .collect();
            assert_eq!(plunge.len(), 1, "{s:?}");
            assert_eq!(s.real_eigenvalues.len(), 1, "{s:?}");
            (plunge[0], s.real_eigenvalues[0])
        };
        let (on, real) = plunge_mode(boundary);
        assert!(on.damping_ratio.abs() < 1e-9, "{on:?}");
        assert!(
            (on.frequency / (a0 / a2).sqrt() - 1.0).abs() < 1e-9,
            "{on:?}"
        );
        assert!((real / (-a2 / (q_inf * b * b * boundary / V)) - 1.0).abs() < 1e-9);
        assert!(plunge_mode(0.9 * boundary).0.damping_ratio > 0.0);
        assert!(plunge_mode(1.1 * boundary).0.damping_ratio < 0.0);
        println!("Routh boundary Cl_alphaddot = {boundary}");
    }

    /// The determinant expansion of the typical section: each eigenvalue makes `P(s)` singular
    /// (its smallest singular value vanishes), with every derivative non-zero, the plunge's
    /// third-order term included.
    #[test]
    fn eigenvalues_make_the_coupled_matrix_singular() {
        let d = StabilityDerivatives {
            cl: [7.3, -40.0, 500.0, 7.7, -35.0],
            cd: [0.03, 0.0, 0.0, 0.0, 0.0],
            cm: [0.03, -1.3, 7.6, -0.9, -0.9],
        };
        let section = typical_section();
        let s = linear_stability(&section, &rom(d), V).unwrap();
        assert_eq!(s.modes.len(), 2, "{s:?}");
        assert_eq!(s.real_eigenvalues.len(), 1, "{s:?}");
        let q = 0.125;
        let b = 1.0;
        let p = section.plunge.unwrap();
        let matrix = |re: f64, im: f64| {
            let z = nalgebra::Complex::new(re, im);
            let poly = |c: &[f64]| {
                c.iter()
                    .rev()
                    .fold(nalgebra::Complex::new(0.0, 0.0), |acc, x| acc * z + x)
            };
            let coupling = p.static_moment * s.equilibrium_theta_deg.to_radians().cos();
            nalgebra::Matrix2::new(
                poly(&[
                    p.stiffness,
                    q * (d.cl[0] + d.cd[0] * s.equilibrium_theta_deg.to_radians()) / V,
                    p.mass + q * b * d.cl[1] / V,
                    q * b * b * d.cl[2] / V,
                ]),
                poly(&[
                    -q * d.cl[0],
                    -q * b * (d.cl[1] + d.cl[3]),
                    -coupling - q * (d.cl[2] + d.cl[4]),
                ]),
                poly(&[
                    0.0,
                    q * d.cm[0] / V,
                    -coupling + q * d.cm[1] / V,
                    q * d.cm[2] / V,
                ]),
                poly(&[
                    section.pitch_stiffness - q * d.cm[0],
                    -q * (d.cm[1] + d.cm[3]),
                    section.inertia - q * (d.cm[2] + d.cm[4]),
                ]),
            )
        };
        for m in &s.modes {
            let re = -m.damping_ratio * m.frequency;
            let im = m.frequency * (1.0 - m.damping_ratio.powi(2)).sqrt();
            let sv = matrix(re, im).singular_values();
            assert!(sv[1] < 1e-12 * sv[0], "{m:?}: {sv:?}");
        }
    }

    fn lag_model(roots: bool) -> LagModel {
        let mut m = crate::rom::lag::tests::model();
        m.reference.parameters = [0.0; 5];
        m.reference.coefficients = ForceCoefficients::default();
        if !roots {
            for f in m.functions.iter_mut().flatten() {
                f.poles.clear();
                f.residues.clear();
            }
        }
        m
    }

    fn assert_same(a: &LinearStability, b: &LinearStability) {
        assert_eq!(a.modes.len(), b.modes.len(), "{a:?} {b:?}");
        for (x, y) in a.modes.iter().zip(&b.modes) {
            assert!(
                (x.frequency / y.frequency - 1.0).abs() < 1e-9,
                "{x:?} {y:?}"
            );
            assert!(
                (x.damping_ratio - y.damping_ratio).abs() < 1e-9,
                "{x:?} {y:?}"
            );
        }
        assert_eq!(
            a.real_eigenvalues.len(),
            b.real_eigenvalues.len(),
            "{a:?} {b:?}"
        );
        for (x, y) in a.real_eigenvalues.iter().zip(&b.real_eigenvalues) {
            // A root six orders faster than the structure (the plunge jerk term's) comes out
            // of either method to about 1e-8 only.
            let tolerance = if x.abs() > 1e3 { 1e-7 } else { 1e-9 };
            assert!((x / y - 1.0).abs() < tolerance, "{x} {y}");
        }
        assert!((a.equilibrium_theta_deg - b.equilibrium_theta_deg).abs() < 1e-12);
    }

    /// Without lag roots the descriptor system has the eigenvalues of the Taylor model's
    /// characteristic polynomial, rig and typical section, every derivative non-zero (the
    /// plunge jerk term included): to 1e-9, and 1e-7 for a real root far beyond the others.
    #[test]
    fn lag_model_without_roots_has_the_taylor_eigenvalues() {
        let m = lag_model(false);
        let taylor = rom(m.quasi_steady_derivatives());
        for section in [rig(0.01), typical_section()] {
            let lag = linear_stability_lag(&section, &m, V).unwrap();
            let expected = linear_stability(&section, &taylor, V).unwrap();
            assert_same(&lag, &expected);
        }
    }

    /// A rig with one lag on `Cm_alpha`, `Cm = a0 theta + r s / (s + b) theta`: in time
    /// `(I D^2 + C D + K - q_inf a0)(D + d) - q_inf r D = 0`, `d = 2 V b`, a cubic whose roots
    /// (from its companion matrix) are the eigenvalues.
    #[test]
    fn rig_with_one_lag_has_the_roots_of_its_cubic() {
        let (a0, r, b) = (-0.3, -0.8, 0.1);
        let mut m = lag_model(false);
        for f in m.functions.iter_mut().flatten() {
            *f = crate::rom::RationalFunction::polynomial(0.0, 0.0, 0.0);
        }
        m.functions[2][0] = crate::rom::RationalFunction {
            a0,
            a1: 0.0,
            a2: 0.0,
            poles: vec![b],
            residues: vec![r],
        };
        let section = rig(0.02);
        let s = linear_stability_lag(&section, &m, V).unwrap();
        let q = 0.5 * V * V;
        let d = 2.0 * V * b;
        let (i, c, k) = (
            section.inertia,
            section.pitch_damping,
            section.pitch_stiffness,
        );
        let cubic = [(k - q * a0) * d, c * d + k - q * a0 - q * r, i * d + c, i];
        let expected = roots(&cubic, 0.1).unwrap();
        let pair = expected.iter().find(|z| z.1 > 0.0).unwrap();
        let real = expected.iter().find(|z| z.1.abs() < 1e-12).unwrap();
        assert_eq!((s.modes.len(), s.real_eigenvalues.len()), (1, 1), "{s:?}");
        let mode = s.modes[0];
        assert!(
            (mode.frequency / pair.0.hypot(pair.1) - 1.0).abs() < 1e-10,
            "{s:?}"
        );
        assert!((mode.damping_ratio + pair.0 / pair.0.hypot(pair.1)).abs() < 1e-10);
        assert!(
            (s.real_eigenvalues[0] / real.0 - 1.0).abs() < 1e-10,
            "{s:?}"
        );
        // The lag (r < 0 on a moment that follows alpha) takes energy out of the pitch: it
        // damps beyond the structural damper alone.
        let damper_alone = linear_stability(&section, &rom(StabilityDerivatives::default()), V)
            .unwrap()
            .modes[0];
        assert!(mode.damping_ratio > damper_alone.damping_ratio, "{mode:?}");
    }

    /// Every oscillatory eigenvalue `lambda` of the typical section with lag states makes the
    /// 2 x 2 matrix of the section with the exact transfer functions singular:
    /// `u_alpha = theta - lambda h / V`, `u_q = lambda theta c / (2V)`, `H` at `s = lambda c / (2V)`.
    #[test]
    fn lag_eigenvalues_make_the_transfer_function_matrix_singular() {
        let m = lag_model(true);
        let section = typical_section();
        let s = linear_stability_lag(&section, &m, V).unwrap();
        assert_eq!(s.modes.len(), 2, "{s:?}");
        // One real root per lag state of Cl and Cm (seven; the Cd root does not enter the
        // section), and the plunge jerk term's.
        assert_eq!(s.real_eigenvalues.len(), 7 + 1, "{s:?}");
        let q = 0.5 * V * V;
        let b = 1.0 / (2.0 * V);
        let p = section.plunge.unwrap();
        let theta_e = s.equilibrium_theta_deg.to_radians();
        let cd_e =
            m.reference.coefficients.cd + m.function(Coefficient::Cd, LagInput::Alpha).a0 * theta_e;
        for mode in &s.modes {
            let re = -mode.damping_ratio * mode.frequency;
            let im = mode.frequency * (1.0 - mode.damping_ratio.powi(2)).sqrt();
            let z = nalgebra::Complex::new(re, im);
            let h = |c, u| m.function(c, u).evaluate(z * b);
            let coupling = p.static_moment * theta_e.cos();
            let lift_theta =
                h(Coefficient::Cl, LagInput::Alpha) + h(Coefficient::Cl, LagInput::Q) * z * b;
            let moment_theta =
                h(Coefficient::Cm, LagInput::Alpha) + h(Coefficient::Cm, LagInput::Q) * z * b;
            let matrix = nalgebra::Matrix2::new(
                z * z * p.mass
                    + z * p.damping
                    + p.stiffness
                    + h(Coefficient::Cl, LagInput::Alpha) * z * (q / V)
                    + z * (q * cd_e / V),
                -z * z * coupling - lift_theta * q,
                -z * z * coupling + h(Coefficient::Cm, LagInput::Alpha) * z * (q / V),
                z * z * section.inertia + section.pitch_stiffness - moment_theta * q,
            );
            let sv = matrix.singular_values();
            assert!(sv[1] < 1e-10 * sv[0], "{mode:?}: {sv:?}");
        }
    }
}
