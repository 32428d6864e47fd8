//! Transfer functions of the loads and the dynamic derivatives at a reduced frequency, from
//! the frequency-domain tangents (docs/design.md section 5.1).
//!
//! Non-dimensional throughout: reduced frequency `k = w c / (2V)`, rates per `c / (2V)`,
//! `q^ = q c / (2V)`. With `C_hat_g` per unit parameter in solver units (chord 1):
//!
//! ```text
//! H_alpha = C_hat_alpha + i w C_hat_alphadot          alpha moves, q held (plunge)
//! H_q     = 2V (C_hat_q + i w C_hat_qdot)             q^ moves, alpha held
//! H_pitch = H_alpha + i k H_q                         q = alpha_dot (wind-tunnel pitching)
//! ```
//!
//! For a motion `alpha1 sin(w t)` the first harmonic of a coefficient is
//! `alpha1 Im(H e^{i w t}) = alpha1 |H| sin(w t + arg H)`: in-phase derivative `Re H`,
//! damping (quadrature) derivative `Im H / k`. From pitch the in-phase part is
//! `C_alpha - k^2 (C_alphaddot + C_qdot)` and the damping `C_q + C_alphadot`; from plunge the
//! damping is `C_alphadot`; `H_q` separates `C_q(k) = Re H_q` and `C_qdot(k) = Im H_q / k`, and
//! given the steady `C_alpha`, `C_alphaddot(k) = (C_alpha - Re H_alpha) / k^2`.

use serde::{Deserialize, Serialize};

use crate::loads::ForceCoefficients;
use crate::sensitivity::derivatives::Coefficient;
use crate::sensitivity::frequency::{C64, HarmonicResponse};

/// A forced harmonic motion of the time-domain solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HarmonicKind {
    /// Pitching about the pivot, `q = alpha_dot`.
    Pitch,
    /// Plunging, `q = 0`.
    Plunge,
}

/// The first harmonic of a forced run of the time-domain solver, as in-phase and damping
/// derivatives (the same definitions as [`MotionDerivatives`], from the last complete cycle):
/// the time-domain points of a frequency-response plot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeDomainPoint {
    /// The motion.
    pub motion: HarmonicKind,
    /// Reduced frequency.
    pub k: f64,
    /// Amplitude of the motion, degrees.
    pub alpha1_deg: f64,
    /// `Re H` of Cl, per radian.
    pub cl_in_phase: f64,
    /// `Im H / k` of Cl.
    pub cl_damping: f64,
    /// `Re H` of Cm, per radian.
    pub cm_in_phase: f64,
    /// `Im H / k` of Cm.
    pub cm_damping: f64,
}

impl TimeDomainPoint {
    /// The point of a motion `alpha1 sin(w t)` whose Cl and Cm have the first harmonics
    /// `amplitude sin(w t + phase)`, given as `(amplitude, phase_deg)`.
    pub fn new(
        motion: HarmonicKind,
        k: f64,
        alpha1_deg: f64,
        cl: (f64, f64),
        cm: (f64, f64),
    ) -> Self {
        let h = |(amplitude, phase_deg): (f64, f64)| {
            C64::from_polar(amplitude / alpha1_deg.to_radians(), phase_deg.to_radians())
        };
        let (hl, hm) = (h(cl), h(cm));
        Self {
            motion,
            k,
            alpha1_deg,
            cl_in_phase: hl.re,
            cl_damping: hl.im / k,
            cm_in_phase: hm.re,
            cm_damping: hm.im / k,
        }
    }
}

/// The transfer functions of Cl, Cd and Cm at one reduced frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferFunctions {
    /// Reduced frequency `k = w c / (2V)`.
    pub k: f64,
    /// Loads per radian of alpha with q held (plunge).
    pub h_alpha: ForceCoefficients<C64>,
    /// Loads per unit `q^` with alpha held.
    pub h_q: ForceCoefficients<C64>,
    /// Loads per radian of pitch (`q = alpha_dot`).
    pub h_pitch: ForceCoefficients<C64>,
}

/// In-phase and damping derivatives, amplitude and phase of one motion's first harmonic.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MotionDerivatives {
    /// `Re H` of Cl, per radian.
    pub cl_in_phase: f64,
    /// `Im H / k` of Cl.
    pub cl_damping: f64,
    /// `|H|` of Cl: first-harmonic amplitude per radian of motion.
    pub cl_amplitude: f64,
    /// `arg H` of Cl in degrees: the phase lead over the motion.
    pub cl_phase_deg: f64,
    /// The same for Cd.
    pub cd_in_phase: f64,
    /// The same for Cd.
    pub cd_damping: f64,
    /// The same for Cd.
    pub cd_amplitude: f64,
    /// The same for Cd.
    pub cd_phase_deg: f64,
    /// The same for Cm about the pivot.
    pub cm_in_phase: f64,
    /// The same for Cm.
    pub cm_damping: f64,
    /// The same for Cm.
    pub cm_amplitude: f64,
    /// The same for Cm.
    pub cm_phase_deg: f64,
}

