//! The main job: 50 coarse-grained pods fed into the AT60-type sheller at the rated drum
//! speed, from `examples/sheller.ron`; prints the shelling rate, kernel breakage rate and drum
//! power beside the paper's figures. Outputs (CSV, PNG, VTK for ParaView) in `out/sheller`.
//!
//! `cargo run --release --example sheller [-- --preview --rpm 400 --pods 20 --duration 2
//!  --full --set path=value]`

use arachis::io::document::Override;
use arachis::io::progress::ProgressMode;
use arachis::sheller::config::preview_overrides;
use arachis::sheller::run::{run_sheller, summary_text};
use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The AT60 sheller with 50 pods (examples/sheller.ron).
#[derive(Parser)]
struct Options {
    /// Rated drum speed, rpm (default: the file's 360).
    #[arg(long)]
    rpm: Option<f64>,
    /// Number of pods (default: the file's 50).
    #[arg(long)]
    pods: Option<usize>,
    /// Longest machine time, s (the backstop of the end-of-process rule).
    #[arg(long)]
    duration: Option<f64>,
    /// A short preview: 0.2 s of machine time, no end-of-process rule.
    #[arg(long)]
    preview: bool,
    /// Full resolution: the paper's 0.2 mm shell spheres in a lattice shell, 0.5 mm kernel
    /// spheres (10 439 spheres per mean pod, 34 × the default; hours, not measured to the
    /// end). The default materials are calibrated for the 0.8 mm sheet and do not carry over:
    /// calibrate at 0.2 mm first
    /// (`--example calibrate -- --shell-radius 0.0002`) and pass that file with
    /// `--set materials=...`.
    #[arg(long)]
    full: bool,
    /// Output directory.
    #[arg(long, default_value = "out/sheller")]
    out: PathBuf,
    /// Any other value of the sheller file: `--set machine.parts.0.mesh="../meshes/at60/drum_4bars.stl"`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// Plain log lines instead of a progress bar.
    #[arg(long)]
    quiet: bool,
}

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let o = Options::parse();
    let mut texts = o.set.clone();
    if let Some(r) = o.rpm {
        texts.push(format!("drum_rpm=Some({r:e})"));
    }
    if let Some(n) = o.pods {
        texts.push(format!("feed.count={n}"));
    }
    if let Some(d) = o.duration {
        texts.push(format!("duration={d:e}"));
    }
    if o.full {
        texts.push("pod.shell.sphere_radius=0.0002".into());
        texts.push("pod.shell.form=Lattice".into());
        texts.push("pod.kernels.sphere_radius=0.0005".into());
    }
    let mut overrides = Vec::new();
    for t in &texts {
        match Override::parse(t) {
            Ok(v) => overrides.push(v),
            Err(e) => {
                eprintln!("error: --set {t}: {e}");
                return ExitCode::from(2);
            }
        }
    }
    if o.preview {
        overrides.splice(0..0, preview_overrides());
    }
    let stop = match arachis::io::stop_signal::stop_flag() {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mode = if o.quiet {
        ProgressMode::Lines
    } else {
        ProgressMode::Auto
    };
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sheller.ron");
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .expect("thread pool");
    match pool.install(|| run_sheller(&config, &overrides, &o.out, mode, Some(stop))) {
        Ok((prep, report)) => {
            print!("{}", summary_text(&prep, &report));
            for f in &report.files {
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
