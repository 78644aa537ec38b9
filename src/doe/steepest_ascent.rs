//! Path of steepest ascent (or descent) from a first-order model in coded units.

use serde::{Deserialize, Serialize};

use super::{DoeError, Factor};

/// Size of one step of the base factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum StepSize {
    /// In coded units (1 = half the factor's range).
    Coded(f64),
    /// In the base factor's real units.
    Real(f64),
}

/// Whether the path climbs or descends the fitted first-order surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    /// Increase the response.
    Ascent,
    /// Decrease the response.
    Descent,
}

/// The points of a steepest-ascent path, point 0 being the design centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AscentPath {
    /// The factors of the path, in the order of the coefficients.
    pub factors: Vec<Factor>,
    /// Step per factor, coded units.
    pub step_coded: Vec<f64>,
    /// Step per factor, real units.
    pub step_real: Vec<f64>,
    /// `coded[s][j]`: coded level of factor `j` at step `s` (s = 0 is the centre).
    pub coded: Vec<Vec<f64>>,
    /// The same points in real units.
    pub real: Vec<Vec<f64>>,
}

/// Steepest-ascent path for first-order coded coefficients `b` (one per factor, no intercept).
///
/// The base factor `base` moves by `|step|` per step, in the direction that improves the
/// response; every other factor moves by Δⱼ = bⱼ / |b_base| · |Δ_base| (coded units), so the path
/// follows the gradient of ŷ = b₀ + Σ bⱼ xⱼ. Returns `steps + 1` points starting at the centre.
pub fn steepest_ascent(
    factors: &[Factor],
    coefficients: &[f64],
    base: usize,
    step: StepSize,
    steps: usize,
    direction: Direction,
) -> Result<AscentPath, DoeError> {
    if factors.len() != coefficients.len() {
        return Err(DoeError::Shape(format!(
            "{} factors but {} coefficients",
            factors.len(),
            coefficients.len()
        )));
    }
    let b_base = *coefficients
        .get(base)
        .ok_or_else(|| DoeError::Design(format!("base factor index {base} is out of range")))?;
    if b_base == 0.0 || !b_base.is_finite() {
        return Err(DoeError::Design(format!(
            "the base factor {} has coefficient {b_base}; choose a factor with an effect",
            factors[base].name
        )));
    }
    let base_coded = match step {
        StepSize::Coded(s) => s.abs(),
        StepSize::Real(s) => s.abs() / factors[base].half_range(),
    };
    if base_coded == 0.0 || !base_coded.is_finite() {
        return Err(DoeError::Design("the step size must be non-zero".into()));
    }
    let sign = match direction {
        Direction::Ascent => 1.0,
        Direction::Descent => -1.0,
    };
    let step_coded: Vec<f64> = coefficients
        .iter()
        .map(|b| sign * b / b_base.abs() * base_coded)
        .collect();
    let step_real = step_coded
        .iter()
        .zip(factors)
        .map(|(d, f)| d * f.half_range())
        .collect();
    let coded: Vec<Vec<f64>> = (0..=steps)
        .map(|s| step_coded.iter().map(|d| s as f64 * d).collect())
        .collect();
    let real = coded
        .iter()
        .map(|p| p.iter().zip(factors).map(|(&c, f)| f.to_real(c)).collect())
        .collect();
    Ok(AscentPath {
        factors: factors.to_vec(),
        step_coded,
        step_real,
        coded,
        real,
    })
}
