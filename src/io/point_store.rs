//! The resumable point store shared by studies and sweeps: each point of a designed study or
//! a sweep keeps its outcome in its own directory as `result.ron`, with the fingerprint of what
//! it computed, so a rerun skips the points that are current and retries only the failed and
//! missing ones. Results are written atomically (temporary file, then rename); a failure
//! leaves `error.txt`; a point being run holds an advisory lock.

use crate::error::{Error, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{de::DeserializeOwned, Serialize};
use std::path::Path;

/// A point's stored outcome: it carries the fingerprint of the inputs it was computed from.
pub trait StoredPoint: Serialize + DeserializeOwned {
    /// Fingerprint of the inputs (a result with another fingerprint is stale).
    fn signature(&self) -> &str;
}

/// The current result stored in `dir`, if any: None when absent, unreadable or stale.
pub fn read<T: StoredPoint>(dir: &Path, signature: &str) -> Option<T> {
    let text = std::fs::read_to_string(dir.join("result.ron")).ok()?;
    let r: T = ron::from_str(&text).ok()?;
    (r.signature() == signature).then_some(r)
}

/// Stores `result` in `dir` atomically and clears an earlier failure's `error.txt`.
pub fn write<T: StoredPoint>(dir: &Path, result: &T) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let text = ron::ser::to_string_pretty(result, Default::default())
        .map_err(|e| Error::Run(format!("cannot encode the result: {e}")))?;
    let tmp = dir.join("result.ron.tmp");
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, dir.join("result.ron")))
        .map_err(|e| Error::io(&tmp, e))?;
    let _ = std::fs::remove_file(dir.join("error.txt"));
    Ok(())
}

/// Records a failure of the point in `dir` (`error.txt`), as far as the disk allows.
pub fn write_error(dir: &Path, message: &str) {
    let _ = std::fs::create_dir_all(dir);
    let _ = std::fs::write(dir.join("error.txt"), message);
}

/// The advisory lock a point's run holds on `<point dir>.lock` (released when the process
/// ends, however it ends), so that two processes never run one point at once.
pub struct PointLock {
    _file: std::fs::File,
}

impl PointLock {
    /// Takes the lock of the point in `dir` (`what` names it in the error), or refuses.
    pub fn acquire(dir: &Path, what: &str) -> Result<Self> {
        let parent = dir.parent().unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned());
        let path = parent.join(format!("{}.lock", name.unwrap_or_default()));
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
        match file.try_lock() {
            Ok(()) => Ok(PointLock { _file: file }),
            Err(std::fs::TryLockError::WouldBlock) => Err(Error::Run(format!(
                "{what} is being run by another process (lock {}); not starting it twice",
                path.display()
            ))),
            Err(std::fs::TryLockError::Error(e)) => Err(Error::io(&path, e)),
        }
    }
}

/// A bar over `total` points with `done` already stored, named `prefix` (hidden when `quiet`).
pub fn points_bar(prefix: &'static str, total: usize, done: usize, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(total as u64);
    b.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} points, ETA {eta} {msg}")
            .expect("static template")
            .progress_chars("=> "),
    );
    b.set_prefix(prefix);
    b.set_position(done as u64);
    b
}

/// Runs `run` on each point of `todo`, `concurrent` at a time (no more than the current pool
/// has threads), one point per task, ticking `bar`; returns the failures (point, message)
/// sorted by point.
pub fn run_concurrently(
    todo: &[usize],
    concurrent: usize,
    bar: &ProgressBar,
    run: impl Fn(usize) -> Option<String> + Sync,
) -> Result<Vec<(usize, String)>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(concurrent.min(rayon::current_num_threads().max(1)))
        .build()
        .map_err(|e| Error::Run(format!("thread pool: {e}")))?;
    let mut failures: Vec<(usize, String)> = pool.install(|| {
        todo.par_iter()
            .with_max_len(1)
            .filter_map(|&k| {
                let failure = run(k).map(|m| (k, m));
                bar.inc(1);
                failure
            })
            .collect()
    });
    bar.finish();
    failures.sort();
    Ok(failures)
}
