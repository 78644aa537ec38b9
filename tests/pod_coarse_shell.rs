//! The shell at coarse sphere radii is a sheet without pimples: the plates of a compression
//! test (or a drum's bar) meet the sheet, not a lone sphere standing on it. Before the fix, the
//! lattice left one sphere (0.4 mm) or two (0.8 mm) on the pod's top and bottom, a plane
//! spacing proud of the rest and held by 4 bonds.

use arachis::particles::Layer;
use arachis::pod::{PodParams, PodTemplate};
use arachis::Vec3;

/// For each of the six axis directions: the outermost shell sphere, and the height (m) along
/// that direction of its highest bonded neighbour below or beside it, relative to it.
fn outermost_drops(t: &PodTemplate) -> Vec<(usize, f64, f64)> {
    let shell: Vec<usize> = (0..t.spheres.len())
        .filter(|&i| t.spheres[i].layer == Layer::Shell)
        .collect();
    let mut out = Vec::new();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut dir = Vec3::zeros();
            dir[axis] = sign;
            let height = |i: usize| t.spheres[i].position.dot(&dir);
            let top = *shell
                .iter()
                .max_by(|&&a, &&b| height(a).total_cmp(&height(b)))
                .unwrap();
            let best = t
                .bonds
                .iter()
                .filter_map(|b| {
                    let (i, j) = (b.i as usize, b.j as usize);
                    (i == top).then_some(j).or((j == top).then_some(i))
                })
                .map(|n| height(n) - height(top))
                .fold(f64::NEG_INFINITY, f64::max);
            out.push((axis, sign, best));
        }
    }
    out
}

#[test]
fn the_outermost_shell_sphere_has_a_neighbour_beside_it_at_every_radius() {
    // The lattice as placed along the pod's axes, and turned (as the resolution study turns it).
    let cases = [0.25, 0.4, 0.5, 0.6, 0.8]
        .map(|r| (r, [0.0; 3]))
        .into_iter()
        .chain([(0.4, [20.0, -35.0, 50.0]), (0.8, [-108.8, 48.1, 67.0])]);
    for (r_mm, rotation) in cases {
        let mut params = PodParams::default();
        params.shell.sphere_radius = r_mm * 1e-3;
        params.shell.lattice_rotation = rotation;
        params.kernels.sphere_radius = 0.5e-3;
        let t = PodTemplate::build(&params, 1).unwrap();
        let plane = 2.0 * params.shell.sphere_radius / std::f64::consts::SQRT_2;
        // A pimple's neighbours all lie a plane spacing (r√2 or more) lower; a sheet
        // sphere's beside it, lower only by the surface's curvature over one spacing when
        // the cube axes are the pod's, and by up to a terrace step (0.85 r measured over 16
        // orientations) when the lattice is turned.
        let limit = if rotation == [0.0; 3] {
            0.5 * plane
        } else {
            params.shell.sphere_radius
        };
        for (axis, sign, drop) in outermost_drops(&t) {
            assert!(
                drop > -limit,
                "r = {r_mm} mm, lattice {rotation:?}, axis {axis} {sign:+}: the outermost \
                 sphere's nearest neighbour is {:.3} mm lower (limit {:.3} mm)",
                -drop * 1e3,
                limit * 1e3
            );
        }
    }
}

/// The coarse sheet pod against the drawn pod and the paper-resolution pod (issue 21): its
/// spheres' envelope within 3 % of the drawn extents in each dimension, and, with the
/// coarse-graining rule's densities, its mass within 5 % of the 0.2 mm pod's, over lattice
/// orientations. No sphere overlaps another at creation; the bonds join the first ring of
/// neighbours only (4 to 7 each), and the shell is one piece.
#[test]
fn the_coarse_sheet_pod_has_the_drawn_size_and_the_reference_mass() {
    use arachis::pod::{CoarseGraining, ShellForm};
    let drawn = [18.75e-3, 12.54e-3, 14.44e-3];
    let mut reference = PodParams::default();
    reference.shape.length = drawn[0];
    reference.shape.width = drawn[1];
    reference.shape.thickness = drawn[2];
    let reference_mass = PodTemplate::build(&reference, 1).unwrap().summary().mass;
    for rotation in [[0.0; 3], [20.0, -35.0, 50.0], [-108.8, 48.1, 67.0]] {
        let mut params = reference;
        params.shell.form = ShellForm::Sheet;
        params.shell.sphere_radius = 0.8e-3;
        params.shell.lattice_rotation = rotation;
        params.kernels.sphere_radius = 0.8e-3;
        let t = PodTemplate::build(&params, 1).unwrap();
        let s = t.summary();
        let ext = s.bounds.extents();
        for k in 0..3 {
            let err = ext[k] / drawn[k] - 1.0;
            println!(
                "{rotation:?} axis {k}: {:.3} mm ({:+.2} %)",
                ext[k] * 1e3,
                100.0 * err
            );
            assert!(
                err.abs() <= 0.03,
                "axis {k}: envelope {:+.2} % off",
                100.0 * err
            );
        }
        let f = CoarseGraining::default().factors(&params, &t, 1).unwrap();
        let mass = s.shell_mass * f.shell_density + s.kernel_mass * f.kernel_density;
        println!(
            "{rotation:?}: {} shell + {:?} kernel spheres, {} shell bonds; mass {:.4} g \
             (reference {:.4} g), kernel density ×{:.3}",
            s.shell_spheres,
            s.kernel_spheres,
            s.shell_bonds,
            mass * 1e3,
            reference_mass * 1e3,
            f.kernel_density
        );
        assert!((mass / reference_mass - 1.0).abs() <= 0.05);
        let shell: Vec<usize> = (0..t.spheres.len())
            .filter(|&i| t.spheres[i].layer == Layer::Shell)
            .collect();
        let r = params.shell.sphere_radius;
        for (a, &i) in shell.iter().enumerate() {
            for &j in &shell[a + 1..] {
                let d = (t.spheres[i].position - t.spheres[j].position).norm();
                assert!(
                    d >= 2.0 * r * (1.0 - 1e-6),
                    "spheres {i} and {j} overlap: {d:e}"
                );
            }
        }
        let mut degree = vec![0usize; t.spheres.len()];
        for b in &t.bonds {
            if t.spheres[b.i as usize].layer == Layer::Shell {
                degree[b.i as usize] += 1;
                degree[b.j as usize] += 1;
            }
        }
        let (lo, hi) = shell
            .iter()
            .map(|&i| degree[i])
            .fold((usize::MAX, 0), |(a, b), d| (a.min(d), b.max(d)));
        println!("{rotation:?}: bonds per shell sphere {lo} to {hi}");
        assert!(lo >= 4 && hi <= 7, "bonds per sheet sphere {lo} to {hi}");
    }
}

