//! Analysis of variance in Design-Expert's layout, with partial (Type III) term sums of squares.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use statrs::function::beta::beta_reg;

use super::regression::LeastSquares;
use super::{Fit, Term};

/// Two runs are the same design point if their coded levels differ by less than this.
const SAME_POINT: f64 = 1e-9;

/// One line of the ANOVA table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnovaRow {
    /// `Model`, a term label, `Residual`, `Lack of Fit`, `Pure Error` or `Cor Total`.
    pub source: String,
    /// Sum of squares, response units².
    pub ss: f64,
    /// Degrees of freedom.
    pub df: usize,
    /// Mean square SS/df (none for Cor Total).
    pub ms: Option<f64>,
    /// F value (Model and terms against the residual; Lack of Fit against pure error).
    pub f: Option<f64>,
    /// Upper-tail p-value of F.
    pub p: Option<f64>,
}

/// Fit statistics printed under Design-Expert's ANOVA.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitStatistics {
    /// Std. Dev. = √(residual mean square), response units.
    pub std_dev: f64,
    /// Mean of the response.
    pub mean: f64,
    /// C.V. % = 100 · std dev / mean.
    pub cv_percent: f64,
    /// R² = SS_model / SS_total (corrected).
    pub r2: f64,
    /// Adjusted R² = 1 − (SSE/(n−p)) / (SST/(n−1)).
    pub adj_r2: f64,
    /// PRESS = Σ (eᵢ / (1 − hᵢᵢ))²; none if some run has leverage 1.
    pub press: Option<f64>,
    /// Predicted R² = 1 − PRESS / SST.
    pub pred_r2: Option<f64>,
    /// Adequate precision = (max ŷ − min ŷ) / √(p σ̂² / n), ŷ at the design points
    /// (the mean prediction variance over the runs is p σ̂²/n).
    pub adeq_precision: f64,
}

/// The ANOVA of a fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Anova {
    /// All terms but the intercept together, against the mean-only model.
    pub model: AnovaRow,
    /// One row per non-intercept term, partial (Type III) sums of squares.
    pub terms: Vec<AnovaRow>,
    /// Residual.
    pub residual: AnovaRow,
    /// Lack of fit (residual minus pure error), when there are replicated points and
    /// degrees of freedom left for it.
    pub lack_of_fit: Option<AnovaRow>,
    /// Pure error from replicated design points.
    pub pure_error: Option<AnovaRow>,
    /// Corrected total.
    pub cor_total: AnovaRow,
    /// R², adjusted and predicted R², C.V. and adequate precision.
    pub stats: FitStatistics,
}

impl Anova {
    /// All rows in table order.
    pub fn rows(&self) -> Vec<&AnovaRow> {
        let mut rows = vec![&self.model];
        rows.extend(&self.terms);
        rows.push(&self.residual);
        rows.extend(self.lack_of_fit.iter().chain(&self.pure_error));
        rows.push(&self.cor_total);
        rows
    }

    /// The row of a source by label, e.g. `"C1"` or `"Lack of Fit"`.
    pub fn row(&self, source: &str) -> Option<&AnovaRow> {
        self.rows().into_iter().find(|r| r.source == source)
    }
}

/// Upper-tail probability of F(d1, d2) at `f`: I_{d2/(d2+d1 f)}(d2/2, d1/2).
///
/// The same as statrs' `FisherSnedecor::sf`, with the argument formed directly so that small
/// p-values keep their relative precision.
pub fn f_sf(f: f64, d1: usize, d2: usize) -> f64 {
    let (d1, d2) = (d1 as f64, d2 as f64);
    if f <= 0.0 {
        return 1.0;
    }
    beta_reg(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f))
}

fn tested(
    source: &str,
    ss: f64,
    df: usize,
    denominator_ms: f64,
    denominator_df: usize,
) -> AnovaRow {
    let ms = ss / df as f64;
    let f = ms / denominator_ms;
    AnovaRow {
        source: source.to_string(),
        ss,
        df,
        ms: Some(ms),
        f: Some(f),
        p: Some(f_sf(f, df, denominator_df)),
    }
}

fn untested(source: &str, ss: f64, df: usize) -> AnovaRow {
    AnovaRow {
        source: source.to_string(),
        ss,
        df,
        ms: Some(ss / df as f64),
        f: None,
        p: None,
    }
}

