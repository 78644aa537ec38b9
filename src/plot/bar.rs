//! Horizontal bar charts (e.g. Pareto charts of standardized effects).

use std::path::Path;

use plotters::coord::ranged1d::SegmentedCoord;
use plotters::coord::types::{RangedCoordf64, RangedCoordi32};
use plotters::prelude::*;

use super::font::{ensure_font, FAMILY};
use super::frame::draw_legend;
use super::{PlotError, SIZE};

/// One bar: its category label, length (x units) and fill colour (RGB).
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// Category label on the y axis.
    pub label: String,
    /// Bar length, x-axis units.
    pub value: f64,
    /// Fill colour.
    pub rgb: (u8, u8, u8),
}

/// A vertical reference line across the bars, named in the legend (e.g. a critical t value).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceLine {
    /// Legend text.
    pub label: String,
    /// Position, x-axis units.
    pub value: f64,
}

/// The bar chart's coordinates: linear x, one segment per bar on y (bar `i` from the top at
/// segment `n − 1 − i`).
type BarChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<RangedCoordf64, SegmentedCoord<RangedCoordi32>>,
>;

/// One PNG of horizontal bars, the first bar at the top, with vertical reference lines and a
/// legend of `legend` (name, colour) entries for the bar colours.
pub fn bar_chart_horizontal(
    path: &Path,
    title: &str,
    x_label: &str,
    bars: &[Bar],
    references: &[ReferenceLine],
    legend: &[(String, (u8, u8, u8))],
) -> Result<(), PlotError> {
    ensure_font()?;
    if bars.is_empty() {
        return Err(PlotError::Empty {
            path: path.to_path_buf(),
            what: "no bars".to_string(),
        });
    }
    let x_min = bars.iter().map(|b| finite(b.value)).fold(0.0, f64::min);
    let x_max = bars
        .iter()
        .map(|b| finite(b.value))
        .chain(references.iter().map(|r| finite(r.value)))
        .fold(0.0, f64::max);
    let span = (x_max - x_min).max(1e-12);
    let n = bars.len() as i32;
    let err = PlotError::draw(path);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let longest = bars
        .iter()
        .map(|b| b.label.chars().count())
        .max()
        .unwrap_or(1) as u32;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 28))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(30 + 11 * longest)
        .build_cartesian_2d(
            x_min - 0.02 * span..x_max + 0.08 * span,
            (0..n - 1).into_segmented(),
        )
        .map_err(&err)?;
    let label_of = |v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(i) if (0..n).contains(i) => bars[(n - 1 - i) as usize].label.clone(),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_y_mesh()
        .light_line_style(TRANSPARENT)
        .x_desc(x_label)
        .y_labels(bars.len())
        .y_label_formatter(&label_of)
        .label_style((FAMILY, 18))
        .axis_desc_style((FAMILY, 20))
        .draw()
        .map_err(&err)?;
    draw_bars(&mut chart, bars, path)?;
    draw_keys(&mut chart, legend, references, path)?;
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, path)?;
    root.present().map_err(&err)?;
    Ok(())
}

/// A bar length or reference position to draw: 0 for a value that is not finite.
fn finite(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// Draws `bars`, the first at the top; errors name `path`.
fn draw_bars(chart: &mut BarChart, bars: &[Bar], path: &Path) -> Result<(), PlotError> {
    let n = bars.len() as i32;
    chart
        .draw_series(bars.iter().enumerate().map(|(i, b)| {
            let y = n - 1 - i as i32;
            let (r, g, bl) = b.rgb;
            let mut rect = Rectangle::new(
                [
                    (0.0, SegmentValue::Exact(y)),
                    (finite(b.value), SegmentValue::Exact(y + 1)),
                ],
                RGBColor(r, g, bl).filled(),
            );
            rect.set_margin(4, 4, 0, 0);
            rect
        }))
        .map_err(PlotError::draw(path))?;
    Ok(())
}

/// The legend's entries: a swatch per `legend` colour, then the `references` drawn across the
/// bars; errors name `path`.
fn draw_keys(
    chart: &mut BarChart,
    legend: &[(String, (u8, u8, u8))],
    references: &[ReferenceLine],
    path: &Path,
) -> Result<(), PlotError> {
    let err = PlotError::draw(path);
    for (name, (r, g, b)) in legend {
        let c = RGBColor(*r, *g, *b);
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, SegmentValue<i32>)>>())
            .map_err(&err)?
            .label(name.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], c.filled()));
    }
    for r in references {
        chart
            .draw_series(LineSeries::new(
                [
                    (r.value, SegmentValue::Exact(0)),
                    (r.value, SegmentValue::Last),
                ],
                BLACK.stroke_width(2),
            ))
            .map_err(&err)?
            .label(r.label.as_str())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    }
    Ok(())
}
