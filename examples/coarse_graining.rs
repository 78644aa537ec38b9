//! Does the coarse-graining rule keep a pod's critical load? The compression test of
//! `examples/compression.ron` (the paper's bonds through the rule) at several shell sphere
//! radii, each over several uniformly random orientations of the shell's lattice; the mean
//! critical load (of the pods that failed with a sharp drop) and the mean peak force (of
//! all) at each radius beside the reference (the first radius) — `resolution.csv`,
//! `resolution_loads.csv`, `resolution.png` in the output directory.
//!
//! `cargo run --release --example coarse_graining` (0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.8 mm × 8
//! orientations, to 1 mm displacement: with the paper's bonds the 0.2 mm pods fail by
//! 0.4 mm; about 17 min); `-- --orientations 16` extends it to the figures of docs/calibration.md.
//! A stopped study continues where it stopped when run again with the same arguments (its
//! points are known by their settings, not by the build that ran them: after a change to
//! the pod model, give a fresh `--out`).

use arachis::experiments::resolution::ResolutionSpec;
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

/// The resolution study.
#[derive(Parser)]
struct Args {
    /// Shell sphere radii, mm, the reference first.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.2,0.25,0.3,0.4,0.5,0.6,0.8"
    )]
    radii_mm: Vec<f64>,
    /// Lattice orientations per radius.
    #[arg(long, default_value_t = 8)]
    orientations: usize,
    /// Compression test file.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/compression.ron"))]
    experiment: PathBuf,
    /// Override a value of the test file for every point (repeatable; given, it replaces the
    /// default).
    #[arg(
        long = "set",
        value_name = "PATH=VALUE",
        default_value = "test.max_displacement=0.001"
    )]
    set: Vec<String>,
    /// Points simulated at once.
    #[arg(long, default_value_t = 2)]
    concurrent: usize,
    /// Output directory.
    #[arg(long, default_value = "out/coarse_graining")]
    out: PathBuf,
    /// Plain log lines instead of a progress bar.
    #[arg(long)]
    quiet: bool,
}

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let a = Args::parse();
    let spec = ResolutionSpec {
        experiment: a.experiment,
        set: a.set,
        radii: a.radii_mm.iter().map(|r| r * 1e-3).collect(),
        orientations: a.orientations,
        concurrent: a.concurrent,
    };
    match spec.run(&a.out, a.quiet) {
        Ok((summaries, files)) => {
            println!(
                "radius    runs  drops  mean critical load     sd  vs reference  \
                 mean peak  vs reference"
            );
            for s in &summaries {
                println!(
                    "{:5.3} mm  {:4}  {:5}  {:16.4} N {:8.4} N  {:+10.1} %  {:8.4} N  {:+10.1} %",
                    s.radius * 1e3,
                    s.runs,
                    s.loads.len(),
                    s.mean,
                    s.sd,
                    100.0 * s.deviation,
                    s.mean_peak,
                    100.0 * s.peak_deviation
                );
            }
            for f in files {
                println!("wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
