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
