//! Checkpoints: the whole state of a run in one file, written atomically (temporary file,
//! then rename) with a versioned header, the last K kept.
//!
//! File layout: 8 bytes magic `ARACHCKP`, u32 little-endian format version, then the state as
//! bincode (serde). A checkpoint from another format version is refused with a clear message.

use crate::error::{Error, InputError, Result};
use crate::field_check::{positive, Checked};
use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};

/// File magic.
const MAGIC: &[u8; 8] = b"ARACHCKP";
/// Version of the state layout; bump when a serialised type changes.
pub const FORMAT_VERSION: u32 = 5;
/// Sub-directory of a run's output that holds its checkpoints.
pub const DIR: &str = "checkpoints";

/// When to write checkpoints, and how many to keep.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointSpec {
    /// Every this many steps.
    #[serde(default)]
    pub every_steps: Option<u64>,
    /// Every this many minutes of wall time (default 10).
    #[serde(default = "ten")]
    pub every_minutes: Option<f64>,
    /// How many to keep (the oldest are deleted).
    #[serde(default = "three")]
    pub keep: usize,
}

fn ten() -> Option<f64> {
    Some(10.0)
}

fn three() -> usize {
    3
}

impl CheckpointSpec {
    /// Checks the wall-time interval (positive where given).
    pub fn validate(&self) -> Checked {
        match self.every_minutes {
            Some(m) => positive("every_minutes", m),
            None => Ok(()),
        }
    }
}

impl Default for CheckpointSpec {
    fn default() -> Self {
        CheckpointSpec {
            every_steps: None,
            every_minutes: ten(),
            keep: three(),
        }
    }
}

fn file_name(step: u64) -> String {
    format!("ckpt_{step:012}.bin")
}

/// Writes `state` as the checkpoint of `step` in `out/checkpoints`, atomically, and keeps the
/// newest `keep`. Returns the file written.
pub fn write<T: Serialize>(out: &Path, step: u64, state: &T, keep: usize) -> Result<PathBuf> {
    let dir = out.join(DIR);
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let mut bytes = Vec::with_capacity(1 << 20);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    let payload = bincode::serde::encode_to_vec(state, bincode::config::standard())
        .map_err(|e| Error::Run(format!("cannot encode checkpoint: {e}")))?;
    bytes.extend_from_slice(&payload);
    let path = dir.join(file_name(step));
    let tmp = dir.join(format!("{}.tmp", file_name(step)));
    // A failed write (a full disk) leaves no partial file; the older checkpoints stay.
    // The data is made durable before the rename makes it visible (where the file system
    // syncs at all).
    let written = std::fs::write(&tmp, &bytes).and_then(|()| {
        if let Ok(f) = std::fs::File::open(&tmp) {
            let _ = f.sync_all();
        }
        std::fs::rename(&tmp, &path)
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(&path, e));
    }
    for old in list(out)?.iter().rev().skip(keep.max(1)) {
        let _ = std::fs::remove_file(old);
    }
    Ok(path)
}

/// Checkpoint files of a run, oldest first.
pub fn list(out: &Path) -> Result<Vec<PathBuf>> {
    let dir = out.join(DIR);
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("ckpt_") && n.ends_with(".bin"))
            })
            .collect(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(Error::io(&dir, e)),
    };
    files.sort();
    Ok(files)
}

/// The format version of a checkpoint file (its header only).
pub fn format_of(path: &Path) -> Result<u32> {
    use std::io::Read;
    let mut head = [0u8; 12];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .map_err(|e| Error::io(path, e))?;
    if &head[..8] != MAGIC {
        return Err(InputError::file(path, "not an Arachis checkpoint").into());
    }
    Ok(u32::from_le_bytes(head[8..12].try_into().unwrap()))
}

/// Reads a checkpoint file.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err(InputError::file(path, "not an Arachis checkpoint").into());
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if version != FORMAT_VERSION {
        return Err(InputError::file(
            path,
            format!(
                "checkpoint format version {version}, this build reads version {FORMAT_VERSION}"
            ),
        )
        .into());
    }
    let (state, _) = bincode::serde::decode_from_slice(&bytes[12..], bincode::config::standard())
        .map_err(|e| InputError::file(path, format!("damaged checkpoint: {e}")))?;
    Ok(state)
}

/// The newest readable checkpoint of a run.
pub fn latest<T: DeserializeOwned>(out: &Path) -> Result<(T, PathBuf)> {
    let files = list(out)?;
    if files.is_empty() {
        return Err(InputError::file(&out.join(DIR), "no checkpoint to resume from").into());
    }
    let mut last_err = None;
    for f in files.iter().rev() {
        match read(f) {
            Ok(s) => return Ok((s, f.clone())),
            Err(e) => last_err = Some(e),
        }
    }
    Err(last_err.unwrap())
}
