//! The thin-shell rule of the shell: a slab of the FCC lattice one sphere diameter wide (in
//! centre positions) is one bonded piece at any orientation; a much thinner one is not.

use arachis::pod::lattice::fcc_sites;
use arachis::Vec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Pieces of the touching-neighbour graph of the sites within `width/2` of the plane
/// n·p = off, inside a disk of radius 12 (r = 1).
fn slab_pieces(sites: &[Vec3], n: &Vec3, off: f64, width: f64) -> usize {
    let kept: Vec<Vec3> = sites
        .iter()
        .filter(|p| {
            let h = n.dot(p) - off;
            h.abs() <= 0.5 * width && (*p - n * n.dot(p)).norm() < 12.0
        })
        .copied()
        .collect();
    let mut parent: Vec<usize> = (0..kept.len()).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..kept.len() {
        for j in i + 1..kept.len() {
            if (kept[i] - kept[j]).norm() <= 2.0 * (1.0 + 1e-9) {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let mut roots: Vec<usize> = (0..kept.len()).map(|i| find(&mut parent, i)).collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

#[test]
fn a_slab_one_diameter_wide_is_one_piece_at_any_orientation() {
    let sites = fcc_sites(2.0, Vec3::zeros(), Vec3::repeat(-16.0), Vec3::repeat(16.0));
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut thin_failures = 0;
    for _ in 0..300 {
        let n = loop {
            let v = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if v.norm() > 0.1 && v.norm() <= 1.0 {
                break v.normalize();
            }
        };
        let off = rng.random_range(0.0..2.0);
        assert_eq!(
            slab_pieces(&sites, &n, off, 2.0),
            1,
            "normal {n:?}, offset {off}"
        );
        thin_failures += (slab_pieces(&sites, &n, off, 1.0) > 1) as usize;
    }
    // Half as wide falls apart at many orientations: the rule is not slack.
    assert!(thin_failures > 30, "{thin_failures}");
}
