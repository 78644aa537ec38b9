//! Regions that particle sets fill: boxes and cylinders.

use crate::field_check::{box_bounds, direction, positive, Checked};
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
    /// Checks the geometry.
    pub fn validate(&self) -> Checked {
        match self {
            Region::Box { min, max } => box_bounds("max", min, max),
            Region::Cylinder {
                axis,
                radius,
                length,
                ..
            } => {
                direction("axis", axis)?;
                positive("radius", *radius)?;
                positive("length", *length)
            }
        }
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
