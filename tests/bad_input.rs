//! Bad scenario input: each a clear one-line error naming the file, the line and the field,
//! with a non-zero exit and no panic.

use std::path::Path;
use std::process::Command;

const GOOD: &str = r#"Scenario(
    materials: [
        (name: "glass", density: 2500.0, shear_modulus: 1.9e7, poisson: 0.3),
    ],
    interactions: [
        (materials: ("glass", "glass"), restitution: 0.5, friction: 0.5),
    ],
    particles: [
        List(material: "glass", spheres: [
            (position: (0, 0, 0.01), radius: 0.001),
        ]),
    ],
    walls: [Plane(name: "floor", point: (0, 0, 0), normal: (0, 0, 1), material: "glass")],
    duration: 0.001,
    output: (snapshot_every: 0),
)
"#;

/// Runs `arachis run` on `text`; returns (exit code, stderr).
fn run(text: &str, extra: &[&str]) -> (i32, String, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap().keep();
    let path = dir.join("case.ron");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_arachis"))
        .arg("run")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    (out.status.code().unwrap_or(-1), stderr, path)
}

/// Asserts one error line naming file, line and the expected words.
fn assert_error(text: &str, line: usize, words: &[&str]) {
    let (code, stderr, path) = run(text, &[]);
    assert_eq!(code, 2, "exit code; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "one error line expected: {stderr}");
    let e = errors[0];
    let loc = format!("{}:{line}", path.display());
    assert!(e.contains(&loc), "'{e}' should name {loc}");
    for w in words {
        assert!(e.contains(w), "'{e}' should mention '{w}'");
    }
}

fn with(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

#[test]
fn the_good_scenario_runs() {
    let (code, stderr, path) = run(GOOD, &[]);
    assert_eq!(code, 0, "{stderr}");
    let dir = path.parent().unwrap().join("out");
    assert!(Path::new(&dir.join("series.csv")).exists());
}

#[test]
fn ron_syntax_error() {
    assert_error(
        &with("radius: 0.001),", "radius: 0.001,,),"),
        10,
        &["Expected"],
    );
}

#[test]
fn unknown_field() {
    assert_error(
        &with("friction: 0.5)", "friction: 0.5, stickiness: 2)"),
        6,
        &["stickiness"],
    );
}

#[test]
fn negative_radius() {
    assert_error(
        &with("radius: 0.001", "radius: -0.001"),
        10,
        &["particles.0.spheres.0.radius", "positive"],
    );
}

#[test]
fn restitution_outside_zero_one() {
    for bad in ["1.3", "0.0", "-0.2"] {
        assert_error(
            &with("restitution: 0.5", &format!("restitution: {bad}")),
            6,
            &["interactions.0.restitution", "(0, 1]"],
        );
    }
}

#[test]
fn negative_friction() {
    assert_error(
        &with("friction: 0.5", "friction: -0.1"),
        6,
        &["interactions.0.friction", "friction"],
    );
}

#[test]
fn unknown_material() {
    assert_error(
        &with("List(material: \"glass\"", "List(material: \"glas\""),
        9,
        &["particles.0.material", "unknown material 'glas'"],
    );
}

#[test]
fn step_above_the_stability_limit() {
    assert_error(
        &with("duration: 0.001,", "duration: 0.001,\n    step: 1e-3,"),
        15,
        &["step", "stability limit", "Rayleigh"],
    );
}

#[test]
fn bad_override_is_named() {
    let (code, stderr, _) = run(GOOD, &["--set", "interactions.0.restitution=abc"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("--set interactions.0.restitution=abc"),
        "{stderr}"
    );
    let (code, stderr, _) = run(GOOD, &["--set", "interactions.0.restitution=1.5"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("interactions.0.restitution"), "{stderr}");
}

#[test]
fn override_changes_the_run() {
    let (code, stderr, _) = run(
        GOOD,
        &[
            "--set",
            "interactions.0.restitution=0.7",
            "--set",
            "duration=0.0005",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn the_peanut_material_file_loads() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("materials/peanut.ron");
    let (set, _) = arachis::scenario::MaterialSet::load(&path, &[]).expect("valid material file");
    let (shell, kernel, steel) = (
        set.index("shell").unwrap(),
        set.index("kernel").unwrap(),
        set.index("steel").unwrap(),
    );
    for (a, b) in [
        (shell, steel),
        (kernel, steel),
        (shell, shell),
        (shell, kernel),
        (kernel, kernel),
    ] {
        assert!(set.has_pair(a, b));
    }
    let table = set.table();
    assert!(table.bond(shell as usize, shell as usize).is_some());
    assert!(table.bond(kernel as usize, kernel as usize).is_some());
    assert!(
        table.bond(shell as usize, kernel as usize).is_none(),
        "no shell–kernel bonds"
    );
}

/// Output into a pipe whose reader has gone (`arachis ... | head`) ends the process quietly,
/// as a Unix tool does, instead of panicking on the write.
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_the_output_without_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let sweep = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sweep_rotor_speed.ron");
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_arachis"))
        .arg("sweep")
        .arg(&sweep)
        .arg("--out")
        .arg(dir.path())
        .arg("--list")
        .stdout(writer)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert_eq!(
        out.status.signal(),
        Some(13),
        "ended by SIGPIPE: {:?}",
        out.status
    );
}
