//! Pod size: the three axis dimensions of one pod, and their distribution over a batch.
//!
//! The paper (section 2.1, Figure 2) measured 100 "Dabaisha" pods: means length 18.75 mm,
//! width 12.54 mm, thickness 14.44 mm, each normally distributed, "mainly distributed" between
//! 17.5–19.5 mm (length), 11.75–13.25 mm (width) and 14.5–15 mm (thickness). It gives no
//! standard deviations, so they are estimated here:
//!
//! - **Length and width**: "mainly" is read as the central ±1σ band (about 68 % of pods), so
//!   σ = half the range: σ_L = 1.00 mm, σ_W = 0.75 mm (coefficients of variation 5.3 % and
//!   6.0 %). Reading it as the central 95 % (±2σ) would give CVs of 2.7 % and 3.0 %, narrower
//!   than is usual for a natural product; ±1σ is the reading that matches both the words and
//!   the usual spread of seed dimensions.
//! - **Thickness**: the printed range 14.5–15 mm does not contain the printed mean 14.44 mm, so
//!   at least one of the two is wrong and the range cannot be used as it stands. The mean is
//!   kept (it is what the paper's model uses), and σ_T takes the mean coefficient of variation
//!   of length and width, (5.33 % + 5.98 %)/2 = 5.66 %: σ_T = 0.817 mm. Taking the range's
//!   half-width (0.25 mm, CV 1.7 %) at face value would make thickness three times less
//!   variable than the other two axes with no physical reason.
//!
//! The three axes are drawn independently (the paper gives no correlations), each from a
//! normal truncated at ±[`DEFAULT_TRUNCATION`] σ by rejection, and a draw is redrawn as a whole
//! until it is consistent (width and thickness not above length).

use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use super::error::{in_range, positive, PodError};

/// Mean pod length (x axis), m (paper section 2.1).
pub const PAPER_MEAN_LENGTH: f64 = 18.75e-3;
/// Mean pod width (y axis), m (paper section 2.1).
pub const PAPER_MEAN_WIDTH: f64 = 12.54e-3;
/// Mean pod thickness (z axis), m (paper section 2.1).
pub const PAPER_MEAN_THICKNESS: f64 = 14.44e-3;
/// Estimated standard deviation of the length, m: half of 17.5–19.5 mm (module docs).
pub const PAPER_SD_LENGTH: f64 = 1.0e-3;
/// Estimated standard deviation of the width, m: half of 11.75–13.25 mm (module docs).
pub const PAPER_SD_WIDTH: f64 = 0.75e-3;
/// Estimated standard deviation of the thickness, m: the mean CV of length and width times
/// the mean thickness (module docs).
pub const PAPER_SD_THICKNESS: f64 = PAPER_MEAN_THICKNESS
    * 0.5
    * (PAPER_SD_LENGTH / PAPER_MEAN_LENGTH + PAPER_SD_WIDTH / PAPER_MEAN_WIDTH);
/// Default truncation of each axis' normal, in standard deviations either side of the mean.
pub const DEFAULT_TRUNCATION: f64 = 2.5;

/// The three axis dimensions of a pod, m: length along x, width along y, thickness along z
/// (pod frame; see [`PodShape`](super::PodShape)). Each is the full extent (caliper
/// measurement) of the pod along its axis, suture ridge included.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PodDims {
    /// Extent along x, m.
    pub length: f64,
    /// Extent along y, m.
    pub width: f64,
    /// Extent along z, m.
    pub thickness: f64,
}

impl Default for PodDims {
    /// The paper's means: 18.75 × 12.54 × 14.44 mm.
    fn default() -> Self {
        PodDims {
            length: PAPER_MEAN_LENGTH,
            width: PAPER_MEAN_WIDTH,
            thickness: PAPER_MEAN_THICKNESS,
        }
    }
}

impl PodDims {
    /// Checks that the dimensions are positive and that length is the longest axis.
    pub fn validate(&self) -> Result<(), PodError> {
        positive("shape.length", self.length)?;
        positive("shape.width", self.width)?;
        positive("shape.thickness", self.thickness)?;
        for (field, value) in [("width", self.width), ("thickness", self.thickness)] {
            if value > self.length {
                return Err(PodError::LongerThanLength {
                    field,
                    value_mm: value * 1e3,
                    length_mm: self.length * 1e3,
                });
            }
        }
        Ok(())
    }

