//! Slow tier (`cargo test --release -- --ignored`): checks that take minutes and stay out of the
//! default suite.
//!
//! The anchor drum (`examples/scenarios/drum.ron`: 7 227 glass spheres settled, then turned at
//! 60 rpm) run in full, its mean drum torque about the axis compared with LIGGGHTS 3.8's on the
//! same input (`tests/fixtures/liggghts_drum/torque_mean.txt`). Tolerance 6 %: the bed is
//! chaotic, and two LIGGGHTS runs of it differ by 3.5 % (the anchor's own measurement); the
//! last Arachis run gave +3.5 %.

use arachis::io::progress::ProgressMode;
use arachis::run::Runner;
use arachis::scenario::Scenario;
use std::path::Path;

fn liggghts_torque() -> f64 {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/liggghts_drum/torque_mean.txt"),
    )
    .unwrap();
    let last = text.lines().rfind(|l| !l.starts_with('#')).unwrap();
    last.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
#[ignore = "slow tier: the full anchor drum, 300 000 steps (about 7 min on 2 cores)"]
fn the_anchor_drum_torque_matches_liggghts() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/drum.ron");
    let (sc, doc) = Scenario::load(&path, &[]).unwrap();
    let out = tempfile::tempdir().unwrap();
    let mut runner = Runner::new(sc.prepare(&doc).unwrap(), out.path()).unwrap();
    runner.run(ProgressMode::Lines).unwrap();
    let machine = runner.sim().machine.as_ref().unwrap();
    let (name, meter) = machine.meters()[0];
    assert_eq!(name, "drum");
    // Column 6 of a part's meter: the torque about its axis.
    let ours = meter.window.mean()[6];
    let theirs = liggghts_torque();
    let diff = ours / theirs - 1.0;
    eprintln!(
        "drum torque: Arachis {ours:.5e} N·m, LIGGGHTS {theirs:.5e} N·m ({:+.1} %)",
        100.0 * diff
    );
    assert!(
        diff.abs() <= 0.06,
        "Arachis {ours:.5e} N·m, LIGGGHTS {theirs:.5e} N·m ({:+.1} %)",
        100.0 * diff
    );
}
