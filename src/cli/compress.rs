//! `arachis compress CONFIG.ron --out DIR [--set path=value]…`: the virtual compression test.

use super::run::overrides;
use arachis::error::Error;
use arachis::experiments::compression_config::compress;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `arachis compress`.
#[derive(Args)]
pub struct CompressArgs {
    /// Compression test file (RON), e.g. examples/compression.ron.
    pub config: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out/compression")]
    pub out: PathBuf,
    /// Override a value: `--set pod.shell.sphere_radius=0.0004`,
    /// `--set materials.interactions.2.bond.normal_strength=3e5`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

/// Runs the command.
pub fn run(a: CompressArgs) -> Result<(), Error> {
    let ov = overrides(&a.set)?;
    let (prep, report) = compress(&a.config, &ov, &a.out)?;
    print!("{}", prep.summary(&report));
    for f in &report.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
