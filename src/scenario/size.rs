//! Particle size distributions.

use rand::Rng;
use rand_distr::{Distribution, Normal, Uniform};
use serde::{Deserialize, Serialize};

/// A distribution of sphere radii, m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum SizeDistribution {
    /// Every sphere has this radius, m.
    Fixed(f64),
    /// Uniform between `min` and `max`, m.
    Uniform {
        /// Smallest radius, m.
        min: f64,
        /// Largest radius, m.
        max: f64,
    },
    /// Normal with `mean` and `std`, truncated to [min, max] by redrawing, m.
    Normal {
        /// Mean radius, m.
        mean: f64,
        /// Standard deviation, m.
        std: f64,
        /// Smallest radius, m.
        min: f64,
        /// Largest radius, m.
        max: f64,
    },
}

impl SizeDistribution {
    /// Checks the values; returns the offending field and the reason.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let pos = |f: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((f, format!("radius must be positive, got {v}")))
            }
        };
        match *self {
            SizeDistribution::Fixed(r) => pos("0", r),
            SizeDistribution::Uniform { min, max } => {
                pos("min", min)?;
                pos("max", max)?;
                if max < min {
                    return Err(("max", format!("must be at least min ({min}), got {max}")));
                }
                Ok(())
            }
            SizeDistribution::Normal {
                mean,
                std,
                min,
                max,
            } => {
                pos("mean", mean)?;
                pos("min", min)?;
                pos("max", max)?;
                if !(std.is_finite() && std >= 0.0) {
                    return Err(("std", format!("must be zero or positive, got {std}")));
                }
                if !(min <= mean && mean <= max) {
                    return Err((
                        "mean",
                        format!("must lie in [min, max] = [{min}, {max}], got {mean}"),
                    ));
                }
                Ok(())
            }
        }
    }

    /// Largest radius the distribution can give, m.
    pub fn max(&self) -> f64 {
        match *self {
            SizeDistribution::Fixed(r) => r,
            SizeDistribution::Uniform { max, .. } | SizeDistribution::Normal { max, .. } => max,
        }
    }

    /// Draws a radius, m.
    pub fn sample(&self, rng: &mut impl Rng) -> f64 {
        match *self {
            SizeDistribution::Fixed(r) => r,
            SizeDistribution::Uniform { min, max } => {
                if max > min {
                    Uniform::new_inclusive(min, max)
                        .expect("validated bounds")
                        .sample(rng)
                } else {
                    min
                }
            }
            SizeDistribution::Normal {
                mean,
                std,
                min,
                max,
            } => {
                if std == 0.0 {
                    return mean;
                }
                let d = Normal::new(mean, std).expect("validated std");
                loop {
                    let r = d.sample(rng);
                    if (min..=max).contains(&r) {
                        return r;
                    }
                }
            }
        }
    }
}
