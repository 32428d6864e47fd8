//! The linear analysis of a free response flown with a reduced-order model: the eigenvalues
//! of the scenario's section with the model ([`rom_stability`], `aerosens stability`), the
//! flutter sweep of a typical section's reduced velocity, and the mean live derivatives a CFD
//! run's analysis uses.

use serde::Serialize;

use super::DriverError;
use super::setup::{load_rom, load_section};
use crate::dynamics::{RigidBodyModel, TypicalSection};
use crate::rom::{FlutterSweep, LinearStability, ReducedModel, flutter_sweep};
use crate::scenario::{FreeResponse, Scenario};
use crate::sensitivity::{Coefficient, Parameter, StabilityDerivatives};

/// The mean of the derivatives `(t, d)` over the last `period` of the run (all of it if
/// shorter); `None` without derivatives.
pub(super) fn mean_of_last_period(
    derivatives: &[(f64, StabilityDerivatives)],
    period: f64,
) -> Option<StabilityDerivatives> {
    let t_end = derivatives.last()?.0;
    let last: Vec<&StabilityDerivatives> = derivatives
        .iter()
        .filter(|(t, _)| *t > t_end - period * (1.0 + 1e-9))
        .map(|(_, d)| d)
        .collect();
    let mut mean = StabilityDerivatives::default();
    let n = last.len() as f64;
    for g in Parameter::ALL {
        let i = g.index();
        for c in Coefficient::ALL {
            let m = last.iter().map(|d| d.get(c, g)).sum::<f64>() / n;
            match c {
                Coefficient::Cl => mean.cl[i] = m,
                Coefficient::Cd => mean.cd[i] = m,
                Coefficient::Cm => mean.cm[i] = m,
            }
        }
    }
    Some(mean)
}

/// The linear analysis of a section flying with a reduced-order model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityReport {
    /// Eigenvalues of the linearised coupled system.
    pub linear: LinearStability,
    /// What a sweep of a typical section's reduced velocity over
    /// `flutter_sweep_reduced_velocity` finds; `None` for a free-to-pitch rig.
    pub flutter: Option<FlutterSweep>,
    /// The reduced velocities swept (typical sections only).
    pub flutter_sweep_reduced_velocity: Option<[f64; 2]>,
}

/// The linear analysis of the scenario's section flying with its model file's reduced-order
/// model (`aero = "rom"`), without running: input errors as for a run, and one naming
/// `dynamics.aero` for a scenario that flies the CFD.
pub fn rom_stability(
    scenario: &Scenario,
    free: &FreeResponse,
) -> Result<StabilityReport, DriverError> {
    let Some(rom) = load_rom(scenario, free)? else {
        return Err(DriverError::DynamicsInput {
            origin: format!("scenario `{}` [dynamics]", scenario.case.name),
            message: "the linear analysis needs a model file: set aero = \"rom\" and \
                      rom_model"
                .to_owned(),
        });
    };
    let section = load_section(scenario, free)?;
    let v = scenario.flow.mach;
    let linear = rom
        .linear_stability(&section, v)
        .map_err(|error| DriverError::DynamicsInput {
            origin: format!("scenario `{}` [dynamics]", scenario.case.name),
            message: error.to_string(),
        })?;
    let typical = section.plunge.is_some();
    Ok(StabilityReport {
        linear,
        flutter: if typical {
            flutter_of(free, &rom, v)
        } else {
            None
        },
        flutter_sweep_reduced_velocity: typical.then_some(FLUTTER_SWEEP),
    })
}

/// Reduced velocities `U*` swept for the flutter point.
pub(super) const FLUTTER_SWEEP: [f64; 2] = [0.5, 30.0];

/// The sweep for the flutter point of the scenario's typical section flying with `rom` at
/// speed `v` (`None` if the model cannot be read again or the analysis fails), by a
/// sweep of its reduced velocity `U*` over [`FLUTTER_SWEEP`] in steps of 0.05 (the structure's
/// frequencies follow `U*` at the fixed Mach number of the model).
pub(super) fn flutter_of(free: &FreeResponse, rom: &ReducedModel, v: f64) -> Option<FlutterSweep> {
    let model = RigidBodyModel::from_file(&free.dynamics.model).ok()?;
    let RigidBodyModel::PitchPlunge(section) = model else {
        return None;
    };
    let [lo, hi] = FLUTTER_SWEEP;
    let n = ((hi - lo) / 0.05).round() as usize;
    let sweep: Vec<f64> = (0..=n).map(|i| lo + 0.05 * i as f64).collect();
    flutter_sweep(&sweep, |u| {
        let at = RigidBodyModel::PitchPlunge(TypicalSection {
            reduced_velocity: u,
            ..section.clone()
        });
        rom.linear_stability(&at.section(v), v)
    })
    .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean covers the samples within one period of the last, each derivative on its own.
    #[test]
    fn mean_is_over_the_last_period() {
        let sample = |t: f64| {
            let mut d = StabilityDerivatives::default();
            d.cl[Parameter::Alpha.index()] = t;
            d.cm[Parameter::QDot.index()] = -2.0 * t;
            (t, d)
        };
        let samples: Vec<_> = [1.0, 2.0, 3.0].into_iter().map(sample).collect();
        let mean = mean_of_last_period(&samples, 1.5).unwrap();
        assert_eq!(mean.cl[Parameter::Alpha.index()], 2.5);
        assert_eq!(mean.cm[Parameter::QDot.index()], -5.0);
        assert_eq!(mean.cd, [0.0; 5]);
        let all = mean_of_last_period(&samples, 10.0).unwrap();
        assert_eq!(all.cl[Parameter::Alpha.index()], 2.0);
        assert!(mean_of_last_period(&[], 1.0).is_none());
    }
}
