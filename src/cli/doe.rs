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
