//! The records `summary.json` files share, written by the runs and read back by whoever builds
//! on them (a model from a run, a database from its points): one definition each, so a
//! writer and its reader cannot drift apart.

use std::marker::PhantomData;

use serde::de::{Error as _, IgnoredAny, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::loads::ForceCoefficients;
use crate::sensitivity::{Coefficient, Parameter, StabilityDerivatives};

/// The steady flow a run converged: its case, conditions, grid and loads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyRecord {
    /// Scenario name.
    pub case: String,
    /// Free-stream Mach number.
    pub mach: f64,
    /// Angle of attack of the steady state, degrees.
    pub alpha_deg: f64,
    /// Cells around the body.
    pub ni: usize,
    /// Cells outward.
    pub nj: usize,
    /// Steady lift coefficient.
    pub cl: f64,
    /// Steady drag coefficient (spurious, numerical, in inviscid subsonic flow).
    pub cd: f64,
    /// Steady pitching-moment coefficient about the pivot, positive nose up.
    pub cm: f64,
}

/// The steady derivatives `H(0)` of the frequency-domain tangents: per radian of alpha and
/// per `q c/(2V)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyDerivatives {
    /// `Cl_alpha`.
    pub cl_alpha: f64,
    /// `Cd_alpha`.
    pub cd_alpha: f64,
    /// `Cm_alpha`.
    pub cm_alpha: f64,
    /// `Cl_q`.
    pub cl_q: f64,
    /// `Cd_q`.
    pub cd_q: f64,
    /// `Cm_q`.
    pub cm_q: f64,
}

impl SteadyDerivatives {
    /// The derivatives to alpha and to `q^` of the three coefficients.
    pub fn new(alpha: ForceCoefficients<f64>, q: ForceCoefficients<f64>) -> Self {
        Self {
            cl_alpha: alpha.cl,
            cd_alpha: alpha.cd,
            cm_alpha: alpha.cm,
            cl_q: q.cl,
            cd_q: q.cd,
            cm_q: q.cm,
        }
    }
}

/// How a summary names the fifteen stability derivatives: `cl_alpha`, ..., `cm_qdot`, each
/// followed by the form's suffix.
pub trait DerivativeForm {
    /// Appended to each derivative's name.
    const SUFFIX: &'static str;
    /// What the values are, for a message naming a missing key.
    const DESCRIPTION: &'static str;
}

/// A steady run's derivatives: keys `cl_alpha`, ..., `cm_qdot`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SteadyValues {}

impl DerivativeForm for SteadyValues {
    const SUFFIX: &'static str = "";
    const DESCRIPTION: &'static str = "a steady run's value";
}

/// An unsteady run's last-cycle means: keys `cl_alpha_mean`, ..., `cm_qdot_mean`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CycleMeans {}

impl DerivativeForm for CycleMeans {
    const SUFFIX: &'static str = "_mean";
    const DESCRIPTION: &'static str = "an unsteady run's cycle mean";
}

/// The fifteen stability derivatives as flat summary keys of form `F`, written by the runs and
/// read back by `model build`. Reading refuses a missing key and a value that is not a finite
/// number (JSON writes NaN and infinity as null), naming the key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DerivativeRecord<F> {
    /// The derivatives, non-dimensional.
    pub derivatives: StabilityDerivatives,
    form: PhantomData<F>,
}

impl<F: DerivativeForm> DerivativeRecord<F> {
    /// The record of `derivatives`.
    pub fn new(derivatives: StabilityDerivatives) -> Self {
        Self {
            derivatives,
            form: PhantomData,
        }
    }

    /// Every `(coefficient, parameter)` with its key, in the order of
    /// [`StabilityDerivatives::named`].
    fn keys() -> impl Iterator<Item = (Coefficient, Parameter, String)> {
        Coefficient::ALL.into_iter().flat_map(|c| {
            Parameter::ALL
                .into_iter()
                .map(move |g| (c, g, format!("{}_{}{}", c.name(), g.suffix(), F::SUFFIX)))
        })
    }
}

impl<F: DerivativeForm> Serialize for DerivativeRecord<F> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(15))?;
        for (c, g, key) in Self::keys() {
            map.serialize_entry(&key, &self.derivatives.get(c, g))?;
        }
        map.end()
    }
}

impl<'de, F: DerivativeForm> Deserialize<'de> for DerivativeRecord<F> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(RecordVisitor(PhantomData))
    }
}

struct RecordVisitor<F>(PhantomData<F>);

impl<'de, F: DerivativeForm> Visitor<'de> for RecordVisitor<F> {
    type Value = DerivativeRecord<F>;

    fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            formatter,
            "the fifteen derivatives `cl_alpha{}`, ...",
            F::SUFFIX
        )
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let keys: Vec<_> = DerivativeRecord::<F>::keys().collect();
        let mut values: [Option<f64>; 15] = [None; 15];
        while let Some(key) = map.next_key::<String>()? {
            let Some(index) = keys.iter().position(|(_, _, k)| *k == key) else {
                map.next_value::<IgnoredAny>()?;
                continue;
            };
            let value = map.next_value::<serde_json::Value>()?;
            match value.as_f64() {
                Some(x) if x.is_finite() => values[index] = Some(x),
                _ => {
                    return Err(A::Error::custom(format!(
                        "`{key}` = {value}: must be a finite number (JSON writes NaN and \
                         infinity as null)"
                    )));
                }
            }
        }
        let mut derivatives = StabilityDerivatives::default();
        for ((c, g, key), value) in keys.iter().zip(values) {
            let value = value
                .ok_or_else(|| A::Error::custom(format!("missing `{key}` ({})", F::DESCRIPTION)))?;
            derivatives.set(*c, *g, value);
        }
        Ok(DerivativeRecord::new(derivatives))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a run writes, `model build` reads back exactly, in both forms, beside other keys.
    #[test]
    fn derivative_record_round_trips_through_summary_keys() {
        let mut d = StabilityDerivatives::default();
        for (i, (c, g)) in Coefficient::ALL
            .into_iter()
            .flat_map(|c| Parameter::ALL.into_iter().map(move |g| (c, g)))
            .enumerate()
        {
            d.set(c, g, (i as f64 - 7.0) / 3.0);
        }
        let mut steady = serde_json::to_value(DerivativeRecord::<SteadyValues>::new(d)).unwrap();
        assert_eq!(steady["cm_qdot"], serde_json::json!(d.cm[4]));
        steady["cl_q_mean"] = serde_json::json!(1.0);
        let back: DerivativeRecord<SteadyValues> = serde_json::from_value(steady).unwrap();
        assert_eq!(back.derivatives, d);
        let means = serde_json::to_value(DerivativeRecord::<CycleMeans>::new(d)).unwrap();
        assert_eq!(means["cl_alphadot_mean"], serde_json::json!(d.cl[1]));
        let back: DerivativeRecord<CycleMeans> = serde_json::from_value(means.clone()).unwrap();
        assert_eq!(back.derivatives, d);
        let error = serde_json::from_value::<DerivativeRecord<SteadyValues>>(means).unwrap_err();
        assert_eq!(
            error.to_string(),
            "missing `cl_alpha` (a steady run's value)"
        );
    }
}
