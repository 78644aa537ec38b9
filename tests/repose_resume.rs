//! A repose run stopped part way and run again continues from its last checkpoint and ends
//! where the uninterrupted run ended, to the bit; a finished run is not run again.

use arachis::experiments::repose::{run_stage, ReposeReport, Stage};
use arachis::experiments::repose_resume::resume_repose;
use arachis::io::document::Override;
use arachis::io::progress::ProgressMode;
use std::path::{Path, PathBuf};

/// Six rigid pods of 1.0 mm shell spheres dropped a short way into the paper's tube, lifted
/// fast: a whole test (pour, lift, clearance, rest) in a few thousand steps, a checkpoint every
/// 1 000 steps. The resolution is fixed here so that the test's cost does not follow the
/// default's.
fn small_test() -> Vec<Override> {
    [
        "pod.shell.sphere_radius=0.001",
        "pods=Some(6)",
        "pour_height=Some(0.08)",
        "pour_bottom=Some(0.02)",
        "pour_speed=0.0",
        "fill_time=0.25",
        "lift_speed=0.2",
        "settle_time=0.05",
        "snapshot_every=0.0",
        "checkpoint=(every_steps: Some(1000), every_minutes: None, keep: 1000)",
    ]
    .iter()
    .map(|s| Override::parse(s).unwrap())
    .collect()
}

fn file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron")
}

fn run(out: &Path) -> ReposeReport {
    let ov = small_test();
    run_stage(&file(), &ov, out, ProgressMode::Silent, Stage::Whole, None).unwrap()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        match e.file_type().unwrap().is_dir() {
            true => copy_dir(&e.path(), &target),
            false => {
                std::fs::copy(e.path(), target).unwrap();
            }
        }
    }
}

/// Checkpoints of a run directory, oldest first.
fn checkpoints(out: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(out.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

/// The measured part of a report (not its wall time or its files' directory).
fn measured(r: &ReposeReport) -> String {
    let mut r = r.clone();
    r.wall_seconds = 0.0;
    r.files.clear();
    format!("{r:?}")
}

#[test]
fn a_stopped_repose_run_continues_to_the_same_end() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let a = run(&whole);
    let lift_start = 0.25;
    let cleared = lift_start + a.cleared_at.expect("the tube cleared the pile") / 0.2;
    assert!(a.at_rest.is_some(), "the pile came to rest: {a:?}");
    // A copy stopped at its last checkpoint after the clearance, as a killed process leaves it.
    let stopped = tmp.path().join("stopped");
    copy_dir(&whole, &stopped);
    for f in ["report.ron", "summary.txt", "profile.csv", "profile.png"] {
        std::fs::remove_file(stopped.join(f)).unwrap();
    }
    let all = checkpoints(&stopped);
    let dt = {
        let (state, _): (arachis::run::RunState, _) =
            arachis::checkpoint::latest(&stopped).unwrap();
        state.sim.dt
    };
    let after_clearance: Vec<&PathBuf> = all
        .iter()
        .filter(|p| {
            let step: f64 = p.file_stem().unwrap().to_str().unwrap()[5..]
                .parse()
                .unwrap();
            step * dt > cleared
        })
        .collect();
    assert!(
        after_clearance.len() >= 2,
        "checkpoints after the clearance at {cleared} s: {after_clearance:?}"
    );
    let kept = after_clearance[0].clone();
    for later in &after_clearance[1..] {
        std::fs::remove_file(later).unwrap();
    }
    let b = run(&stopped);
    assert!(kept.is_file(), "a fresh start would have removed {kept:?}");
    assert_eq!(
        measured(&b),
        measured(&a),
        "the continued run ended elsewhere"
    );
    // Run again, the finished run returns its stored report without stepping.
    let again = run(&whole);
    assert_eq!(measured(&again), measured(&a));
    assert_eq!(
        again.wall_seconds, a.wall_seconds,
        "run again instead of read"
    );
}

/// A stop asked for before the first step leaves a checkpoint; `arachis resume` continues it
/// to the unbroken run's end. With nothing to continue, resume is an error, and a run of other
/// values in the directory starts afresh.
#[test]
fn a_repose_run_stopped_by_its_flag_resumes_and_other_values_start_afresh() {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let a = run(&whole);
    let stopped = tmp.path().join("stopped");
    let flag = Some(Arc::new(AtomicBool::new(true)));
    let ov = small_test();
    let r = run_stage(
        &file(),
        &ov,
        &stopped,
        ProgressMode::Silent,
        Stage::Whole,
        flag,
    );
    assert!(
        matches!(r, Err(arachis::error::Error::Interrupted(_))),
        "{r:?}"
    );
    assert_eq!(checkpoints(&stopped).len(), 1);
    let b = resume_repose(&stopped, ProgressMode::Silent, None).unwrap();
    assert_eq!(measured(&b), measured(&a));
    // Nothing to continue: an empty directory is not a run.
    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert!(resume_repose(&empty, ProgressMode::Silent, None).is_err());
    // Other values in the stopped run's place: a fresh run, not the stored report.
    let mut other = small_test();
    other.push(Override::parse("seed=2").unwrap());
    let c = run_stage(
        &file(),
        &other,
        &stopped,
        ProgressMode::Silent,
        Stage::Whole,
        None,
    );
    assert_ne!(
        measured(&c.unwrap()),
        measured(&a),
        "seed 2 returned seed 1's report"
    );
}
