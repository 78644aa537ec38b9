//! The pod template at the defaults (0.2 mm shell spheres): geometry, bonds, suture,
//! connectivity, determinism, instancing. Every check is made independently of the builder
//! (brute-force pair search, own union–find).

use std::sync::OnceLock;

use arachis::particles::Layer;
use arachis::pod::{
    Aabb, Ellipsoid, PodParams, PodShape, PodSurface, PodTemplate, ShellLayer, TemplateSphere,
};
use arachis::Vec3;
use nalgebra::UnitQuaternion;
use rayon::prelude::*;

const SEED: u64 = 20_260_213;

fn params() -> PodParams {
    PodParams::default()
}

fn template() -> &'static PodTemplate {
    static T: OnceLock<PodTemplate> = OnceLock::new();
    T.get_or_init(|| PodTemplate::build(&params(), SEED).unwrap())
}

fn shape() -> PodShape {
    PodShape::new(&params().shape).unwrap()
}

/// Every pair (i < j) within `reach(i, j)`, by brute force.
fn pairs_within(
    s: &[TemplateSphere],
    reach: impl Fn(usize, usize) -> Option<f64> + Sync,
) -> Vec<(u32, u32)> {
    (0..s.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            let reach = &reach;
            (i + 1..s.len()).filter_map(move |j| {
                let r = reach(i, j)?;
                ((s[i].position - s[j].position).norm() <= r).then_some((i as u32, j as u32))
            })
        })
        .collect()
}

