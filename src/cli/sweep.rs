//! `arachis sweep SWEEP.ron --out DIR [--point K | --collect | --list | --slurm]`: rotor-speed
//! sweeps of the sheller, on this machine or as a Slurm job array.

use super::run::overrides;
use arachis::error::Error;
use arachis::io::progress::ProgressMode;
use arachis::sheller::slurm::{self, SlurmOptions, SweepCommand};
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
    /// Write a Slurm job array (one task per point not yet done) and a collect job that
    /// depends on it into `OUT/slurm/`, print the command that submits them, and stop.
    #[arg(long, conflicts_with_all = ["collect", "point", "list"])]
    pub slurm: bool,
    /// Slurm partition of the jobs (with `--slurm`; the cluster's default otherwise).
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// Slurm wall-time limit of each point (with `--slurm`).
    #[arg(long, requires = "slurm", default_value = "02:00:00")]
    pub time: String,
    /// Cores per point (with `--slurm`); each point's thread pool uses them.
    #[arg(long, requires = "slurm", default_value_t = 2)]
    pub cpus_per_task: usize,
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
    if a.slurm {
        return submit_slurm(&sweep, &a);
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

/// Writes the Slurm scripts and prints how to submit them.
fn submit_slurm(sweep: &Sweep, a: &SweepArgs) -> Result<(), Error> {
    let absolute = |p: &std::path::Path| -> Result<PathBuf, Error> {
        std::path::absolute(p).map_err(|e| Error::io(p, e))
    };
    let arachis =
        std::env::current_exe().map_err(|e| Error::io(std::path::Path::new("arachis"), e))?;
    let (sweep_file, out) = (absolute(&a.sweep)?, absolute(&a.out)?);
    let cmd = SweepCommand {
        arachis: &arachis,
        sweep_file: &sweep_file,
        out: &out,
        set: &a.set,
    };
    let opts = SlurmOptions {
        partition: a.partition.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task,
    };
    let job = slurm::write_job(sweep, &cmd, &opts)?;
    match &job.array_script {
        Some(p) => println!(
            "wrote {} (array {} of the {} points: those not done yet)",
            p.display(),
            slurm::array_spec(&job.points),
            sweep.points.len()
        ),
        None => println!("every point is done; only the collect job is left"),
    }
    println!("wrote {}", job.collect_script.display());
    println!("submit with:\n  {}", job.command);
    let submit = std::fs::read_to_string(&job.submit_script)
        .map_err(|e| Error::io(&job.submit_script, e))?;
    println!("which runs:");
    for line in submit.lines().filter(|l| l.contains("sbatch")) {
        println!("  {line}");
    }
    println!(
        "after a failed task, run this command again: the new array holds only the missing points"
    );
    Ok(())
}
