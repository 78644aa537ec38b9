//! Designed experiments for calibration studies: Plackett–Burman screening, factorial designs,
//! steepest ascent, Box–Behnken response surfaces, least-squares fits with Design-Expert-style
//! ANOVA, desirability optimisation and reports.
//!
//! All models are fitted on coded factor levels (−1 low, +1 high); equations in real units are
//! obtained by expanding the coded polynomial.

mod analyze;
mod anova;
mod box_behnken;
mod dataset;
mod design;
mod equation;
mod error;
mod factor;
mod factorial;
mod format;
mod model;
mod optimize;
mod plackett_burman;
pub mod plots;
mod regression;
pub mod report;
mod steepest_ascent;

pub use analyze::{analyze, analyze_csv, analyze_factors, Analysis, Levels};
pub use anova::{anova, f_sf, Anova, AnovaRow, FitStatistics};
pub use box_behnken::{blocks as box_behnken_blocks, box_behnken};
pub use dataset::Dataset;
pub use design::Design;
pub use equation::{coded_equation, real_equation, Equation};
pub use error::{Alias, DoeError};
pub use factor::{letter_names, Factor};
pub use factorial::{fractional_factorial, full_factorial};
pub use model::{Model, ModelKind, Term};
pub use optimize::{desirability, optimize, Goal, Optimum};
pub use plackett_burman::{generator as plackett_burman_generator, plackett_burman};
pub use regression::{critical_t, fit, Coefficient, Fit};
pub use report::{analyze_and_report, write_report};
pub use steepest_ascent::{steepest_ascent, AscentPath, Direction, StepSize};
