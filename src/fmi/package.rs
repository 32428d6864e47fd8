//! Writing the `.fmu`: a zip of `modelDescription.xml`, `binaries/linux64/aerosens.so` (this
//! package's `cdylib`) and `resources/` holding the scenario, the files it references (section
//! coordinates, grid, motion history, rigid-body model) under fixed names, and the reduced-order model file.

use std::io::Write;
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;

use super::MODEL_IDENTIFIER;
use super::description::{DefaultExperiment, model_description};
use super::resources::{ROM_MODEL_FILE, Resources, SCENARIO_FILE, guid};
use crate::driver::{DriverError, setup};
use crate::output::out_path::{OutKind, OutPathError, check_out_path};
use crate::rom::{ModelError, ModelFile};
use crate::scenario::{GridConfig, MotionConfig, Scenario, ScenarioError, Unsteady};

/// Why an FMU could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    /// The scenario is unusable.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The model file is unusable.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A file the scenario refers to (grid, motion history, rigid-body or reduced-order
    /// model) is unusable, as `aerosens run` would find.
    #[error(transparent)]
    Inputs(DriverError),
    /// The FMU's path breaks the rule every `--out` follows.
    #[error(transparent)]
    Out(#[from] OutPathError),
    /// The shared library is not where the executable is.
    #[error(
        "the FMU's shared library {} is missing: build it with `cargo build --release` (the \
         library is built next to the aerosens executable)",
        path.display()
    )]
    MissingLibrary {
        /// Where it was looked for.
        path: PathBuf,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
}

/// What was packaged.
#[derive(Debug, Clone, PartialEq)]
pub struct Packaged {
    /// The FMU's GUID.
    pub guid: String,
    /// The files under `resources/`.
    pub resources: Vec<String>,
}

/// The shared library built with the executable running now: `libaerosens.so` beside it
/// (where `cargo build` puts it) or in `deps/` beside it (where cargo leaves it when the
/// library was built only as a dependency, as `cargo test` does); the newer of the two.
pub fn library_beside_executable() -> Result<PathBuf, PackageError> {
    let exe = std::env::current_exe().map_err(|source| PackageError::Io {
        path: PathBuf::from("the running executable"),
        source,
    })?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let name = format!("lib{MODEL_IDENTIFIER}.so");
    let beside = dir.join(&name);
    [beside.clone(), dir.join("deps").join(&name)]
        .into_iter()
        .filter_map(|path| {
            let modified = std::fs::metadata(&path).ok()?.modified().ok()?;
            Some((modified, path))
        })
        .max_by_key(|(modified, _)| *modified)
        .map(|(_, path)| path)
        .ok_or(PackageError::MissingLibrary { path: beside })
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> PackageError + '_ {
    move |source| PackageError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The files the scenario references, each with its name in `resources/`, and the dotted key
/// that names it.
fn referenced_files(scenario: &Scenario) -> Vec<(&'static str, &'static str, String, PathBuf)> {
    let name = |stem: &str, path: &Path| match path.extension() {
        Some(ext) => format!("{stem}.{}", ext.to_string_lossy()),
        None => stem.to_owned(),
    };
    let mut files = vec![];
    if let Some(path) = &scenario.geometry.coordinates {
        files.push((
            "geometry",
            "coordinates",
            name("section", path),
            path.clone(),
        ));
    }
    if let GridConfig::File(path) = &scenario.grid {
        files.push(("grid", "file", name("grid", path), path.clone()));
    }
    if let Some(Unsteady {
        motion: MotionConfig::History(h),
        ..
    }) = &scenario.unsteady
    {
        files.push(("motion", "file", name("motion", &h.file), h.file.clone()));
    }
    if let Some(free) = &scenario.free_response {
        let path = &free.dynamics.model;
        files.push((
            "dynamics",
            "model",
            name("rigid_body_model", path),
            path.clone(),
        ));
    }
    files
}

/// The scenario's own run: its time step and end, where it has them.
fn default_experiment(scenario: &Scenario) -> Option<DefaultExperiment> {
    let (dt, steps) = if let Some(unsteady) = &scenario.unsteady {
        setup::step_plan(scenario, unsteady, None)
    } else {
        let free = scenario.free_response.as_ref()?;
        let section = setup::load_section(scenario, free).ok()?;
        setup::release_step_plan(&section, free)
    };
    Some(DefaultExperiment {
        step_size: dt,
        stop_time: dt * steps as f64,
    })
}

/// Writes the FMU of the scenario file `scenario_path` (with the reduced-order model file
/// `model_path`, if given) around the shared library `library` to `out`.
pub fn write_fmu(
    scenario_path: &Path,
    model_path: Option<&Path>,
    library: &Path,
    out: &Path,
) -> Result<Packaged, PackageError> {
    check_out_path("--out", out, OutKind::File("the .fmu file"))?;
    let scenario = Scenario::from_file(scenario_path)?;
    setup::read_inputs(&scenario).map_err(PackageError::Inputs)?;
    let text = std::fs::read_to_string(scenario_path).map_err(io(scenario_path))?;
    let mut table: toml::Table = text.parse().expect("a scenario that loaded is valid TOML");
    let files = referenced_files(&scenario);
    for (section, key, name, _) in &files {
        if let Some(toml::Value::Table(t)) = table.get_mut(*section) {
            t.insert((*key).to_owned(), toml::Value::String(name.clone()));
        }
    }
    let scenario_text = format!(
        "# Packaged by aerosens {} from {}; referenced files renamed into resources/.\n{table}",
        env!("CARGO_PKG_VERSION"),
        scenario_path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
    );
    let rom = match model_path {
        Some(path) => Some((
            ModelFile::load(path)?,
            std::fs::read_to_string(path).map_err(io(path))?,
        )),
        None => None,
    };
    let resources = Resources {
        scenario: Scenario::from_toml_str(&scenario_text, SCENARIO_FILE)?,
        guid: guid(&scenario_text, rom.as_ref().map(|(_, t)| t.as_str())),
        rom: rom.as_ref().map(|(m, _)| m.clone()),
    };
    let xml = model_description(&resources, default_experiment(&scenario));
    let library_bytes = std::fs::read(library).map_err(|source| match source.kind() {
        std::io::ErrorKind::NotFound => PackageError::MissingLibrary {
            path: library.to_path_buf(),
        },
        _ => PackageError::Io {
            path: library.to_path_buf(),
            source,
        },
    })?;

    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (
            format!("binaries/linux64/{MODEL_IDENTIFIER}.so"),
            library_bytes,
        ),
        (
            format!("resources/{SCENARIO_FILE}"),
            scenario_text.into_bytes(),
        ),
    ];
    if let Some((_, text)) = rom {
        entries.push((format!("resources/{ROM_MODEL_FILE}"), text.into_bytes()));
    }
    for (_, _, name, path) in &files {
        entries.push((
            format!("resources/{name}"),
            std::fs::read(path).map_err(io(path))?,
        ));
    }
    let file = std::fs::File::create(out).map_err(io(out))?;
    let mut zip = zip::ZipWriter::new(file);
    let zip_error = |e: zip::result::ZipError| PackageError::Io {
        path: out.to_path_buf(),
        source: std::io::Error::other(e),
    };
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in &entries {
        zip.start_file(name.as_str(), options).map_err(zip_error)?;
        zip.write_all(bytes).map_err(io(out))?;
    }
    zip.finish().map_err(zip_error)?;
    Ok(Packaged {
        guid: resources.guid,
        resources: entries
            .iter()
            .filter_map(|(n, _)| n.strip_prefix("resources/").map(String::from))
            .collect(),
    })
}
