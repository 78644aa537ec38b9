//! Reports of an analysis: Markdown, CSV tables, PNG charts and a terminal summary.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::format::{p_value, sig, trimmed};
use super::plots::{contour_plot, pareto_chart, predicted_vs_actual};
use super::{analyze_csv, Analysis, AnovaRow, DoeError, Goal, Levels, ModelKind, Optimum, Term};

/// Most contour plots drawn: all pairs of the four factors with the largest main-effect |t|.
const CONTOUR_FACTORS: usize = 4;

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_default()
}

/// Design-Expert's remark for the Model and Lack of Fit rows.
fn remark(row: &AnovaRow) -> &'static str {
    match (row.source.as_str(), row.p) {
        ("Model", Some(p)) | ("Lack of Fit", Some(p)) if p < 0.05 => "significant",
        ("Model", Some(_)) | ("Lack of Fit", Some(_)) => "not significant",
        _ => "",
    }
}

/// The cells of an ANOVA row as the reports print them: source, sum of squares, df, mean
/// square, F value, p-value and remark (empty where a value does not apply).
fn anova_cells(r: &AnovaRow) -> [String; 7] {
    [
        r.source.clone(),
        sig(r.ss, 6),
        r.df.to_string(),
        opt(r.ms, |v| sig(v, 6)),
        opt(r.f, |v| sig(v, 5)),
        opt(r.p, p_value),
        remark(r).to_string(),
    ]
}

/// The ANOVA table as Markdown.
fn anova_markdown(a: &Analysis) -> String {
    let mut s = String::from(
        "| Source | Sum of squares | df | Mean square | F value | p-value | |\n|---|---:|---:|---:|---:|---:|---|\n",
    );
    for r in a.anova.rows() {
        let [source, ss, df, ms, f, p, remark] = anova_cells(r);
        let _ = writeln!(
            s,
            "| {source} | {ss} | {df} | {ms} | {f} | {p} | {remark} |"
        );
    }
    s
}

/// Fit statistics as Markdown lines.
fn stats_markdown(a: &Analysis) -> String {
    let st = &a.anova.stats;
    let na = || "N/A (a run has leverage 1)".to_string();
    format!(
        "| Statistic | Value |\n|---|---:|\n| Std. Dev. | {} |\n| Mean | {} |\n| C.V. % | {} |\n\
         | R² | {:.4} |\n| Adjusted R² | {:.4} |\n| Predicted R² | {} |\n| PRESS | {} |\n\
         | Adeq Precision | {:.4} |\n| t critical (α = 0.05, {} df) | {:.5} |\n",
        sig(st.std_dev, 6),
        sig(st.mean, 6),
        sig(st.cv_percent, 4),
        st.r2,
        st.adj_r2,
        st.pred_r2.map_or_else(na, |v| format!("{v:.4}")),
        st.press.map_or_else(na, |v| sig(v, 6)),
        st.adeq_precision,
        a.fit.df_residual,
        a.fit.critical_t(0.05)
    )
}

/// The complete report as Markdown.
pub fn markdown(a: &Analysis) -> String {
    let names: Vec<&str> = a.factors.iter().map(|f| f.name.as_str()).collect();
    let mut s = format!(
        "# Response-surface analysis of {}\n\nData: `{}`, {} runs; {:?} model in {} (coded from {}).\n\n",
        a.response,
        a.source.display(),
        a.fit.y.len(),
        a.fit.model.kind,
        names.join(", "),
        if a.real_units { "real units" } else { "coded levels as given" }
    );
    s.push_str(&factors_markdown(a));
    s.push_str(&runs_markdown(a, &names));
    s.push_str("\n## ANOVA (partial sums of squares)\n\n");
    s.push_str(&anova_markdown(a));
    s.push_str("\n## Fit statistics\n\n");
    s.push_str(&stats_markdown(a));
    s.push_str(&coefficients_markdown(a));
    let _ = writeln!(
        s,
        "\n## Equations\n\nCoded factors:\n\n    {}\n",
        a.coded_equation
    );
    if a.real_units {
        let _ = writeln!(s, "Real factors:\n\n    {}\n", a.real_equation);
    }
    if let Some((goal, sols)) = &a.optimum {
        s.push_str(&optimum_markdown(a, &names, *goal, sols));
    }
    s
}

/// The factors' section: each factor's real low and high levels.
fn factors_markdown(a: &Analysis) -> String {
    let mut s = String::from("## Factors\n\n| Factor | Low (−1) | High (+1) |\n|---|---:|---:|\n");
    for f in &a.factors {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            f.name,
            trimmed(f.low, 6),
            trimmed(f.high, 6)
        );
    }
    s
}

