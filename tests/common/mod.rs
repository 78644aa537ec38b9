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

/// A bonded block of shell spheres thrown into a steel box over 300 loose spheres: series every
/// 2e-5 s, snapshots every 2e-4 s, a checkpoint every `steps_per_checkpoint` steps.
pub fn bonded_block_scenario(steps_per_checkpoint: u64, duration: f64) -> String {
    format!(
        r#"Scenario(
    materials: [
        (name: "shell", density: 1400.0, shear_modulus: 1.589e7, poisson: 0.35),
        (name: "steel", density: 7800.0, shear_modulus: 7.1e10, poisson: 0.3),
    ],
    interactions: [
        (materials: ("shell", "shell"), restitution: 0.38, friction: 0.42, rolling_friction: 0.1,
         bond: (normal_stiffness: 7.81e10, shear_stiffness: 9.0e8, normal_strength: 2.17e5,
                shear_strength: 2.25e5, scatter: (stiffness: 0.1, strength: 0.3))),
        (materials: ("shell", "steel"), restitution: 0.57, friction: 0.378),
    ],
    particles: [
        Block(material: "shell", corner: (0.002, 0.002, 0.003), counts: (6, 6, 6), radius: 0.0002,
              velocity: (0.3, 0, -6)),
        Random(material: "shell", region: Box(min: (0, 0, 0), max: (0.006, 0.006, 0.002)),
               count: 300, radius: Uniform(min: 0.00015, max: 0.00025), seed: 5),
    ],
    walls: [Box(name: "box", min: (0, 0, 0), max: (0.006, 0.006, 0.01), material: "steel")],
    duration: {duration},
    output: (series_every: 2e-5, snapshot_every: 2e-4),
    checkpoint: (every_steps: {steps_per_checkpoint}, every_minutes: None, keep: 2),
)"#
    )
}

/// Every output file of a run directory (series, bond records, snapshots, indices), by name.
pub fn outputs(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            (name, std::fs::read(e.path()).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// The two runs wrote the same files with the same bytes.
pub fn assert_same_outputs(a: &[(String, Vec<u8>)], b: &[(String, Vec<u8>)]) {
    let names_a: Vec<&String> = a.iter().map(|x| &x.0).collect();
    let names_b: Vec<&String> = b.iter().map(|x| &x.0).collect();
    assert_eq!(names_a, names_b, "different output files");
    for ((n, x), (_, y)) in a.iter().zip(b) {
        assert!(x == y, "{n} differs from the unbroken run");
    }
}

/// xorshift64*: a fixed sequence in [−1, 1).
pub struct Draw(pub u64);

impl Draw {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        u as f64 / (1u64 << 52) as f64 - 1.0
    }

    pub fn vector(&mut self, scale: f64) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next()) * scale
    }

    pub fn unit(&mut self) -> Vec3 {
        (self.vector(1.0) + Vec3::new(0.0, 0.0, 1e-3)).normalize()
    }
}
