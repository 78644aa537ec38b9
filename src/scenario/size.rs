//! Particle size distributions.

use crate::field_check::{not_below, positive, within, zero_or_positive, Checked, Interval};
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
    /// Checks the values.
    pub fn validate(&self) -> Checked {
        match *self {
            SizeDistribution::Fixed(r) => positive("0", r),
            SizeDistribution::Uniform { min, max } => {
                positive("min", min)?;
                positive("max", max)?;
                not_below("max", max, "min", min)
            }
            SizeDistribution::Normal {
                mean,
                std,
                min,
                max,
            } => {
                positive("mean", mean)?;
                positive("min", min)?;
                positive("max", max)?;
                zero_or_positive("std", std)?;
                within("mean", mean, Interval::Closed(min, max))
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
