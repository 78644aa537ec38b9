//! Line charts and scatter plots with a reference line.

use std::path::Path;

use plotters::prelude::*;

use super::font::{ensure_font, FAMILY};
use super::frame::{draw_axes, draw_legend};
use super::range::padded;
use super::{PlotError, Series, SIZE};

/// Colours given to series in order (cycled).
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn empty(path: &Path, what: &str) -> PlotError {
    PlotError::Empty {
        path: path.to_path_buf(),
        what: what.to_string(),
    }
}

/// One PNG with each series drawn as a polyline and named in a legend.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), PlotError> {
    draw_xy(path, title, x_label, y_label, &[], series)
}

/// One PNG with the `scatter` series drawn as points and the `lines` as polylines, all named
/// in a legend.
pub fn chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    scatter: &[Series],
    lines: &[Series],
) -> Result<(), PlotError> {
    draw_xy(path, title, x_label, y_label, scatter, lines)
}

/// One PNG with `scatter` drawn as points and `line` as a polyline (e.g. predicted vs actual
/// with the 45° line).
pub fn scatter_with_line(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    scatter: &Series,
    line: &Series,
) -> Result<(), PlotError> {
    draw_xy(
        path,
        title,
        x_label,
        y_label,
        std::slice::from_ref(scatter),
        std::slice::from_ref(line),
    )
}

fn draw_xy(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    scatters: &[Series],
    lines: &[Series],
) -> Result<(), PlotError> {
    ensure_font()?;
    let all = || scatters.iter().chain(lines).flat_map(|s| s.points.iter());
    let xr = padded(all().map(|p| p.0)).ok_or_else(|| empty(path, "no finite x"))?;
    let yr = padded(all().map(|p| p.1)).ok_or_else(|| empty(path, "no finite y"))?;
    let err = PlotError::draw(path);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 28))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(xr, yr)
        .map_err(&err)?;
    draw_axes(&mut chart, x_label, y_label, true, path)?;
    let finite = |s: &Series| -> Vec<(f64, f64)> {
        s.points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect()
    };
    let mut colours = PALETTE.iter().cycle();
    for s in scatters {
        let c = *colours.next().unwrap_or(&BLACK);
        chart
            .draw_series(finite(s).into_iter().map(|p| Circle::new(p, 5, c.filled())))
            .map_err(&err)?
            .label(s.name.as_str())
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
    }
    for s in lines {
        let c = *colours.next().unwrap_or(&BLACK);
        chart
            .draw_series(LineSeries::new(finite(s), c.stroke_width(2)))
            .map_err(&err)?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, path)?;
    root.present().map_err(&err)?;
    Ok(())
}
