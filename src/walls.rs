//! Analytic walls: infinite planes (half-spaces) and boxes that hold particles inside.

use crate::field_check::{box_bounds, direction, Checked};
use crate::Vec3;
use serde::{Deserialize, Serialize};

/// A wall as the scenario describes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Wall {
    /// An infinite plane; particles live on the side the normal points to.
    Plane {
        /// Name used in outputs.
        name: String,
        /// A point on the plane, m.
        point: Vec3,
        /// Normal towards the particles (normalised on load).
        normal: Vec3,
        /// Material name.
        material: String,
        /// Constant velocity of the plane, m/s.
        #[serde(default = "zero")]
        velocity: Vec3,
    },
    /// An axis-aligned box; particles live inside. Its six faces are one wall in the outputs.
    Box {
        /// Name used in outputs.
        name: String,
        /// Lower corner, m.
        min: Vec3,
        /// Upper corner, m.
        max: Vec3,
        /// Material name.
        material: String,
    },
}

fn zero() -> Vec3 {
    Vec3::zeros()
}

impl Wall {
    /// Checks the geometry: a non-zero plane normal, a box with max > min on every axis.
    pub fn validate(&self) -> Checked {
        match self {
            Wall::Plane { normal, .. } => direction("normal", normal),
            Wall::Box { min, max, .. } => box_bounds("max", min, max),
        }
    }

    /// The wall's name.
    pub fn name(&self) -> &str {
        match self {
            Wall::Plane { name, .. } | Wall::Box { name, .. } => name,
        }
    }

    /// The wall's material name.
    pub fn material(&self) -> &str {
        match self {
            Wall::Plane { material, .. } | Wall::Box { material, .. } => material,
        }
    }

    /// The half-spaces that make up the wall.
    pub fn planes(&self) -> Vec<HalfSpace> {
        match self {
            Wall::Plane {
                point,
                normal,
                velocity,
                ..
            } => vec![HalfSpace {
                point: *point,
                normal: normal.normalize(),
                velocity: *velocity,
            }],
            Wall::Box { min, max, .. } => (0..3)
                .flat_map(|axis| {
                    let mut n = Vec3::zeros();
                    n[axis] = 1.0;
                    [
                        HalfSpace {
                            point: *min,
                            normal: n,
                            velocity: Vec3::zeros(),
                        },
                        HalfSpace {
                            point: *max,
                            normal: -n,
                            velocity: Vec3::zeros(),
                        },
                    ]
                })
                .collect(),
        }
    }
}

/// One plane of a wall: particles live where (x − point)·normal > 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HalfSpace {
    /// A point on the plane, m.
    pub point: Vec3,
    /// Unit normal towards the particles.
    pub normal: Vec3,
    /// Velocity of the plane, m/s.
    pub velocity: Vec3,
}

impl HalfSpace {
    /// Signed distance of `x` from the plane, m (positive on the particles' side).
    #[inline]
    pub fn distance(&self, x: &Vec3) -> f64 {
        (x - self.point).dot(&self.normal)
    }
}
