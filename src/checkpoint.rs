//! Restart files of unsteady runs: the flow at one physical time step, the previous time level
//! a two-step scheme (BDF2) needs, and the digest of the scenario that produced them.
//!
//! File layout (all integers little-endian):
//!
//! ```text
//! offset  size  content
//! 0       8     magic "AEROCKPT"
//! 8       4     format version, u32 (FORMAT_VERSION)
//! 12      8     payload length n, u64
//! 20      n     payload: the Checkpoint, postcard-encoded (f64 as its 8 IEEE-754 bytes)
//! 20 + n  16    FNV-1a 128 of the payload
//! ```
//!
//! The version is read before anything else, so a file of another version is reported as
//! such rather than as corrupt. Floats are stored as their bits, so a round trip is exact.
//! [`Checkpoint::save`] writes a temporary file beside the target, flushes it to disk and
//! renames it over the target, so a run killed mid-write leaves the previous checkpoint whole.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Format version written by [`Checkpoint::save`], the only one [`Checkpoint::load`] reads.
pub const FORMAT_VERSION: u32 = 2;

/// The first bytes of every checkpoint file.
const MAGIC: [u8; 8] = *b"AEROCKPT";

/// Bytes before the payload: magic, version, payload length.
const HEADER_LEN: usize = 8 + 4 + 8;

/// Bytes after the payload: its checksum.
const CHECKSUM_LEN: usize = 16;

/// The state of an unsteady run after `step` physical time steps.
///
/// Cell states are conservative variables `(rho, rho u, rho v, rho E)` in the body frame, one
/// per cell in the grid's cell order (`i` fastest), `ni * nj` of them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Physical time steps taken.
    pub step: usize,
    /// Physical time reached, in `c / a_inf`.
    pub time: f64,
    /// The flow at `time`, `ni * nj` cells.
    pub state: Vec<[f64; 4]>,
    /// The flow one step earlier, `ni * nj` cells, for BDF2; empty if the scheme keeps no
    /// earlier level (explicit SSP-RK3) or none exists yet (step 0).
    pub previous_state: Vec<[f64; 4]>,
    /// The five tangents of the flow at `time` (order of
    /// [`Parameter::ALL`](crate::sensitivity::Parameter::ALL)), `ni * nj` cells each; empty
    /// when the sensitivities are off.
    pub tangents: Vec<Vec<[f64; 4]>>,
    /// The tangents one step earlier, like `previous_state`.
    pub previous_tangents: Vec<Vec<[f64; 4]>>,
    /// [`scenario_digest`] of the scenario that produced the run.
    pub scenario_digest: String,
    /// Cells around the airfoil.
    pub ni: usize,
    /// Cells from the wall to the far field.
    pub nj: usize,
}

