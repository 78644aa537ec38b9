//! `arachis sheller CONFIG.ron --out DIR [--set path=value]…`: the shelling machine.

use super::run::overrides;
use arachis::error::Error;
use arachis::io::progress::ProgressMode;
use arachis::io::stop_signal::stop_flag;
use arachis::sheller::config::preview_overrides;
use arachis::sheller::run::{run_sheller, summary_text};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `arachis sheller`.
#[derive(Args)]
pub struct ShellerArgs {
    /// Sheller file (RON), e.g. examples/sheller.ron.
    pub config: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out/sheller")]
    pub out: PathBuf,
    /// Override a value: `--set drum_rpm=400`, `--set feed.count=20`,
    /// `--set machine.parts.0.mesh="../meshes/at60/drum_4bars.stl"`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Plain log lines instead of a progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// A short preview: 0.2 s of machine time, no end-of-process rule.
    #[arg(long)]
    pub preview: bool,
}

/// Runs the command.
pub fn run(a: ShellerArgs) -> Result<(), Error> {
    let mut ov = overrides(&a.set)?;
    if a.preview {
        ov.splice(0..0, preview_overrides());
    }
    let mode = if a.quiet {
        ProgressMode::Lines
    } else {
        ProgressMode::Auto
    };
    let (prep, report) = run_sheller(&a.config, &ov, &a.out, mode, Some(stop_flag()?))?;
    print!("{}", summary_text(&prep, &report));
    for f in &report.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
