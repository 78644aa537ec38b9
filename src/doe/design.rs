//! A design: a list of runs in coded units.

use serde::{Deserialize, Serialize};

use super::{DoeError, Factor};

/// Runs of an experiment in coded units, one row per run, in standard (not randomised) order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// `runs[i][j]` is the coded level of factor `j` in run `i`.
    pub runs: Vec<Vec<f64>>,
}

impl Design {
    /// Number of runs.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// True if the design has no runs.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// Number of factors (columns).
    pub fn factors(&self) -> usize {
        self.runs.first().map_or(0, Vec::len)
    }

    /// Append `n` centre points (all factors at coded 0).
    pub fn with_centre_points(mut self, n: usize) -> Self {
        let k = self.factors();
        self.runs.extend(std::iter::repeat_n(vec![0.0; k], n));
        self
    }

    /// The runs in real units of the given factors (one per column).
    pub fn to_real(&self, factors: &[Factor]) -> Result<Vec<Vec<f64>>, DoeError> {
        if factors.len() != self.factors() {
            return Err(DoeError::Shape(format!(
                "{} factors given for a design with {} columns",
                factors.len(),
                self.factors()
            )));
        }
        Ok(self
            .runs
            .iter()
            .map(|run| {
                run.iter()
                    .zip(factors)
                    .map(|(&c, f)| f.to_real(c))
                    .collect()
            })
            .collect())
    }
}
