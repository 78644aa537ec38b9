//! A study's stored points are keyed by what they ran: a factor addressed by its material
//! pair (`interactions[shell,shell]`) reuses the points stored under the index path of the
//! same interaction, and another pair's points are run afresh.

mod calibration_common;

use arachis::experiments::study::run_study_with;
use calibration_common::Synthetic;
use std::path::{Path, PathBuf};

fn write(dir: &Path, interaction: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let experiment = root.join("examples/studies/compression_coarse.ron");
    let text = format!(
        r#"Study(
    experiment: "{}",
    factors: [
        (name: "C", path: "materials.interactions{interaction}.bond.normal_strength", low: 2.0e5, high: 4.0e5),
        (name: "D", path: "materials.interactions{interaction}.bond.shear_strength", low: 2.0e5, high: 4.0e5),
    ],
    design: FullFactorial,
    model: "linear",
)"#,
        experiment.display()
    );
    let path = dir.join("study.ron");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn name_paths_reuse_the_points_of_their_index_paths() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let r = Synthetic::new(|a| 40.0 + a.scatter());
    let by_index = run_study_with(&write(dir.path(), ".2"), &[], &out, true, &r).unwrap();
    assert_eq!(r.calls(), 4);
    let by_name = run_study_with(&write(dir.path(), "[shell,shell]"), &[], &out, true, &r).unwrap();
    assert_eq!(r.calls(), 4, "the shell–shell points are stored");
    assert_eq!(by_name.points, by_index.points);
    run_study_with(&write(dir.path(), "[kernel,kernel]"), &[], &out, true, &r).unwrap();
    assert_eq!(r.calls(), 8, "another interaction runs again");
}
