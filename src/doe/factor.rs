//! A factor of a designed experiment and its coding to [-1, 1].

use serde::{Deserialize, Serialize};

use super::DoeError;

/// A factor with its low (coded −1) and high (coded +1) levels in real units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Factor {
    /// Short name used in tables and equations, e.g. `"A1"`.
    pub name: String,
    /// Real value at coded −1 (any unit, e.g. N/m³ or Pa).
    pub low: f64,
    /// Real value at coded +1, same unit as `low`.
    pub high: f64,
}

impl Factor {
    /// A factor; refuses non-finite levels and `low >= high`.
    pub fn new(name: impl Into<String>, low: f64, high: f64) -> Result<Self, DoeError> {
        let name = name.into();
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(DoeError::BadFactorRange { name, low, high });
        }
        Ok(Self { name, low, high })
    }

    /// A factor already in coded units: low −1, high +1.
    pub fn coded(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            low: -1.0,
            high: 1.0,
        }
    }

    /// Centre (coded 0), real units.
    pub fn centre(&self) -> f64 {
        0.5 * (self.low + self.high)
    }

    /// Half the range (real units per coded unit).
    pub fn half_range(&self) -> f64 {
        0.5 * (self.high - self.low)
    }

    /// Coded level of a real value: (x − centre) / half-range, evaluated as
    /// ((x − low) − (high − x)) / (high − low) so that `low` and `high` map to exactly ∓1.
    pub fn to_coded(&self, real: f64) -> f64 {
        ((real - self.low) - (self.high - real)) / (self.high - self.low)
    }

    /// Real value of a coded level: centre + coded · half-range, evaluated as
    /// ((1 − c)·low + (1 + c)·high) / 2 so that ∓1 map to exactly `low` and `high`.
    pub fn to_real(&self, coded: f64) -> f64 {
        0.5 * ((1.0 - coded) * self.low + (1.0 + coded) * self.high)
    }
}

/// Default factor names A, B, C, … (skipping I, as Design-Expert does, since I is the identity).
pub fn letter_names(k: usize) -> Vec<String> {
    letters().take(k).map(String::from).collect()
}

/// The factor letters in order: A–H, J–Z (25 letters).
pub(crate) fn letters() -> impl Iterator<Item = char> {
    ('A'..='Z').filter(|&c| c != 'I')
}
