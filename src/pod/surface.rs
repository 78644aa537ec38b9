//! The pod's outer surface as the shell and kernel builders see it.
//!
//! The builders need only the signed distance to the outer surface: the shell layer is the set
//! of points less than the shell thickness below it, and the cavity is everything deeper (see
//! [`ShellLayer`](super::ShellLayer)). The analytic [`PodShape`](super::PodShape) implements
//! this trait; a surface read from a closed triangle mesh (STL) implements it with an exact
//! point–mesh distance and an inside test (e.g. parry's `TriMesh` point projection), and is
//! then passed to [`PodTemplate::build_with_surface`](super::PodTemplate::build_with_surface).

use crate::Vec3;
use serde::{Deserialize, Serialize};

/// Axis-aligned box, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower corner, m.
    pub min: Vec3,
    /// Upper corner, m.
    pub max: Vec3,
}

impl Aabb {
    /// Edge lengths, m.
    pub fn extents(&self) -> Vec3 {
        self.max - self.min
    }

    /// Centre, m.
    pub fn centre(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// The smallest box holding `points` grown by `radius` each (None if empty).
    pub fn of_spheres<'a>(spheres: impl IntoIterator<Item = (&'a Vec3, f64)>) -> Option<Aabb> {
        let mut it = spheres.into_iter();
        let (p, r) = it.next()?;
        let mut b = Aabb {
            min: p.add_scalar(-r),
            max: p.add_scalar(r),
        };
        for (p, r) in it {
            b.min = b.min.inf(&p.add_scalar(-r));
            b.max = b.max.sup(&p.add_scalar(r));
        }
        Some(b)
    }
}

/// A closed outer pod surface in the pod frame (m): length along x, width along y, thickness
/// along z, centred on the origin. `Sync` because the builders query it from several threads.
pub trait PodSurface: Sync {
    /// Signed Euclidean distance from `p` to the outer surface, m: negative inside. It must be
    /// the true distance (1-Lipschitz) within a few millimetres of the surface (the shell
    /// layer, the kernel gap and one kernel sphere); deeper inside, any value at least that
    /// deep will do.
    fn outer_distance(&self, p: &Vec3) -> f64;

    /// The bounding box of the outer surface, m.
    fn bounds(&self) -> Aabb;

    /// The point of the outer surface closest to `p` (m) and the outward unit normal there.
    /// Default: one Newton step on the distance, its gradient by central differences.
    fn outer_foot(&self, p: &Vec3) -> (Vec3, Vec3) {
        let d = self.outer_distance(p);
        let n = outward_normal(self, p, 1e-7);
        (p - d * n, n)
    }

    /// `true` strictly inside the outer surface.
    fn inside_outer(&self, p: &Vec3) -> bool {
        self.outer_distance(p) < 0.0
    }

    /// Where the kernels sit: `count` points inside the cavity, ordered along x, near which
    /// kernel 1, 2, … are centred; neighbouring kernels are separated by the plane x = const
    /// halfway between their seats. Default: evenly spaced along the x axis of the bounds
    /// (the centres of `count` equal slices of the length).
    fn kernel_seats(&self, count: usize) -> Vec<Vec3> {
        let b = self.bounds();
        let c = b.centre();
        let len = b.extents().x;
        (0..count)
            .map(|k| Vec3::new(b.min.x + (k as f64 + 0.5) * len / count as f64, c.y, c.z))
            .collect()
    }

    /// The suture plane (a point on it and its unit normal): the plane containing the length
    /// axis that splits the pod into its two halves (valves). Shell bonds crossing it are the
    /// suture. Default: the x–z plane y = 0 (normal +y), so the halves are y > 0 and y < 0 and
    /// the seam runs along the top and bottom (z = ±T/2) and round the tips. Of the two planes
    /// containing the length axis this is the one across the larger cross-section dimension:
    /// the suture ridges add to the thickness, and the paper's thickness (14.44 mm) exceeds its
    /// width (12.54 mm).
    fn suture_plane(&self) -> (Vec3, Vec3) {
        (Vec3::zeros(), Vec3::y())
    }
}

/// Outward unit normal of the outer surface nearest `p` (m): the gradient of the signed
/// distance, by central differences of step `step` (m).
pub(crate) fn outward_normal(surface: &(impl PodSurface + ?Sized), p: &Vec3, step: f64) -> Vec3 {
    let mut g = Vec3::zeros();
    for k in 0..3 {
        let mut e = Vec3::zeros();
        e[k] = step;
        g[k] = surface.outer_distance(&(p + e)) - surface.outer_distance(&(p - e));
    }
    g.try_normalize(0.0).unwrap_or_else(Vec3::z)
}
