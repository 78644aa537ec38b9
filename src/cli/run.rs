//! `arachis run SCENARIO.ron --out DIR [--set path=value]…`

use arachis::error::{Error, InputError};
use arachis::io::document::Override;
use arachis::io::progress::ProgressMode;
use arachis::run::Runner;
use arachis::scenario::Scenario;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `arachis run`.
#[derive(Args)]
pub struct RunArgs {
    /// Scenario file (RON).
    pub scenario: PathBuf,
    /// Output directory (created if needed).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Override a value of the scenario: `--set interactions.0.restitution=0.7`. Paths are
    /// dotted field names and element indices; the value is RON text.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Plain log lines instead of a progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Parses the `--set` options.
pub fn overrides(set: &[String]) -> Result<Vec<Override>, Error> {
    set.iter()
        .map(|s| {
            Override::parse(s).map_err(|m| {
                Error::Input(InputError::file(&PathBuf::from(format!("--set {s}")), m))
            })
        })
        .collect()
}

/// Runs the command.
pub fn run(a: RunArgs) -> Result<(), Error> {
    let ov = overrides(&a.set)?;
    let (scenario, doc) = Scenario::load(&a.scenario, &ov)?;
    let prep = scenario.prepare(&doc)?;
    let dt = prep.sim.dt;
    if let Some(l) = &prep.limit {
        eprintln!(
            "step {dt:.4e} s = {:.1} % of the stability limit {:.4e} s ({})",
            100.0 * dt / l.step,
            l.step,
            l.source
        );
    }
    if let Some(m) = &prep.sim.machine {
        for w in m.warnings() {
            eprintln!("warning: {w}");
        }
    }
    let mut runner = Runner::new(prep, &a.out)?;
    let mode = if a.quiet {
        ProgressMode::Lines
    } else {
        ProgressMode::Auto
    };
    let label = a
        .scenario
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let s = runner.run(mode, &label)?;
    println!(
        "{} particles, {} steps of {:.4e} s in {:.2} s: {:.3} M particle-steps/s; outputs in {}",
        s.particles,
        s.steps,
        s.dt,
        s.wall_seconds,
        s.particle_steps_per_second / 1e6,
        a.out.display()
    );
    if let Some(m) = &runner.sim.machine {
        for line in arachis::machine::report::summary_lines(m) {
            println!("{line}");
        }
    }
    Ok(())
}
