//! Regions that particle sets fill: boxes and cylinders.

use crate::Vec3;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// A region of space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Region {
    /// Axis-aligned box.
    Box {
        /// Lower corner, m.
        min: Vec3,
        /// Upper corner, m.
        max: Vec3,
    },
    /// Right circular cylinder.
    Cylinder {
        /// Centre of one end face, m.
        base: Vec3,
        /// Direction of the axis from `base` (normalised on use).
        axis: Vec3,
        /// Radius, m.
        radius: f64,
        /// Length along the axis, m.
        length: f64,
    },
}

/// Relative tolerance for points on a region's boundary.
const EDGE: f64 = 1e-9;

impl Region {
    /// Checks the geometry; returns the offending field and the reason.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        match self {
            Region::Box { min, max } => {
                if (0..3).any(|k| !(min[k].is_finite() && max[k].is_finite() && max[k] > min[k])) {
                    return Err((
                        "max",
                        format!(
                            "box must have max > min on every axis, got min {min:?} max {max:?}",
                            min = min.as_slice(),
                            max = max.as_slice()
                        ),
                    ));
                }
            }
            Region::Cylinder {
                axis,
                radius,
                length,
                ..
            } => {
                if !(axis.norm() > 0.0 && axis.iter().all(|a| a.is_finite())) {
                    return Err(("axis", "cylinder axis must be a non-zero vector".into()));
                }
                if !(radius.is_finite() && *radius > 0.0) {
                    return Err(("radius", format!("must be positive, got {radius}")));
                }
                if !(length.is_finite() && *length > 0.0) {
                    return Err(("length", format!("must be positive, got {length}")));
                }
            }
        }
        Ok(())
    }

    /// Axis-aligned bounds, m.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match self {
            Region::Box { min, max } => (*min, *max),
            Region::Cylinder {
                base,
                axis,
                radius,
                length,
            } => {
                let a = axis.normalize();
                let top = base + a * *length;
                let mut lo = base.inf(&top);
                let mut hi = base.sup(&top);
                for k in 0..3 {
                    // Extent of the end disks along axis k.
                    let e = radius * (1.0 - a[k] * a[k]).max(0.0).sqrt();
                    lo[k] -= e;
                    hi[k] += e;
                }
                (lo, hi)
            }
        }
    }

    /// Whether a sphere of radius `r` centred at `p` lies inside (r = 0: the point itself).
    pub fn contains(&self, p: &Vec3, r: f64) -> bool {
        match self {
            Region::Box { min, max } => (0..3).all(|k| {
                let tol = EDGE * (max[k] - min[k]);
                p[k] >= min[k] + r - tol && p[k] <= max[k] - r + tol
            }),
            Region::Cylinder {
                base,
                axis,
                radius,
                length,
            } => {
                let a = axis.normalize();
                let d = p - base;
                let t = d.dot(&a);
                let radial = (d - a * t).norm();
                let tol = EDGE * length.max(*radius);
                t >= r - tol && t <= length - r + tol && radial <= radius - r + tol
            }
        }
    }

    /// A uniformly random point where a sphere of radius `r` fits entirely.
    pub fn sample(&self, r: f64, rng: &mut impl Rng) -> Vec3 {
        let (lo, hi) = self.bounds();
        loop {
            let p = Vec3::new(
                rng.random_range(lo.x..=hi.x),
                rng.random_range(lo.y..=hi.y),
                rng.random_range(lo.z..=hi.z),
            );
            if self.contains(&p, r) {
                return p;
            }
        }
    }

    /// Volume, m³.
    pub fn volume(&self) -> f64 {
        match self {
            Region::Box { min, max } => (max - min).iter().product(),
            Region::Cylinder { radius, length, .. } => {
                std::f64::consts::PI * radius * radius * length
            }
        }
    }
}
