//! The torque reported on a turning drum equals the sum of r × F over its contacts.

mod machine_common;
use arachis::machine::Drive;
use arachis::particles::Sphere;
use arachis::Vec3;
use machine_common::*;

const GRAVITY: Vec3 = Vec3::new(0.0, 0.0, -9.81);

/// `spheres` in a drum of radius `rd` and length `l` (32 segments) turning at 60 rpm about y
/// through the origin, under gravity, 10 µs steps.
fn turning_drum(
    spheres: &[Sphere],
    it: &arachis::model::Interaction,
    rd: f64,
    l: f64,
) -> arachis::solver::Simulation {
    let drive = Drive::Rotation {
        rpm: 60.0,
        axis: Vec3::y(),
        centre: Vec3::zeros(),
        ramp: 0.0,
        start: 0.0,
    };
    machine_sim(
        spheres,
        it,
        vec![part("drum", &drum(rd, l, 32), drive)],
        GRAVITY,
        1e-5,
    )
}

#[test]
fn reported_drum_torque_is_the_sum_of_r_cross_f_over_its_contacts() {
    // Twelve spheres spread along the bottom of a 60 rpm drum (R = 50 mm, 32 segments), far
    // enough apart never to touch one another during the 0.03 s checked. At every 10th step
    // the force of the drum on each sphere is read back from the particle's total force
    // (minus its weight: there are no pair contacts), its contact point is found again from
    // the drum's surface, and Σ (p − c) × (−F) is compared with the reported torque vector and
    // with the reported torque about the axis (at the steps where every sphere has one contact
    // at most). Tolerance: 1e-9 of Σ |p − c| |F|.
    let (rd, l) = (0.05, 0.04);
    let r = 1.5e-3;
    let it = interaction(0.5, 0.5);
    let mut spheres = Vec::new();
    for k in 0..12 {
        let phi = -1.2 + 0.2 * k as f64; // angle from the bottom, rad
        let y = 0.008 + 0.0022 * k as f64;
        let d = rd - r * 0.999;
        spheres.push(Sphere::new(
            Vec3::new(d * phi.sin(), y, -d * phi.cos()),
            r,
            0,
        ));
    }
    let mut sim = turning_drum(&spheres, &it, rd, l);
    sim.step_forces_only();
    let mut compared = 0;
    for step in 0..3000 {
        sim.step();
        if step % 10 != 0 {
            continue;
        }
        assert_eq!(sim.pair_contacts(), 0, "spheres must not touch each other");
        let body = &sim.bodies[0];
        let c = body.reference;
        let mut sum = Vec3::zeros();
        let mut scale = 0.0;
        let mut single = true;
        for i in 0..sim.particles.len() {
            let x = sim.particles.position[i];
            let mut points = Vec::new();
            body.surface
                .for_each_contact(&x, sim.particles.radius[i], |sc| points.push(sc.point));
            match points.len() {
                0 => continue,
                1 => {}
                _ => {
                    single = false;
                    break;
                }
            }
            let f = sim.particles.force[i] - GRAVITY * sim.particles.mass[i];
            sum += (points[0] - c).cross(&(-f));
            scale += (points[0] - c).norm() * f.norm();
        }
        if !single || scale == 0.0 {
            continue;
        }
        let load = sim.body_loads()[0];
        assert!(
            (load.torque - sum).norm() <= 1e-9 * scale,
            "step {step}: reported {:?}, Σ r × F {:?}",
            load.torque,
            sum
        );
        let sample = sim
            .machine
            .as_ref()
            .unwrap()
            .samples(&sim.bodies, sim.body_loads())[0];
        assert!((sample.axis_torque - sum.y).abs() <= 1e-9 * scale);
        compared += 1;
    }
    // Steps where a sphere touches two facets at once (a concave edge of the polygon) cannot
    // split its force among them and are skipped.
    assert!(compared >= 150, "only {compared} steps compared");
    // The drum drags the spheres: a torque against the rotation (about −y).
    let s = sim
        .machine
        .as_ref()
        .unwrap()
        .samples(&sim.bodies, sim.body_loads())[0];
    assert!(s.axis_torque < 0.0, "{s:?}");
}

#[test]
fn drum_torque_about_its_axis_matches_the_angular_momentum_the_spheres_receive() {
    let with = axis_torque_balance(0.2);
    let without = axis_torque_balance(0.0);
    // The rolling couples matter to the drum's torque here.
    assert!(
        (with / without - 1.0).abs() > 0.01,
        "mean axis torque {with} N·m with rolling friction, {without} without"
    );
}

/// Runs the check below with rolling friction `mu_r`; returns the mean torque about the axis
/// over the checked steps, N·m.
fn axis_torque_balance(mu_r: f64) -> f64 {
    // Independent of the code's reference point and contact points: the torque of the drum's
    // contacts about its known axis (y through the origin) is minus the rate at which the
    // spheres gain angular momentum about that axis from the drum, ŷ·Σ(x × F + T), with F and
    // T each sphere's total force (less its weight) and torque — with rolling friction on, so
    // that the rolling couples' reaction on the drum is checked too. A bed of 40 spheres in a
    // 60 rpm drum, touching the drum and, at some steps, each other (pair forces cancel in the
    // sum). Checked
    // at every 10th step over 0.03 s. Tolerance: 1e-9 of Σ(|x||F| + |T|).
    let (rd, l) = (0.05, 0.04);
    let r = 1.5e-3;
    let mut it = interaction(0.5, 0.5);
    it.rolling_friction = mu_r;
    let mut spheres = Vec::new();
    // Twenty stacks of two along the bottom: one on the drum, one resting on it.
    for k in 0..20 {
        let phi = -0.6 + 0.06 * k as f64;
        let y = 0.01 + 0.004 * (k % 5) as f64;
        for d in [rd - r * 0.999, rd - r * 2.9988] {
            spheres.push(Sphere::new(
                Vec3::new(d * phi.sin(), y, -d * phi.cos()),
                r,
                0,
            ));
        }
    }
    let mut sim = turning_drum(&spheres, &it, rd, l);
    sim.step_forces_only();
    let (mut compared, mut with_pairs, mut sum) = (0, 0, 0.0);
    for step in 0..3000 {
        sim.step();
        if step % 10 != 0 {
            continue;
        }
        let p = &sim.particles;
        let (mut expected, mut scale) = (0.0, 0.0);
        for i in 0..p.len() {
            let f = p.force[i] - GRAVITY * p.mass[i];
            expected -= (p.position[i].cross(&f) + p.torque[i]).y;
            scale += p.position[i].norm() * f.norm() + p.torque[i].norm();
        }
        if scale == 0.0 {
            continue;
        }
        let sample = sim
            .machine
            .as_ref()
            .unwrap()
            .samples(&sim.bodies, sim.body_loads())[0];
        assert!(
            (sample.axis_torque - expected).abs() <= 1e-9 * scale,
            "step {step}: reported {} N·m about the axis, angular momentum balance {expected}",
            sample.axis_torque
        );
        compared += 1;
        sum += expected;
        if sim.pair_contacts() > 0 {
            with_pairs += 1;
        }
    }
    assert!(compared >= 150, "only {compared} steps compared");
    assert!(
        with_pairs >= 20,
        "the spheres touched each other at {with_pairs} steps only"
    );
    sum / compared as f64
}