/// The design section: each run's levels of the factors `names`, its response, prediction,
/// residual and leverage.
fn runs_markdown(a: &Analysis, names: &[&str]) -> String {
    let mut s = String::from("\n## Design and responses\n\n| Run |");
    for n in names {
        let _ = write!(s, " {n} |");
    }
    let _ = writeln!(s, " {} | Predicted | Residual | Leverage |", a.response);
    s.push_str(&"|---".repeat(names.len() + 5));
    s.push_str("|\n");
    for (i, row) in a.table.iter().enumerate() {
        let _ = write!(s, "| {} |", i + 1);
        for v in row {
            let _ = write!(s, " {} |", trimmed(*v, 6));
        }
        let _ = writeln!(
            s,
            " {} | {} | {} | {:.4} |",
            trimmed(a.fit.y[i], 6),
            trimmed(a.fit.fitted[i], 6),
            sig(a.fit.residuals[i], 4),
            a.fit.leverages[i]
        );
    }
    s
}

/// The coefficients' section: estimates in coded factors with their errors, intervals and
/// tests.
fn coefficients_markdown(a: &Analysis) -> String {
    let mut s = String::from("\n## Coefficients (coded factors)\n\n| Term | Estimate | Std. error | 95 % CI low | 95 % CI high | t | p-value |\n|---|---:|---:|---:|---:|---:|---:|\n");
    for c in &a.fit.coefficients {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            c.label,
            sig(c.estimate, 6),
            sig(c.std_error, 6),
            sig(c.ci_low, 6),
            sig(c.ci_high, 6),
            sig(c.t, 5),
            p_value(c.p)
        );
    }
    s
}

/// The optimisation section: the best five of `sols` for `goal`, in coded (and real) levels
/// of the factors `names`.
fn optimum_markdown(a: &Analysis, names: &[&str], goal: Goal, sols: &[Optimum]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Optimisation ({goal:?}, desirability)\n");
    s.push_str("| # |");
    for n in names {
        if a.real_units {
            let _ = write!(s, " {n} (coded) | {n} |");
        } else {
            let _ = write!(s, " {n} |");
        }
    }
    let _ = writeln!(s, " Predicted {} | Desirability |", a.response);
    let per_factor = if a.real_units { 2 } else { 1 };
    s.push_str(&"|---".repeat(per_factor * names.len() + 3));
    s.push_str("|\n");
    for (i, o) in sols.iter().take(5).enumerate() {
        let _ = write!(s, "| {} |", i + 1);
        for (c, r) in o.coded.iter().zip(&o.real) {
            let _ = write!(s, " {c:.4} |");
            if a.real_units {
                let _ = write!(s, " {} |", sig(*r, 6));
            }
        }
        let _ = writeln!(s, " {} | {:.4} |", sig(o.predicted, 6), o.desirability);
    }
    s
}

/// The ANOVA table as CSV (shortest round-trip precision; empty cells where a value does not
/// apply).
pub fn anova_csv(a: &Analysis) -> String {
    let mut s = String::from("source,sum_of_squares,df,mean_square,f_value,p_value\n");
    let num = |v: Option<f64>| v.map(|x| format!("{x:?}")).unwrap_or_default();
    for r in a.anova.rows() {
        let _ = writeln!(
            s,
            "{},{:?},{},{},{},{}",
            r.source,
            r.ss,
            r.df,
            num(r.ms),
            num(r.f),
            num(r.p)
        );
    }
    s
}

/// The coefficients as CSV: coded estimates with their statistics, and the real-unit coefficient
/// of the same term.
pub fn coefficients_csv(a: &Analysis) -> String {
    let mut s =
        String::from("term,estimate_coded,std_error,t,p_value,ci95_low,ci95_high,estimate_real\n");
    for (c, (_, real)) in a.fit.coefficients.iter().zip(&a.real_equation.terms) {
        let _ = writeln!(
            s,
            "{},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            c.label, c.estimate, c.std_error, c.t, c.p, c.ci_low, c.ci_high, real
        );
    }
    s
}

