//! A small plotting layer over plotters: PNG line, scatter, horizontal bar and contour charts.
//!
//! Text uses the bundled DejaVu Sans (registered once as "sans-serif"), so no system fonts are
//! needed. Every chart is 1024 × 768 pixels.

mod bar;
mod contour;
mod error;
mod font;
mod frame;
mod label;
mod line;
mod range;
mod section;

pub use bar::{bar_chart_horizontal, Bar, ReferenceLine};
pub use contour::{contour_chart, Grid2d};
pub use error::PlotError;
pub use label::{sig_digits, trimmed};
pub use line::{chart, line_chart, scatter_with_line};
pub use section::{section_view, Disk, Segment};

/// Chart size in pixels (width, height).
pub const SIZE: (u32, u32) = (1024, 768);

/// A named series of (x, y) points, drawn in the given order.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Points in data units.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series from a name and points.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
        }
    }
}
