//! The axes and legend as the charts draw them: one style of labels and legend box for every
//! chart.

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::CoordTranslate;
use plotters::prelude::*;

use super::font::FAMILY;
use super::PlotError;

/// A chart with linear x and y axes on the PNG backend.
pub(super) type XyChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the axes of `chart` described `x_label` and `y_label`, with the grid lines when
/// `grid` is set; errors name `path`.
pub(super) fn draw_axes(
    chart: &mut XyChart,
    x_label: &str,
    y_label: &str,
    grid: bool,
    path: &Path,
) -> Result<(), PlotError> {
    let mut mesh = chart.configure_mesh();
    if !grid {
        mesh.disable_mesh();
    }
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .label_style((FAMILY, 18))
        .axis_desc_style((FAMILY, 20))
        .draw()
        .map_err(PlotError::draw(path))
}

/// Draws the legend of `chart`'s named series at `position`, on a framed, nearly opaque white
/// box; errors name `path`.
pub(super) fn draw_legend<'a, 'b: 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, CT>,
    position: SeriesLabelPosition,
    path: &Path,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .label_font((FAMILY, 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(PlotError::draw(path))
}
