//! The cylinder-lifting repose test (`examples/repose.ron`) for three seeds, and one run at a
//! second lifting speed to show the speed does not change the angle; prints mean ± std beside
//! the physical 25.47°. Outputs in `out/repose/`.
//!
//! `cargo run --release --example repose [-- --set pods=Some(30) --seeds 1,4,5 --no-speed-check]`
//!
//! The default seeds are 1, 4 and 5: at the default coarse resolution the pods of seeds 2 and 3
//! are refused at construction (a kernel's bonds form separate pieces; docs/validation.md).

use arachis::experiments::repose::run_repose;
use arachis::io::document::Override;
use arachis::io::progress::ProgressMode;
use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The cylinder-lifting test.
#[derive(Parser)]
struct Options {
    /// Seeds (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "1,4,5")]
    seeds: Vec<u64>,
    /// Second lifting speed for the first seed, m/s.
    #[arg(long, default_value_t = 0.25)]
    second_speed: f64,
    /// Skip the run at the second lifting speed.
    #[arg(long)]
    no_speed_check: bool,
    /// Output directory.
    #[arg(long, default_value = "out/repose")]
    out: PathBuf,
    /// Any value of the repose file.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let o = Options::parse();
    let mut base = Vec::new();
    for t in &o.set {
        match Override::parse(t) {
            Ok(v) => base.push(v),
            Err(e) => {
                eprintln!("error: --set {t}: {e}");
                return ExitCode::from(2);
            }
        }
    }
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron");
    let mut runs: Vec<(String, Vec<Override>)> = o
        .seeds
        .iter()
        .map(|s| {
            let mut v = base.clone();
            v.push(Override::parse(&format!("seed={s}")).expect("valid"));
            (format!("seed_{s}"), v)
        })
        .collect();
    if !o.no_speed_check {
        let mut v = runs[0].1.clone();
        v.push(Override::parse(&format!("lift_speed={:e}", o.second_speed)).expect("valid"));
        runs.push((format!("{}_speed_{}", runs[0].0, o.second_speed), v));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .expect("thread pool");
    let mut angles = Vec::new();
    for (k, (name, ov)) in runs.iter().enumerate() {
        let dir = o.out.join(name);
        match pool.install(|| run_repose(&file, ov, &dir, ProgressMode::Auto)) {
            Ok(r) => {
                println!(
                    "{name}: {:.2}° (quadrants {:.1}, {:.1}, {:.1}, {:.1}), {} of {} pods placed ({:.1} g), {} of {} shell bonds broken, {:.0} s",
                    r.angle,
                    r.quadrants[0],
                    r.quadrants[1],
                    r.quadrants[2],
                    r.quadrants[3],
                    r.pods,
                    r.poured,
                    r.mass * 1e3,
                    r.shell_bonds.1,
                    r.shell_bonds.0,
                    r.wall_seconds
                );
                if k < o.seeds.len() {
                    angles.push(r.angle);
                }
            }
            Err(e) => {
                eprintln!("error: {name}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let n = angles.len() as f64;
    let mean = angles.iter().sum::<f64>() / n;
    let std = if angles.len() > 1 {
        (angles.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    println!(
        "angle of repose over {} seeds: {mean:.2} ± {std:.2}° (physical 25.47°, paper's simulation 24.99°)",
        angles.len()
    );
    ExitCode::SUCCESS
}
