//! The Python clients the plugin tests drive, FMPy and JSBSim, at pinned versions: the system
//! `python3` when it imports exactly those, else a virtual environment under the target folder,
//! made once with `python3 -m venv` and filled with pip from PyPI. Test processes that start
//! together wait on one lock file, so the environment is built once. When neither works the
//! test fails naming what is missing and the command that failed: no plugin test passes by
//! skipping.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// A Python package a plugin test imports.
struct Client {
    /// The distribution name on PyPI.
    package: &'static str,
    /// The module the tests import.
    module: &'static str,
    /// The version the tests were written against.
    version: &'static str,
}

const CLIENTS: [Client; 2] = [
    Client {
        package: "fmpy",
        module: "fmpy",
        version: "0.3.32",
    },
    Client {
        package: "jsbsim",
        module: "jsbsim",
        version: "1.3.3",
    },
];

/// A Python interpreter that imports every pinned client. Panics, naming what is missing and
/// the command that failed, when neither the system `python3` nor an installed environment has
/// them.
pub fn python() -> PathBuf {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    match PYTHON.get_or_init(find_or_install) {
        Ok(python) => python.clone(),
        Err(why) => panic!("{why}"),
    }
}

fn find_or_install() -> Result<PathBuf, String> {
    let system = PathBuf::from("python3");
    if has_clients(&system).is_ok() {
        return Ok(system);
    }
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let venv = tmp.join("python-clients");
    let python = venv.join("bin").join("python");
    let lock_path = tmp.join("python-clients.lock");
    let lock = File::create(&lock_path).map_err(|e| format!("{}: {e}", lock_path.display()))?;
    // Released when the file closes, also when a test process dies mid-install.
    lock.lock()
        .map_err(|e| format!("locking {}: {e}", lock_path.display()))?;
    if has_clients(&python).is_ok() {
        return Ok(python);
    }
    let missing = has_clients(&system).unwrap_err();
    let requirements: Vec<String> = CLIENTS
        .iter()
        .map(|c| format!("{}=={}", c.package, c.version))
        .collect();
    let venv_arg = venv.to_string_lossy().into_owned();
    let steps: [(PathBuf, Vec<&str>); 2] = [
        (system, vec!["-m", "venv", "--clear", &venv_arg]),
        (
            python.clone(),
            ["-m", "pip", "install", "--quiet"]
                .into_iter()
                .chain(requirements.iter().map(String::as_str))
                .collect(),
        ),
    ];
    for (program, args) in &steps {
        eprintln!(
            "installing the test clients: {} {}",
            program.display(),
            args.join(" ")
        );
        let shown = format!("`{} {}`", program.display(), args.join(" "));
        let output = Command::new(program).args(args).output().map_err(|e| {
            format!("the plugin tests need {missing}; installing them failed: {shown}: {e}")
        })?;
        if !output.status.success() {
            return Err(format!(
                "the plugin tests need {missing}; installing them failed: {shown} exited with \
                 {}:\n{}",
                output.status,
                String::from_utf8_lossy(&output.stderr)
            ));
        }
    }
    has_clients(&python).map_err(|still| {
        format!(
            "the plugin tests need {missing}; after installing them {} still lacks {still}",
            python.display()
        )
    })?;
    Ok(python)
}

/// Whether `python` imports every client at its pinned version; else what it lacks, as
/// `fmpy 0.3.32, jsbsim 1.3.3 (python3: ...)`.
fn has_clients(python: &Path) -> Result<(), String> {
    let checks: Vec<String> = CLIENTS
        .iter()
        .map(|c| {
            format!(
                "import {}; assert version('{}') == '{}', '{} ' + version('{}')",
                c.module, c.package, c.version, c.package, c.package
            )
        })
        .collect();
    let script = format!(
        "from importlib.metadata import version\n{}",
        checks.join("\n")
    );
    let wanted: Vec<String> = CLIENTS
        .iter()
        .map(|c| format!("{} {}", c.package, c.version))
        .collect();
    let wanted = wanted.join(" and ");
    match Command::new(python).args(["-c", &script]).output() {
        Ok(output) if output.status.success() => Ok(()),
        Ok(output) => {
            let stderr = String::from_utf8_lossy(&output.stderr);
            let last = stderr.lines().last().unwrap_or("").trim().to_owned();
            Err(format!("{wanted} ({}: {last})", python.display()))
        }
        Err(e) => Err(format!("{wanted} ({}: {e})", python.display())),
    }
}

/// Runs the client script `tests/python/SCRIPT` with `args` and returns what it printed,
/// failing the test with both streams when it does not succeed.
pub fn run_client(script: &str, args: &[&str]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/python")
        .join(script);
    let output = Command::new(python())
        .arg(path)
        .args(args)
        .output()
        .expect("the client Python runs");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    stdout
}
