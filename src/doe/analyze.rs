//! From a data table to a fitted model, its ANOVA and equations.

use std::path::{Path, PathBuf};

use super::{
    anova, coded_equation, fit, optimize, real_equation, Anova, Dataset, DoeError, Equation,
    Factor, Fit, Goal, Model, ModelKind, Optimum,
};

/// How the factor columns of a table are given.
#[derive(Debug, Clone, PartialEq)]
pub enum Levels {
    /// Already coded (−1 low, +1 high).
    Coded,
    /// In real units; each factor's low and high are the minimum and maximum found in the data.
    /// Right for two-level and Box–Behnken designs, whose runs reach both levels of every factor;
    /// give [`Levels::Ranges`] when the data do not span the intended range.
    Real,
    /// In real units, with each factor's low and high given by name.
    Ranges(Vec<Factor>),
}

/// Everything computed from one table.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The data file.
    pub source: PathBuf,
    /// Response name.
    pub response: String,
    /// Factors with their real low/high (coded input: −1 and +1).
    pub factors: Vec<Factor>,
    /// True if the table was in real units (then `real_equation` is meaningful).
    pub real_units: bool,
    /// Factor values as read (real or coded, per `real_units`).
    pub table: Vec<Vec<f64>>,
    /// The least-squares fit on coded levels.
    pub fit: Fit,
    /// Its analysis of variance.
    pub anova: Anova,
    /// ŷ in coded factors.
    pub coded_equation: Equation,
    /// ŷ in real factors (equal to the coded one for coded input).
    pub real_equation: Equation,
    /// The goal of an optimisation and its solutions, best first, if one was asked for.
    pub optimum: Option<(Goal, Vec<Optimum>)>,
}

impl Analysis {
    /// Add the optimisation of the fitted response for `goal`.
    pub fn with_optimum(mut self, goal: Goal) -> Result<Self, DoeError> {
        let solutions = optimize(&self.fit, &self.factors, goal)?;
        self.optimum = Some((goal, solutions));
        Ok(self)
    }
}

/// Read `path` (see [`Dataset::read_csv`]) and analyse it with a `model` of all its factors.
///
/// `response` names the response column (default: the last column). With [`Levels::Real`] the
/// coded levels are (x − centre)/half-range with the centre and half-range from each factor's
/// minimum and maximum in the data. Errors name the file (and line and column for cell errors).
pub fn analyze_csv(
    path: &Path,
    response: Option<&str>,
    model: ModelKind,
    levels: Levels,
) -> Result<Analysis, DoeError> {
    analyze(&Dataset::read_csv(path, response)?, model, levels)
}

/// Analyse a dataset with a `model` of all its factors (see [`analyze_csv`]).
pub fn analyze(data: &Dataset, model: ModelKind, levels: Levels) -> Result<Analysis, DoeError> {
    let all: Vec<&str> = data.factor_names.iter().map(String::as_str).collect();
    analyze_factors(data, &all, model, levels)
}

/// Analyse a dataset with a `model` in the named factors only (e.g. the screening model on
/// A1, B1, C1, D1 of an 8-factor Plackett–Burman design).
///
/// The other factor columns stay part of the design: runs count as replicates (pure error)
/// only if they agree in every factor column, as in Design-Expert; plots and optimisation hold
/// them at their centres.
pub fn analyze_factors(
    data: &Dataset,
    names: &[&str],
    model: ModelKind,
    levels: Levels,
) -> Result<Analysis, DoeError> {
    if names.is_empty() {
        return Err(DoeError::InFile {
            path: data.path.clone(),
            source: Box::new(DoeError::Shape(
                "choose at least one factor for the model".into(),
            )),
        });
    }
    let active = names
        .iter()
        .map(|n| {
            data.factor_names
                .iter()
                .position(|f| f == n)
                .ok_or_else(|| DoeError::UnknownColumn {
                    path: data.path.clone(),
                    name: n.to_string(),
                    available: data.factor_names.join(", "),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let in_file = |e: DoeError| DoeError::InFile {
        path: data.path.clone(),
        source: Box::new(e),
    };
    let factors = factors_for(data, &levels).map_err(in_file)?;
    let coded: Vec<Vec<f64>> = data
        .x
        .iter()
        .map(|row| {
            row.iter()
                .zip(&factors)
                .map(|(&v, f)| f.to_coded(v))
                .collect()
        })
        .collect();
    let model = Model::in_factors(model, data.factor_names.clone(), &active);
    let fit = fit(&model, &coded, &data.y).map_err(in_file)?;
    let anova = anova(&fit);
    let coded_equation = coded_equation(&fit, &data.response_name);
    let real_equation = real_equation(&fit, &data.response_name, &factors).map_err(in_file)?;
    Ok(Analysis {
        source: data.path.clone(),
        response: data.response_name.clone(),
        factors,
        real_units: levels != Levels::Coded,
        table: data.x.clone(),
        fit,
        anova,
        coded_equation,
        real_equation,
        optimum: None,
    })
}

fn factors_for(data: &Dataset, levels: &Levels) -> Result<Vec<Factor>, DoeError> {
    match levels {
        Levels::Coded => Ok(data.factor_names.iter().map(Factor::coded).collect()),
        Levels::Real => data
            .factor_names
            .iter()
            .enumerate()
            .map(|(j, name)| {
                let (lo, hi) = data
                    .x
                    .iter()
                    .map(|r| r[j])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                        (a.min(v), b.max(v))
                    });
                if lo == hi {
                    return Err(DoeError::ConstantFactor {
                        name: name.clone(),
                        value: lo,
                    });
                }
                Factor::new(name.clone(), lo, hi)
            })
            .collect(),
        Levels::Ranges(given) => data
            .factor_names
            .iter()
            .map(|name| {
                given
                    .iter()
                    .find(|f| &f.name == name)
                    .cloned()
                    .ok_or_else(|| DoeError::Shape(format!("no range given for factor {name}")))
                    .and_then(|f| Factor::new(f.name, f.low, f.high))
            })
            .collect(),
    }
}
