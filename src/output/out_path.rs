//! The one rule every `--out` follows, checked before any work is done: the folder that is to
//! hold the output must exist (a mistyped path is refused, not made), a folder output must
//! not be an existing file and a file output not an existing folder. A folder output that
//! does not exist yet is made by its command, inside that existing folder.

use std::path::{Path, PathBuf};

/// What an output path is to name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutKind {
    /// A folder the command writes its files into.
    Folder,
    /// One file, described in the message (`"the .fmu file"`).
    File(&'static str),
}

/// An output path that breaks the rule: one line naming the flag, the path and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{flag} {}: {reason}", path.display())]
pub struct OutPathError {
    /// The flag the path was given with.
    pub flag: &'static str,
    /// The path as given.
    pub path: PathBuf,
    /// What is wrong, and what to do.
    pub reason: String,
}

/// Checks the output path `path`, given with `flag`, as an output of `kind` (module docs).
pub fn check_out_path(flag: &'static str, path: &Path, kind: OutKind) -> Result<(), OutPathError> {
    let refuse = |reason: String| OutPathError {
        flag,
        path: path.to_path_buf(),
        reason,
    };
    let folder = path.parent().filter(|f| !f.as_os_str().is_empty());
    if let Some(folder) = folder {
        if folder.exists() && !folder.is_dir() {
            return Err(refuse(format!(
                "{} is a file, not a folder",
                folder.display()
            )));
        }
        if !folder.exists() {
            return Err(refuse(format!(
                "the folder {} does not exist; make it first, or name an existing one",
                folder.display()
            )));
        }
    }
    match kind {
        OutKind::Folder if path.exists() && !path.is_dir() => Err(refuse(
            "is a file, not a folder; name a folder for the results".to_owned(),
        )),
        OutKind::File(what) if path.is_dir() => {
            Err(refuse(format!("is a folder; name {what} to write")))
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each way a path breaks the rule is refused with the flag and the path, and the paths
    /// that keep it pass, a relative name in the working folder included.
    #[test]
    fn output_paths_follow_one_rule() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a_file");
        std::fs::write(&file, "").unwrap();
        let refused = [
            (
                file.join("x.fmu"),
                OutKind::File("the .fmu file"),
                "is a file, not a folder",
            ),
            (file.join("db"), OutKind::Folder, "is a file, not a folder"),
            (
                dir.path().join("new/dir/x.fmu"),
                OutKind::File("the .fmu file"),
                "does not exist",
            ),
            (
                dir.path().to_path_buf(),
                OutKind::File("the .fmu file"),
                "is a folder",
            ),
            (
                file.clone(),
                OutKind::Folder,
                "is a file, not a folder; name a folder",
            ),
        ];
        for (path, kind, reason) in refused {
            let error = check_out_path("--out", &path, kind)
                .unwrap_err()
                .to_string();
            assert!(
                error.starts_with(&format!("--out {}: ", path.display())),
                "{error}"
            );
            assert!(error.contains(reason), "{error}");
        }
        for (path, kind) in [
            (dir.path().join("new"), OutKind::Folder),
            (dir.path().to_path_buf(), OutKind::Folder),
            (dir.path().join("x.fmu"), OutKind::File("the .fmu file")),
            (file, OutKind::File("the .fmu file")),
            (PathBuf::from("x.fmu"), OutKind::File("the .fmu file")),
        ] {
            assert_eq!(
                check_out_path("--out", &path, kind),
                Ok(()),
                "{}",
                path.display()
            );
        }
    }
}
