//! Sphere–mesh contact de-duplication: a concave three-face corner gives exactly three
//! contacts; a sphere moved across the shared edge of two coplanar triangles, or across a
//! vertex shared by a fan of triangles, feels one contact and no jump in normal force.

mod machine_common;
use arachis::boundary::Surface;
use arachis::geometry::{Feature, MeshSurface, Side};
use arachis::machine::Drive;
use arachis::particles::Sphere;
use arachis::Vec3;
use machine_common::*;

/// Three faces x = 0, y = 0, z = 0 of side `l`, each 2 × 2 quads (internal edges and
/// vertices on every face, welded along the corner's edges).
fn corner(l: f64) -> Vec<[Vec3; 3]> {
    let face = |map: &dyn Fn(f64, f64) -> Vec3| {
        let h = l / 2.0;
        let mut t = Vec::new();
        for i in 0..2 {
            for j in 0..2 {
                let p = |a: usize, b: usize| map(a as f64 * h, b as f64 * h);
                t.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
                t.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
            }
        }
        t
    };
    let mut t = face(&|a, b| Vec3::new(a, b, 0.0));
    t.extend(face(&|a, b| Vec3::new(0.0, a, b)));
    t.extend(face(&|a, b| Vec3::new(b, 0.0, a)));
    t
}

fn contacts(s: &MeshSurface, x: Vec3, r: f64) -> Vec<arachis::geometry::MeshContact> {
    let mut v = Vec::new();
    s.for_each_contact(&x, r, |c| v.push(c));
    v
}

#[test]
fn a_sphere_in_a_concave_three_face_corner_gets_exactly_three_contacts() {
    // Exactly three contacts, one per face, normals along the axes to 1e-12 and overlaps equal
    // to R − a to 1e-15 m; at a depth where the corner's edges (distance √2 a) and its vertex
    // (√3 a) are within reach too, so edge and vertex candidates must be dropped. Both with and
    // without the cell index, and whichever way the faces are wound.
    let r = 1e-3;
    let m = mesh(&corner(0.01));
    for a in [0.95 * r, 0.55 * r] {
        for indexed in [false, true] {
            let mut s = MeshSurface::new(&m, Side::Both);
            if indexed {
                s.build_index(r);
            }
            let c = contacts(&s, Vec3::new(a, a, a), r);
            assert_eq!(c.len(), 3, "a = {a}: {c:?}");
            let mut axes: Vec<usize> = c.iter().map(|k| k.normal.imax()).collect();
            axes.sort_unstable();
            assert_eq!(axes, vec![0, 1, 2]);
            for k in &c {
                assert!((k.normal.norm() - 1.0).abs() < 1e-12);
                assert!((k.normal.max() - 1.0).abs() < 1e-12, "{:?}", k.normal);
                assert!((k.overlap - (r - a)).abs() < 1e-15);
                assert!(matches!(k.feature, Feature::Face(_)));
            }
        }
    }
    // Reversed winding: the same three contacts.
    let flipped: Vec<[Vec3; 3]> = corner(0.01).iter().map(|t| [t[0], t[2], t[1]]).collect();
    let s = MeshSurface::new(&mesh(&flipped), Side::Both);
    assert_eq!(contacts(&s, Vec3::repeat(0.55 * r), r).len(), 3);
}

#[test]
fn convex_edges_and_vertices_give_one_contact() {
    // Outside a box corner (convex): beyond the vertex one vertex contact, beyond an edge one
    // edge contact, over a face near the edge one face contact.
    let r = 1e-3;
    let s = MeshSurface::new(&mesh(&corner(0.01)), Side::Both);
    let c = contacts(&s, Vec3::new(-0.5, -0.5, -0.5) * r, r);
    assert_eq!(c.len(), 1, "{c:?}");
    assert!(matches!(c[0].feature, Feature::Vertex(_)));
    let c = contacts(&s, Vec3::new(-0.5 * r, -0.5 * r, 0.004), r);
    assert_eq!(c.len(), 1, "{c:?}");
    assert!(matches!(c[0].feature, Feature::Edge(_)));
    let c = contacts(&s, Vec3::new(0.2 * r, -0.5 * r, 0.004), r);
    assert_eq!(c.len(), 1, "{c:?}");
    assert!(matches!(c[0].feature, Feature::Face(_)));
}

#[test]
fn a_large_sphere_on_a_fine_flat_mesh_gets_one_contact() {
    // A sphere much larger than the triangles of a flat grid reaches dozens of them (and many
    // of their edges and vertices): one contact, at the foot of the perpendicular, everywhere.
    let r = 5e-3;
    let s = MeshSurface::new(
        &mesh(&grid_plane(16, 0.02, &rotation(Vec3::x(), 0.0))),
        Side::Both,
    );
    for (x, y) in [
        (0.0, 0.0),
        (0.000625, 0.0),
        (0.0003, 0.0011),
        (0.00125, 0.00125),
    ] {
        let c = contacts(&s, Vec3::new(x, y, 0.9 * r), r);
        assert_eq!(c.len(), 1, "at ({x}, {y}): {c:?}");
        assert!((c[0].point - Vec3::new(x, y, 0.0)).norm() < 1e-15);
        assert!((c[0].overlap - 0.1 * r).abs() < 1e-15);
    }
}

