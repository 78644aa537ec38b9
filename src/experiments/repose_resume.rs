//! Continuing a repose run: what it was started with (`repose_run.ron` in its output
//! directory), what its checkpoints keep besides the simulation, and its stored report. A
//! rerun of the same test (the same values of the repose file after its overrides, the same
//! material file, the same stage and pile) continues a stopped run from its last checkpoint and
//! ends where the uninterrupted run would have; a finished one returns its report without
//! running again. A change of the code is not seen: after one, give the run a new directory.

use super::repose::{run_or_continue, LiftEnd, ReposeConfig, ReposeReport, Stage, Start};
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

/// What a repose run was started with, and what its results depend on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReposeInvocation {
    /// The repose file, absolute.
    pub config: PathBuf,
    /// The `--set` overrides, as `path=value`.
    pub set: Vec<String>,
    /// The stage: the whole test, a pour, or a lift of the pile in this directory (absolute).
    pub stage: StageRecord,
    /// The test's values after the overrides (RON).
    pub values: String,
    /// FNV-1a hash of the material file's bytes.
    pub materials: u64,
    /// FNV-1a hash of the saved pile a lift starts from (0 for the other stages).
    pub pile: u64,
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

impl StageRecord {
    /// The stage this record stands for.
    pub fn stage(&self) -> Stage<'_> {
        match self {
            StageRecord::Whole => Stage::Whole,
            StageRecord::Pour => Stage::Pour,
            StageRecord::Lift(dir) => Stage::Lift(dir),
        }
    }
}

fn absolute(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

/// 64-bit FNV-1a of `bytes`: a stable fingerprint of a file's contents.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn file_hash(path: &Path) -> Result<u64> {
    Ok(fnv1a(&std::fs::read(path).map_err(|e| Error::io(path, e))?))
}

impl ReposeInvocation {
    /// The invocation of repose file `path` with `overrides` for `stage`, its values `c`
    /// as loaded; reads the material file and a lift's pile to fingerprint them.
    pub fn of(
        c: &ReposeConfig,
        path: &Path,
        overrides: &[Override],
        stage: &Stage,
    ) -> Result<Self> {
        let dir = path.parent().unwrap_or(Path::new("."));
        let pile = match stage {
            Stage::Lift(d) => {
                let piles = crate::checkpoint::list(&d.join(super::repose::PILE))?;
                match piles.last() {
                    Some(p) => file_hash(p)?,
                    None => 0,
                }
            }
            _ => 0,
        };
        Ok(ReposeInvocation {
            config: absolute(path),
            set: overrides.iter().map(|o| o.to_string()).collect(),
            stage: match stage {
                Stage::Whole => StageRecord::Whole,
                Stage::Pour => StageRecord::Pour,
                Stage::Lift(d) => StageRecord::Lift(absolute(d)),
            },
            values: ron::to_string(c).expect("serialisable"),
            materials: file_hash(&dir.join(&c.materials))?,
            pile,
        })
    }

    /// The invocation stored in run directory `out`.
    pub fn read(out: &Path) -> Result<Self> {
        let path = out.join(INVOCATION);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        ron::from_str(&text).map_err(|e| {
            Error::Input(InputError::file(
                &path,
                format!("not a repose invocation of this build: {e}"),
            ))
        })
    }

    /// Stores the invocation in `out`.
    pub fn write(&self, out: &Path) -> Result<()> {
        let path = out.join(INVOCATION);
        let text = ron::ser::to_string_pretty(self, Default::default()).expect("serialisable");
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))
    }

    /// The overrides, parsed again (`out`: the run directory, for the error).
    pub fn overrides(&self, out: &Path) -> Result<Vec<Override>> {
        self.set
            .iter()
            .map(|s| {
                Override::parse(s)
                    .map_err(|m| Error::Input(InputError::file(&out.join(INVOCATION), m)))
            })
            .collect()
    }
}

/// Continues the stopped repose run in `out` (`arachis resume`) with the file, overrides and
/// stage it was started with; a finished one returns its stored report. A run that cannot be
/// continued is an error, not a new run.
pub fn resume_repose(
    out: &Path,
    mode: ProgressMode,
    stop: Option<Arc<AtomicBool>>,
) -> Result<ReposeReport> {
    let inv = ReposeInvocation::read(out)?;
    let overrides = inv.overrides(out)?;
    let stage = inv.stage.stage();
    run_or_continue(
        &inv.config,
        &overrides,
        out,
        (mode, stage, stop),
        Start::Never,
    )
}

