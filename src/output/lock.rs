//! The lock on a results folder: a run writes its process id into [`LOCK_FILE`] before it
//! writes anything else, so that a second run on the same folder is refused instead of mixing
//! its files with the first's. The lock is released when [`FolderLock`] is dropped, on
//! success, error or panic; a lock left by a process that no longer exists (a killed run) is
//! taken over.

use std::fs;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

/// The lock file's name inside a results folder.
pub const LOCK_FILE: &str = ".aerosens.lock";

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another live process holds the lock.
    #[error(
        "is in use by another aerosens run (process {pid}, lock file {}); wait for it to end \
         or choose another folder",
        path.display()
    )]
    Held {
        /// The lock file.
        path: PathBuf,
        /// The process holding it.
        pid: u32,
    },
    /// The lock file could not be written or read.
    #[error("cannot write into the results folder ({0})")]
    Io(#[from] std::io::Error),
}

/// A held lock on a folder; dropping it removes the lock file.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
}

impl FolderLock {
    /// Locks the existing folder `dir` for this process.
    pub fn acquire(dir: &Path) -> Result<Self, LockError> {
        let path = dir.join(LOCK_FILE);
        let pid = std::process::id();
        // The id is written into a file of this process's own and linked into place, so that
        // the lock file appears whole or not at all, and only one of two racing runs links it.
        let own = dir.join(format!("{LOCK_FILE}.{pid}"));
        fs::write(&own, format!("{pid}\n"))?;
        let linked = loop {
            match fs::hard_link(&own, &path) {
                Ok(()) => break Ok(()),
                Err(e) if e.kind() == ErrorKind::AlreadyExists => match holder(&path) {
                    Some(holder) if holder != pid && process_exists(holder) => {
                        break Err(LockError::Held {
                            path: path.clone(),
                            pid: holder,
                        });
                    }
                    // A stale lock, or one holding this process's id (an earlier run's in a
                    // container that reuses ids): take it over.
                    _ => match fs::remove_file(&path) {
                        Err(e) if e.kind() != ErrorKind::NotFound => break Err(e.into()),
                        _ => continue,
                    },
                },
                Err(e) => break Err(e.into()),
            }
        };
        let removed = fs::remove_file(&own);
        let lock = linked.map(|()| Self { path })?;
        removed?;
        Ok(lock)
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Only this process's own lock is removed; failing to remove it leaves a stale lock,
        // which the next run takes over.
        if holder(&self.path) == Some(std::process::id()) {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// The process id a lock file holds; `None` if it is unreadable or not an id.
fn holder(path: &Path) -> Option<u32> {
    fs::read_to_string(path).ok()?.trim().parse().ok()
}

/// Whether process `pid` exists: signal 0 checks without sending anything, and a process of
/// another user answers with a permission error. Id 0 (the process group) is no process.
#[cfg(unix)]
fn process_exists(pid: u32) -> bool {
    let Some(pid) = libc::pid_t::try_from(pid).ok().filter(|&pid| pid > 0) else {
        return false;
    };
    // SAFETY: kill with signal 0 sends no signal; it only checks that the process exists.
    let status = unsafe { libc::kill(pid, 0) };
    status == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Without a portable check every lock counts as held; the message names the file to remove.
#[cfg(not(unix))]
fn process_exists(_pid: u32) -> bool {
    true
}
