//! Continuing a repose run: what it was started with (`repose_run.ron` in its output
//! directory), what its checkpoints keep besides the simulation, and its stored report. A
//! rerun of the same file, overrides and stage continues a stopped run from its last
//! checkpoint and ends where the uninterrupted run would have; a finished one returns its
//! report without running again.

use super::repose::{run_stage, LiftEnd, ReposeReport, Stage};
use crate::error::{Error, InputError, Result};
use crate::io::document::Override;
use crate::io::progress::ProgressMode;
use crate::run::Runner;
use crate::scenario::MaterialSet;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// The invocation file in a repose run's output directory.
const INVOCATION: &str = "repose_run.ron";
/// The stored report of a finished repose run.
const REPORT: &str = "report.ron";

/// What a repose run was started with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReposeInvocation {
    /// The repose file, absolute.
    pub config: PathBuf,
    /// The `--set` overrides, as `path=value`.
    pub set: Vec<String>,
    /// The stage: the whole test, a pour, or a lift of the pile in this directory (absolute).
    pub stage: StageRecord,
}

/// A [`Stage`] as stored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum StageRecord {
    /// [`Stage::Whole`].
    Whole,
    /// [`Stage::Pour`].
    Pour,
    /// [`Stage::Lift`] of the pile in this directory.
    Lift(PathBuf),
}

fn absolute(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

impl ReposeInvocation {
    /// The invocation of repose file `path` with `overrides` for `stage`.
    pub fn of(path: &Path, overrides: &[Override], stage: &Stage) -> Self {
        ReposeInvocation {
            config: absolute(path),
            set: overrides.iter().map(|o| o.to_string()).collect(),
            stage: match stage {
                Stage::Whole => StageRecord::Whole,
                Stage::Pour => StageRecord::Pour,
                Stage::Lift(dir) => StageRecord::Lift(absolute(dir)),
            },
        }
    }

    /// The invocation stored in run directory `out`.
    pub fn read(out: &Path) -> Result<Self> {
        let path = out.join(INVOCATION);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        ron::from_str(&text).map_err(|e| {
            Error::Input(InputError::file(
                &path,
                format!("not a repose invocation: {e}"),
            ))
        })
    }

    /// Stores the invocation in `out`, and removes a report of another invocation there.
    pub fn write(&self, out: &Path) -> Result<()> {
        let report = out.join(REPORT);
        if report.is_file() {
            std::fs::remove_file(&report).map_err(|e| Error::io(&report, e))?;
        }
        let path = out.join(INVOCATION);
        let text = ron::ser::to_string_pretty(self, Default::default()).expect("serialisable");
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))
    }

    /// The overrides, parsed again.
    pub fn overrides(&self) -> Result<Vec<Override>> {
        self.set
            .iter()
            .map(|s| {
                Override::parse(s)
                    .map_err(|m| Error::Input(InputError::file(&PathBuf::from(INVOCATION), m)))
            })
            .collect()
    }
}

/// Continues the stopped repose run in `out` (`arachis resume`) with the file, overrides and
/// stage it was started with; a finished one returns its stored report.
pub fn resume_repose(
    out: &Path,
    mode: ProgressMode,
    stop: Option<Arc<AtomicBool>>,
) -> Result<ReposeReport> {
    let inv = ReposeInvocation::read(out)?;
    let overrides = inv.overrides()?;
    let stage = match &inv.stage {
        StageRecord::Whole => Stage::Whole,
        StageRecord::Pour => Stage::Pour,
        StageRecord::Lift(dir) => Stage::Lift(dir),
    };
    let done = stored_report(out, &inv).is_some();
    if !done && crate::checkpoint::list(out)?.is_empty() {
        return Err(InputError::file(
            &out.join(crate::checkpoint::DIR),
            "no checkpoint to resume from",
        )
        .into());
    }
    run_stage(&inv.config, &overrides, out, mode, stage, stop)
}

/// Whether `out` holds a repose run (its invocation file).
pub fn is_repose_run(out: &Path) -> bool {
    out.join(INVOCATION).is_file()
}

/// What a repose run's checkpoints keep besides the simulation
/// ([`crate::run::RunState::hook_state`]).
#[derive(Serialize, Deserialize)]
pub struct RunProgress {
    /// The lift's end rule with its events so far (its test file's values, the lift's start
    /// as the run used it).
    pub lift: LiftEnd,
    /// Pods placed before the run (a lift's pile), pods to pour, pods in the sample.
    pub counts: (usize, usize, usize),
    /// The materials of the run (a pour saves them with its pile).
    pub materials: MaterialSet,
}

impl RunProgress {
    /// As RON text.
    pub fn text(&self) -> String {
        ron::to_string(self).expect("serialisable")
    }
}

/// The run in `out` reopened at its newest checkpoint with its progress, when `out` holds a
/// run of `invocation` with a checkpoint this build reads; `Ok(None)` when there is nothing
/// to continue (a checkpoint of another build's format is reported and left to be replaced).
pub fn reopen(out: &Path, invocation: &ReposeInvocation) -> Result<Option<(Runner, RunProgress)>> {
    let same = ReposeInvocation::read(out).is_ok_and(|i| &i == invocation);
    if !same || crate::checkpoint::list(out)?.is_empty() {
        return Ok(None);
    }
    let runner = match Runner::resume(out) {
        Ok(r) => r,
        Err(e) => {
            eprintln!(
                "{}: the stopped run cannot be continued ({e}); starting afresh",
                out.display()
            );
            return Ok(None);
        }
    };
    let text = runner.state.hook_state.clone().unwrap_or_default();
    let progress: RunProgress = ron::from_str(&text).map_err(|e| {
        Error::Input(InputError::file(
            &out.join(crate::checkpoint::DIR),
            format!("the checkpoint holds no repose progress: {e}"),
        ))
    })?;
    Ok(Some((runner, progress)))
}

/// Stores the report of a finished run of `invocation` in `out`.
pub fn store_report(
    out: &Path,
    invocation: &ReposeInvocation,
    report: &ReposeReport,
) -> Result<()> {
    let path = out.join(REPORT);
    let text = ron::ser::to_string_pretty(&(invocation, report), Default::default())
        .expect("serialisable");
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))
}

/// The stored report of a finished run of `invocation` in `out`, if there is one.
pub fn stored_report(out: &Path, invocation: &ReposeInvocation) -> Option<ReposeReport> {
    let text = std::fs::read_to_string(out.join(REPORT)).ok()?;
    let (i, r): (ReposeInvocation, ReposeReport) = ron::from_str(&text).ok()?;
    (&i == invocation).then_some(r)
}