/// The ANOVA of `fit`.
///
/// Each term's SS is partial (Type III) by the extra-sum-of-squares principle:
/// SS(term) = SSE(model without the term) − SSE(full model). For orthogonal designs this equals
/// the sequential SS. Pure error pools the within-group variation of runs at identical settings.
pub fn anova(fit: &Fit) -> Anova {
    let n = fit.y.len();
    let p = fit.model.terms.len();
    let mean = fit.y.iter().sum::<f64>() / n as f64;
    let sst: f64 = fit.y.iter().map(|v| (v - mean).powi(2)).sum();
    let sse = fit.sse;
    let df_e = fit.df_residual;
    let mse = fit.mse();

    let terms = term_rows(fit, mse, df_e);
    // SS_model = ‖ŷ − ȳ‖² (equal to SST − SSE for a model with intercept, without cancellation).
    let ss_model: f64 = fit.fitted.iter().map(|v| (v - mean).powi(2)).sum();
    let model = tested("Model", ss_model, p - 1, mse, df_e);
    let residual = untested("Residual", sse, df_e);

    let (pe_ss, pe_df, lof_ss) = pure_error(fit);
    let lof_df = df_e.saturating_sub(pe_df);
    let (lack_of_fit, pure_error) = if pe_df > 0 && lof_df > 0 {
        let pe_ms = pe_ss / pe_df as f64;
        (
            Some(tested("Lack of Fit", lof_ss, lof_df, pe_ms, pe_df)),
            Some(untested("Pure Error", pe_ss, pe_df)),
        )
    } else {
        (None, None)
    };
    let cor_total = AnovaRow {
        source: "Cor Total".to_string(),
        ss: sst,
        df: n - 1,
        ms: None,
        f: None,
        p: None,
    };

    Anova {
        model,
        terms,
        residual,
        lack_of_fit,
        pure_error,
        cor_total,
        stats: fit_statistics(fit, mean, sst, ss_model),
    }
}

/// The row of each term but the intercept, its partial SS tested against the residual mean
/// square `mse` on `df_e` degrees of freedom.
fn term_rows(fit: &Fit, mse: f64, df_e: usize) -> Vec<AnovaRow> {
    let x = fit.model.matrix(&fit.runs);
    let yv = DVector::from_column_slice(&fit.y);
    let full = DVector::from_column_slice(&fit.fitted);
    let mut terms = Vec::new();
    for (j, term) in fit.model.terms.iter().enumerate() {
        if *term == Term::Intercept {
            continue;
        }
        // SSE(reduced) − SSE(full) = ‖ŷ_full − ŷ_reduced‖² (the full residual is orthogonal to
        // both fits' column spaces), which avoids cancelling two large sums.
        let reduced = x.clone().remove_column(j);
        let ls = LeastSquares::solve(&reduced, &yv);
        let ss = (&full - &reduced * &ls.beta).norm_squared();
        terms.push(tested(&fit.coefficients[j].label, ss, 1, mse, df_e));
    }
    terms
}

/// The fit statistics of `fit`, given the response's `mean`, total SS `sst` and model SS
/// `ss_model` (response units²).
fn fit_statistics(fit: &Fit, mean: f64, sst: f64, ss_model: f64) -> FitStatistics {
    let n = fit.y.len();
    let p = fit.model.terms.len();
    let mse = fit.mse();
    let press = fit
        .residuals
        .iter()
        .zip(&fit.leverages)
        .map(|(e, h)| (1.0 - h > 1e-10).then(|| (e / (1.0 - h)).powi(2)))
        .sum::<Option<f64>>();
    let (lo, hi) = fit
        .fitted
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let std_dev = mse.sqrt();
    FitStatistics {
        std_dev,
        mean,
        cv_percent: 100.0 * std_dev / mean,
        r2: ss_model / sst,
        adj_r2: 1.0 - mse / (sst / (n - 1) as f64),
        press,
        pred_r2: press.map(|pr| 1.0 - pr / sst),
        adeq_precision: (hi - lo) / (p as f64 * mse / n as f64).sqrt(),
    }
}

/// Pure-error SS and df, and the lack-of-fit SS, from runs grouped by identical settings
/// (within [`SAME_POINT`]): SS_PE = Σ (y − ȳ_group)², SS_LOF = Σ n_group (ȳ_group − ŷ_group)²
/// (= SSE − SS_PE, without the cancellation).
fn pure_error(fit: &Fit) -> (f64, usize, f64) {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, run) in fit.runs.iter().enumerate() {
        let same = |g: &&mut Vec<usize>| {
            fit.runs[g[0]]
                .iter()
                .zip(run)
                .all(|(a, b)| (a - b).abs() < SAME_POINT)
        };
        match groups.iter_mut().find(same) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups.iter().fold((0.0, 0, 0.0), |(pe, df, lof), g| {
        let n = g.len() as f64;
        let m = g.iter().map(|&i| fit.y[i]).sum::<f64>() / n;
        let yhat = g.iter().map(|&i| fit.fitted[i]).sum::<f64>() / n;
        (
            pe + g.iter().map(|&i| (fit.y[i] - m).powi(2)).sum::<f64>(),
            df + g.len() - 1,
            lof + n * (m - yhat).powi(2),
        )
    })
}
