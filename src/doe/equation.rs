//! The fitted polynomial written out, in coded and in real units.

use std::collections::HashMap;
use std::fmt;

use serde::{Deserialize, Serialize};

use super::format::trimmed;
use super::{DoeError, Factor, Fit, Term};

/// A polynomial ŷ = Σ cᵢ · termᵢ with named factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Equation {
    /// Response name (left-hand side).
    pub response: String,
    /// Factor names used in the labels.
    pub factor_names: Vec<String>,
    /// Terms and coefficients, in model order.
    pub terms: Vec<(Term, f64)>,
}

impl Equation {
    /// Value at a point in the equation's own units.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.terms.iter().map(|(t, c)| c * t.value(x)).sum()
    }
}

impl fmt::Display for Equation {
    /// `Y = 37.2 - 2.0625*A1 + 6.7625*C1 + …`, coefficients to 6 significant digits.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} =", self.response)?;
        for (i, (term, c)) in self.terms.iter().enumerate() {
            let sign = match (i, *c < 0.0) {
                (0, true) => "-",
                (0, false) => "",
                (_, true) => "- ",
                (_, false) => "+ ",
            };
            let mag = trimmed(c.abs(), 6);
            match term {
                Term::Intercept => write!(f, " {sign}{mag}")?,
                t => write!(f, " {sign}{mag}*{}", t.label(&self.factor_names))?,
            }
        }
        Ok(())
    }
}

/// The fitted equation in coded units.
pub fn coded_equation(fit: &Fit, response: &str) -> Equation {
    Equation {
        response: response.to_string(),
        factor_names: fit.model.factor_names.clone(),
        terms: fit
            .model
            .terms
            .iter()
            .zip(&fit.coefficients)
            .map(|(t, c)| (*t, c.estimate))
            .collect(),
    }
}

/// The fitted equation in real units, by substituting xⱼ = (Xⱼ − cⱼ)/hⱼ (centre cⱼ, half-range hⱼ)
/// into the coded polynomial and collecting terms.
pub fn real_equation(fit: &Fit, response: &str, factors: &[Factor]) -> Result<Equation, DoeError> {
    if factors.len() != fit.model.factors() {
        return Err(DoeError::Shape(format!(
            "{} factors for a model in {}",
            factors.len(),
            fit.model.factors()
        )));
    }
    let c: Vec<f64> = factors.iter().map(Factor::centre).collect();
    let h: Vec<f64> = factors.iter().map(Factor::half_range).collect();
    let mut acc: HashMap<Term, f64> = HashMap::new();
    let mut add = |t: Term, v: f64| *acc.entry(t).or_insert(0.0) += v;
    for (term, coef) in fit.model.terms.iter().zip(&fit.coefficients) {
        let b = coef.estimate;
        match *term {
            Term::Intercept => add(Term::Intercept, b),
            Term::Main(i) => {
                add(Term::Main(i), b / h[i]);
                add(Term::Intercept, -b * c[i] / h[i]);
            }
            Term::Interaction(i, j) => {
                let s = b / (h[i] * h[j]);
                add(Term::Interaction(i, j), s);
                add(Term::Main(i), -s * c[j]);
                add(Term::Main(j), -s * c[i]);
                add(Term::Intercept, s * c[i] * c[j]);
            }
            Term::Square(i) => {
                let s = b / (h[i] * h[i]);
                add(Term::Square(i), s);
                add(Term::Main(i), -2.0 * s * c[i]);
                add(Term::Intercept, s * c[i] * c[i]);
            }
        }
    }
    Ok(Equation {
        response: response.to_string(),
        factor_names: fit.model.factor_names.clone(),
        terms: fit.model.terms.iter().map(|t| (*t, acc[t])).collect(),
    })
}