    /// As a vector (length, width, thickness), m.
    pub fn as_vec(&self) -> crate::Vec3 {
        crate::Vec3::new(self.length, self.width, self.thickness)
    }
}

/// A normal distribution of one dimension, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalDim {
    /// Mean, m.
    pub mean: f64,
    /// Standard deviation, m (0 gives the mean every time).
    pub sd: f64,
}

/// Distribution of pod sizes: independent truncated normals per axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SizeDistribution {
    /// Length (x), m.
    pub length: NormalDim,
    /// Width (y), m.
    pub width: NormalDim,
    /// Thickness (z), m.
    pub thickness: NormalDim,
    /// Each axis is truncated to mean ± `truncation` · sd (by rejection), in standard
    /// deviations; must be at least 0.5.
    pub truncation: f64,
}

impl Default for SizeDistribution {
    /// The paper's means with the spreads estimated in the module docs, truncated at ±2.5σ.
    fn default() -> Self {
        SizeDistribution {
            length: NormalDim {
                mean: PAPER_MEAN_LENGTH,
                sd: PAPER_SD_LENGTH,
            },
            width: NormalDim {
                mean: PAPER_MEAN_WIDTH,
                sd: PAPER_SD_WIDTH,
            },
            thickness: NormalDim {
                mean: PAPER_MEAN_THICKNESS,
                sd: PAPER_SD_THICKNESS,
            },
            truncation: DEFAULT_TRUNCATION,
        }
    }
}

/// Draws that fail the consistency check before giving up (never reached with sane input:
/// validation guarantees the all-means draw is consistent, and draws near it are too).
const MAX_REDRAWS: usize = 10_000;

impl SizeDistribution {
    /// Checks means, spreads and truncation; the lower truncation bounds must stay positive
    /// and the means must form a consistent pod.
    pub fn validate(&self) -> Result<(), PodError> {
        in_range(
            "size.truncation",
            self.truncation,
            0.5,
            f64::INFINITY,
            "at least 0.5 standard deviations",
        )?;
        for (mean_field, sd_field, d) in [
            ("size.length.mean", "size.length.sd", self.length),
            ("size.width.mean", "size.width.sd", self.width),
            ("size.thickness.mean", "size.thickness.sd", self.thickness),
        ] {
            positive(mean_field, d.mean)?;
            in_range(
                sd_field,
                d.sd,
                0.0,
                d.mean / self.truncation * (1.0 - 1e-9),
                "non-negative, and mean - truncation * sd must stay above zero",
            )?;
        }
        self.means().validate()
    }

    /// The dimensions at the means.
    pub fn means(&self) -> PodDims {
        PodDims {
            length: self.length.mean,
            width: self.width.mean,
            thickness: self.thickness.mean,
        }
    }

    /// One pod size. Deterministic for a given generator state.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Result<PodDims, PodError> {
        self.validate()?;
        for _ in 0..MAX_REDRAWS {
            let d = PodDims {
                length: self.draw(self.length, rng),
                width: self.draw(self.width, rng),
                thickness: self.draw(self.thickness, rng),
            };
            if d.validate().is_ok() {
                return Ok(d);
            }
        }
        Err(PodError::OutOfRange {
            field: "size",
            value: self.truncation,
            expected: "a distribution whose draws have width and thickness below length",
        })
    }

    /// `n` pod sizes from a ChaCha8 generator seeded with `seed`.
    pub fn sample_n(&self, seed: u64, n: usize) -> Result<Vec<PodDims>, PodError> {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| self.sample(&mut rng)).collect()
    }

    fn draw<R: Rng + ?Sized>(&self, d: NormalDim, rng: &mut R) -> f64 {
        if d.sd == 0.0 {
            return d.mean;
        }
        // sd > 0 and finite after validation, so the constructor cannot fail.
        let normal = Normal::new(d.mean, d.sd).expect("validated normal");
        loop {
            let x = normal.sample(rng);
            if (x - d.mean).abs() <= self.truncation * d.sd {
                return x;
            }
        }
    }
}
