//! Helpers shared by the integration tests: small hand-built simulations.
#![allow(dead_code)] // each test binary uses its own subset

use arachis::boundary::{Body, Surface};
use arachis::model::{Interaction, InteractionTable, Material, RollingModel};
use arachis::particles::{Particles, Sphere};
use arachis::solver::Simulation;
use arachis::walls::HalfSpace;
use arachis::Vec3;

/// A glass-like material: ρ 2500 kg/m³, E ≈ 10 MPa (soft, so contacts last many steps).
pub fn soft_material(name: &str) -> Material {
    Material {
        name: name.into(),
        density: 2500.0,
        shear_modulus: 1.0e7 / 2.6,
        poisson: 0.3,
    }
}

pub fn interaction(e: f64, mu: f64, mu_r: f64, rolling: RollingModel) -> Interaction {
    Interaction {
        materials: ("a".into(), "a".into()),
        restitution: e,
        friction: mu,
        rolling_friction: mu_r,
        rolling,
        bond: None,
    }
}

/// One material (index 0) interacting with itself (also as the wall material).
pub fn one_material_table(it: &Interaction) -> (Vec<Material>, InteractionTable) {
    let mats = vec![soft_material("a")];
    let table = InteractionTable::new(&mats, &[((0, 0), it)]);
    (mats, table)
}

pub fn floor(z: f64) -> Body {
    Body {
        name: "floor".into(),
        material: 0,
        surface: Surface::Planes(vec![HalfSpace {
            point: Vec3::new(0.0, 0.0, z),
            normal: Vec3::z(),
            velocity: Vec3::zeros(),
        }]),
        reference: Vec3::zeros(),
        velocity: Vec3::zeros(),
        omega: Vec3::zeros(),
    }
}

pub fn particles(spheres: &[Sphere], mats: &[Material]) -> Particles {
    let mut p = Particles::default();
    for s in spheres {
        p.push(s, mats[s.material as usize].density);
    }
    p
}

/// A simulation without gravity unless given.
pub fn sim(
    spheres: &[Sphere],
    it: &Interaction,
    bodies: Vec<Body>,
    gravity: Vec3,
    dt: f64,
) -> Simulation {
    let (mats, table) = one_material_table(it);
    let p = particles(spheres, &mats);
    Simulation::new(mats, table, p, bodies, gravity, dt, None)
}

/// Writes `text` to a scenario file in a fresh temporary directory and prepares it.
pub fn prepare_scenario(text: &str) -> (tempfile::TempDir, arachis::scenario::Prepared) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scenario.ron");
    std::fs::write(&path, text).unwrap();
    let (sc, doc) = arachis::scenario::Scenario::load(&path, &[]).unwrap();
    let prep = sc.prepare(&doc).unwrap();
    (dir, prep)
}

/// Runs `f` on a thread pool of `threads` threads.
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}
