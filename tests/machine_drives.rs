//! Prescribed drives through rapier: each part's body follows its drive (pose and velocity),
//! and the boundary body the particles see is placed where rapier has it.

mod machine_common;
use arachis::boundary::Surface;
use arachis::machine::drive::{rotation_angle, rpm_to_rad};
use arachis::machine::Drive;
use arachis::Vec3;
use machine_common::*;
use std::f64::consts::PI;

#[test]
fn kinematic_parts_follow_their_drives() {
    // Rotation with a start time and a ramp, a position profile and an oscillation, stepped
    // 2000 times by 1e-4 s. Tolerances: poses to 1e-12 (rapier integrates nothing for them, it
    // moves to the pose given); velocities are the mean over the last step, so they are
    // compared with the drive's displacement over that step divided by Δt, to 1e-9.
    let dt = 1e-4;
    let rot = Drive::Rotation {
        rpm: 90.0,
        axis: Vec3::new(0.0, 1.0, 1.0),
        centre: Vec3::new(0.01, 0.0, 0.0),
        ramp: 0.05,
        start: 0.02,
    };
    let profile = Drive::Profile {
        points: vec![
            (0.0, Vec3::zeros()),
            (0.1, Vec3::new(0.0, 0.0, -0.002)),
            (0.15, Vec3::new(0.0, 0.0, -0.002)),
        ],
    };
    let osc = Drive::Oscillation {
        direction: Vec3::new(1.0, 0.0, 1.0),
        amplitude: 0.003,
        frequency: 12.0,
        phase: 0.3,
    };
    let plate = grid_plane(2, 0.02, &rotation(Vec3::z(), 0.0));
    let it = interaction(0.5, 0.5);
    let mut sim = machine_sim(
        &[],
        &it,
        vec![
            part("rotor", &plate, rot.clone()),
            part("plate", &plate, profile.clone()),
            part("screen", &plate, osc.clone()),
        ],
        Vec3::zeros(),
        dt,
    );
    let axis = Vec3::new(0.0, 1.0, 1.0).normalize();
    for k in 1..=2000 {
        sim.step();
        let t = k as f64 * dt;
        let m = sim.machine.as_ref().unwrap();
        // Rotation: angle about the axis, centre fixed.
        let s = m.state(0);
        let angle = rotation_angle(rpm_to_rad(90.0), 0.05, 0.02, t);
        let q =
            nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
        assert!(s.rotation.angle_to(&q) < 1e-9, "t = {t}");
        assert!((s.translation - Vec3::new(0.01, 0.0, 0.0)).norm() < 1e-12);
        let step_angle = angle - rotation_angle(rpm_to_rad(90.0), 0.05, 0.02, t - dt);
        assert!(
            (s.omega - axis * (step_angle / dt)).norm() < 1e-6,
            "t = {t}: {:?}",
            s.omega
        );
        // Profile and oscillation: displacement of the reference point (the origin).
        for (idx, drive) in [(1, &profile), (2, &osc)] {
            let s = m.state(idx);
            let d = drive.pose(t).1;
            assert!((s.translation - d).norm() < 1e-12, "part {idx}, t = {t}");
            let v = (d - drive.pose(t - dt).1) / dt;
            assert!((s.velocity - v).norm() < 1e-9, "part {idx}, t = {t}");
        }
        // The boundary body is placed where rapier has the part.
        let b = &sim.bodies[2];
        assert_eq!(b.reference, m.state(2).translation);
        if let Surface::Mesh(mesh) = &b.surface {
            let (lo, hi) = mesh.world_aabb();
            let d = osc.pose(t).1;
            assert!((lo - (Vec3::new(-0.01, -0.01, 0.0) + d)).norm() < 1e-12);
            assert!((hi - (Vec3::new(0.01, 0.01, 0.0) + d)).norm() < 1e-12);
        } else {
            panic!("a part is a mesh");
        }
    }
    // The oscillation's velocity matches the analytic one to first order in Δt.
    let t = 2000.0 * dt;
    let w = 2.0 * PI * 12.0;
    let analytic =
        Vec3::new(1.0, 0.0, 1.0).normalize() * (0.003 * w * (w * (t - 0.5 * dt) + 0.3).cos());
    let v = sim.machine.as_ref().unwrap().state(2).velocity;
    assert!(
        (v - analytic).norm() < 1e-4 * analytic.norm().max(1e-3),
        "{v:?} vs {analytic:?}"
    );
}
