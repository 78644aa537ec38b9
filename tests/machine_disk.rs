//! A sphere resting on a turning disk mesh picks up the disk's velocity.

mod machine_common;
use arachis::machine::drive::rpm_to_rad;
use arachis::machine::Drive;
use arachis::particles::Sphere;
use arachis::Vec3;
use machine_common::*;

#[test]
fn a_block_on_a_turning_disk_moves_with_the_disk() {
    // A sphere that cannot turn (so that it rides the disk rather than rolling on it, which a
    // free ball on a turntable does along a (2/7)Ω circle) rests on a 32-triangle disk of
    // radius 50 mm; the disk spins up about z to 30 rpm over 0.2 s (μ = 0.5 holds it: the
    // needed friction is ω²r ≈ 0.2 m/s² ≪ μg). From 0.4 s on, its velocity equals the disk's
    // ω × x within 0.5 % of |ω × x| at every sampled step, and its distance from the axis
    // stays within 1 µm of the start.
    let r = 2e-3;
    let it = interaction(0.5, 0.5);
    let delta = hertz_overlap(mass(r) * 9.81, r);
    let x0 = Vec3::new(0.02, 0.01, r - delta);
    let rpm = 30.0;
    let drive = Drive::Rotation {
        rpm,
        axis: Vec3::z(),
        centre: Vec3::zeros(),
        ramp: 0.2,
        start: 0.0,
    };
    let mut sim = machine_sim(
        &[Sphere::new(x0, r, 0)],
        &it,
        vec![part("disk", &disk(32, 0.05), drive)],
        Vec3::new(0.0, 0.0, -9.81),
        1e-5,
    );
    sim.particles.fixity[0].rotation = true;
    let radius0 = x0.xy().norm();
    let omega = Vec3::z() * rpm_to_rad(rpm);
    let mut checked = 0;
    for k in 0..60_000 {
        sim.step();
        if sim.time >= 0.4 && k % 500 == 0 {
            let x = sim.particles.position[0];
            let v = sim.particles.velocity[0];
            let disk_v = omega.cross(&x);
            assert!(
                (v - disk_v).norm() < 5e-3 * disk_v.norm(),
                "t = {}: sphere {v:?}, disk {disk_v:?}",
                sim.time
            );
            assert!((x.xy().norm() - radius0).abs() < 1e-6);
            // The disk's own state agrees with the drive.
            let body = &sim.bodies[0];
            assert!((body.omega - omega).norm() < 1e-9 * omega.norm());
            checked += 1;
        }
    }
    assert!(checked >= 40);
    // It went round: the angle turned matches the disk's (ramp: ω·(t − ramp/2)).
    let x = sim.particles.position[0];
    let turned = x.y.atan2(x.x) - x0.y.atan2(x0.x);
    let disk_angle = rpm_to_rad(rpm) * (sim.time - 0.1);
    let wrap = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
    };
    assert!(
        wrap(turned - disk_angle).abs() < 0.01,
        "turned {turned}, disk {disk_angle}"
    );
}