#[test]
fn one_sided_parts_touch_from_the_front_only() {
    // A part declared `Front` (counter-clockwise normals up) is touched from above only;
    // `Back` from below only; `Both` from either side.
    let r = 1e-3;
    let m = mesh(&grid_plane(2, 0.01, &rotation(Vec3::x(), 0.0)));
    for (side, above, below) in [(Side::Both, 1, 1), (Side::Front, 1, 0), (Side::Back, 0, 1)] {
        let s = MeshSurface::new(&m, side);
        assert_eq!(
            contacts(&s, Vec3::new(0.001, 0.002, 0.5 * r), r).len(),
            above
        );
        assert_eq!(
            contacts(&s, Vec3::new(0.001, 0.002, -0.5 * r), r).len(),
            below
        );
    }
}

/// A fan whose closing vertex is recomputed at angle 2π instead of reusing the first one.
fn unwelded_fan(n: usize, radius: f64) -> Vec<[Vec3; 3]> {
    let p = |k: usize| {
        let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        Vec3::new(radius * a.cos(), radius * a.sin(), 0.0)
    };
    (0..n).map(|k| [Vec3::zeros(), p(k), p(k + 1)]).collect()
}

/// Moves a sphere of radius `r` at constant height (overlap `delta`) along `from → to` over
/// a fixed mesh through the full simulation (boundary pass, rapier placement), and returns
/// the normal force at every step and the number of contacts.
fn sweep(tris: &[[Vec3; 3]], r: f64, delta: f64, from: Vec3, to: Vec3) -> Vec<(f64, usize)> {
    let it = interaction(0.5, 0.5);
    let steps = 2000;
    let dt = 1e-6;
    let mut s = Sphere::new(from + Vec3::new(0.0, 0.0, r - delta), r, 0);
    s.velocity = (to - from) / (steps as f64 * dt);
    // Rolling without slip: ω × (−r ẑ) = −v.
    s.omega = Vec3::z().cross(&s.velocity) / r;
    let mut sim = machine_sim(
        &[s],
        &it,
        vec![part("plate", tris, Drive::Fixed)],
        Vec3::zeros(),
        dt,
    );
    sim.particles.fixity[0].translation = true;
    sim.particles.fixity[0].rotation = true;
    sim.step_forces_only();
    let mut out = Vec::new();
    for _ in 0..steps {
        sim.step();
        let l = sim.body_loads()[0];
        out.push((-l.force.z, l.contacts));
    }
    out
}

#[test]
fn crossing_a_shared_edge_or_a_shared_vertex_gives_no_jump_in_normal_force() {
    // Normal force within 1 % of Hertz's (4/3)E*√R δ^{3/2} at every step, and one contact,
    // while the sphere crosses the diagonal edge shared by two coplanar triangles, and while
    // it crosses the vertex shared by the eight triangles of a fan. (A doubled contact would
    // show as a 100 % jump.)
    let r: f64 = 1e-3;
    let delta: f64 = 1e-5;
    let hertz = 4.0 / 3.0 * e_star_wall() * r.sqrt() * delta.powf(1.5);
    let square = grid_plane(1, 0.02, &rotation(Vec3::z(), 0.0));
    let fan = disk(8, 0.01);
    for (name, tris, from, to) in [
        (
            "shared edge",
            square,
            Vec3::new(-0.004, 0.004, 0.0),
            Vec3::new(0.004, -0.004, 0.0),
        ),
        (
            "shared vertex",
            fan,
            Vec3::new(-0.004, -0.0013, 0.0),
            Vec3::new(0.004, 0.0013, 0.0),
        ),
        (
            // The seam of a fan whose last vertex is computed at 2π (not welded to the first:
            // sin 2π ≠ 0), as `mkdrum.py`'s drum has it: an edge 1e-18 m off the first face.
            "unwelded seam",
            unwelded_fan(8, 0.01),
            Vec3::new(0.001, -0.004, 0.0),
            Vec3::new(0.003, 0.004, 0.0),
        ),
    ] {
        let out = sweep(&tris, r, delta, from, to);
        for (k, (f, n)) in out.iter().enumerate() {
            assert_eq!(*n, 1, "{name}, step {k}: {n} contacts");
            assert!(
                (f / hertz - 1.0).abs() < 0.01,
                "{name}, step {k}: normal force {f} vs {hertz}"
            );
        }
    }
}

#[test]
fn the_boundary_pass_sees_the_three_corner_contacts() {
    // Through the simulation: a sphere pressed into the corner has three boundary contacts.
    let r = 1e-3;
    let a = 0.9 * r;
    let it = interaction(0.5, 0.5);
    let mut sim = machine_sim(
        &[Sphere::new(Vec3::repeat(a), r, 0)],
        &it,
        vec![part("corner", &corner(0.01), Drive::Fixed)],
        Vec3::zeros(),
        1e-6,
    );
    sim.step_forces_only();
    assert_eq!(sim.boundary_contacts(), 3);
    assert_eq!(sim.body_loads()[0].contacts, 3);
    // The reaction is symmetric: equal components along the three axes.
    let f = sim.body_loads()[0].force;
    assert!((f.x - f.y).abs() < 1e-12 * f.norm() && (f.y - f.z).abs() < 1e-12 * f.norm());
    assert!(matches!(sim.bodies[0].surface, Surface::Mesh(_)));
}
