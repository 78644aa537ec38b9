//! Charts of a fit: Pareto chart of standardized effects, predicted vs actual, contour plots.

use std::path::Path;

use crate::plot::{
    bar_chart_horizontal, contour_chart, scatter_with_line, Bar, Grid2d, PlotError, ReferenceLine,
    Series,
};

use super::{Factor, Fit, Term};

/// Bar colour of a positive effect (orange, as Design-Expert).
const POSITIVE: (u8, u8, u8) = (255, 127, 14);
/// Bar colour of a negative effect (blue).
const NEGATIVE: (u8, u8, u8) = (31, 119, 180);
/// Colour bands of a contour plot.
const BANDS: usize = 10;
/// Grid nodes per axis of a contour plot.
const NODES: usize = 121;

/// Pareto chart: |t| of every non-intercept term, largest first, coloured by the sign of the
/// effect, with the two-sided critical t (α = 0.05, residual df) as a vertical line.
pub fn pareto_chart(fit: &Fit, path: &Path) -> Result<(), PlotError> {
    let mut bars: Vec<Bar> = fit
        .coefficients
        .iter()
        .filter(|c| c.term != Term::Intercept)
        .map(|c| Bar {
            label: c.label.clone(),
            value: c.t.abs(),
            rgb: if c.t >= 0.0 { POSITIVE } else { NEGATIVE },
        })
        .collect();
    bars.sort_by(|a, b| b.value.total_cmp(&a.value));
    let t = fit.critical_t(0.05);
    bar_chart_horizontal(
        path,
        "Pareto chart of standardized effects",
        "|t| = |coefficient| / standard error",
        &bars,
        &[ReferenceLine {
            label: format!("t critical = {t:.5} (α = 0.05, {} df)", fit.df_residual),
            value: t,
        }],
        &[
            ("positive effect".to_string(), POSITIVE),
            ("negative effect".to_string(), NEGATIVE),
        ],
    )
}

/// Predicted against actual response at the runs, with the 45° line.
pub fn predicted_vs_actual(fit: &Fit, response: &str, path: &Path) -> Result<(), PlotError> {
    let points: Vec<(f64, f64)> = fit
        .y
        .iter()
        .copied()
        .zip(fit.fitted.iter().copied())
        .collect();
    let (lo, hi) = points
        .iter()
        .flat_map(|p| [p.0, p.1])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    scatter_with_line(
        path,
        &format!("Predicted vs. actual: {response}"),
        &format!("Actual {response}"),
        &format!("Predicted {response}"),
        &Series::new("runs", points),
        &Series::new("45° line", vec![(lo, lo), (hi, hi)]),
    )
}

/// Contour plot of the fitted response over factors `a` and `b` (real units, their full
/// ranges), the other factors at their centres.
pub fn contour_plot(
    fit: &Fit,
    factors: &[Factor],
    (a, b): (usize, usize),
    response: &str,
    path: &Path,
) -> Result<(), PlotError> {
    let (fa, fb) = (&factors[a], &factors[b]);
    let k = factors.len();
    let grid = Grid2d::sample(
        (fa.low, fa.high),
        (fb.low, fb.high),
        (NODES, NODES),
        |xa, xb| {
            let mut x = vec![0.0; k];
            x[a] = fa.to_coded(xa);
            x[b] = fb.to_coded(xb);
            fit.predict(&x)
        },
    );
    let others: Vec<&str> = factors
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != a && *i != b)
        .map(|(_, f)| f.name.as_str())
        .collect();
    let title = if others.is_empty() {
        format!("{response}: {} × {}", fa.name, fb.name)
    } else {
        format!(
            "{response}: {} × {} ({} at centre)",
            fa.name,
            fb.name,
            others.join(", ")
        )
    };
    contour_chart(path, &title, &fa.name, &fb.name, response, &grid, BANDS)
}
