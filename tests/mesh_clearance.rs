//! The mesh clearance that lets the boundary pass skip the mesh queries of particles far from
//! every part: its distance bound never exceeds the true distance and is that distance near
//! the part, a mesh's travel bounds how far any of its points has moved (and no more than a
//! turn moves its farthest vertex), and a paddle sweeping a resting charge finds every contact
//! that a full search finds.

mod machine_common;
use arachis::geometry::{MeshSurface, Side};
use arachis::machine::Drive;
use arachis::particles::Sphere;
use arachis::Vec3;
use machine_common::*;
use nalgebra::UnitQuaternion;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::PointQuery;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A point drawn uniformly in the box whose per-axis ranges are `ranges` (x, y, z drawn in that
/// order), m.
fn random_point(rng: &mut ChaCha8Rng, ranges: [std::ops::Range<f64>; 3]) -> Vec3 {
    let [x, y, z] = ranges.map(|r| rng.random_range(r));
    Vec3::new(x, y, z)
}

/// The LIGGGHTS-anchor-like drum (R = 50 mm, L = 40 mm, 32 segments) with its cell index for
/// spheres up to 1.5 mm.
fn indexed_drum() -> MeshSurface {
    let mut s = MeshSurface::new(&mesh(&drum(0.05, 0.04, 32)), Side::Both);
    s.build_index(1.5e-3);
    s
}

#[test]
fn the_distance_bound_never_exceeds_the_distance_to_the_mesh() {
    // 20 000 seeded points in a box 30 mm larger than the drum all round, the drum turned and
    // moved: the bound must not exceed parry's exact point–mesh distance (the mesh is at the
    // same pose) by more than 1e-15 m. It must also be useful: at least (d − m)/√3 − 3h for
    // points inside the drum's bounding box at d ≥ 10 mm from its surface (m = 1.5 mm margin,
    // h = 3 mm cells: the cell holding the point is at least (d − m)/(√3 h) − 2 cells from one
    // within the margin of a triangle), and at least the distance to the bounding box outside.
    let mut s = indexed_drum();
    let rot = UnitQuaternion::from_axis_angle(&Vec3::x_axis(), 0.3)
        * UnitQuaternion::from_axis_angle(&Vec3::y_axis(), 1.1);
    let shift = Vec3::new(0.2, -0.1, 0.05);
    s.set_pose(&rot, &shift);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (m, h) = (1.5e-3, 3e-3);
    let mut useful = 0;
    for _ in 0..20_000 {
        let local = random_point(&mut rng, [-0.08..0.08, -0.03..0.07, -0.08..0.08]);
        let world = rot * local + shift;
        let exact = s
            .trimesh()
            .distance_to_local_point(PVec::new(local.x, local.y, local.z), false);
        let bound = s.distance_lower_bound(&world);
        assert!(
            bound <= exact + 1e-15,
            "at {local:?}: bound {bound} > distance {exact}"
        );
        let outside = (Vec3::new(-0.05, 0.0, -0.05) - local)
            .sup(&(local - Vec3::new(0.05, 0.04, 0.05)))
            .sup(&Vec3::zeros())
            .norm();
        assert!(
            bound >= outside * (1.0 - 1e-6),
            "at {local:?}: bound {bound} < {outside}"
        );
        if outside == 0.0 && exact >= 0.01 {
            assert!(
                bound >= (exact - m) / 3f64.sqrt() - 3.0 * h,
                "at {local:?}: bound {bound} too loose for distance {exact}"
            );
            useful += 1;
        }
    }
    assert!(
        useful > 500,
        "only {useful} points inside, 10 mm or more away"
    );
}

#[test]
fn no_point_of_a_moving_mesh_moves_farther_than_its_travel() {
    // 200 seeded pose changes (turns up to 0.2 rad about random axes, shifts up to 5 mm): for
    // every pair of poses (i, j), each vertex moved at most travel(j) − travel(i) (+1e-15 m).
    let mut s = indexed_drum();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut rot = UnitQuaternion::identity();
    let mut shift = Vec3::zeros();
    let mut history = vec![(s.travel(), s.world_vertices())];
    for _ in 0..200 {
        let axis = nalgebra::Unit::new_normalize(random_point(
            &mut rng,
            [-1.0..1.0, -1.0..1.0, -1.0..1.0],
        ));
        rot = UnitQuaternion::from_axis_angle(&axis, rng.random_range(0.0..0.2)) * rot;
        shift += random_point(&mut rng, [-5e-3..5e-3, -5e-3..5e-3, -5e-3..5e-3]);
        s.set_pose(&rot, &shift);
        history.push((s.travel(), s.world_vertices()));
    }
    for (i, (ti, vi)) in history.iter().enumerate() {
        for (tj, vj) in &history[i + 1..] {
            let farthest = vi
                .iter()
                .zip(vj)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(
                farthest <= tj - ti + 1e-15,
                "moved {farthest} > travel {}",
                tj - ti
            );
        }
    }
}

#[test]
fn the_bounds_of_a_block_of_points_are_those_of_each_point_alone() {
    // 5 000 seeded points around the turned drum, each with its own reach from 0 to 20 mm
    // (so that some take the box's bound alone, some the cell index's, some the exact
    // distance), on the indexed drum and on one without an index: the batch of
    // `distance_lower_bounds_within` must give every point the bits of
    // `distance_lower_bound_within` (the 5 000 points span many blocks and a short last one).
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let rot = UnitQuaternion::from_axis_angle(&Vec3::y_axis(), 0.4);
    let shift = Vec3::new(0.01, -0.02, 0.03);
    let mut plain = MeshSurface::new(&mesh(&drum(0.05, 0.04, 32)), Side::Both);
    let mut indexed = indexed_drum();
    let points: Vec<Vec3> = (0..5_000)
        .map(|_| rot * random_point(&mut rng, [-0.09..0.09, -0.05..0.09, -0.09..0.09]) + shift)
        .collect();
    let reach: Vec<f64> = (0..points.len())
        .map(|_| rng.random_range(0.0..0.02))
        .collect();
    for s in [&mut plain, &mut indexed] {
        s.set_pose(&rot, &shift);
        let mut batch = vec![0.0; points.len()];
        s.distance_lower_bounds_within(&points, &reach, &mut batch);
        for ((x, r), b) in points.iter().zip(&reach).zip(&batch) {
            let alone = s.distance_lower_bound_within(x, *r);
            assert_eq!(b.to_bits(), alone.to_bits(), "at {x:?}, reach {r}");
        }
    }
}

#[test]
fn the_bound_within_reach_is_the_distance_itself() {
    // 20 000 seeded points around the turned and moved drum: within 4 mm of its surface,
    // `distance_lower_bound_within(x, 4 mm)` must be parry's exact point–mesh distance to
    // 2e-9 of it (the bound's rounding safety is 1e-9; it is what lets a particle near one
    // part skip the others); farther, it must still not exceed the distance.
    let mut s = indexed_drum();
    let rot = UnitQuaternion::from_axis_angle(&Vec3::z_axis(), 0.7);
    let shift = Vec3::new(-0.03, 0.02, 0.01);
    s.set_pose(&rot, &shift);
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let reach = 4e-3;
    let mut near = 0;
    for _ in 0..20_000 {
        let local = random_point(&mut rng, [-0.06..0.06, -0.01..0.05, -0.06..0.06]);
        let exact = s
            .trimesh()
            .distance_to_local_point(PVec::new(local.x, local.y, local.z), false);
        let bound = s.distance_lower_bound_within(&(rot * local + shift), reach);
        assert!(
            bound <= exact + 1e-15,
            "at {local:?}: bound {bound} > distance {exact}"
        );
        if exact < reach {
            assert!(
                exact - bound <= 2e-9 * exact + 1e-15,
                "at {local:?}: bound {bound}, distance {exact}"
            );
            near += 1;
        }
    }
    assert!(near > 1000, "only {near} points within reach");
}

#[test]
fn a_turn_about_an_axis_across_the_farthest_vertex_moves_it_by_the_whole_travel() {
    // The travel bound is ‖ΔR‖₂·reach + |Δt|: for a turn by θ about an axis through the origin
    // and across the vertex farthest from it, that vertex moves by exactly 2 sin(θ/2)·reach,
    // so the bound must be within 2e-6 of its displacement (the Frobenius norm would give
    // √2 times it).
    let mut s = indexed_drum();
    let before = s.world_vertices();
    let far = *before
        .iter()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .expect("the drum has vertices");
    let axis = nalgebra::Unit::new_normalize(far.cross(&Vec3::new(0.3, -0.2, 0.9)));
    for theta in [1e-7, 1e-4, 0.05, 0.5] {
        let t0 = s.travel();
        let turned = UnitQuaternion::from_axis_angle(&axis, theta);
        s.set_pose(&turned, &Vec3::zeros());
        let moved = (turned * far - far).norm();
        let travel = s.travel() - t0;
        assert!(
            travel >= moved && travel <= moved * (1.0 + 2e-6),
            "turn {theta}: travel {travel}, farthest vertex moved {moved}"
        );
        s.set_pose(&UnitQuaternion::identity(), &Vec3::zeros());
    }
    assert!(s.travel() > 0.0 && before.len() > 3);
}

#[test]
fn a_paddle_sweeping_a_resting_charge_finds_every_contact_a_full_search_finds() {
    // Spheres of 1.5 mm on a lattice in the lower half of a fixed drum (R = 50 mm) settle for
    // 0.03 s; then a paddle inside (a plate from 5 to 45 mm off the axis, across the drum's
    // length) turns at 300 rpm and sweeps through the resting charge, faster than the charge
    // moves (so its travel, not the particles, must make them query it again). At every 20th
    // of 10 000 steps the run's boundary contacts (particles far from both parts skipped
    // their mesh queries) must equal, in number, the contacts found by querying both parts
    // for every particle at the same positions and poses.
    let (rd, l, r) = (0.05, 0.04, 1.5e-3);
    let mut spheres = Vec::new();
    for i in -10..=10 {
        for k in -14..=-6 {
            for j in 0..4 {
                let p = Vec3::new(
                    i as f64 * 3.2e-3,
                    0.006 + j as f64 * 9e-3,
                    k as f64 * 3.2e-3,
                );
                if (p.x * p.x + p.z * p.z).sqrt() < rd - 2.0 * r {
                    spheres.push(Sphere::new(p, r, 0));
                }
            }
        }
    }
    let drive = Drive::Rotation {
        rpm: 300.0,
        axis: Vec3::y(),
        centre: Vec3::zeros(),
        ramp: 0.0,
        start: 0.03,
    };
    let plate = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    let paddle = [
        [
            plate(0.005, 0.002),
            plate(0.045, 0.002),
            plate(0.045, 0.038),
        ],
        [
            plate(0.005, 0.002),
            plate(0.045, 0.038),
            plate(0.005, 0.038),
        ],
    ];
    let mut sim = machine_sim(
        &spheres,
        &interaction(0.5, 0.5),
        vec![
            part("drum", &drum(rd, l, 32), Drive::Fixed),
            part("paddle", &paddle, drive),
        ],
        Vec3::new(0.0, 0.0, -9.81),
        1e-5,
    );
    sim.step_forces_only();
    let mut touching_steps = 0;
    for step in 0..10_000 {
        sim.step();
        if step % 20 != 0 {
            continue;
        }
        let mut full = 0;
        for (x, r) in sim.particles.position.iter().zip(&sim.particles.radius) {
            for body in &sim.bodies {
                body.surface.for_each_contact(x, *r, |_| full += 1);
            }
        }
        assert_eq!(sim.boundary_contacts(), full, "step {step}");
        touching_steps += usize::from(full > 0);
    }
    assert!(
        touching_steps > 300,
        "the charge reached the drum at only {touching_steps} checks"
    );
    assert!(sim.rebuilds() > 5, "too few rebuilds to exercise the gaps");
}

#[test]
fn a_restored_surface_builds_the_same_cell_index_and_stores_none() {
    // A checkpoint stores the index's margin, not its cells: the encoded surface with an
    // index is at most a few bytes longer than the one without. Decoded, it must build the
    // same cells: for 20 000 seeded spheres, bit for bit the same contacts (points, normals,
    // overlaps) and the same distance bounds as the surface that was encoded.
    let s = indexed_drum();
    let config = bincode::config::standard();
    let bytes = bincode::serde::encode_to_vec(&s, config).unwrap();
    let bare = MeshSurface::new(&mesh(&drum(0.05, 0.04, 32)), Side::Both);
    let bare_len = bincode::serde::encode_to_vec(&bare, config).unwrap().len();
    assert!(
        bytes.len() <= bare_len + 16,
        "the encoded index holds {} bytes more than the margin",
        bytes.len() - bare_len
    );
    let (restored, _): (MeshSurface, usize) =
        bincode::serde::decode_from_slice(&bytes, config).unwrap();
    let contacts = |surface: &MeshSurface, x: &Vec3, r: f64| {
        let mut found = Vec::new();
        surface.for_each_contact(x, r, |c| {
            found.push([c.point, c.normal, Vec3::repeat(c.overlap)].map(|v| v.map(f64::to_bits)))
        });
        found
    };
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut touching = 0;
    for _ in 0..20_000 {
        let x = random_point(&mut rng, [-0.055..0.055, -0.005..0.045, -0.055..0.055]);
        let r = rng.random_range(2e-4..1.5e-3);
        let found = contacts(&s, &x, r);
        touching += usize::from(!found.is_empty());
        assert_eq!(
            found,
            contacts(&restored, &x, r),
            "sphere at {x:?}, r = {r}"
        );
        assert_eq!(
            s.distance_lower_bound(&x).to_bits(),
            restored.distance_lower_bound(&x).to_bits(),
            "bound at {x:?}"
        );
    }
    assert!(touching > 500, "only {touching} spheres touch the drum");
}
