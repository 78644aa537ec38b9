//! Templates away from the defaults: coarse shell spheres (thin-shell rule), other kernel
//! counts, other sizes, and a user surface through the `PodSurface` trait.

use arachis::particles::Layer;
use arachis::pod::{
    Aabb, Ellipsoid, PodParams, PodShape, PodSurface, PodTemplate, ShapeParams, ShellParams,
};
use arachis::Vec3;

/// Shared invariants: one piece per part, inscribed extents, spheres in their layers, no
/// overlaps (brute force), bonds only within parts.
fn check(t: &PodTemplate, surface: &dyn PodSurface, p: &PodParams) {
    let s = &t.spheres;
    // One piece per part.
    let mut sets = arachis::union_find::UnionFind::new(s.len());
    for b in &t.bonds {
        assert_eq!(s[b.i as usize].part, s[b.j as usize].part);
        sets.union(b.i as usize, b.j as usize);
    }
    for part in 0..t.parts() as u8 {
        let mut roots: Vec<usize> = (0..s.len())
            .filter(|&i| s[i].part == part)
            .map(|i| sets.find(i))
            .collect();
        roots.sort_unstable();
        roots.dedup();
        assert_eq!(roots.len(), 1, "part {part} in {} pieces", roots.len());
    }
    // Extents: inscribed, within one shell sphere diameter.
    let ext = t.summary().bounds.extents();
    let want = surface.bounds().extents();
    let d = 2.0 * p.shell.sphere_radius;
    for k in 0..3 {
        assert!(
            ext[k] <= want[k] + 1e-12 && want[k] - ext[k] < d,
            "axis {k}: {ext:?}"
        );
    }
    // Layers (tolerance 1e-12 m) and no overlaps (1e-9 of the radius sum).
    let (lo, hi) = t.shell.centre_depths;
    for x in s {
        let depth = -surface.outer_distance(&x.position);
        match x.layer {
            Layer::Shell => assert!(depth >= lo - 1e-12 && depth <= hi + 1e-12),
            _ => assert!(depth >= t.shell.model_thickness + p.kernels.gap + x.radius - 1e-12),
        }
    }
    for i in 0..s.len() {
        for j in i + 1..s.len() {
            let dist = (s[i].position - s[j].position).norm();
            assert!(dist >= (s[i].radius + s[j].radius) * (1.0 - 1e-9));
        }
    }
}

#[test]
fn coarse_shell_spheres_keep_one_full_layer() {
    // r = 0.3 to 0.6 mm with the 1 mm shell: the shell is modelled max(t, κ r) thick,
    // inwards (κ = 5 by default: a band of centre depths 3r wide; κ = 4, the least: one
    // diameter), and stays one piece.
    for (kappa, r) in [(5.0, 0.3e-3), (5.0, 0.6e-3), (4.0, 0.3e-3), (4.0, 0.4e-3)] {
        let mut p = PodParams::default();
        p.shell.sphere_radius = r;
        p.shell.min_thickness_radii = kappa;
        let t = PodTemplate::build(&p, 5).unwrap();
        assert!((t.shell.model_thickness - (kappa * r).max(1e-3)).abs() < 1e-15);
        let band = t.shell.centre_depths.1 - t.shell.centre_depths.0;
        assert!((band - (kappa - 2.0) * r).abs() < 1e-15);
        let shape = PodShape::new(&p.shape).unwrap();
        check(&t, &shape, &p);
        assert!(t.bonds.iter().any(|b| b.suture));
    }
}

#[test]
fn thin_shell_and_other_sizes() {
    // A 0.5 mm hull (modelled 0.8 mm at r = 0.2 mm), a big flat pod, and a pod without
    // waist or ridge.
    let cases = [
        PodParams {
            shell: ShellParams {
                thickness: 0.5e-3,
                ..ShellParams::default()
            },
            ..PodParams::default()
        },
        PodParams {
            shape: ShapeParams {
                length: 24e-3,
                width: 11e-3,
                thickness: 13e-3,
                waist: 0.65,
                ..ShapeParams::default()
            },
            ..PodParams::default()
        },
        PodParams {
            shape: ShapeParams {
                waist: 1.0,
                suture_ridge_height: 0.0,
                ..ShapeParams::default()
            },
            ..PodParams::default()
        },
    ];
    for p in cases {
        let mut p = p;
        p.shell.sphere_radius = 0.3e-3; // coarser, to keep the brute-force checks quick
        let t = PodTemplate::build(&p, 9).unwrap();
        check(&t, &PodShape::new(&p.shape).unwrap(), &p);
    }
}

#[test]
fn one_or_three_kernels_or_none() {
    for count in [0u8, 1, 3] {
        let mut p = PodParams::default();
        p.shell.sphere_radius = 0.4e-3;
        p.kernels.count = count;
        let t = PodTemplate::build(&p, 2).unwrap();
        assert_eq!(t.kernels.len(), count as usize);
        assert_eq!(t.summary().kernel_spheres.len(), count as usize);
        check(&t, &PodShape::new(&p.shape).unwrap(), &p);
    }
}

/// A user surface: a plain ellipsoid (as a mesh-backed surface would be plugged in).
struct EggSurface(Ellipsoid);

impl PodSurface for EggSurface {
    fn outer_distance(&self, p: &Vec3) -> f64 {
        self.0.signed_distance(p)
    }
    fn bounds(&self) -> Aabb {
        Aabb {
            min: self.0.centre - self.0.semi_axes,
            max: self.0.centre + self.0.semi_axes,
        }
    }
}

#[test]
fn a_user_surface_through_the_trait() {
    let egg = EggSurface(Ellipsoid {
        centre: Vec3::zeros(),
        semi_axes: Vec3::new(9e-3, 6e-3, 7e-3),
    });
    let mut p = PodParams::default();
    p.shell.sphere_radius = 0.3e-3;
    let t = PodTemplate::build_with_surface(&egg, &p, 4).unwrap();
    assert_eq!(t.dims.as_vec(), Vec3::new(18e-3, 12e-3, 14e-3));
    // Default seats: the centres of two equal slices of the length.
    assert!(t.kernels[0].centre.x < 0.0 && t.kernels[1].centre.x > 0.0);
    check(&t, &egg, &p);
}
