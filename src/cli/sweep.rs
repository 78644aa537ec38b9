//! `arachis sweep SWEEP.ron --out DIR [--point K | --collect]`: rotor-speed sweeps of the
//! sheller.

use super::run::overrides;
use arachis::error::Error;
use arachis::io::progress::ProgressMode;
use arachis::sheller::sweep::Sweep;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `arachis sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// Sweep file (RON), e.g. examples/sweep_rotor_speed.ron.
    pub sweep: PathBuf,
    /// Output directory (one subdirectory per point under `points/`).
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Run only point K (0-based, speed-major: K = speed index × seeds + seed index) as this
    /// process, then stop; `--collect` merges the points later.
    #[arg(long, conflicts_with = "collect")]
    pub point: Option<usize>,
    /// Only merge the points already on disk into the table and plots.
    #[arg(long)]
    pub collect: bool,
    /// List the points and whether each is done, then stop.
    #[arg(long, conflicts_with_all = ["collect", "point"])]
    pub list: bool,
    /// Override a value of the sweep file: `--set 'rpm=[300, 400]'`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Plain log lines instead of progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the command.
pub fn run(a: SweepArgs) -> Result<(), Error> {
    let sweep = Sweep::load(&a.sweep, &overrides(&a.set)?)?;
    if a.list {
        for p in &sweep.points {
            let done = if sweep.stored(&a.out, p.index).is_some() {
                "done"
            } else {
                "to run"
            };
            println!("{:3}  {:7} rpm  seed {:3}  {done}", p.index, p.rpm, p.seed);
        }
        return Ok(());
    }
    if let Some(k) = a.point {
        let mode = if a.quiet {
            ProgressMode::Lines
        } else {
            ProgressMode::Auto
        };
        let r = sweep.run_point(&a.out, k, mode)?;
        println!(
            "point {k}: {} rpm, seed {}: shelling {:.1} %, breakage {:.1} %, drum power {:.1} W ({:.0} s)",
            r.rpm,
            r.seed,
            100.0 * r.shelling_rate,
            100.0 * r.breakage_rate,
            r.drum_power,
            r.wall_seconds
        );
        return Ok(());
    }
    let failures = if a.collect {
        Vec::new()
    } else {
        sweep.run_missing(&a.out, a.quiet)?
    };
    let (table, files) = sweep.collect(&a.out)?;
    print!("{table}");
    for f in &files {
        println!("wrote {}", f.display());
    }
    if failures.is_empty() {
        Ok(())
    } else {
        for (k, m) in &failures {
            eprintln!("point {k} failed: {m}");
        }
        Err(Error::Run(format!(
            "{} of {} points failed (kept in their directories' error.txt; a rerun retries them)",
            failures.len(),
            sweep.points.len()
        )))
    }
}
