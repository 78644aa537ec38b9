//! `arachis doe analyze DATA.csv --model linear|interaction|quadratic`: the designed-experiment
//! analysis of a table a user brings (factor columns and one response column).

use arachis::doe::{analyze_factors, report, Dataset, Goal, Levels, ModelKind};
use arachis::error::{Error, InputError};
use clap::{Args, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Arguments of `arachis doe`.
#[derive(Args)]
pub struct DoeArgs {
    #[command(subcommand)]
    pub what: DoeCommand,
}

/// DOE subcommands.
#[derive(Subcommand)]
pub enum DoeCommand {
    /// Fit a model to a CSV table and write the ANOVA report (Markdown, CSV, PNG).
    Analyze(AnalyzeArgs),
    /// Run a study: every design point as a simulation, then the analysis and report.
    Run(StudyArgs),
}

/// Arguments of `arachis doe run`.
#[derive(Args)]
pub struct StudyArgs {
    /// Study file (RON).
    pub study: PathBuf,
    /// Output directory (finished points are kept; a rerun continues).
    #[arg(long, default_value = "out/study")]
    pub out: PathBuf,
    /// Override a value of the study file.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// How the factor columns are given.
#[derive(Clone, Copy, ValueEnum)]
pub enum LevelsArg {
    /// Coded −1 … +1.
    Coded,
    /// Real units; each factor's low and high are its minimum and maximum in the table.
    Real,
}

/// Arguments of `arachis doe analyze`.
#[derive(Args)]
pub struct AnalyzeArgs {
    /// CSV table: a header, factor columns, a response column (the last one by default).
    pub data: PathBuf,
    /// Model: linear, interaction (2fi) or quadratic.
    #[arg(long, default_value = "linear")]
    pub model: String,
    /// Response column (default: the last column).
    #[arg(long)]
    pub response: Option<String>,
    /// Factors in the model, comma-separated (default: every factor column). The others stay
    /// in the design (they decide which runs are replicates).
    #[arg(long, value_delimiter = ',')]
    pub factors: Vec<String>,
    /// How the factor levels are given.
    #[arg(long, value_enum, default_value = "coded")]
    pub levels: LevelsArg,
    /// Find settings that bring the response to this target (desirability).
    #[arg(long)]
    pub target: Option<f64>,
    /// Output directory for report.md, anova.csv, coefficients.csv and the plots.
    #[arg(long, default_value = "out/doe")]
    pub out: PathBuf,
}

/// Runs `arachis doe`.
pub fn run(a: DoeArgs) -> Result<(), Error> {
    match a.what {
        DoeCommand::Analyze(a) => analyze(a),
        DoeCommand::Run(a) => study(a),
    }
}

fn study(a: StudyArgs) -> Result<(), Error> {
    let ov = super::run::overrides(&a.set)?;
    let o = arachis::experiments::study::run_study(&a.study, &ov, &a.out, a.quiet)?;
    let done = o.points.iter().filter(|p| p.is_some()).count();
    println!("{done}/{} points finished", o.points.len());
    for (k, msg) in &o.failures {
        println!("point {k} failed: {msg}");
    }
    if let Some(an) = &o.analysis {
        print!("{}", report::terminal_summary(an));
    }
    for f in &o.files {
        println!("wrote {}", f.display());
    }
    if o.failures.is_empty() {
        Ok(())
    } else {
        Err(Error::Run(format!(
            "{} point(s) failed; rerun the same command to retry only those",
            o.failures.len()
        )))
    }
}

fn analyze(a: AnalyzeArgs) -> Result<(), Error> {
    let model: ModelKind = a.model.parse().map_err(|m: String| {
        Error::Input(InputError::field(
            std::path::Path::new("--model"),
            None,
            "model",
            m,
        ))
    })?;
    let data = Dataset::read_csv(&a.data, a.response.as_deref())?;
    let names: Vec<&str> = if a.factors.is_empty() {
        data.factor_names.iter().map(|s| s.as_str()).collect()
    } else {
        a.factors.iter().map(|s| s.as_str()).collect()
    };
    let levels = match a.levels {
        LevelsArg::Coded => Levels::Coded,
        LevelsArg::Real => Levels::Real,
    };
    let mut analysis = analyze_factors(&data, &names, model, levels)?;
    if let Some(t) = a.target {
        analysis = analysis.with_optimum(Goal::Target(t))?;
    }
    let files = report::write_report(&analysis, &a.out)?;
    print!("{}", report::terminal_summary(&analysis));
    println!("\nwrote:");
    for f in files {
        println!("  {}", f.display());
    }
    Ok(())
}
