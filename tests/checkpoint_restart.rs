//! Long runs that survive: exact restart from checkpoints, SIGKILL at any moment, graceful
//! SIGINT/SIGTERM, and the runaway guards.

mod common;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

fn scenario(steps_per_checkpoint: u64, duration: f64) -> String {
    common::bonded_block_scenario(steps_per_checkpoint, duration)
}

fn write_scenario(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("run.ron");
    std::fs::write(&path, text).unwrap();
    path
}

fn arachis(args: &[&str], threads: usize) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_arachis"));
    c.args(args)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

use common::outputs;

fn reference(text: &str, threads: usize) -> (tempfile::TempDir, Vec<(String, Vec<u8>)>) {
    let dir = tempfile::tempdir().unwrap();
    let path = write_scenario(dir.path(), text);
    let out = dir.path().join("out");
    let st = arachis(
        &[
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        threads,
    )
    .status()
    .unwrap();
    assert!(st.success());
    let o = outputs(&out);
    (dir, o)
}

fn assert_same(a: &[(String, Vec<u8>)], b: &[(String, Vec<u8>)]) {
    common::assert_same_outputs(a, b)
}

#[test]
fn resumed_run_is_bitwise_the_uninterrupted_one_at_one_and_two_threads() {
    let text = scenario(300, 3e-3);
    for threads in [1, 2] {
        let (_r, want) = reference(&text, threads);
        // Stop gracefully mid-run with SIGTERM, resume on the other thread count.
        let dir = tempfile::tempdir().unwrap();
        let path = write_scenario(dir.path(), &text);
        let out = dir.path().join("out");
        let mut child = arachis(
            &[
                "run",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            threads,
        )
        .spawn()
        .unwrap();
        wait_for_checkpoint(&out, &mut child);
        signal(&child, "TERM");
        let st = child.wait().unwrap();
        assert_eq!(
            st.code(),
            Some(130),
            "SIGTERM should stop with a final checkpoint"
        );
        let other = 3 - threads;
        let st = arachis(&["resume", out.to_str().unwrap(), "--quiet"], other)
            .status()
            .unwrap();
        assert!(st.success());
        assert_same(&want, &outputs(&out));
    }
}

fn wait_for_checkpoint(out: &Path, child: &mut Child) {
    for _ in 0..2000 {
        if arachis::checkpoint::list(out)
            .map(|l| !l.is_empty())
            .unwrap_or(false)
        {
            return;
        }
        if let Ok(Some(st)) = child.try_wait() {
            panic!("run ended ({st}) before its first checkpoint");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    panic!("no checkpoint appeared");
}

fn signal(child: &Child, sig: &str) {
    let st = Command::new("kill")
        .args([&format!("-{sig}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
}

#[test]
fn sigkill_at_several_moments_loses_only_work_since_the_last_checkpoint() {
    let text = scenario(200, 6e-3);
    let (_r, want) = reference(&text, 2);
    let dir = tempfile::tempdir().unwrap();
    let path = write_scenario(dir.path(), &text);
    let out = dir.path().join("out");
    let mut child = arachis(
        &[
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        2,
    )
    .spawn()
    .unwrap();
    wait_for_checkpoint(&out, &mut child);
    let mut kills = 0;
    for pause in [30u64, 170, 90, 250] {
        std::thread::sleep(Duration::from_millis(pause));
        if child.try_wait().unwrap().is_some() {
            break;
        }
        signal(&child, "KILL");
        let _ = child.wait();
        kills += 1;
        child = arachis(&["resume", out.to_str().unwrap(), "--quiet"], 2)
            .spawn()
            .unwrap();
    }
    let st = child.wait().unwrap();
    assert!(st.success(), "the last resume should finish");
    assert!(
        kills >= 2,
        "the run finished too fast to be killed ({kills} kills)"
    );
    assert_same(&want, &outputs(&out));
}

#[test]
fn sigint_stops_gracefully_with_a_final_checkpoint() {
    let text = scenario(100_000, 6e-3);
    let dir = tempfile::tempdir().unwrap();
    let path = write_scenario(dir.path(), &text);
    let out = dir.path().join("out");
    let child = arachis(
        &[
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        1,
    )
    .spawn()
    .unwrap();
    std::thread::sleep(Duration::from_millis(400));
    signal(&child, "INT");
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("arachis resume"), "{stderr}");
    assert_eq!(
        arachis::checkpoint::list(&out).unwrap().len(),
        1,
        "final checkpoint"
    );
}

#[test]
fn guards_stop_a_runaway_with_a_diagnostic() {
    // A sphere thrown at 500 m/s trips the speed guard; two spheres placed 60 % into each
    // other trip the overlap guard.
    let base = r#"Scenario(
    materials: [(name: "a", density: 2500.0, shear_modulus: 1e7, poisson: 0.3)],
    interactions: [(materials: ("a", "a"), restitution: 0.5, friction: 0.5)],
    particles: [List(material: "a", spheres: SPHERES)],
    gravity: (0, 0, 0),
    duration: 1e-3,
    checkpoint: (every_steps: 5, every_minutes: None),
)"#;
    let cases = [
        (
            "[(position: (0, 0, 0), radius: 0.001), (position: (0.01, 0, 0), radius: 0.001, velocity: (500, 0, 0))]",
            "speed",
        ),
        (
            "[(position: (0, 0, 0), radius: 0.001), (position: (0.0008, 0, 0), radius: 0.001)]",
            "overlap",
        ),
    ];
    for (spheres, word) in cases {
        let dir = tempfile::tempdir().unwrap();
        let path = write_scenario(dir.path(), &base.replace("SPHERES", spheres));
        let out = dir.path().join("out");
        let o = arachis(
            &[
                "run",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            1,
        )
        .output()
        .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(word) && stderr.contains("diagnostic"),
            "{stderr}"
        );
        let diag = std::fs::read_to_string(out.join("checkpoints/diagnostic.txt")).unwrap();
        assert!(diag.contains("particle id 1"), "{diag}");
        assert!(diag.contains("suggested step"), "{diag}");
        assert!(diag.contains("step:"), "{diag}");
    }
}
