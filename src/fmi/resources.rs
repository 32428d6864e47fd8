//! What an FMU carries in its `resources/` folder (the scenario, the files it references and the
//! reduced-order model file), read back by the instance, and the start values both the
//! packager and the instance derive from it.

use std::fmt;
use std::path::Path;

use crate::checkpoint::scenario_digest;
use crate::rom::{ModelError, ModelFile};
use crate::scenario::{Scenario, ScenarioError};
use crate::time::DualTimeSettings;

/// The scenario in `resources/`.
pub const SCENARIO_FILE: &str = "scenario.toml";
/// The reduced-order model file in `resources/`, when packaged.
pub const ROM_MODEL_FILE: &str = "rom_model.toml";

/// Which aerodynamic model an instance flies with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Fidelity {
    /// The Euler CFD with its sensitivities.
    Cfd,
    /// The linear reduced-order model of the packaged model file.
    Rom,
}

impl Fidelity {
    /// The value of the `fidelity` parameter.
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Cfd => "cfd",
            Fidelity::Rom => "rom",
        }
    }

    /// From the value of the `fidelity` parameter.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "cfd" => Some(Fidelity::Cfd),
            "rom" => Some(Fidelity::Rom),
            _ => None,
        }
    }
}

impl fmt::Display for Fidelity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The parameters of an instance.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// Default `rom` when a model file is packaged, else `cfd`.
    pub fidelity: Fidelity,
    /// Default `false`: the motion inputs.
    pub rigid_body_inputs: bool,
    /// Default 1.
    pub steps_per_communication_step: usize,
    /// Default the scenario's `time.inner_iterations` (30 without `[time]`).
    pub inner_iterations: usize,
    /// Default the scenario's `time.inner_drop_orders` (4 without `[time]`).
    pub inner_drop_orders: f64,
    /// Default the scenario's `solver.threads`.
    pub threads: usize,
}

/// Why `resources/` could not be read: one line naming the file.
#[derive(Debug, thiserror::Error)]
pub enum ResourceError {
    /// A packaged file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The packaged scenario is not valid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The packaged model file is not valid.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// The packaged scenario and model file.
#[derive(Debug, Clone)]
pub struct Resources {
    /// The scenario.
    pub scenario: Scenario,
    /// The reduced-order model, when packaged.
    pub rom: Option<ModelFile>,
    /// The FMU's GUID: a digest of the packaged scenario and model file and of the version of
    /// aerosens, so that a library and resources of different packagings do not mix.
    pub guid: String,
}

impl Resources {
    /// Reads `resources/` (the folder `dir`) as the instance does.
    pub fn load(dir: &Path) -> Result<Self, ResourceError> {
        let read = |path: &Path| {
            std::fs::read_to_string(path).map_err(|source| ResourceError::Read {
                path: path.display().to_string(),
                source,
            })
        };
        let scenario_path = dir.join(SCENARIO_FILE);
        let scenario_text = read(&scenario_path)?;
        let scenario = Scenario::from_file(&scenario_path)?;
        let rom_path = dir.join(ROM_MODEL_FILE);
        let (rom, rom_text) = if rom_path.is_file() {
            let text = read(&rom_path)?;
            (Some(ModelFile::load(&rom_path)?), Some(text))
        } else {
            (None, None)
        };
        Ok(Self {
            guid: guid(&scenario_text, rom_text.as_deref()),
            scenario,
            rom,
        })
    }

    /// The parameters' start values.
    pub fn settings(&self) -> Settings {
        let time = self.scenario.unsteady.as_ref().map(|u| &u.time).or(self
            .scenario
            .free_response
            .as_ref()
            .map(|f| &f.time));
        let dual = DualTimeSettings::default();
        Settings {
            fidelity: if self.rom.is_some() {
                Fidelity::Rom
            } else {
                Fidelity::Cfd
            },
            rigid_body_inputs: false,
            steps_per_communication_step: 1,
            inner_iterations: time.map_or(dual.inner_iterations, |t| t.inner_iterations),
            inner_drop_orders: time.map_or(dual.inner_drop_orders, |t| t.inner_drop_orders),
            threads: self.scenario.solver.threads,
        }
    }

    /// The inputs' start values, indexed by [`Input::index`](super::variables::Input::index):
    /// the scenario's speed and angle of attack (as alpha and theta), rates and plunge zero.
    pub fn start_inputs(&self) -> [f64; 11] {
        use super::variables::Input;
        let mut inputs = [0.0; 11];
        inputs[Input::V.index()] = self.scenario.flow.mach;
        inputs[Input::Alpha.index()] = self.scenario.flow.alpha_deg.to_radians();
        inputs[Input::Theta.index()] = self.scenario.flow.alpha_deg.to_radians();
        inputs
    }
}

/// The GUID of a packaging: [`scenario_digest`]s of the scenario and the model file text, and
/// the version of aerosens.
pub fn guid(scenario_text: &str, rom_text: Option<&str>) -> String {
    let hex = |digest: String| digest.trim_start_matches("fnv1a128:").to_owned();
    format!(
        "aerosens-{}-{}-{}",
        env!("CARGO_PKG_VERSION"),
        hex(scenario_digest(scenario_text)),
        rom_text.map_or_else(|| "no-rom".to_owned(), |t| hex(scenario_digest(t)))
    )
}
