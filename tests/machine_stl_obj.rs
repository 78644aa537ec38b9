//! The same mesh as ASCII STL, binary STL and OBJ gives bitwise the same run, through the
//! whole path a user takes: scenario file → machine file → mesh file.

mod machine_common;
use arachis::io::document::Override;
use arachis::scenario::Scenario;
use arachis::Vec3;
use machine_common::drum;
use std::fmt::Write as _;
use std::path::Path;

/// The drum's triangles as single-precision corners (what CAD files hold).
fn corners() -> Vec<[[f32; 3]; 3]> {
    drum(0.03, 0.02, 24)
        .iter()
        .map(|t| t.map(|v| [v.x as f32, v.y as f32, v.z as f32]))
        .collect()
}

fn write_ascii_stl(path: &Path) {
    let mut s = String::from("solid drum\n");
    for t in corners() {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for v in t {
            let _ = writeln!(s, "   vertex {} {} {}", v[0], v[1], v[2]);
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s.push_str("endsolid drum\n");
    std::fs::write(path, s).unwrap();
}

fn write_binary_stl(path: &Path) {
    let tris: Vec<stl_io::Triangle> = corners()
        .into_iter()
        .map(|t| stl_io::Triangle {
            normal: stl_io::Normal::new([0.0, 0.0, 0.0]),
            vertices: t.map(stl_io::Vertex::new),
        })
        .collect();
    let mut f = std::fs::File::create(path).unwrap();
    stl_io::write_stl(&mut f, tris.iter()).unwrap();
}

fn write_obj(path: &Path) {
    // Unique vertices in first-occurrence order, faces in file order.
    let mut verts: Vec<[f32; 3]> = Vec::new();
    let mut faces = Vec::new();
    for t in corners() {
        let ids = t.map(|v| match verts.iter().position(|w| *w == v) {
            Some(k) => k + 1,
            None => {
                verts.push(v);
                verts.len()
            }
        });
        faces.push(ids);
    }
    let mut s = String::from("# drum\no drum\n");
    for v in &verts {
        let _ = writeln!(s, "v {} {} {}", v[0], v[1], v[2]);
    }
    for f in &faces {
        let _ = writeln!(s, "f {} {} {}", f[0], f[1], f[2]);
    }
    std::fs::write(path, s).unwrap();
}

const SCENARIO: &str = r#"Scenario(
    materials: [(name: "glass", density: 2500.0, shear_modulus: 3.846e6, poisson: 0.3)],
    interactions: [(materials: ("glass", "glass"), restitution: 0.5, friction: 0.5)],
    particles: [
        Lattice(
            material: "glass",
            region: Cylinder(base: (0, 0.002, 0), axis: (0, 1, 0), radius: 0.026, length: 0.016),
            spacing: 0.0032,
            radius: Fixed(0.0015),
        ),
    ],
    machine: "machine.ron",
    step: 1e-5,
    duration: 0.03,
)"#;

fn machine(mesh: &str) -> String {
    format!(
        r#"Machine(
    parts: [(
        name: "drum",
        mesh: "{mesh}",
        material: "glass",
        drive: Rotation(rpm: 60.0, axis: (0, 1, 0), start: 0.002),
    )],
)"#
    )
}

/// Final positions, velocities and the drum's load after 3000 steps, as bits.
fn run(dir: &Path, mesh: &str) -> (Vec<[u64; 6]>, [u64; 6]) {
    std::fs::write(dir.join("scenario.ron"), SCENARIO).unwrap();
    std::fs::write(dir.join("machine.ron"), machine(mesh)).unwrap();
    let (s, doc) = Scenario::load(&dir.join("scenario.ron"), &[] as &[Override]).unwrap();
    let mut prep = s.prepare(&doc).unwrap();
    assert!(prep.sim.particles.len() > 100);
    prep.sim.run_steps(3000);
    let bits = |a: &Vec3, b: &Vec3| [a.x, a.y, a.z, b.x, b.y, b.z].map(f64::to_bits);
    let p = &prep.sim.particles;
    let l = prep.sim.body_loads()[0];
    (
        p.position
            .iter()
            .zip(&p.velocity)
            .map(|(x, v)| bits(x, v))
            .collect(),
        bits(&l.force, &l.torque),
    )
}

#[test]
fn stl_ascii_stl_binary_and_obj_give_bitwise_the_same_run() {
    // Tolerance: none — every position, velocity and the drum's force and torque bit for bit.
    let dir = tempfile::tempdir().unwrap();
    write_ascii_stl(&dir.path().join("drum_ascii.stl"));
    write_binary_stl(&dir.path().join("drum_binary.stl"));
    write_obj(&dir.path().join("drum.obj"));
    let a = run(dir.path(), "drum_ascii.stl");
    let b = run(dir.path(), "drum_binary.stl");
    let c = run(dir.path(), "drum.obj");
    assert!(a.1.iter().any(|&x| x != 0), "the drum must carry a load");
    assert!(a == b, "ASCII and binary STL differ");
    assert!(a == c, "STL and OBJ differ");
}
