//! A quick test, run for every particle before the boundary contacts, of whether a sphere can
//! touch any body at all: the planes of every body flattened into one array, and the world
//! bounding box of every mesh. Most particles of a bed or a machine touch nothing, and for
//! them the pass is then a handful of dot products instead of a walk over the bodies.

use super::{Body, Surface};
use crate::geometry::mesh_contact::sphere_outside_box;
use crate::Vec3;

/// Planes tested together: the screen's inner loop runs over all lanes without a branch.
const LANES: usize = 4;

/// Slack of the plane test, m: the screen evaluates n·x − n·p instead of the contact's
/// (x − p)·n, whose rounding differs by far less than this, so a sphere the contact would
/// find touching always passes (a pass only costs the exact test).
const PLANE_SLACK: f64 = 1e-9;

/// Up to [`LANES`] planes n·x = d, as columns (unused lanes never pass: n = 0, d = −∞).
#[derive(Clone, Copy, Debug)]
struct PlaneBlock {
    /// Unit normal components.
    n: [[f64; LANES]; 3],
    /// Offsets n·p, m.
    d: [f64; LANES],
}

impl PlaneBlock {
    const EMPTY: PlaneBlock = PlaneBlock {
        n: [[0.0; LANES]; 3],
        d: [f64::NEG_INFINITY; LANES],
    };

    /// Whether a sphere at `x` of radius `r` may lie less than `r` from some plane's
    /// positive side (its centre behind the plane or within `r` of it).
    #[inline]
    fn may_touch(&self, x: &Vec3, r: f64) -> bool {
        let reach = r + PLANE_SLACK;
        let mut hit = false;
        for l in 0..LANES {
            let s = self.n[0][l] * x.x + self.n[1][l] * x.y + self.n[2][l] * x.z - self.d[l];
            hit |= s < reach;
        }
        hit
    }
}

/// The flattened surfaces of one step's bodies.
#[derive(Clone, Debug, Default)]
pub struct Screen {
    /// Every plane of every body, in blocks.
    planes: Vec<PlaneBlock>,
    /// World bounding box (min, max) of every mesh, m.
    boxes: Vec<(Vec3, Vec3)>,
}

impl Screen {
    /// The screen of `bodies` at their current poses.
    pub fn new(bodies: &[Body]) -> Self {
        let mut s = Screen::default();
        let mut lane = LANES;
        for b in bodies {
            match &b.surface {
                Surface::Planes(planes) => {
                    for p in planes {
                        if lane == LANES {
                            s.planes.push(PlaneBlock::EMPTY);
                            lane = 0;
                        }
                        let block = s.planes.last_mut().expect("a block was just pushed");
                        for (axis, column) in block.n.iter_mut().enumerate() {
                            column[lane] = p.normal[axis];
                        }
                        block.d[lane] = p.normal.dot(&p.point);
                        lane += 1;
                    }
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
        self.planes.iter().any(|b| b.may_touch(x, r))
            || (meshes
                && self
                    .boxes
                    .iter()
                    .any(|(lo, hi)| !sphere_outside_box(lo, hi, x, r)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walls::HalfSpace;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Seven tilted planes around the origin (two blocks, one partly empty), one body each.
    fn bodies(rng: &mut ChaCha8Rng) -> Vec<Body> {
        (0..7)
            .map(|k| {
                let normal = Vec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize();
                // 0.2–0.3 m from the origin, which lies on every plane's particle side.
                let point = normal * -rng.random_range(0.2..0.3);
                Body {
                    name: format!("plane {k}"),
                    material: 0,
                    surface: Surface::Planes(vec![HalfSpace {
                        point,
                        normal,
                        velocity: Vec3::zeros(),
                    }]),
                    reference: Vec3::zeros(),
                    velocity: Vec3::zeros(),
                    omega: Vec3::zeros(),
                }
            })
            .collect()
    }

    /// The screen passes every sphere that some plane's exact contact test finds touching,
    /// including spheres placed to touch by a rounding error, and stops the spheres that are
    /// clear of every plane by more than its slack.
    #[test]
    fn plane_screen_passes_exactly_the_touching_spheres() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let bodies = bodies(&mut rng);
        let screen = Screen::new(&bodies);
        let planes: Vec<HalfSpace> = bodies
            .iter()
            .flat_map(|b| match &b.surface {
                Surface::Planes(p) => p.clone(),
                Surface::Mesh(_) => Vec::new(),
            })
            .collect();
        let (mut touching, mut clear) = (0, 0);
        for k in 0..200_000 {
            let r = rng.random_range(1e-4..5e-3);
            let mut x = Vec3::new(
                rng.random_range(-0.25..0.25),
                rng.random_range(-0.25..0.25),
                rng.random_range(-0.25..0.25),
            );
            if k % 2 == 0 {
                // On the edge of touching one plane: distance r plus or minus a few ulps.
                let p = &planes[k % planes.len()];
                let d = p.distance(&x);
                x += p.normal * (r - d + rng.random_range(-4.0..4.0) * f64::EPSILON * r);
            }
            let gap = planes
                .iter()
                .map(|p| p.distance(&x) - r)
                .fold(f64::INFINITY, f64::min);
            if gap < 0.0 {
                touching += 1;
                assert!(
                    screen.may_touch(&x, r, true),
                    "missed a touching sphere at {x}"
                );
            } else if gap > 2.0 * PLANE_SLACK {
                clear += 1;
                assert!(
                    !screen.may_touch(&x, r, true),
                    "passed a clear sphere at {x}"
                );
            }
        }
        assert!(
            touching > 1000 && clear > 1000,
            "{touching} touching, {clear} clear"
        );
    }
}
