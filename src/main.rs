//! The `arachis` command line.

use arachis::error::Error;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cli;

/// Arachis: discrete element simulation of peanut processing machinery.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Refuse any run that would hold more particles than this, before allocating
    /// (default: whatever fits this machine's memory; also ARACHIS_MAX_PARTICLES).
    #[arg(long, global = true, value_name = "N")]
    max_particles: Option<u64>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file.
    Run(cli::run::RunArgs),
    /// Continue a run from its newest checkpoint.
    Resume(cli::run::ResumeArgs),
    /// The virtual compression test of a pod between steel plates.
    Compress(cli::compress::CompressArgs),
    /// The shelling machine: pods fed into the AT60 sheller, shelling and breakage rates.
    Sheller(cli::sheller::ShellerArgs),
    /// Rotor-speed sweeps of the sheller (points in parallel, resumable, `--point K`).
    Sweep(cli::sweep::SweepArgs),
    /// Designed experiments: analyse a table of runs.
    Doe(cli::doe::DoeArgs),
    /// Benchmarks (the throughput figures of docs/performance.md).
    Bench(cli::bench::BenchArgs),
}

fn dispatch(command: Command) -> Result<(), Error> {
    match command {
        Command::Run(a) => cli::run::run(a),
        Command::Resume(a) => cli::run::resume(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::Doe(a) => cli::doe::run(a),
        Command::Compress(a) => cli::compress::run(a),
        Command::Sheller(a) => cli::sheller::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
    }
}

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let cli = Cli::parse();
    if let Some(n) = cli.max_particles {
        arachis::sizing::set_max_particles(n);
    }
    // Run the command on a worker of the pool (RAYON_NUM_THREADS threads), so that parallel
    // loops start without waking a thread from outside: with one thread they run inline.
    let result = match rayon::ThreadPoolBuilder::new().build() {
        Ok(pool) => pool.install(|| dispatch(cli.command)),
        Err(e) => Err(Error::Run(format!("cannot start the thread pool: {e}"))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            match e {
                Error::Input(_) | Error::Doe(_) => ExitCode::from(2),
                Error::Interrupted(_) => ExitCode::from(130),
                _ => ExitCode::from(1),
            }
        }
    }
}
