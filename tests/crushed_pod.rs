//! A sheller pod (a sheet of 0.8 mm shell spheres, 0.8 mm kernel spheres, its calibrated
//! bonds) crushed between two plates to 13 %
//! of its thickness at 1 m/s, past the failure of its kernels: the run goes to the end
//! with no guard trip under the step control, and the energy in the pod never exceeds the work
//! the plate has done on it.
//!
//! Energy: the kinetic energy (translation and rotation), the Hertz normal elastic energy of
//! every contact, the elastic energy of the intact bonds and the gravitational potential,
//! against their start; the plate's work is Σ F·v Δt of the upper plate. Tangential springs and bonds that broke carry
//! energy the count leaves out, so the bound only tightens. Tolerance: 2 % of the work (the
//! step's own error on a crush this violent).

use arachis::experiments::compression::{build, CompressionSpec};
use arachis::experiments::compression_config::CompressionConfig;
use arachis::guards::{check, GuardSpec};
use arachis::io::document::Override;
use arachis::particles::Layer;
use arachis::solver::simulation::StepControl;
use arachis::solver::Simulation;
use std::path::Path;

fn energy(sim: &Simulation) -> f64 {
    sim.particles.kinetic_energy()
        + sim.particles.rotational_energy()
        + sim.contact_energy()
        + sim.bonds.energy()
        + sim.potential_energy()
}

#[test]
fn a_pod_crushed_past_kernel_failure_runs_to_the_end_within_the_work_done_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = format!(
        r#"Compression(
    materials: "{}",
    pod: (
        shape: (length: 0.01875, width: 0.01254, thickness: 0.01444),
        shell: (sphere_radius: 0.0008, form: Sheet),
        kernels: (sphere_radius: 0.0008),
    ),
    test: (plate_speed: 1.0, max_displacement: 0.0125, drop_fraction: 0.3,
           initial_gap: 0.00002, bond_step_fraction: 0.2, records_per_mm: 100.0),
    snapshots: 0,
)"#,
        root.join("materials/peanut_calibrated_sheet_0.8mm.ron")
            .display()
    );
    let path = dir.path().join("crush.ron");
    std::fs::write(&path, text).unwrap();
    // The kernel bonds' strengths (the middle of the paper's screening range, 40.4 MPa) hold
    // through a crush to 13 % of the thickness: the whole kernels are pushed out sideways.
    // At a hundredth of them the kernels fail under the plates, which is the state this test
    // is about.
    let ov: Vec<Override> = [
        "materials.interactions[kernel,kernel].bond.normal_strength=4.04e5",
        "materials.interactions[kernel,kernel].bond.shear_strength=4.04e5",
    ]
    .iter()
    .map(|s| Override::parse(s).unwrap())
    .collect();
    let (c, doc) = CompressionConfig::load(&path, &ov).unwrap();
    let prep = c.prepare(&doc, &ov).unwrap();
    let spec: CompressionSpec = prep.config.test.clone();
    let (mut sim, _, _) = build(&prep.pod, &prep.materials, &spec).unwrap();
    sim.step_control = Some(StepControl {
        fraction: 0.8,
        every: 10,
    });
    // The sheller's guards.
    let guards = GuardSpec {
        max_speed: 100.0,
        max_overlap: 2.0,
    };
    let kernel_bonds = |sim: &Simulation, broken: bool| {
        sim.bonds
            .list
            .iter()
            .filter(|b| sim.particles.layer[b.i as usize] == Layer::Kernel)
            .filter(|b| !broken || !b.is_intact())
            .count()
    };
    let kernel_bonds_total = kernel_bonds(&sim, false);
    sim.step_forces_only();
    let e0 = energy(&sim);
    let end = (spec.initial_gap + spec.max_displacement) / spec.plate_speed;
    let mut work = 0.0;
    let mut worst_excess: f64 = f64::NEG_INFINITY;
    while sim.time < end {
        // The work over the step: the plate's load at the step's start times its travel.
        let f = sim.body_loads()[1].force.z;
        sim.step();
        work += f * spec.plate_speed * sim.dt;
        if let Some(trip) = check(&sim, &guards) {
            panic!("guard tripped at t = {:.4e} s: {}", sim.time, trip.reason);
        }
        if sim.steps % 50 == 0 {
            let excess = energy(&sim) - e0 - work;
            worst_excess = worst_excess.max(excess / work.max(1e-12));
            assert!(
                excess <= 0.02 * work + 1e-9,
                "t = {:.4e} s: pod energy rose {:.4e} J, plate work {:.4e} J",
                sim.time,
                energy(&sim) - e0,
                work
            );
        }
    }
    let broken_kernel = kernel_bonds(&sim, true);
    assert!(
        broken_kernel as f64 > 0.2 * kernel_bonds_total as f64,
        "crushed past kernel failure: {broken_kernel} of {kernel_bonds_total} kernel bonds broke"
    );
    println!(
        "work {work:.4e} J, energy rise at most {worst_excess:+.3} of the work; {} of {} steps \
         split, at most {} sub-steps; kernel bonds broken {broken_kernel} of {kernel_bonds_total}",
        sim.shortened.steps, sim.steps, sim.shortened.most
    );
}