/// A short plain-text summary for the terminal: ANOVA, fit statistics, equations, optimum.
pub fn terminal_summary(a: &Analysis) -> String {
    let mut s = format!(
        "{}: {:?} model of {} on {} runs\n\n{:<14}{:>14}{:>5}{:>14}{:>11}{:>10}\n",
        a.source.display(),
        a.fit.model.kind,
        a.response,
        a.fit.y.len(),
        "Source",
        "SS",
        "df",
        "MS",
        "F",
        "p"
    );
    for r in a.anova.rows() {
        let [source, ss, df, ms, f, p, remark] = anova_cells(r);
        let _ = writeln!(
            s,
            "{source:<14}{ss:>14}{df:>5}{ms:>14}{f:>11}{p:>10}  {remark}"
        );
    }
    let st = &a.anova.stats;
    let _ = writeln!(
        s,
        "\nR² {:.4}   adj R² {:.4}   pred R² {}   C.V. {:.2} %   Adeq Precision {:.3}",
        st.r2,
        st.adj_r2,
        st.pred_r2.map_or("N/A".to_string(), |v| format!("{v:.4}")),
        st.cv_percent,
        st.adeq_precision
    );
    let _ = writeln!(s, "\ncoded: {}", a.coded_equation);
    if a.real_units {
        let _ = writeln!(s, "real:  {}", a.real_equation);
    }
    if let Some((goal, sols)) = &a.optimum {
        match sols.first() {
            Some(o) => {
                let set: Vec<String> = a
                    .factors
                    .iter()
                    .zip(o.coded.iter().zip(&o.real))
                    .map(|(f, (c, r))| format!("{} = {} ({c:+.4})", f.name, sig(*r, 6)))
                    .collect();
                let _ = writeln!(
                    s,
                    "\noptimum for {goal:?}: {}; predicted {}, desirability {:.4}",
                    set.join(", "),
                    sig(o.predicted, 6),
                    o.desirability
                );
            }
            None => {
                let _ = writeln!(s, "\noptimum for {goal:?}: no solution found");
            }
        }
    }
    s
}

fn write_file(path: PathBuf, text: &str) -> Result<PathBuf, DoeError> {
    std::fs::write(&path, text).map_err(|source| DoeError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}

/// Write `report.md`, `anova.csv`, `coefficients.csv`, `pareto.png`, `predicted_vs_actual.png`
/// and `contour_<A>_<B>.png` (pairs of the up to four factors with the largest main-effect |t|)
/// into `out_dir`, creating it. Returns the files written.
pub fn write_report(a: &Analysis, out_dir: &Path) -> Result<Vec<PathBuf>, DoeError> {
    std::fs::create_dir_all(out_dir).map_err(|source| DoeError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let mut files = vec![
        write_file(out_dir.join("report.md"), &markdown(a))?,
        write_file(out_dir.join("anova.csv"), &anova_csv(a))?,
        write_file(out_dir.join("coefficients.csv"), &coefficients_csv(a))?,
    ];
    let pareto = out_dir.join("pareto.png");
    pareto_chart(&a.fit, &pareto)?;
    files.push(pareto);
    let pva = out_dir.join("predicted_vs_actual.png");
    predicted_vs_actual(&a.fit, &a.response, &pva)?;
    files.push(pva);
    let mut ranked: Vec<(usize, f64)> = a
        .fit
        .coefficients
        .iter()
        .filter_map(|c| match c.term {
            Term::Main(i) => Some((i, c.t.abs())),
            _ => None,
        })
        .collect();
    ranked.sort_by(|x, y| y.1.total_cmp(&x.1));
    let mut top: Vec<usize> = ranked.iter().take(CONTOUR_FACTORS).map(|r| r.0).collect();
    top.sort_unstable();
    for (n, &i) in top.iter().enumerate() {
        for &j in &top[n + 1..] {
            let name = format!(
                "contour_{}_{}.png",
                file_safe(&a.factors[i].name),
                file_safe(&a.factors[j].name)
            );
            let path = out_dir.join(name);
            contour_plot(&a.fit, &a.factors, (i, j), &a.response, &path)?;
            files.push(path);
        }
    }
    Ok(files)
}

fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The CLI's one call: analyse `path`, optionally optimise for `goal`, write the report files
/// into `out_dir` and the terminal summary (plus the list of files) to `terminal`.
pub fn analyze_and_report(
    path: &Path,
    response: Option<&str>,
    model: ModelKind,
    levels: Levels,
    goal: Option<Goal>,
    out_dir: &Path,
    terminal: &mut dyn Write,
) -> Result<Analysis, DoeError> {
    let mut analysis = analyze_csv(path, response, model, levels)?;
    if let Some(g) = goal {
        analysis = analysis.with_optimum(g)?;
    }
    let files = write_report(&analysis, out_dir)?;
    let io = |source| DoeError::Io {
        path: PathBuf::from("<terminal>"),
        source,
    };
    write!(terminal, "{}", terminal_summary(&analysis)).map_err(io)?;
    writeln!(terminal, "\nwrote:").map_err(io)?;
    for f in &files {
        writeln!(terminal, "  {}", f.display()).map_err(io)?;
    }
    Ok(analysis)
}
