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
    let mut sets = arachis::union_find::UnionFind::new(kept.len());
    for i in 0..kept.len() {
        for j in i + 1..kept.len() {
            if (kept[i] - kept[j]).norm() <= 2.0 * (1.0 + 1e-9) {
                sets.union(i, j);
            }
        }
    }
    sets.groups().len()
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

/// A turned lattice keeps its geometry: every site's twelve neighbours at the spacing, and
/// the sites inside the box asked for.
#[test]
fn a_placed_lattice_turned_keeps_its_neighbours_and_box() {
    use arachis::pod::lattice::PlacedLattice;
    let lattice = PlacedLattice {
        spacing: 2.0,
        offset: Vec3::new(0.3, -0.2, 0.1),
        rotation: nalgebra::Rotation3::new(Vec3::new(0.4, -1.1, 0.7)),
    };
    let (lo, hi) = (Vec3::repeat(-6.0), Vec3::new(6.0, 5.0, 4.0));
    let sites = lattice.sites(lo, hi);
    // FCC number density 1/(4√2 r³) with r = 1, times the box volume, to a surface layer.
    let expected = 12.0 * 11.0 * 10.0 / (4.0 * std::f64::consts::SQRT_2);
    assert!(
        (sites.len() as f64 - expected).abs() < 0.1 * expected,
        "{} sites, {expected:.0} expected",
        sites.len()
    );
    assert!(sites
        .iter()
        .all(|p| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k])));
    let keys: std::collections::HashSet<_> = sites.iter().map(|p| lattice.key(p)).collect();
    assert_eq!(keys.len(), sites.len(), "keys are unique");
    for d in lattice.neighbour_offsets() {
        assert!((d.norm() - 2.0).abs() < 1e-12);
    }
    // An inner site has all twelve neighbours among the sites, found by key.
    let inner = sites
        .iter()
        .find(|p| p.norm() < 2.5)
        .expect("a site near the middle");
    for d in lattice.neighbour_offsets() {
        assert!(keys.contains(&lattice.key(&(inner + d))));
        let q = inner + d;
        assert!(sites.iter().any(|p| (p - q).norm() < 1e-9));
    }
}