/// What can go wrong saving or loading a checkpoint. Every message starts with the file's
/// path.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file (or its temporary sibling while saving) could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: io::Error,
    },
    /// The file does not start with the checkpoint magic bytes.
    #[error("{}: not an aerosens checkpoint (it does not start with \"AEROCKPT\")", path.display())]
    NotACheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// The file is a checkpoint of another format version.
    #[error(
        "{}: checkpoint format version {found}, but this build reads version {supported} only",
        path.display()
    )]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u32,
        /// [`FORMAT_VERSION`].
        supported: u32,
    },
    /// The file ends early (a write that did not finish, or a copy that was cut).
    #[error("{}: truncated checkpoint: {len} bytes, expected {expected}", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// The file's length.
        len: u64,
        /// The length its header promises (at least the header's, if the header is cut).
        expected: u64,
    },
    /// The file has the right length but its content is damaged.
    #[error("{}: corrupt checkpoint: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What does not check out.
        reason: String,
    },
    /// The cell states do not match the grid size `ni x nj`.
    #[error("{}: inconsistent checkpoint: {reason}", path.display())]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// Which sizes disagree.
        reason: String,
    },
    /// The checkpoint could not be encoded.
    #[error("{}: cannot encode the checkpoint: {message}", path.display())]
    Encode {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

impl Checkpoint {
    /// Writes the checkpoint to `path` atomically: the bytes go to `<file name>.tmp` in the
    /// same folder, which is flushed to disk (`fsync`) and then renamed over `path`. On any
    /// failure the temporary file is removed and an existing file at `path` is left as it
    /// was. A temporary file left by a killed run is overwritten by the next save. The folder
    /// is flushed after the rename where the platform allows it (best effort: the file is
    /// complete either way).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), CheckpointError> {
        let path = path.as_ref();
        self.check_sizes(path)?;
        let payload = postcard::to_stdvec(self).map_err(|error| CheckpointError::Encode {
            path: path.to_owned(),
            message: error.to_string(),
        })?;
        let mut bytes = Vec::with_capacity(HEADER_LEN + payload.len() + CHECKSUM_LEN);
        bytes.extend_from_slice(&MAGIC);
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&payload);
        bytes.extend_from_slice(&fnv1a_128(&payload).to_le_bytes());
        write_atomically(path, |file| file.write_all(&bytes))
    }

    /// Reads a checkpoint written by [`Checkpoint::save`]. Errors name the file and say
    /// whether it is unreadable, not a checkpoint, of another format version, truncated,
    /// corrupt (checksum or encoding), or inconsistent (cell counts against `ni x nj`).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, CheckpointError> {
        let path = path.as_ref();
        let bytes = fs::read(path).map_err(|source| CheckpointError::Io {
            path: path.to_owned(),
            source,
        })?;
        let checkpoint = decode(&bytes).map_err(|failure| failure.at(path, bytes.len()))?;
        checkpoint.check_sizes(path)?;
        Ok(checkpoint)
    }

    /// Requires `ni * nj` cells in `state` and in `previous_state` (or none in the latter).
    fn check_sizes(&self, path: &Path) -> Result<(), CheckpointError> {
        let inconsistent = |reason| CheckpointError::Inconsistent {
            path: path.to_owned(),
            reason,
        };
        let cells = self
            .ni
            .checked_mul(self.nj)
            .ok_or_else(|| inconsistent(format!("grid {} x {} is too large", self.ni, self.nj)))?;
        if self.state.len() != cells {
            return Err(inconsistent(format!(
                "state has {} cells, the grid {} x {} has {cells}",
                self.state.len(),
                self.ni,
                self.nj
            )));
        }
        if !self.previous_state.is_empty() && self.previous_state.len() != cells {
            return Err(inconsistent(format!(
                "previous_state has {} cells, the grid {} x {} has {cells} (or 0 without a \
                 previous level)",
                self.previous_state.len(),
                self.ni,
                self.nj
            )));
        }
        Ok(())
    }
}

/// Why bytes are not a checkpoint, before the file's path is attached.
enum DecodeFailure {
    NotACheckpoint,
    UnsupportedVersion(u32),
    Truncated { expected: u64 },
    Corrupt(String),
}

impl DecodeFailure {
    fn at(self, path: &Path, len: usize) -> CheckpointError {
        let path = path.to_owned();
        match self {
            Self::NotACheckpoint => CheckpointError::NotACheckpoint { path },
            Self::UnsupportedVersion(found) => CheckpointError::UnsupportedVersion {
                path,
                found,
                supported: FORMAT_VERSION,
            },
            Self::Truncated { expected } => CheckpointError::Truncated {
                path,
                len: len as u64,
                expected,
            },
            Self::Corrupt(reason) => CheckpointError::Corrupt { path, reason },
        }
    }
}

