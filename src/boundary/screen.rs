//! A quick test, run for every particle before the boundary contacts, of whether a sphere can
//! touch any body at all: the planes of every body flattened into one array, and the world
//! bounding box of every mesh. Most particles of a bed or a machine touch nothing, and for
//! them the pass is then a handful of dot products instead of a walk over the bodies.

use super::{Body, Surface};
use crate::geometry::mesh_contact::sphere_outside_box;
use crate::Vec3;

/// The flattened surfaces of one step's bodies.
#[derive(Clone, Debug, Default)]
pub struct Screen {
    /// (point, unit normal) of every plane, m.
    planes: Vec<(Vec3, Vec3)>,
    /// World bounding box (min, max) of every mesh, m.
    boxes: Vec<(Vec3, Vec3)>,
}

impl Screen {
    /// The screen of `bodies` at their current poses.
    pub fn new(bodies: &[Body]) -> Self {
        let mut s = Screen::default();
        for b in bodies {
            match &b.surface {
                Surface::Planes(planes) => {
                    s.planes.extend(planes.iter().map(|p| (p.point, p.normal)))
                }
                Surface::Mesh(mesh) => s.boxes.push(mesh.world_aabb()),
            }
        }
        s
    }

    /// Whether a sphere at `x` of radius `r` (m) may touch some body (only the planes when
    /// not `meshes`): false only when it overlaps no plane and lies outside every mesh's
    /// bounding box (exactly the cases in which [`Surface::for_each_contact`] finds nothing).
    #[inline]
    pub fn may_touch(&self, x: &Vec3, r: f64, meshes: bool) -> bool {
        self.planes.iter().any(|(p, n)| (x - p).dot(n) < r)
            || (meshes
                && self
                    .boxes
                    .iter()
                    .any(|(lo, hi)| !sphere_outside_box(lo, hi, x, r)))
    }
}
