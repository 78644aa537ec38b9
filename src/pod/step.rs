//! The time step a run of pods needs: the Rayleigh limit of their spheres and the bond limit
//! of their bonds, each at its fraction, for one template; and a pod's critical step at rest
//! over every stiff mode.

use super::PodTemplate;
use crate::bonds::creation::new_bond;
use crate::bonds::limits::bond_limit;
use crate::bonds::NewBond;
use crate::particles::{Layer, Particles, Sphere};
use crate::scenario::MaterialSet;
use crate::solver::stability::critical_step;
use crate::solver::timestep::{rayleigh_limit, DEFAULT_RAYLEIGH_FRACTION};
use crate::solver::Simulation;
use crate::Vec3;

/// The step (s) for pods like `template`: the smaller of 20 % of the Rayleigh limit and
/// `bond_fraction` of the bond limit, with the (coarse-grained) `materials`.
pub fn pod_step(
    template: &PodTemplate,
    materials: &MaterialSet,
    shell: u16,
    kernel: u16,
    bond_fraction: f64,
) -> f64 {
    let (p, bonds) = pod_at_rest(template, materials, shell, kernel);
    let r = rayleigh_limit(&p, &materials.materials)
        .map_or(f64::INFINITY, |l| DEFAULT_RAYLEIGH_FRACTION * l.step);
    let b = bond_limit(&bonds, &p, &materials.materials)
        .map_or(f64::INFINITY, |l| bond_fraction * l.step);
    r.min(b)
}

/// The critical step (s) of one pod like `template` at rest, alone, over every stiff mode of
/// its bonds and internal contacts (see [`crate::solver::stability`]).
pub fn pod_critical_step(
    template: &PodTemplate,
    materials: &MaterialSet,
    shell: u16,
    kernel: u16,
) -> Option<f64> {
    let (p, bonds) = pod_at_rest(template, materials, shell, kernel);
    let mut sim = Simulation::new(
        materials.materials.clone(),
        materials.table(),
        p,
        Vec::new(),
        Vec3::zeros(),
        1.0,
        None,
    );
    sim.bonds.extend(bonds);
    sim.step_forces_only();
    critical_step(&sim, None).map(|c| c.step)
}

/// The spheres and bonds of one pod like `template`, in the template's frame.
fn pod_at_rest(
    template: &PodTemplate,
    materials: &MaterialSet,
    shell: u16,
    kernel: u16,
) -> (Particles, Vec<NewBond>) {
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
    (p, bonds)
}
