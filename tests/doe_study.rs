//! Studies that drive compression runs: results on disk, failures isolated and retried
//! alone on a rerun, and factors that name unknown parameters refused.

use arachis::experiments::study::run_study;
use std::path::Path;

fn write(dir: &Path, radius_high: &str, strength_path: &str) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let experiment = root.join("examples/studies/compression_coarse.ron");
    let text = format!(
        r#"Study(
    experiment: "{}",
    factors: [
        (name: "C1", path: "{strength_path}", low: 2.0e5, high: 4.0e5),
        (name: "R", path: "pod.shell.sphere_radius", low: 0.0006, high: {radius_high}),
    ],
    design: FullFactorial,
    model: "linear",
    concurrent: 2,
)"#,
        experiment.display()
    );
    let path = dir.join("study.ron");
    std::fs::write(&path, text).unwrap();
    path
}

fn mtime(p: &Path) -> std::time::SystemTime {
    std::fs::metadata(p).unwrap().modified().unwrap()
}

#[test]
fn failed_points_are_reported_and_retried_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let strength = "materials.interactions.2.bond.normal_strength";
    // R's high level is larger than the shell is thick: those two points must fail alone.
    let o = run_study(&write(dir.path(), "0.0015", strength), &[], &out, true).unwrap();
    let failed: Vec<usize> = o.failures.iter().map(|f| f.0).collect();
    assert_eq!(failed.len(), 2, "{:?}", o.failures);
    assert!(
        o.failures
            .iter()
            .all(|f| f.1.contains("shell.sphere_radius")),
        "{:?}",
        o.failures
    );
    assert_eq!(o.points.iter().filter(|p| p.is_some()).count(), 2);
    assert!(o.analysis.is_none(), "no analysis with points missing");
    let kept: Vec<_> = (0..4)
        .filter(|k| !failed.contains(k))
        .map(|k| out.join(format!("points/{k:03}/result.ron")))
        .collect();
    let before: Vec<_> = kept.iter().map(|p| mtime(p)).collect();
    // Fixed: only the failed points run again; the others are read back.
    let o = run_study(&write(dir.path(), "0.0007", strength), &[], &out, true).unwrap();
    assert!(o.failures.is_empty(), "{:?}", o.failures);
    assert!(o.analysis.is_some());
    let after: Vec<_> = kept.iter().map(|p| mtime(p)).collect();
    assert_eq!(before, after, "finished points must not be run again");
    // The strength raises the critical load at either radius.
    let r: Vec<f64> = o
        .points
        .iter()
        .map(|p| p.as_ref().unwrap().response)
        .collect();
    assert!(r[1] > r[0] && r[3] > r[2], "responses {r:?}");
}

#[test]
fn a_factor_naming_an_unknown_parameter_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let bad = "materials.interactions.2.bond.normal_strenght";
    let err = run_study(
        &write(dir.path(), "0.0007", bad),
        &[],
        &dir.path().join("out"),
        true,
    )
    .err()
    .expect("refused")
    .to_string();
    assert!(
        err.contains("study.ron") && err.contains("factors"),
        "{err}"
    );
    assert!(err.contains("normal_strenght"), "{err}");
}