/// Whether `out` holds a repose run (its invocation file).
pub fn is_repose_run(out: &Path) -> bool {
    out.join(INVOCATION).is_file()
}

/// Whether `out` holds a finished repose run (its stored report), of whatever values.
pub fn is_finished(out: &Path) -> bool {
    out.join(REPORT).is_file()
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

/// What is in a run directory for an invocation.
pub enum Found {
    /// Nothing of this invocation: start afresh (what an earlier run with other values left
    /// is named, to be replaced).
    Nothing(Option<String>),
    /// A stopped run of this invocation, reopened at its newest checkpoint.
    Stopped(Box<(Runner, RunProgress)>),
}

/// The stopped run of `invocation` in `out`, reopened at its newest checkpoint with its
/// progress; a checkpoint of another build's format, or a run of other values, is named in
/// [`Found::Nothing`] for the caller to report before it is replaced. Any other failure to
/// reopen is an error (the checkpoints stay).
pub fn reopen(out: &Path, invocation: &ReposeInvocation) -> Result<Found> {
    let checkpoints = crate::checkpoint::list(out)?;
    let Some(newest) = checkpoints.last() else {
        return Ok(Found::Nothing(None));
    };
    if !ReposeInvocation::read(out).is_ok_and(|i| &i == invocation) {
        return Ok(Found::Nothing(Some(format!(
            "the stopped run in {} was started with other values or another build",
            out.display()
        ))));
    }
    let version = crate::checkpoint::format_of(newest)?;
    if version != crate::checkpoint::FORMAT_VERSION {
        return Ok(Found::Nothing(Some(format!(
            "{} is of checkpoint format {version}; this build reads {}",
            newest.display(),
            crate::checkpoint::FORMAT_VERSION
        ))));
    }
    let runner = Runner::resume(out)?;
    let text = runner.state.hook_state.clone().unwrap_or_default();
    let progress: RunProgress = ron::from_str(&text).map_err(|e| {
        Error::Input(InputError::file(
            newest,
            format!("the checkpoint holds no repose progress: {e}"),
        ))
    })?;
    Ok(Found::Stopped(Box::new((runner, progress))))
}

/// Stores the report of a finished run of `invocation` in `out` (its files relative to `out`).
pub fn store_report(
    out: &Path,
    invocation: &ReposeInvocation,
    report: &ReposeReport,
) -> Result<()> {
    let mut r = report.clone();
    for f in &mut r.files {
        if let Ok(rel) = f.strip_prefix(out) {
            *f = rel.to_path_buf();
        }
    }
    let path = out.join(REPORT);
    let text =
        ron::ser::to_string_pretty(&(invocation, &r), Default::default()).expect("serialisable");
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))
}

/// The stored report of a finished run of `invocation` in `out`, if there is one.
pub fn stored_report(out: &Path, invocation: &ReposeInvocation) -> Option<ReposeReport> {
    let text = std::fs::read_to_string(out.join(REPORT)).ok()?;
    let (i, mut r): (ReposeInvocation, ReposeReport) = ron::from_str(&text).ok()?;
    for f in &mut r.files {
        *f = out.join(&*f);
    }
    (&i == invocation).then_some(r)
}

/// Removes what an earlier run left in `out` before a fresh start: its report, summary,
/// profile and snapshots (the checkpoints go when the new run starts), and a pour's saved pile.
pub fn clear_outputs(out: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    for e in entries.filter_map(|e| e.ok()) {
        let name = e.file_name().to_string_lossy().into_owned();
        let snapshot = (name.starts_with("particles_") || name.starts_with("parts_"))
            && name.ends_with(".vtu");
        let ours = [REPORT, "summary.txt", "profile.csv", "profile.png"].contains(&name.as_str());
        if snapshot || ours {
            std::fs::remove_file(e.path()).map_err(|err| Error::io(&e.path(), err))?;
        }
    }
    let pile = out.join(super::repose::PILE);
    if pile.is_dir() {
        std::fs::remove_dir_all(&pile).map_err(|e| Error::io(&pile, e))?;
    }
    Ok(())
}