/// Number of connected pieces of the graph on `nodes` with `edges`.
fn pieces(n: usize, nodes: &[usize], edges: impl Iterator<Item = (usize, usize)>) -> usize {
    let mut sets = arachis::union_find::UnionFind::new(n);
    for (a, b) in edges {
        sets.union(a, b);
    }
    let mut roots: Vec<usize> = nodes.iter().map(|&i| sets.find(i)).collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

#[test]
fn extents_equal_the_dimensions_within_one_sphere_diameter() {
    let t = template();
    let p = params();
    let ext = t.summary().bounds.extents();
    let diameter = 2.0 * p.shell.sphere_radius;
    for (e, want) in [
        (ext.x, p.shape.length),
        (ext.y, p.shape.width),
        (ext.z, p.shape.thickness),
    ] {
        // Inscribed: never larger (1e-12 m), and short by less than one diameter.
        assert!(e <= want + 1e-12 && want - e < diameter, "{e} vs {want}");
    }
    assert_eq!(t.dims, p.shape.dims());
}

#[test]
fn no_two_spheres_overlap() {
    // Tolerance: 1e-9 of the radius sum (far tighter than the contact tolerance 1e-3: lattice
    // neighbours touch to rounding error, kernel neighbours are ≥ 2r apart by construction).
    let s = &template().spheres;
    let overlapping = pairs_within(s, |i, j| Some((s[i].radius + s[j].radius) * (1.0 - 1e-9)));
    assert!(
        overlapping.is_empty(),
        "{} overlapping pairs",
        overlapping.len()
    );
}

#[test]
fn shell_spheres_lie_in_the_shell_layer() {
    // The whole sphere between the outer and the inner surface: depth of the centre in
    // [r, t − r] (t = 1 mm, modelled as is at r = 0.2 mm), tolerance 1e-12 m.
    let t = template();
    let shape = shape();
    let layer = t.shell;
    assert_eq!(layer.model_thickness, params().shell.thickness);
    let r = params().shell.sphere_radius;
    let mut n = 0;
    for s in t.spheres.iter().filter(|s| s.layer == Layer::Shell) {
        assert_eq!((s.part, s.radius), (0, r));
        let depth = -shape.outer_distance(&s.position);
        assert!(
            depth >= r - 1e-12 && depth <= layer.model_thickness - r + 1e-12,
            "{depth}"
        );
        assert!(layer.in_layer(&shape, &s.position));
        n += 1;
    }
    assert!(n > 5000, "{n}");
}

#[test]
fn kernel_spheres_lie_in_the_cavity_with_the_gap() {
    // Each kernel sphere: at least gap + r_k deeper than the inner surface (1e-12 m), inside
    // its ellipsoid, and at least the gap away from every sphere of another part.
    let t = template();
    let p = params();
    let shape = shape();
    let gap = p.kernels.gap;
    let rk = p.kernels.sphere_radius;
    assert_eq!(t.kernels.len(), 2);
    for s in t.spheres.iter().filter(|s| s.layer == Layer::Kernel) {
        assert!(s.part == 1 || s.part == 2);
        assert_eq!(s.radius, rk);
        let inner = t.shell.inner_distance(&shape, &s.position);
        assert!(inner <= -(gap + rk) + 1e-12, "{inner}");
        assert!(t.shell.inside_inner(&shape, &s.position));
        let body: &Ellipsoid = &t.kernels[s.part as usize - 1];
        assert!(body.signed_distance(&s.position) <= -rk + 1e-12);
    }
    let s = &t.spheres;
    let too_close = pairs_within(s, |i, j| {
        (s[i].part != s[j].part).then(|| s[i].radius + s[j].radius + gap * (1.0 - 1e-9))
    });
    assert!(
        too_close.is_empty(),
        "{} pairs of different parts closer than the gap",
        too_close.len()
    );
    // The two kernels: the lobes' mirror images, each a few hundred spheres.
    let k1 = s.iter().filter(|s| s.part == 1).count();
    let k2 = s.iter().filter(|s| s.part == 2).count();
    assert!(k1 > 200 && k2 > 200, "{k1} {k2}");
    assert!(t.kernels[0].centre.x < 0.0 && t.kernels[1].centre.x > 0.0);
    // The pod is mirror-symmetric in x, and so are the fitted bodies (1e-9 m).
    let (a, b) = (&t.kernels[0], &t.kernels[1]);
    assert!((a.centre + b.centre).x.abs() < 1e-9 && (a.centre - b.centre).yz().norm() < 1e-9);
    assert!((a.semi_axes - b.semi_axes).norm() < 1e-9, "{a:?} {b:?}");
}

#[test]
fn bonds_follow_the_layered_rule_exactly() {
    // The bond set equals, by brute force: shell pairs with distance ≤ 2r(1 + tol); pairs of
    // one kernel with surface gap ≤ bond_gap·r_k; nothing else (no shell–kernel, no
    // kernel–kernel across kernels).
    let t = template();
    let p = params();
    let s = &t.spheres;
    let tol = p.shell.contact_tolerance;
    let expected = pairs_within(s, |i, j| {
        if s[i].part != s[j].part {
            None
        } else if s[i].layer == Layer::Shell {
            Some((s[i].radius + s[j].radius) * (1.0 + tol))
        } else {
            Some(s[i].radius + s[j].radius + p.kernels.bond_gap * s[i].radius.min(s[j].radius))
        }
    });
    let got: Vec<(u32, u32)> = t.bonds.iter().map(|b| (b.i, b.j)).collect();
    assert_eq!(got, expected);
    for b in &t.bonds {
        let (a, c) = (&s[b.i as usize], &s[b.j as usize]);
        assert!(b.i < b.j);
        assert_eq!(a.part, c.part, "bond across parts");
        assert_eq!(a.layer, c.layer);
    }
    // Shell bonds are the touching lattice neighbours: twelve at most per sphere.
    let mut degree = vec![0usize; s.len()];
    for b in &t.bonds {
        degree[b.i as usize] += 1;
        degree[b.j as usize] += 1;
    }
    assert!(degree.iter().all(|d| (1..=12).contains(d)));
}

/// The index gaps j − i of the template's bonds, sorted, for the sphere order `order` (the
/// store index of each template sphere).
fn bond_gaps(t: &PodTemplate, order: &[usize]) -> Vec<usize> {
    let mut gaps: Vec<usize> = t
        .bonds
        .iter()
        .map(|b| order[b.i as usize].abs_diff(order[b.j as usize]))
        .collect();
    gaps.sort_unstable();
    gaps
}

#[test]
fn bonded_neighbours_are_close_in_the_store() {
    // The template stores each part in space order, so a bond's two spheres are near in the
    // store. Compared with the same spheres layer by layer (z, then y, then x, as a lattice
    // laid out row by row), most bonds' index gap is many times smaller.
    let t = template();
    let n = t.spheres.len();
    let stored: Vec<usize> = (0..n).collect();
    let mut by_layers: Vec<usize> = (0..n).collect();
    let key = |k: usize| {
        let (s, h) = (&t.spheres[k], 0.5 * t.spheres[k].radius);
        let q = |x: f64| (x / h).round() as i64;
        (s.part, q(s.position.z), q(s.position.y), q(s.position.x))
    };
    by_layers.sort_by_key(|&k| key(k));
    let mut rank = vec![0usize; n];
    for (r, &k) in by_layers.iter().enumerate() {
        rank[k] = r;
    }
    let (ours, layers) = (bond_gaps(t, &stored), bond_gaps(t, &rank));
    let quantile = |g: &[usize], q: f64| g[((g.len() - 1) as f64 * q) as usize];
    for q in [0.5, 0.75] {
        assert!(
            quantile(&ours, q) * 4 <= quantile(&layers, q),
            "{q} quantile of the bonds' index gaps: {} stored, {} layer by layer",
            quantile(&ours, q),
            quantile(&layers, q)
        );
    }
}

#[test]
fn shell_and_each_kernel_are_one_piece() {
    let t = template();
    let n = t.spheres.len();
    for part in 0..t.parts() as u8 {
        let nodes: Vec<usize> = (0..n).filter(|&i| t.spheres[i].part == part).collect();
        let edges = t
            .bonds
            .iter()
            .filter(|b| t.spheres[b.i as usize].part == part)
            .map(|b| (b.i as usize, b.j as usize));
        assert_eq!(pieces(n, &nodes, edges), 1, "part {part}");
    }
}

#[test]
fn suture_bonds_lie_on_the_suture_plane_and_cut_the_shell_in_two() {
    let t = template();
    let p = params();
    let s = &t.spheres;
    assert_eq!(t.suture_plane, (Vec3::zeros(), Vec3::y()));
    let suture: Vec<_> = t.bonds.iter().filter(|b| b.suture).collect();
    assert!(suture.len() > 100, "{}", suture.len());
    for b in &t.bonds {
        let (a, c) = (&s[b.i as usize].position, &s[b.j as usize].position);
        let crosses = (a.y >= 0.0) != (c.y >= 0.0);
        let shell = s[b.i as usize].layer == Layer::Shell;
        assert_eq!(b.suture, shell && crosses);
        assert_eq!(
            b.strength_factor,
            if b.suture {
                p.shell.suture_strength
            } else {
                1.0
            }
        );
        if b.suture {
            // On the plane: the bond segment meets y = 0.
            assert!(a.y * c.y <= 0.0);
            assert!(((a + c) * 0.5).y.abs() <= 0.5 * (a - c).norm() + 1e-15);
        }
    }
    // The suture runs the whole length of the pod, top and bottom.
    let mids: Vec<Vec3> = suture
        .iter()
        .map(|b| (s[b.i as usize].position + s[b.j as usize].position) * 0.5)
        .collect();
    let span = mids.iter().map(|m| m.x).fold(f64::NEG_INFINITY, f64::max)
        - mids.iter().map(|m| m.x).fold(f64::INFINITY, f64::min);
    assert!(span > 0.9 * p.shape.length, "{span}");
    assert!(mids.iter().any(|m| m.z > 0.4 * p.shape.thickness));
    assert!(mids.iter().any(|m| m.z < -0.4 * p.shape.thickness));
    // Without the suture bonds the shell falls into exactly its two halves.
    let n = s.len();
    let nodes: Vec<usize> = (0..n).filter(|&i| s[i].part == 0).collect();
    let edges = t
        .bonds
        .iter()
        .filter(|b| s[b.i as usize].part == 0 && !b.suture)
        .map(|b| (b.i as usize, b.j as usize));
    assert_eq!(pieces(n, &nodes, edges), 2);
}

#[test]
fn same_seed_same_bits_any_thread_count_other_seed_other_kernels() {
    let a = template();
    let b = PodTemplate::build(&params(), SEED).unwrap();
    assert_eq!(a.spheres.len(), b.spheres.len());
    for (x, y) in a.spheres.iter().zip(&b.spheres) {
        for k in 0..3 {
            assert_eq!(x.position[k].to_bits(), y.position[k].to_bits());
        }
        assert_eq!(x.radius.to_bits(), y.radius.to_bits());
    }
    assert_eq!(a.bonds, b.bonds);
    assert_eq!(*a, b);

    // Whatever the thread count.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| PodTemplate::build(&params(), SEED).unwrap());
    assert_eq!(*a, one);

    let c = PodTemplate::build(&params(), SEED + 1).unwrap();
    let shell = |t: &PodTemplate| -> Vec<Vec3> {
        t.spheres
            .iter()
            .filter(|s| s.part == 0)
            .map(|s| s.position)
            .collect()
    };
    let kernel = |t: &PodTemplate| -> Vec<Vec3> {
        t.spheres
            .iter()
            .filter(|s| s.part > 0)
            .map(|s| s.position)
            .collect()
    };
    assert_eq!(shell(a), shell(&c), "the shell does not depend on the seed");
    assert_ne!(kernel(a), kernel(&c), "the kernel packing does");
}

#[test]
fn summary_counts_and_mass() {
    let t = template();
    let s = t.summary();
    let p = params();
    assert_eq!(s.spheres(), t.spheres.len());
    assert_eq!(s.bonds(), t.bonds.len());
    assert_eq!(s.kernel_spheres.len(), 2);
    assert_eq!(s.suture_bonds, t.bonds.iter().filter(|b| b.suture).count());
    let vol = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let shell_mass = s.shell_spheres as f64 * vol(p.shell.sphere_radius) * 1400.0;
    let kernel_mass =
        s.kernel_spheres.iter().sum::<usize>() as f64 * vol(p.kernels.sphere_radius) * 1030.0;
    assert!((s.shell_mass / shell_mass - 1.0).abs() < 1e-12);
    assert!((s.kernel_mass / kernel_mass - 1.0).abs() < 1e-12);
    assert!((s.mass - shell_mass - kernel_mass).abs() < 1e-15);
    // The pod is symmetric, the packings nearly so: centre of mass within 0.1 mm of the origin.
    assert!(s.centre_of_mass.norm() < 1e-4, "{:?}", s.centre_of_mass);
    // Mass of the order of a real pod (envelope volume × the paper's pod density 499.6 kg/m³,
    // within a factor 1.5).
    let real = shape().volume() * 499.6;
    assert!(
        s.mass > real / 1.5 && s.mass < real * 1.5,
        "{} vs {}",
        s.mass,
        real
    );
}

#[test]
fn instances_rotate_translate_and_scale_positions_only() {
    let t = template();
    let id = t.instance(UnitQuaternion::identity(), Vec3::zeros(), Vec3::repeat(1.0));
    assert_eq!(id, t.spheres);
    let rot = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
    let shift = Vec3::new(0.1, -0.2, 0.3);
    let placed = t.instance(rot, shift, Vec3::repeat(1.0));
    for b in t.bonds.iter().step_by(97) {
        let d0 = (t.spheres[b.i as usize].position - t.spheres[b.j as usize].position).norm();
        let d1 = (placed[b.i as usize].position - placed[b.j as usize].position).norm();
        assert!((d0 - d1).abs() < 1e-15);
    }
    // Scaled to a drawn size: positions scale per axis (before rotation), radii stay.
    let dims = arachis::pod::PodDims {
        length: 19.5e-3,
        width: 12.0e-3,
        thickness: 14.8e-3,
    };
    let scale = t.scale_to(&dims);
    assert!((scale.x - 19.5 / 18.75).abs() < 1e-12);
    let scaled = t.instance(rot, shift, scale);
    for (a, b) in t.spheres.iter().zip(&scaled).step_by(53) {
        let want = rot * a.position.component_mul(&scale) + shift;
        assert!((b.position - want).norm() < 1e-15);
        assert_eq!((b.radius, b.layer, b.part), (a.radius, a.layer, a.part));
    }
    let inst = t.instance(UnitQuaternion::identity(), Vec3::zeros(), scale);
    let world = Aabb::of_spheres(inst.iter().map(|s| (&s.position, s.radius))).unwrap();
    let d = 2.0 * params().shell.sphere_radius;
    assert!((world.extents().x - dims.length).abs() < 1.5 * d);
}

#[test]
fn layer_helpers_agree_with_the_distance() {
    let shape = shape();
    let layer = ShellLayer::new(&params().shell).unwrap();
    let lobe = shape.lobe_centres().unwrap()[0];
    assert!(layer.inside_inner(&shape, &lobe));
    assert!(!layer.in_layer(&shape, &lobe));
    let top = Vec3::new(lobe.x, 0.0, 0.5 * params().shape.thickness - 0.5e-3);
    assert!(layer.in_layer(&shape, &top) && !layer.inside_inner(&shape, &top));
    assert!(shape.inside_outer(&top));
    assert!(!shape.inside_outer(&Vec3::new(0.0, 0.0, 0.5 * params().shape.thickness)));
}
