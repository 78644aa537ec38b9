//! An order of points along a space-filling (Morton, Z-order) curve: points close in space
//! come close in the order. Particles stored in this order have their bonded and touching
//! neighbours nearby in memory, so the bond and pair passes find them in a nearer cache.

use super::surface::Aabb;
use crate::Vec3;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::utils::morton::morton_encode_u64_unorm;

/// The indices of `points` in Morton order over their bounding cube (21 bits an axis); points
/// in one curve cell keep their order. The order depends on the points only.
pub fn morton_order(points: &[Vec3]) -> Vec<usize> {
    let Some(bounds) = Aabb::of_spheres(points.iter().map(|p| (p, 0.0))) else {
        return Vec::new();
    };
    let (lo, edge) = (bounds.min, bounds.extents().max());
    // Coordinates in [0, 1): the encoder keeps 21 bits of u·2²¹, and u = 1 would wrap to 0.
    let scale = if edge > 0.0 {
        (1.0 - 1e-12) / edge
    } else {
        0.0
    };
    let code = |p: &Vec3| {
        let u = (p - lo) * scale;
        morton_encode_u64_unorm(PVec::new(u.x, u.y, u.z))
    };
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by_cached_key(|&k| code(&points[k]));
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_order_is_a_permutation_along_the_curve() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let points: Vec<Vec3> = (0..5_000)
            .map(|_| {
                Vec3::new(
                    rng.random_range(-0.01..0.01),
                    rng.random_range(0.0..0.002),
                    rng.random_range(0.3..0.31),
                )
            })
            .collect();
        let order = morton_order(&points);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..points.len()).collect::<Vec<_>>());
        // Along the curve, consecutive points are near: their mean spacing is a small part of
        // the mean distance between two points drawn at random (about half the box's length).
        let step = |a: usize, b: usize| (points[a] - points[b]).norm();
        let along = order.windows(2).map(|w| step(w[0], w[1])).sum::<f64>() / 4_999.0;
        let as_given = (1..points.len()).map(|k| step(k - 1, k)).sum::<f64>() / 4_999.0;
        assert!(
            along < 0.1 * as_given,
            "curve step {along:e} m, random step {as_given:e} m"
        );
    }

    #[test]
    fn a_lattice_row_by_row_comes_cell_by_cell() {
        // A 4 × 4 × 4 lattice: the curve visits each 2 × 2 × 2 block whole before the next.
        let points: Vec<Vec3> = (0..64)
            .map(|k| Vec3::new((k % 4) as f64, ((k / 4) % 4) as f64, (k / 16) as f64))
            .collect();
        let order = morton_order(&points);
        for block in order.chunks(8) {
            let corner = |k: usize| {
                let p = points[k];
                (
                    (p.x / 2.0).floor(),
                    (p.y / 2.0).floor(),
                    (p.z / 2.0).floor(),
                )
            };
            assert!(block.iter().all(|&k| corner(k) == corner(block[0])));
        }
        assert_eq!(morton_order(&[]), Vec::<usize>::new());
        assert_eq!(morton_order(&[Vec3::zeros(); 3]), vec![0, 1, 2]);
    }
}