/// The coarse-graining factors a run takes from its first pod, of a drawn size, give every pod
/// of the feed the mass of the paper-resolution pod of its own size, within 5 %: the factors
/// compare the first pod with the reference of that pod's size, not of the nominal one (seed 2's
/// first pod is about 14 % larger than the nominal pod by volume).
#[test]
fn coarse_grained_pods_of_drawn_sizes_weigh_what_their_reference_pods_weigh() {
    use arachis::pod::{CoarseGraining, FeedSpec, PodFactory, ShellForm};
    let mut params = PodParams::default();
    params.shell.form = ShellForm::Sheet;
    params.shell.sphere_radius = 0.8e-3;
    params.kernels.sphere_radius = 0.8e-3;
    let spec = FeedSpec {
        count: 3,
        min: arachis::Vec3::zeros(),
        max: arachis::Vec3::repeat(0.1),
        start: 0.0,
        interval: 1.0,
        per_insertion: 3,
        velocity: arachis::Vec3::zeros(),
        sizes: Default::default(),
        seed: 2,
    };
    let factory = PodFactory::new(spec, &params, 0, 1).unwrap();
    let t0 = &factory.templates()[0];
    let f = CoarseGraining::default().factors(&params, t0, 2).unwrap();
    for t in factory.templates() {
        let reference = PodParams::default().sized(&t.dims);
        let reference_mass = PodTemplate::build(&reference, 2).unwrap().summary().mass;
        let s = t.summary();
        let mass = s.shell_mass * f.shell_density + s.kernel_mass * f.kernel_density;
        println!(
            "{:.2} × {:.2} × {:.2} mm: {:.4} g against {:.4} g",
            t.dims.length * 1e3,
            t.dims.width * 1e3,
            t.dims.thickness * 1e3,
            mass * 1e3,
            reference_mass * 1e3
        );
        assert!(
            (mass / reference_mass - 1.0).abs() <= 0.05,
            "{mass} kg against {reference_mass} kg"
        );
    }
}

/// With `keep_rolling_torque`, the rule scales each rolling friction coefficient by the ratio
/// of the pair's effective radius at the reference to its own (r₀/r for shell pairs and shell
/// on steel, r_k₀/r_k for kernels, the harmonic radii for shell on kernel), so μr·R* — the
/// rolling torque's limit per unit normal force — is the reference's; off (the default), the
/// coefficients are the file's. Sliding friction, restitution and bonds are left alone.
#[test]
fn the_rolling_torque_rule_keeps_the_reference_spheres_lever() {
    use arachis::pod::{CoarseGraining, ShellForm};
    use arachis::scenario::MaterialSet;
    use std::path::Path;
    let mut params = PodParams::default();
    params.shell.form = ShellForm::Sheet;
    params.shell.sphere_radius = 1.0e-3;
    params.kernels.sphere_radius = 0.8e-3;
    let t = PodTemplate::build(&params, 1).unwrap();
    let rule = CoarseGraining {
        keep_rolling_torque: true,
        ..CoarseGraining::default()
    };
    let f = rule.factors(&params, &t, 1).unwrap();
    let (r0, rk0) = (rule.reference_shell_radius, rule.reference_kernel_radius);
    let star = |a: f64, b: f64| a * b / (a + b);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(f.shell_rolling, r0 / 1.0e-3), "{}", f.shell_rolling);
    assert!(close(f.kernel_rolling, rk0 / 0.8e-3));
    assert!(close(
        f.shell_kernel_rolling,
        star(r0, rk0) / star(1.0e-3, 0.8e-3)
    ));
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("materials/peanut.ron");
    let (given, _) = MaterialSet::load(&file, &[]).unwrap();
    let mut scaled = given.clone();
    f.apply(&mut scaled, "shell", "kernel");
    for (a, b) in given.interactions.iter().zip(&scaled.interactions) {
        let factor = match (a.materials.0.as_str(), a.materials.1.as_str()) {
            ("shell", "kernel") | ("kernel", "shell") => f.shell_kernel_rolling,
            ("shell", _) | (_, "shell") => f.shell_rolling,
            ("kernel", _) | (_, "kernel") => f.kernel_rolling,
            _ => 1.0,
        };
        assert!(
            close(b.rolling_friction, a.rolling_friction * factor),
            "{:?}",
            a.materials
        );
        assert_eq!((a.friction, a.restitution), (b.friction, b.restitution));
    }
    let off = CoarseGraining::default().factors(&params, &t, 1).unwrap();
    assert_eq!(
        (
            off.shell_rolling,
            off.kernel_rolling,
            off.shell_kernel_rolling
        ),
        (1.0, 1.0, 1.0)
    );
}
