//! A run with a machine resumes from its checkpoint bit for bit: the rapier world, the part
//! meshes and their meters travel with the simulation, and parts.csv is cut back and continued.

mod common;
use common::outputs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

const SCENARIO: &str = r#"Scenario(
    materials: [(name: "glass", density: 2500.0, shear_modulus: 3.846e6, poisson: 0.3)],
    interactions: [(materials: ("glass", "glass"), restitution: 0.5, friction: 0.5)],
    particles: [
        Lattice(
            material: "glass",
            region: Cylinder(base: (0, 0.002, 0), axis: (0, 1, 0), radius: 0.028, length: 0.016),
            spacing: 0.0032,
            radius: Fixed(0.0015),
        ),
    ],
    machine: "machine.ron",
    step: 1e-5,
    duration: 0.03,
    output: (series_every: 1e-4, snapshot_every: 0.01),
    checkpoint: (every_steps: 300, every_minutes: None, keep: 2),
)"#;

const MACHINE: &str = r#"Machine(
    parts: [(
        name: "drum",
        mesh: "drum.stl",
        material: "glass",
        drive: Motor(rpm: 60.0, axis: (0, 1, 0), inertia: 1e-4, torque_limit: 0.05),
    )],
    window: (0.01, 0.03),
)"#;

/// The closed drum of `mkdrum.py` (R = 30 mm, L = 20 mm, 24 segments), ASCII STL.
fn write_drum(path: &Path) {
    let (r, l, n) = (0.03f64, 0.02f64, 24);
    let p = |a: f64, y: f64| format!("{} {} {}", r * a.cos(), y, r * a.sin());
    let mut s = String::from("solid drum\n");
    let mut facet = |v: [String; 3]| {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for x in v {
            s.push_str(&format!("   vertex {x}\n"));
        }
        s.push_str("  endloop\n endfacet\n");
    };
    for i in 0..n {
        let a0 = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        let a1 = 2.0 * std::f64::consts::PI * (i + 1) as f64 / n as f64;
        facet([p(a0, 0.0), p(a1, 0.0), p(a1, l)]);
        facet([p(a0, 0.0), p(a1, l), p(a0, l)]);
        facet(["0 0 0".into(), p(a1, 0.0), p(a0, 0.0)]);
        facet([format!("0 {l} 0"), p(a0, l), p(a1, l)]);
    }
    s.push_str("endsolid drum\n");
    std::fs::write(path, s).unwrap();
}

fn setup(dir: &Path) -> std::path::PathBuf {
    std::fs::write(dir.join("run.ron"), SCENARIO).unwrap();
    std::fs::write(dir.join("machine.ron"), MACHINE).unwrap();
    write_drum(&dir.join("drum.stl"));
    dir.join("run.ron")
}

fn arachis(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_arachis"));
    c.args(args)
        .env("RAYON_NUM_THREADS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

#[test]
fn a_machine_run_resumes_bitwise() {
    // Tolerance: none — every output file (series.csv, parts.csv, parts_summary.csv,
    // snapshots) byte for byte equal to the uninterrupted run's.
    let a = tempfile::tempdir().unwrap();
    let run = setup(a.path());
    let out_a = a.path().join("out");
    let st = arachis(&[
        "run",
        run.to_str().unwrap(),
        "--out",
        out_a.to_str().unwrap(),
        "--quiet",
    ])
    .status()
    .unwrap();
    assert!(st.success());
    let want = outputs(&out_a);
    assert!(want.iter().any(|(n, _)| n == "parts.csv"));
    assert!(want.iter().any(|(n, _)| n == "parts_summary.csv"));

    let b = tempfile::tempdir().unwrap();
    let run = setup(b.path());
    let out_b = b.path().join("out");
    let mut child = arachis(&[
        "run",
        run.to_str().unwrap(),
        "--out",
        out_b.to_str().unwrap(),
        "--quiet",
    ])
    .spawn()
    .unwrap();
    let mut seen = false;
    for _ in 0..4000 {
        if arachis::checkpoint::list(&out_b)
            .map(|l| !l.is_empty())
            .unwrap_or(false)
        {
            seen = true;
            break;
        }
        if let Ok(Some(st)) = child.try_wait() {
            panic!("run ended ({st}) before its first checkpoint");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(seen, "no checkpoint appeared");
    let st = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let st = child.wait().unwrap();
    assert_eq!(
        st.code(),
        Some(130),
        "SIGTERM should stop with a final checkpoint"
    );
    let st = arachis(&["resume", out_b.to_str().unwrap(), "--quiet"])
        .status()
        .unwrap();
    assert!(st.success());
    let got = outputs(&out_b);
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&want), names(&got));
    for ((n, x), (_, y)) in want.iter().zip(&got) {
        assert!(x == y, "{n} differs after the restart");
    }
}