/// Decodes the file layout described in the module documentation.
fn decode(bytes: &[u8]) -> Result<Checkpoint, DecodeFailure> {
    let magic_len = bytes.len().min(MAGIC.len());
    if bytes[..magic_len] != MAGIC[..magic_len] {
        return Err(DecodeFailure::NotACheckpoint);
    }
    let header_cut = || DecodeFailure::Truncated {
        expected: HEADER_LEN as u64,
    };
    let version = read_array(bytes, 8)
        .map(u32::from_le_bytes)
        .ok_or_else(header_cut)?;
    if version != FORMAT_VERSION {
        return Err(DecodeFailure::UnsupportedVersion(version));
    }
    let payload_len = read_array(bytes, 12)
        .map(u64::from_le_bytes)
        .ok_or_else(header_cut)?;
    let expected = payload_len
        .checked_add((HEADER_LEN + CHECKSUM_LEN) as u64)
        .ok_or_else(|| {
            DecodeFailure::Corrupt(format!("impossible payload length {payload_len}"))
        })?;
    let len = bytes.len() as u64;
    if len < expected {
        return Err(DecodeFailure::Truncated { expected });
    }
    if len > expected {
        return Err(DecodeFailure::Corrupt(format!(
            "{} bytes after the end of the checkpoint ({expected} bytes)",
            len - expected
        )));
    }
    let payload_end = bytes.len() - CHECKSUM_LEN;
    let payload = &bytes[HEADER_LEN..payload_end];
    let stored = read_array(bytes, payload_end)
        .map(u128::from_le_bytes)
        .ok_or(DecodeFailure::Truncated { expected })?;
    if stored != fnv1a_128(payload) {
        return Err(DecodeFailure::Corrupt(
            "the checksum does not match the content".to_owned(),
        ));
    }
    let (checkpoint, rest) = postcard::take_from_bytes::<Checkpoint>(payload)
        .map_err(|error| DecodeFailure::Corrupt(format!("cannot decode the content: {error}")))?;
    if !rest.is_empty() {
        return Err(DecodeFailure::Corrupt(format!(
            "{} undecoded bytes in the content",
            rest.len()
        )));
    }
    Ok(checkpoint)
}

/// The `N` bytes of `bytes` from `offset`, if there are that many.
fn read_array<const N: usize>(bytes: &[u8], offset: usize) -> Option<[u8; N]> {
    bytes
        .get(offset..offset.checked_add(N)?)
        .and_then(|slice| slice.try_into().ok())
}

/// Writes `path` through a temporary sibling `<file name>.tmp`: `write` fills it, it is
/// flushed to disk and renamed over `path`. On failure the temporary file is removed; the
/// error names `path` and, in its message, the temporary file.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> io::Result<()>,
) -> Result<(), CheckpointError> {
    let io_error = |source| CheckpointError::Io {
        path: path.to_owned(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io_error(io::Error::new(
            io::ErrorKind::InvalidInput,
            "a checkpoint path must end in a file name",
        ))
    })?;
    let mut temp_name = name.to_owned();
    temp_name.push(".tmp");
    let temp = path.with_file_name(temp_name);
    let written = File::create(&temp).and_then(|mut file| {
        write(&mut file)?;
        file.sync_all()
    });
    if let Err(source) = written.and_then(|()| fs::rename(&temp, path)) {
        // The temporary file may not exist (creation failed); there is nothing else to undo.
        let _ = fs::remove_file(&temp);
        let message = format!("writing through {}: {source}", temp.display());
        return Err(io_error(io::Error::new(source.kind(), message)));
    }
    sync_folder(path);
    Ok(())
}

/// Flushes the folder holding `path`, so that the rename itself survives a power loss. Best
/// effort: not every platform or file system can open or flush a folder.
fn sync_folder(path: &Path) {
    let folder = match path.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder,
        _ => Path::new("."),
    };
    if let Ok(folder) = File::open(folder) {
        let _ = folder.sync_all();
    }
}

/// A stable digest of a scenario, so that `--resume` can refuse a checkpoint written for
/// another scenario: `"fnv1a128:"` followed by 32 hex digits.
///
/// The text is parsed as TOML and its values encoded canonically (keys sorted, each value
/// tagged with its type, floats by their bits), so comments, layout and key order do not
/// matter; the same value written differently (`3` and `3.0`, or a default written out and
/// left out) does. Keys that cannot change the flow computed up to a given step are left out,
/// so that a run can be resumed to go further or to write other outputs: the `[output]`
/// table, `case.description`, `solver.threads`, `time.periods`, `time.duration`,
/// `time.checkpoint_every` and `time.vtk_every`. Text that is not TOML is digested as it is
/// (such a scenario never reaches a run). Pass the text with any `--set` overrides applied.
///
/// The hash is 128-bit FNV-1a (offset basis `0x6c62272e07bb014262b821756295c58d`, prime
/// `2^88 + 0x13b`): a fixed, published function, so the digest is the same for every Rust
/// version and platform, unlike `std`'s `DefaultHasher`. It guards against mistakes, not
/// against forgery.
pub fn scenario_digest(text: &str) -> String {
    let hash = match text.parse::<toml::Table>() {
        Ok(table) => {
            let mut bytes = Vec::new();
            encode_table(&mut bytes, &table, "");
            fnv1a_128(&bytes)
        }
        Err(_) => fnv1a_128(text.as_bytes()),
    };
    format!("fnv1a128:{hash:032x}")
}

