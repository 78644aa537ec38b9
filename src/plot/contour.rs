//! Filled contour charts of a function on a rectangular grid, with contour lines, labels and a
//! colour bar.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::font::{ensure_font, FAMILY};
use super::frame::{draw_axes, XyChart};
use super::{trimmed, PlotError, SIZE};

/// Values on a grid: `z[j][i]` is the value at (`x[i]`, `y[j]`); `x` and `y` increase.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid2d {
    /// Grid abscissae, increasing.
    pub x: Vec<f64>,
    /// Grid ordinates, increasing.
    pub y: Vec<f64>,
    /// Values, one row per ordinate.
    pub z: Vec<Vec<f64>>,
}

impl Grid2d {
    /// Sample `f` on an `nx` × `ny` grid over [x0, x1] × [y0, y1].
    pub fn sample(
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        (nx, ny): (usize, usize),
        f: impl Fn(f64, f64) -> f64,
    ) -> Self {
        let lin = |a: f64, b: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| a + (b - a) * i as f64 / (n.max(2) - 1) as f64)
                .collect()
        };
        let x = lin(x0, x1, nx);
        let y = lin(y0, y1, ny);
        let z = y
            .iter()
            .map(|&yv| x.iter().map(|&xv| f(xv, yv)).collect())
            .collect();
        Self { x, y, z }
    }

    fn is_valid(&self) -> bool {
        self.x.len() >= 2
            && self.y.len() >= 2
            && self.z.len() == self.y.len()
            && self.z.iter().all(|r| r.len() == self.x.len())
    }
}

/// Blue → cyan → green → yellow → red for t in [0, 1].
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (0.0, 0.0, 255.0),
        (0.0, 200.0, 255.0),
        (0.0, 200.0, 0.0),
        (255.0, 230.0, 0.0),
        (230.0, 0.0, 0.0),
    ];
    let s = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The round band width (1, 2, 2.5 or 5 × 10ⁿ) that cuts `span` into closest to `bands` bands.
fn nice_step(span: f64, bands: usize) -> f64 {
    let raw = span / bands as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let count = |s: f64| (span / s - bands as f64).abs();
    [0.5, 1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .min_by(|a, b| count(*a).total_cmp(&count(*b)))
        .unwrap_or(mag)
}

/// Contour segments of level `c` by marching squares.
fn segments(g: &Grid2d, c: f64) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for j in 0..g.y.len() - 1 {
        for i in 0..g.x.len() - 1 {
            let corners = [
                (g.x[i], g.y[j], g.z[j][i]),
                (g.x[i + 1], g.y[j], g.z[j][i + 1]),
                (g.x[i + 1], g.y[j + 1], g.z[j + 1][i + 1]),
                (g.x[i], g.y[j + 1], g.z[j + 1][i]),
            ];
            let mut pts = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (corners[e], corners[(e + 1) % 4]);
                if (a.2 < c) != (b.2 < c) {
                    let t = (c - a.2) / (b.2 - a.2);
                    pts.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            for pair in pts.chunks_exact(2) {
                out.push([pair[0], pair[1]]);
            }
        }
    }
    out
}

/// One PNG: the grid filled in about `levels` colour bands of a round width (1, 2, 2.5 or 5 × 10ⁿ),
/// black contour lines at the band edges with
/// their values, and a colour bar titled `z_label`.
pub fn contour_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    z_label: &str,
    grid: &Grid2d,
    levels: usize,
) -> Result<(), PlotError> {
    ensure_font()?;
    let empty = |what: &str| PlotError::Empty {
        path: path.to_path_buf(),
        what: what.to_string(),
    };
    if !grid.is_valid() {
        return Err(empty(
            "the grid needs at least 2 × 2 values in matching rows",
        ));
    }
    let bands = Bands::new(grid, levels).ok_or_else(|| empty("no finite value"))?;
    let err = PlotError::draw(path);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let (main, bar) = root.split_horizontally(SIZE.0 - 170);
    let (x0, x1) = (grid.x[0], grid.x[grid.x.len() - 1]);
    let (y0, y1) = (grid.y[0], grid.y[grid.y.len() - 1]);
    let mut chart = ChartBuilder::on(&main)
        .caption(title, (FAMILY, 28))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(&err)?;
    draw_axes(&mut chart, x_label, y_label, false, path)?;
    let cells = (0..grid.y.len() - 1).flat_map(|j| {
        (0..grid.x.len() - 1).map(move |i| {
            let z =
                0.25 * (grid.z[j][i] + grid.z[j][i + 1] + grid.z[j + 1][i] + grid.z[j + 1][i + 1]);
            Rectangle::new(
                [(grid.x[i], grid.y[j]), (grid.x[i + 1], grid.y[j + 1])],
                bands.colour_of(z).filled(),
            )
        })
    });
    chart.draw_series(cells).map_err(&err)?;
    draw_contour_lines(&mut chart, grid, &bands, path)?;
    draw_colour_bar(&bar, &bands, z_label, path)?;
    root.present().map_err(&err)?;
    Ok(())
}

