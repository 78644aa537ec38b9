//! Helpers of the machine tests: generated meshes and simulations with a machine attached.
#![allow(dead_code)] // each test binary uses its own subset

use arachis::geometry::{mesh_from_triangles, Side, TriangleMesh};
use arachis::machine::{Drive, Machine, PartInput};
use arachis::model::{Interaction, InteractionTable, Material, RollingModel};
use arachis::particles::{Particles, Sphere};
use arachis::solver::Simulation;
use arachis::Vec3;
use nalgebra::{Rotation3, Unit};
use std::f64::consts::PI;

/// A glass-like material: ρ 2500 kg/m³, E = 10 MPa, ν = 0.3.
pub fn soft(name: &str) -> Material {
    Material {
        name: name.into(),
        density: 2500.0,
        shear_modulus: 1.0e7 / 2.6,
        poisson: 0.3,
    }
}

pub fn interaction(e: f64, mu: f64) -> Interaction {
    Interaction {
        materials: ("a".into(), "a".into()),
        restitution: e,
        friction: mu,
        rolling_friction: 0.0,
        rolling: RollingModel::ConstantTorque,
        bond: None,
    }
}

/// Welds triangles given by their corners.
pub fn mesh(tris: &[[Vec3; 3]]) -> TriangleMesh {
    mesh_from_triangles("generated", tris).unwrap().mesh
}

/// A square of side `size` centred at the origin in z = 0, `n` × `n` quads of two triangles
/// each, turned by `rot`.
pub fn grid_plane(n: usize, size: f64, rot: &Rotation3<f64>) -> Vec<[Vec3; 3]> {
    let h = size / n as f64;
    let p = |i: usize, j: usize| {
        rot * Vec3::new(-0.5 * size + i as f64 * h, -0.5 * size + j as f64 * h, 0.0)
    };
    let mut t = Vec::new();
    for i in 0..n {
        for j in 0..n {
            t.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
            t.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
        }
    }
    t
}

/// A disk of radius `radius` in z = 0 centred at the origin: a fan of `n` triangles.
/// (The closing vertex is the first one, so the fan is welded all round.)
pub fn disk(n: usize, radius: f64) -> Vec<[Vec3; 3]> {
    let p = |k: usize| {
        let a = 2.0 * PI * (k % n) as f64 / n as f64;
        Vec3::new(radius * a.cos(), radius * a.sin(), 0.0)
    };
    (0..n).map(|k| [Vec3::zeros(), p(k), p(k + 1)]).collect()
}

/// The closed drum of the LIGGGHTS anchor's `mkdrum.py`: radius `r`, length `l` along y from
/// y = 0, `n` segments, with end caps (welded all round, unlike `mkdrum.py`'s seam at 0).
pub fn drum(r: f64, l: f64, n: usize) -> Vec<[Vec3; 3]> {
    let p = |k: usize, y: f64| {
        let a = 2.0 * PI * (k % n) as f64 / n as f64;
        Vec3::new(r * a.cos(), y, r * a.sin())
    };
    let mut t = Vec::new();
    for i in 0..n {
        let (a, b, c, d) = (p(i, 0.0), p(i + 1, 0.0), p(i + 1, l), p(i, l));
        t.push([a, b, c]);
        t.push([a, c, d]);
        t.push([Vec3::zeros(), b, a]);
        t.push([Vec3::new(0.0, l, 0.0), d, c]);
    }
    t
}

/// Rotation by `angle` about `axis`.
pub fn rotation(axis: Vec3, angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle)
}

/// One material (index 0) meeting itself, for particles and parts alike.
pub fn table(it: &Interaction) -> (Vec<Material>, InteractionTable) {
    let mats = vec![soft("a")];
    let table = InteractionTable::new(&mats, &[((0, 0), it)]);
    (mats, table)
}

/// A part of material 0.
pub fn part(name: &str, tris: &[[Vec3; 3]], drive: Drive) -> PartInput {
    PartInput {
        name: name.into(),
        mesh: mesh(tris),
        material: 0,
        side: Side::Both,
        reference: None,
        drive,
    }
}

/// A simulation of `spheres` with a machine of `parts` (no walls).
pub fn machine_sim(
    spheres: &[Sphere],
    it: &Interaction,
    parts: Vec<PartInput>,
    gravity: Vec3,
    dt: f64,
) -> Simulation {
    let (mats, table) = table(it);
    let mut p = Particles::default();
    for s in spheres {
        p.push(s, mats[s.material as usize].density);
    }
    let mut sim = Simulation::new(mats, table, p, Vec::new(), gravity, dt, None);
    sim.attach_machine(Machine::new(parts, None));
    sim
}

/// E* of a sphere of the soft material against a wall of the same material.
pub fn e_star_wall() -> f64 {
    let m = soft("a");
    m.young() / (2.0 * (1.0 - m.poisson * m.poisson))
}

/// Hertz overlap carrying normal force `f` for a sphere of radius `r` on a wall.
pub fn hertz_overlap(f: f64, r: f64) -> f64 {
    (3.0 * f / (4.0 * e_star_wall() * r.sqrt())).powf(2.0 / 3.0)
}

/// Mass of a sphere of the soft material.
pub fn mass(r: f64) -> f64 {
    2500.0 * 4.0 / 3.0 * PI * r.powi(3)
}
