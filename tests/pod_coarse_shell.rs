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
    for r_mm in [0.25, 0.4, 0.5, 0.6, 0.8] {
        let mut params = PodParams::default();
        params.shell.sphere_radius = r_mm * 1e-3;
        params.kernels.sphere_radius = 0.5e-3;
        let t = PodTemplate::build(&params, 1).unwrap();
        let plane = 2.0 * params.shell.sphere_radius / std::f64::consts::SQRT_2;
        for (axis, sign, drop) in outermost_drops(&t) {
            // A pimple's neighbours all lie a plane spacing lower; a sheet sphere's beside it
            // (lower only by the surface's curvature over one spacing).
            assert!(
                drop > -0.5 * plane,
                "r = {r_mm} mm, axis {axis} {sign:+}: the outermost sphere's nearest \
                 neighbour is {:.3} mm lower (plane spacing {:.3} mm)",
                -drop * 1e3,
                plane * 1e3
            );
        }
    }
}