/// The derivatives separated at the motion's own frequency.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SeparatedDerivatives {
    /// `Re H_q` of Cl.
    pub cl_q: f64,
    /// `Im H_alpha / k` of Cl.
    pub cl_alphadot: f64,
    /// `Im H_q / k` of Cl.
    pub cl_qdot: f64,
    /// `(Cl_alpha - Re H_alpha) / k^2`, with the steady `Cl_alpha`.
    pub cl_alphaddot: f64,
    /// The same for Cd.
    pub cd_q: f64,
    /// The same for Cd.
    pub cd_alphadot: f64,
    /// The same for Cd.
    pub cd_qdot: f64,
    /// The same for Cd.
    pub cd_alphaddot: f64,
    /// The same for Cm.
    pub cm_q: f64,
    /// The same for Cm.
    pub cm_alphadot: f64,
    /// The same for Cm.
    pub cm_qdot: f64,
    /// The same for Cm.
    pub cm_alphaddot: f64,
}

/// One quantity's response to the motions, from its tangents `c` of the parameters of
/// [`crate::sensitivity::frequency::FORCED`] at angular frequency `omega` and speed `v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motions {
    /// Per radian of alpha with q held: `c_alpha + i w c_alphadot`.
    pub plunge: C64,
    /// Per unit `q^` with alpha held: `2V (c_q + i w c_qdot)`.
    pub q: C64,
    /// Per radian of pitch (`q = alpha_dot`): `H_alpha + i k H_q`.
    pub pitch: C64,
}

impl Motions {
    /// The three motions of one quantity.
    pub fn of(c: [C64; 4], omega: f64, v: f64) -> Self {
        let iw = C64::new(0.0, omega);
        let plunge = c[0] + iw * c[1];
        let q = (c[2] + iw * c[3]) * (2.0 * v);
        Self {
            plunge,
            q,
            pitch: plunge + C64::new(0.0, omega / (2.0 * v)) * q,
        }
    }
}

fn select(c: &ForceCoefficients<C64>, coefficient: Coefficient) -> C64 {
    match coefficient {
        Coefficient::Cl => c.cl,
        Coefficient::Cd => c.cd,
        Coefficient::Cm => c.cm,
    }
}

fn map(c: &ForceCoefficients<[C64; 4]>, f: impl Fn([C64; 4]) -> C64) -> ForceCoefficients<C64> {
    ForceCoefficients {
        cl: f(c.cl),
        cd: f(c.cd),
        cm: f(c.cm),
    }
}

impl TransferFunctions {
    /// From a harmonic response at flight speed `v` (the Mach number; chord 1).
    pub fn new(response: &HarmonicResponse, v: f64) -> Self {
        let motions = |c: [C64; 4]| Motions::of(c, response.omega, v);
        let c = &response.coefficients;
        Self {
            k: response.omega / (2.0 * v),
            h_alpha: map(c, |c| motions(c).plunge),
            h_q: map(c, |c| motions(c).q),
            h_pitch: map(c, |c| motions(c).pitch),
        }
    }

    /// The first-harmonic derivatives of pitching (`q = alpha_dot`).
    pub fn pitch(&self) -> MotionDerivatives {
        self.motion(&self.h_pitch)
    }

    /// The first-harmonic derivatives of plunging (`q = 0`).
    pub fn plunge(&self) -> MotionDerivatives {
        self.motion(&self.h_alpha)
    }

    fn motion(&self, h: &ForceCoefficients<C64>) -> MotionDerivatives {
        let k = self.k;
        let of = |c| {
            let z = select(h, c);
            (z.re, z.im / k, z.norm(), z.arg().to_degrees())
        };
        let (a, b, c, d) = of(Coefficient::Cl);
        let (e, f, g, h) = of(Coefficient::Cd);
        let (i, j, l, m) = of(Coefficient::Cm);
        MotionDerivatives {
            cl_in_phase: a,
            cl_damping: b,
            cl_amplitude: c,
            cl_phase_deg: d,
            cd_in_phase: e,
            cd_damping: f,
            cd_amplitude: g,
            cd_phase_deg: h,
            cm_in_phase: i,
            cm_damping: j,
            cm_amplitude: l,
            cm_phase_deg: m,
        }
    }

    /// The derivatives separated at this frequency, with the steady `C_alpha` of Cl, Cd, Cm.
    pub fn separated(&self, steady_alpha: ForceCoefficients<f64>) -> SeparatedDerivatives {
        let k = self.k;
        let of = |c: Coefficient, c_alpha: f64| {
            let (ha, hq) = (select(&self.h_alpha, c), select(&self.h_q, c));
            (hq.re, ha.im / k, hq.im / k, (c_alpha - ha.re) / (k * k))
        };
        let (a, b, c, d) = of(Coefficient::Cl, steady_alpha.cl);
        let (e, f, g, h) = of(Coefficient::Cd, steady_alpha.cd);
        let (i, j, l, m) = of(Coefficient::Cm, steady_alpha.cm);
        SeparatedDerivatives {
            cl_q: a,
            cl_alphadot: b,
            cl_qdot: c,
            cl_alphaddot: d,
            cd_q: e,
            cd_alphadot: f,
            cd_qdot: g,
            cd_alphaddot: h,
            cm_q: i,
            cm_alphadot: j,
            cm_qdot: l,
            cm_alphaddot: m,
        }
    }

    /// The linear model's first harmonic of a coefficient for the motion `amplitude sin(w t)`
    /// at time `t` (solver units): `amplitude Im(H e^{i w t})`.
    pub fn harmonic(h: C64, amplitude: f64, omega: f64, t: f64) -> f64 {
        amplitude * (h * C64::from_polar(1.0, omega * t)).im
    }
}