/// Colour bands of equal, round width over the grid's finite values.
#[derive(Clone, Copy)]
struct Bands {
    /// Lower edge of the first band, z units.
    base: f64,
    /// Band width, z units.
    step: f64,
    /// Number of bands, at least 1.
    count: usize,
}

impl Bands {
    /// About `levels` bands over the finite values of `grid`; `None` without any.
    fn new(grid: &Grid2d, levels: usize) -> Option<Self> {
        let (zmin, zmax) = grid
            .z
            .iter()
            .flatten()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        if zmin > zmax {
            return None;
        }
        let step = nice_step(
            (zmax - zmin).max(1e-12 * zmax.abs().max(1.0)),
            levels.max(2),
        );
        let base = (zmin / step).floor() * step;
        let count = (((zmax - base) / step).ceil() as usize).max(1);
        Some(Bands { base, step, count })
    }

    /// Lower edge of band `k`, z units (`k = count` is the top).
    fn edge(&self, k: usize) -> f64 {
        self.base + self.step * k as f64
    }

    /// Colour of band `k`.
    fn colour(&self, k: usize) -> RGBColor {
        colour((k as f64 + 0.5) / self.count as f64)
    }

    /// Colour of the band holding `z` (the first or last band beyond them).
    fn colour_of(&self, z: f64) -> RGBColor {
        let k = ((z - self.base) / self.step)
            .floor()
            .clamp(0.0, self.count as f64 - 1.0);
        self.colour(k as usize)
    }
}

/// Draws the contour lines at the inner band edges, each labelled with its value at its
/// middle segment; errors name `path`.
fn draw_contour_lines(
    chart: &mut XyChart,
    grid: &Grid2d,
    bands: &Bands,
    path: &Path,
) -> Result<(), PlotError> {
    let err = PlotError::draw(path);
    for k in 1..bands.count {
        let c = bands.edge(k);
        let segs = segments(grid, c);
        chart
            .draw_series(
                segs.iter()
                    .map(|s| PathElement::new(vec![s[0], s[1]], BLACK.stroke_width(1))),
            )
            .map_err(&err)?;
        if let Some(s) = segs.get(segs.len() / 2) {
            let at = (0.5 * (s[0].0 + s[1].0), 0.5 * (s[0].1 + s[1].1));
            let text = trimmed(c, 4);
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    at,
                    (FAMILY, 16).into_font(),
                )))
                .map_err(&err)?;
        }
    }
    Ok(())
}

/// Draws the colour bar of `bands` titled `z_label` on `area`; errors name `path`.
fn draw_colour_bar(
    area: &DrawingArea<BitMapBackend, Shift>,
    bands: &Bands,
    z_label: &str,
    path: &Path,
) -> Result<(), PlotError> {
    let err = PlotError::draw(path);
    let mut scale = ChartBuilder::on(area)
        .margin_top(70)
        .margin_bottom(80)
        .margin_right(20)
        .y_label_area_size(100)
        .build_cartesian_2d(0.0..1.0, bands.base..bands.edge(bands.count))
        .map_err(&err)?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(z_label)
        .label_style((FAMILY, 16))
        .axis_desc_style((FAMILY, 18))
        .draw()
        .map_err(&err)?;
    scale
        .draw_series((0..bands.count).map(|k| {
            Rectangle::new(
                [(0.0, bands.edge(k)), (1.0, bands.edge(k + 1))],
                bands.colour(k).filled(),
            )
        }))
        .map_err(&err)?;
    Ok(())
}
