//! Polynomial models in coded factors: first order, with two-factor interactions, full second order.

use std::str::FromStr;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Which polynomial to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelKind {
    /// b₀ + Σ bᵢxᵢ.
    Linear,
    /// Linear plus all two-factor interactions bᵢⱼxᵢxⱼ (Design-Expert's "2FI").
    Interaction,
    /// Interaction plus all pure quadratic terms bᵢᵢxᵢ².
    Quadratic,
}

impl FromStr for ModelKind {
    type Err = String;

    /// Accepts `linear`, `interaction` (or `2fi`) and `quadratic`, any case.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "linear" => Ok(Self::Linear),
            "interaction" | "2fi" => Ok(Self::Interaction),
            "quadratic" => Ok(Self::Quadratic),
            other => Err(format!(
                "unknown model \"{other}\" (expected linear, interaction or quadratic)"
            )),
        }
    }
}

/// One column of the model matrix; indices are 0-based factor positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Term {
    /// The constant.
    Intercept,
    /// xᵢ.
    Main(usize),
    /// xᵢxⱼ with i < j.
    Interaction(usize, usize),
    /// xᵢ².
    Square(usize),
}

impl Term {
    /// Value of the term at a point (coded or real: the formula is the same).
    pub fn value(&self, x: &[f64]) -> f64 {
        match *self {
            Term::Intercept => 1.0,
            Term::Main(i) => x[i],
            Term::Interaction(i, j) => x[i] * x[j],
            Term::Square(i) => x[i] * x[i],
        }
    }

    /// Label with factor names: `Intercept`, `A1`, `A1*C1`, `A1^2`.
    pub fn label(&self, names: &[String]) -> String {
        match *self {
            Term::Intercept => "Intercept".to_string(),
            Term::Main(i) => names[i].clone(),
            Term::Interaction(i, j) => format!("{}*{}", names[i], names[j]),
            Term::Square(i) => format!("{}^2", names[i]),
        }
    }
}

/// A model: its kind, the factor names and the terms in Design-Expert order
/// (intercept, main effects, interactions AB, AC, …, BC, …, squares).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// The polynomial family.
    pub kind: ModelKind,
    /// Factor names, one per coded column.
    pub factor_names: Vec<String>,
    /// The model's columns.
    pub terms: Vec<Term>,
}

impl Model {
    /// The full model of `kind` in all the named factors.
    pub fn new(kind: ModelKind, factor_names: Vec<String>) -> Self {
        let all: Vec<usize> = (0..factor_names.len()).collect();
        Self::in_factors(kind, factor_names, &all)
    }

    /// The model of `kind` in the factors `active` (indices into `factor_names`) only; the other
    /// factors are part of the design (they tell replicates apart) but have no terms.
    pub fn in_factors(kind: ModelKind, factor_names: Vec<String>, active: &[usize]) -> Self {
        let mut active: Vec<usize> = active
            .iter()
            .copied()
            .filter(|&i| i < factor_names.len())
            .collect();
        active.sort_unstable();
        active.dedup();
        let mut terms = vec![Term::Intercept];
        terms.extend(active.iter().map(|&i| Term::Main(i)));
        if kind != ModelKind::Linear {
            for (n, &i) in active.iter().enumerate() {
                terms.extend(active[n + 1..].iter().map(|&j| Term::Interaction(i, j)));
            }
        }
        if kind == ModelKind::Quadratic {
            terms.extend(active.iter().map(|&i| Term::Square(i)));
        }
        Self {
            kind,
            factor_names,
            terms,
        }
    }

    /// The factors that appear in some term, in increasing order.
    pub fn active_factors(&self) -> Vec<usize> {
        let mut a: Vec<usize> = self
            .terms
            .iter()
            .flat_map(|t| match *t {
                Term::Intercept => vec![],
                Term::Main(i) | Term::Square(i) => vec![i],
                Term::Interaction(i, j) => vec![i, j],
            })
            .collect();
        a.sort_unstable();
        a.dedup();
        a
    }

    /// Number of factors of the design (with or without terms).
    pub fn factors(&self) -> usize {
        self.factor_names.len()
    }

    /// Term labels in model order.
    pub fn labels(&self) -> Vec<String> {
        self.terms
            .iter()
            .map(|t| t.label(&self.factor_names))
            .collect()
    }

    /// The model row of one point.
    pub fn row(&self, x: &[f64]) -> Vec<f64> {
        self.terms.iter().map(|t| t.value(x)).collect()
    }

    /// The n × p model matrix of the runs (one row per run).
    pub fn matrix(&self, runs: &[Vec<f64>]) -> DMatrix<f64> {
        DMatrix::from_fn(runs.len(), self.terms.len(), |i, j| {
            self.terms[j].value(&runs[i])
        })
    }
}
