//! Disk trouble mid-run: an output or a checkpoint that cannot be written (a full disk,
//! simulated with /dev/full; a removed output directory) stops the run with one clear error
//! naming the file and the last good checkpoint; that checkpoint stays readable, no partial
//! checkpoint is left, and the run resumed from it ends bitwise as an unbroken run.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::outputs;

/// Checkpoints every 300 steps, snapshots every 2e-4 s over 3 ms.
fn scenario() -> String {
    common::bonded_block_scenario(300, 3e-3)
}

fn arachis(args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_arachis"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn setup() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.ron");
    std::fs::write(&path, scenario()).unwrap();
    let out = dir.path().join("out");
    (dir, path, out)
}

fn run(path: &Path, out: &Path) -> (i32, String) {
    arachis(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ])
}

/// The one error line: it names `file` and the disk's complaint, and the last checkpoint.
fn assert_stopped(code: i32, stderr: &str, file: &str, cause: &str) -> String {
    assert_eq!(code, 1, "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    let e = errors[0];
    assert!(e.contains(file) && e.contains(cause), "{e}");
    assert!(
        e.contains("the last good checkpoint is") && e.contains("arachis resume"),
        "{e}"
    );
    e.to_string()
}

/// The newest checkpoint reads back, no `.tmp` is left, and the resumed run ends bitwise
/// as `want`.
fn assert_resumes_to(out: &Path, want: &[(String, Vec<u8>)]) {
    let (_, ckpt): (arachis::run::RunState, _) = arachis::checkpoint::latest(out).unwrap();
    assert!(ckpt.exists());
    let leftovers: Vec<_> = std::fs::read_dir(out.join("checkpoints"))
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "a partial checkpoint was left");
    let (code, stderr) = arachis(&["resume", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    common::assert_same_outputs(&outputs(out), want);
}

fn unbroken() -> (tempfile::TempDir, Vec<(String, Vec<u8>)>) {
    let (dir, path, out) = setup();
    let (code, stderr) = run(&path, &out);
    assert_eq!(code, 0, "{stderr}");
    let o = outputs(&out);
    (dir, o)
}

#[test]
fn a_full_disk_at_a_snapshot_stops_the_run_and_it_resumes_from_the_last_checkpoint() {
    let (_r, want) = unbroken();
    let (_d, path, out) = setup();
    std::fs::create_dir_all(&out).unwrap();
    // Snapshot 12 (t = 2.4 ms) lands on a full disk.
    std::os::unix::fs::symlink("/dev/full", out.join("particles_000012.vtu")).unwrap();
    let (code, stderr) = run(&path, &out);
    assert_stopped(
        code,
        &stderr,
        "particles_000012.vtu",
        "No space left on device",
    );
    std::fs::remove_file(out.join("particles_000012.vtu")).unwrap();
    assert_resumes_to(&out, &want);
}

#[test]
fn a_full_disk_at_a_checkpoint_keeps_the_one_before_and_leaves_no_partial_file() {
    let (_r, want) = unbroken();
    let (_d, path, out) = setup();
    let ckpts = out.join("checkpoints");
    std::fs::create_dir_all(&ckpts).unwrap();
    // The second checkpoint (step 600) is written to a full disk.
    std::os::unix::fs::symlink("/dev/full", ckpts.join("ckpt_000000000600.bin.tmp")).unwrap();
    let (code, stderr) = run(&path, &out);
    let e = assert_stopped(
        code,
        &stderr,
        "ckpt_000000000600.bin",
        "No space left on device",
    );
    assert!(e.contains("ckpt_000000000300.bin"), "{e}");
    assert_resumes_to(&out, &want);
}

#[test]
fn a_removed_output_directory_stops_the_run_with_a_clear_error() {
    let (_d, path, out) = setup();
    let (sc, doc) = arachis::scenario::Scenario::load(&path, &[]).unwrap();
    let mut runner = arachis::run::Runner::new(sc.prepare(&doc).unwrap(), &out).unwrap();
    let gone = out.clone();
    let e = runner
        .run_with(arachis::io::progress::ProgressMode::Lines, &mut |sim| {
            if sim.steps == 700 {
                std::fs::remove_dir_all(&gone).unwrap();
            }
            Ok(arachis::run::Flow::Continue)
        })
        .expect_err("the run cannot go on without its directory");
    let m = e.to_string();
    assert!(m.contains(&out.display().to_string()), "{m}");
    assert!(m.contains("removed") || m.contains("No such file"), "{m}");
    assert!(m.contains("stopped at step"), "{m}");
}
