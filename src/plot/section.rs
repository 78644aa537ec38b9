//! Section views: a cut through a machine (mesh outlines as segments) with particles near the
//! cut drawn as filled circles, at equal scale on both axes.

use std::path::Path;

use plotters::prelude::*;

use super::font::{ensure_font, FAMILY};
use super::PlotError;

/// A particle in the section plane: centre, radius (plot units) and colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    /// Centre, horizontal.
    pub x: f64,
    /// Centre, vertical.
    pub y: f64,
    /// Radius.
    pub r: f64,
    /// RGB colour.
    pub color: (u8, u8, u8),
}

/// A line segment between two points (plot units).
pub type Segment = ((f64, f64), (f64, f64));

/// Width of a section view in pixels; the height follows the bounds' aspect ratio.
const WIDTH: u32 = 1024;

/// Draws `segments` (black) and `disks` within `bounds` ((x0, x1), (y0, y1)), with a legend.
pub fn section_view(
    path: &Path,
    title: &str,
    segments: &[Segment],
    disks: &[Disk],
    legend: &[(String, (u8, u8, u8))],
    bounds: ((f64, f64), (f64, f64)),
) -> Result<(), PlotError> {
    ensure_font()?;
    let ((x0, x1), (y0, y1)) = bounds;
    if !(x1 > x0 && y1 > y0) {
        return Err(PlotError::Empty {
            path: path.to_path_buf(),
            what: "empty bounds".into(),
        });
    }
    let plot_w = WIDTH - 40;
    let height = ((plot_w as f64) * (y1 - y0) / (x1 - x0)) as u32 + 80;
    let err = PlotError::draw(path);
    let root = BitMapBackend::new(path, (WIDTH, height.clamp(200, 4000))).into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 24))
        .margin(20)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(&err)?;
    let px_per_unit = plot_w as f64 / (x1 - x0);
    chart
        .draw_series(
            segments
                .iter()
                .map(|&(a, b)| PathElement::new(vec![a, b], BLACK.stroke_width(2))),
        )
        .map_err(&err)?;
    chart
        .draw_series(disks.iter().map(|d| {
            let c = RGBColor(d.color.0, d.color.1, d.color.2);
            Circle::new(
                (d.x, d.y),
                ((d.r * px_per_unit).round() as i32).max(1),
                c.filled(),
            )
        }))
        .map_err(&err)?;
    for (k, (name, col)) in legend.iter().enumerate() {
        let c = RGBColor(col.0, col.1, col.2);
        let y = 50 + 24 * k as i32;
        root.draw(&Circle::new((40, y), 7, c.filled()))
            .map_err(&err)?;
        root.draw(&Text::new(name.clone(), (54, y - 9), (FAMILY, 18)))
            .map_err(&err)?;
    }
    root.present().map_err(&err)?;
    Ok(())
}