/// Dotted keys [`scenario_digest`] leaves out.
const DIGEST_EXCLUDED: [&str; 7] = [
    "output",
    "case.description",
    "solver.threads",
    "time.periods",
    "time.duration",
    "time.checkpoint_every",
    "time.vtk_every",
];

/// Appends the canonical encoding of `table` (at dotted path `prefix`) to `bytes`.
fn encode_table(bytes: &mut Vec<u8>, table: &toml::Table, prefix: &str) {
    let mut entries: Vec<(&str, String, &toml::Value)> = table
        .iter()
        .map(|(key, value)| {
            let path = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            (key.as_str(), path, value)
        })
        .filter(|(_, path, _)| !DIGEST_EXCLUDED.contains(&path.as_str()))
        .collect();
    entries.sort_by(|a, b| a.0.cmp(b.0));
    bytes.push(b'{');
    encode_len(bytes, entries.len());
    for (key, path, value) in entries {
        encode_str(bytes, key);
        encode_value(bytes, value, &path);
    }
}

/// Appends the canonical encoding of one value: a type tag, then its content.
fn encode_value(bytes: &mut Vec<u8>, value: &toml::Value, path: &str) {
    match value {
        toml::Value::String(s) => {
            bytes.push(b's');
            encode_str(bytes, s);
        }
        toml::Value::Integer(i) => {
            bytes.push(b'i');
            bytes.extend_from_slice(&i.to_le_bytes());
        }
        toml::Value::Float(x) => {
            bytes.push(b'f');
            bytes.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        toml::Value::Boolean(b) => bytes.extend_from_slice(if *b { b"b1" } else { b"b0" }),
        toml::Value::Datetime(d) => {
            bytes.push(b'd');
            encode_str(bytes, &d.to_string());
        }
        toml::Value::Array(items) => {
            bytes.push(b'[');
            encode_len(bytes, items.len());
            for item in items {
                encode_value(bytes, item, path);
            }
        }
        toml::Value::Table(table) => encode_table(bytes, table, path),
    }
}

fn encode_str(bytes: &mut Vec<u8>, s: &str) {
    encode_len(bytes, s.len());
    bytes.extend_from_slice(s.as_bytes());
}

fn encode_len(bytes: &mut Vec<u8>, len: usize) {
    bytes.extend_from_slice(&(len as u64).to_le_bytes());
}

/// The digest of a file's bytes as they are, by the hash of [`scenario_digest`]: what a model
/// file's provenance records of the section's coordinate file or grid file.
pub fn content_digest(bytes: &[u8]) -> String {
    format!("fnv1a128:{:032x}", fnv1a_128(bytes))
}

/// 128-bit FNV-1a of `bytes` (Fowler, Noll, Vo; IETF draft-eastlake-fnv).
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET_BASIS: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    bytes.iter().fold(OFFSET_BASIS, |hash, &byte| {
        (hash ^ u128::from(byte)).wrapping_mul(PRIME)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published FNV-1a 128 test vectors.
    #[test]
    fn fnv1a_128_matches_the_reference_values() {
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
        assert_eq!(fnv1a_128(b"foobar"), 0x343e1662793c64bf6f0d3597ba446f18);
    }

    /// A write that fails halfway (a full disk, a killed process) leaves the old checkpoint
    /// and no temporary file.
    #[test]
    fn failed_write_leaves_the_old_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("run.ckpt");
        fs::write(&path, b"old").expect("write");
        let error = write_atomically(&path, |file| {
            file.write_all(b"half of the n")?;
            Err(io::Error::other("disk full"))
        })
        .expect_err("the write fails");
        let message = error.to_string();
        assert!(
            message.starts_with(&path.display().to_string()),
            "{message}"
        );
        assert!(message.contains("run.ckpt.tmp: disk full"), "{message}");
        assert_eq!(fs::read(&path).expect("read"), b"old");
        assert!(!dir.path().join("run.ckpt.tmp").exists());
    }
}
