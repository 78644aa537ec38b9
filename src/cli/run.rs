//! `arachis run SCENARIO.ron --out DIR [--set path=value]…` and `arachis resume DIR`.

use arachis::error::{Error, InputError};
use arachis::experiments::repose_resume::{is_repose_run, resume_repose};
use arachis::io::document::Override;
use arachis::io::progress::ProgressMode;
use arachis::io::stop_signal::stop_flag;
use arachis::run::{RunSummary, Runner};
use arachis::scenario::Scenario;
use arachis::sheller::run::{is_sheller_run, resume_sheller, summary_text};
use clap::Args;
use std::path::{Path, PathBuf};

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

/// Arguments of `arachis resume`.
#[derive(Args)]
pub struct ResumeArgs {
    /// Output directory of the run to continue (it holds `checkpoints/`).
    pub out: PathBuf,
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

fn mode(quiet: bool) -> ProgressMode {
    if quiet {
        ProgressMode::Lines
    } else {
        ProgressMode::Auto
    }
}

fn report(s: &RunSummary, out: &Path) {
    println!(
        "{} particles, {} steps of {:.4e} s in {:.2} s: {:.3} M particle-steps/s; outputs in {}",
        s.particles,
        s.steps,
        s.dt,
        s.wall_seconds,
        s.particle_steps_per_second / 1e6,
        out.display()
    );
}

/// One line per machine part: means over the averaging window (also in parts_summary.csv).
fn report_machine(runner: &Runner) {
    if let Some(m) = &runner.sim().machine {
        for line in arachis::machine::report::summary_lines(m) {
            println!("{line}");
        }
    }
}

/// Runs `arachis run`.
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
    runner.stop_on(stop_flag()?);
    let s = runner.run(mode(a.quiet))?;
    report(&s, &a.out);
    report_machine(&runner);
    Ok(())
}

/// Runs `arachis resume`.
pub fn resume(a: ResumeArgs) -> Result<(), Error> {
    if is_sheller_run(&a.out) {
        eprintln!("resuming the sheller run in {}", a.out.display());
        let (prep, report) = resume_sheller(&a.out, mode(a.quiet), Some(stop_flag()?))?;
        print!("{}", summary_text(&prep, &report));
        for f in &report.files {
            println!("wrote {}", f.display());
        }
        return Ok(());
    }
    if is_repose_run(&a.out) {
        eprintln!("resuming the repose run in {}", a.out.display());
        let report = resume_repose(&a.out, mode(a.quiet), Some(stop_flag()?))?;
        for f in &report.files {
            match f.ends_with("summary.txt") {
                true => print!(
                    "{}",
                    std::fs::read_to_string(f).map_err(|e| Error::io(f, e))?
                ),
                false => println!("wrote {}", f.display()),
            }
        }
        return Ok(());
    }
    let mut runner = Runner::resume(&a.out)?;
    eprintln!(
        "resuming at step {} (t = {:.6e} s)",
        runner.sim().steps,
        runner.sim().time
    );
    runner.stop_on(stop_flag()?);
    let s = runner.run(mode(a.quiet))?;
    report(&s, &a.out);
    report_machine(&runner);
    Ok(())
}
