//! Ordinary least squares on the model matrix, via Householder QR.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

use super::error::Alias;
use super::{DoeError, Model, Term};

/// Relative residual norm below which a model column counts as a combination of earlier ones.
const ALIAS_TOLERANCE: f64 = 1e-8;

/// One estimated coefficient (coded units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coefficient {
    /// The term.
    pub term: Term,
    /// Its label, e.g. `A1*C1`.
    pub label: String,
    /// Estimate, response units per coded unit (or squared coded unit).
    pub estimate: f64,
    /// Standard error of the estimate.
    pub std_error: f64,
    /// t = estimate / standard error.
    pub t: f64,
    /// Two-sided p-value of t with the residual degrees of freedom.
    pub p: f64,
    /// Lower bound of the two-sided 95 % confidence interval.
    pub ci_low: f64,
    /// Upper bound of the two-sided 95 % confidence interval.
    pub ci_high: f64,
}

/// A least-squares fit of a model to runs in coded units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// The fitted model.
    pub model: Model,
    /// The runs, coded units.
    pub runs: Vec<Vec<f64>>,
    /// The observed response, one per run.
    pub y: Vec<f64>,
    /// Coefficients in model order.
    pub coefficients: Vec<Coefficient>,
    /// Fitted values ŷ at the runs.
    pub fitted: Vec<f64>,
    /// Residuals y − ŷ.
    pub residuals: Vec<f64>,
    /// Diagonal of the hat matrix X(XᵀX)⁻¹Xᵀ.
    pub leverages: Vec<f64>,
    /// Residual sum of squares.
    pub sse: f64,
    /// Residual degrees of freedom n − p.
    pub df_residual: usize,
}

impl Fit {
    /// Predicted response at a coded point.
    pub fn predict(&self, x: &[f64]) -> f64 {
        self.model
            .terms
            .iter()
            .zip(&self.coefficients)
            .map(|(t, c)| t.value(x) * c.estimate)
            .sum()
    }

    /// Residual mean square σ̂² = SSE / (n − p).
    pub fn mse(&self) -> f64 {
        self.sse / self.df_residual as f64
    }

    /// Two-sided critical t for level `alpha` with the residual degrees of freedom,
    /// t(1 − α/2, n − p): the reference line of a Pareto chart (2.36462 for α = 0.05, 7 df).
    pub fn critical_t(&self, alpha: f64) -> f64 {
        critical_t(alpha, self.df_residual)
    }
}

/// t(1 − α/2, df).
pub fn critical_t(alpha: f64, df: usize) -> f64 {
    StudentsT::new(0.0, 1.0, df as f64)
        .map(|t| t.inverse_cdf(1.0 - alpha / 2.0))
        .unwrap_or(f64::NAN)
}

/// Fit `model` to `runs` (coded) and responses `y` by least squares.
///
/// Refuses fewer runs than terms, an aliased (rank-deficient) model matrix, naming the aliased
/// terms, and a saturated model (no residual degrees of freedom).
pub fn fit(model: &Model, runs: &[Vec<f64>], y: &[f64]) -> Result<Fit, DoeError> {
    if runs.len() != y.len() {
        return Err(DoeError::Shape(format!(
            "{} runs but {} responses",
            runs.len(),
            y.len()
        )));
    }
    if let Some(bad) = runs.iter().find(|r| r.len() != model.factors()) {
        return Err(DoeError::Shape(format!(
            "a run has {} levels for a model in {} factors",
            bad.len(),
            model.factors()
        )));
    }
    let (n, p) = (runs.len(), model.terms.len());
    if n < p {
        return Err(DoeError::TooFewRuns {
            runs: n,
            terms: p,
            list: model.labels().join(", "),
        });
    }
    let x = model.matrix(runs);
    check_aliases(model, &x)?;
    if n == p {
        return Err(DoeError::Saturated { runs: n, terms: p });
    }
    let yv = DVector::from_column_slice(y);
    let ls = LeastSquares::solve(&x, &yv);
    let df = n - p;
    let mse = ls.sse / df as f64;
    let r_inv =
        ls.r.clone()
            .try_inverse()
            .ok_or_else(|| DoeError::Shape("singular R factor".into()))?;
    let t_crit = critical_t(0.05, df);
    let student =
        StudentsT::new(0.0, 1.0, df as f64).map_err(|e| DoeError::Shape(e.to_string()))?;
    let coefficients = model
        .terms
        .iter()
        .enumerate()
        .map(|(j, &term)| {
            // diag((XᵀX)⁻¹) = row norms² of R⁻¹.
            let var = r_inv.row(j).norm_squared() * mse;
            let se = var.sqrt();
            let b = ls.beta[j];
            let t = b / se;
            Coefficient {
                term,
                label: term.label(&model.factor_names),
                estimate: b,
                std_error: se,
                t,
                p: 2.0 * student.sf(t.abs()),
                ci_low: b - t_crit * se,
                ci_high: b + t_crit * se,
            }
        })
        .collect();
    let fitted = &x * &ls.beta;
    Ok(Fit {
        model: model.clone(),
        runs: runs.to_vec(),
        y: y.to_vec(),
        coefficients,
        fitted: fitted.iter().copied().collect(),
        residuals: (&yv - &fitted).iter().copied().collect(),
        leverages: (0..n).map(|i| ls.q.row(i).norm_squared()).collect(),
        sse: ls.sse,
        df_residual: df,
    })
}

/// Thin QR least-squares solution of a full-column-rank system.
pub(crate) struct LeastSquares {
    /// Coefficients.
    pub beta: DVector<f64>,
    /// Residual sum of squares.
    pub sse: f64,
    /// Thin Q (n × p).
    pub q: DMatrix<f64>,
    /// R (p × p, upper triangular).
    pub r: DMatrix<f64>,
}

impl LeastSquares {
    /// Solve min ‖Xβ − y‖ for X of full column rank.
    pub fn solve(x: &DMatrix<f64>, y: &DVector<f64>) -> Self {
        let qr = x.clone().qr();
        let (q, r) = (qr.q(), qr.r());
        let qty = q.transpose() * y;
        let beta = r
            .solve_upper_triangular(&qty)
            .unwrap_or_else(|| DVector::from_element(x.ncols(), f64::NAN));
        let sse = (y - x * &beta).norm_squared();
        Self { beta, sse, q, r }
    }
}

/// Walk the columns in model order; a column that lies in the span of the earlier independent
/// columns is aliased, and is reported with its expression in those columns.
fn check_aliases(model: &Model, x: &DMatrix<f64>) -> Result<(), DoeError> {
    let labels = model.labels();
    let mut independent: Vec<usize> = Vec::new();
    let mut aliases = Vec::new();
    for j in 0..x.ncols() {
        let col = x.column(j).into_owned();
        let norm = col.norm();
        if norm == 0.0 {
            aliases.push(Alias {
                term: labels[j].clone(),
                equals: Vec::new(),
            });
            continue;
        }
        if independent.is_empty() {
            independent.push(j);
            continue;
        }
        let basis = x.select_columns(&independent);
        let ls = LeastSquares::solve(&basis, &col);
        if ls.sse.sqrt() <= ALIAS_TOLERANCE * norm {
            let equals = independent
                .iter()
                .zip(ls.beta.iter())
                .filter(|(_, w)| w.abs() > 1e-8)
                .map(|(&i, &w)| (labels[i].clone(), w))
                .collect();
            aliases.push(Alias {
                term: labels[j].clone(),
                equals,
            });
        } else {
            independent.push(j);
        }
    }
    if aliases.is_empty() {
        Ok(())
    } else {
        Err(DoeError::Aliased { aliases })
    }
}
