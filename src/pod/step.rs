//! The time step a run of pods needs: the Rayleigh limit of their spheres and the bond limit
//! of their bonds, each at its fraction, for one template.

use super::PodTemplate;
use crate::bonds::creation::new_bond;
use crate::bonds::limits::bond_limit;
use crate::particles::{Layer, Particles, Sphere};
use crate::scenario::MaterialSet;
use crate::solver::timestep::{rayleigh_limit, DEFAULT_RAYLEIGH_FRACTION};

/// The step (s) for pods like `template`: the smaller of 20 % of the Rayleigh limit and
/// `bond_fraction` of the bond limit, with the (coarse-grained) `materials`.
pub fn pod_step(
    template: &PodTemplate,
    materials: &MaterialSet,
    shell: u16,
    kernel: u16,
    bond_fraction: f64,
) -> f64 {
    let mut p = Particles::default();
    for s in &template.spheres {
        let m = if s.layer == Layer::Shell {
            shell
        } else {
            kernel
        };
        let mut sp = Sphere::new(s.position, s.radius, m);
        sp.layer = s.layer;
        p.push(&sp, materials.materials[m as usize].density);
    }
    let table = materials.table();
    let bonds: Vec<_> = template
        .bonds
        .iter()
        .filter_map(|b| {
            new_bond(
                &p,
                &table,
                b.i as usize,
                b.j as usize,
                1.0,
                b.strength_factor,
            )
        })
        .collect();
    let r = rayleigh_limit(&p, &materials.materials)
        .map_or(f64::INFINITY, |l| DEFAULT_RAYLEIGH_FRACTION * l.step);
    let b = bond_limit(&bonds, &p, &materials.materials)
        .map_or(f64::INFINITY, |l| bond_fraction * l.step);
    r.min(b)
}
