//! Rigid pods: the rigid body of a pod template against the bonded template it stands for (mass,
//! inertia, what touches it first), and its motion against closed forms (the torque-free
//! symmetric top, a pod at rest on a plate).

mod common;

use arachis::particles::Layer;
use arachis::pod::{PodParams, PodShape, PodSurface, PodTemplate};
use arachis::rigid::shape::sphere_inertia;
use arachis::rigid::{outer_spheres, RigidShape};
use arachis::Vec3;
use common::{floor, interaction, one_material_table};
use nalgebra::{Matrix3, UnitQuaternion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SHELL_DENSITY: f64 = 1400.0;
const KERNEL_DENSITY: f64 = 1030.0;

/// The repose test's coarse pod (0.9 mm shell spheres, 0.5 mm kernel spheres).
fn coarse_pod() -> (PodParams, PodTemplate, PodShape) {
    let mut p = PodParams::default();
    p.shell.sphere_radius = 0.0009;
    p.shell.min_thickness_radii = 4.0;
    p.kernels.sphere_radius = 0.0005;
    p.shell.density = SHELL_DENSITY;
    p.kernels.density = KERNEL_DENSITY;
    let t = PodTemplate::build(&p, 1).expect("template");
    let shape = PodShape::new(&p.shape).expect("shape");
    (p, t, shape)
}

/// A simulation with no particles yet, of one material with interaction `it` at the pods'
/// shell density, among `bodies`.
fn empty_sim(
    it: &arachis::model::Interaction,
    bodies: Vec<arachis::boundary::Body>,
    gravity: Vec3,
    dt: f64,
) -> arachis::solver::Simulation {
    let (mut mats, table) = one_material_table(it);
    mats[0].density = SHELL_DENSITY;
    arachis::solver::Simulation::new(mats, table, Default::default(), bodies, gravity, dt, None)
}

fn rigid(t: &PodTemplate, s: &PodShape) -> RigidShape {
    RigidShape::new(t, &outer_spheres(t, s), SHELL_DENSITY, KERNEL_DENSITY)
}

#[test]
fn the_rigid_pod_has_the_bonded_pods_mass_and_inertia() {
    let (_, t, s) = coarse_pod();
    let r = rigid(&t, &s);
    let summary = t.summary();
    assert!(
        (r.mass / summary.mass - 1.0).abs() < 1e-12,
        "{} vs {}",
        r.mass,
        summary.mass
    );
    assert!((r.centre - summary.centre_of_mass).norm() < 1e-12);
    // The inertia tensor of every template sphere about the centre of mass, summed here
    // independently, must be the principal moments turned by the principal frame.
    let mut tensor = Matrix3::zeros();
    for (i, sp) in t.spheres.iter().enumerate() {
        tensor += sphere_inertia(t.sphere_mass(i), sp.radius, &(sp.position - r.centre));
    }
    let frame = r.frame.to_rotation_matrix();
    let rebuilt = frame.matrix() * Matrix3::from_diagonal(&r.inertia) * frame.matrix().transpose();
    let scale = tensor.norm();
    assert!(
        (rebuilt - tensor).norm() < 1e-10 * scale,
        "{rebuilt} vs {tensor}"
    );
    // A pod longer than it is wide turns most easily about its length (x in the pod frame).
    let easiest = (0..3)
        .min_by(|&a, &b| r.inertia[a].total_cmp(&r.inertia[b]))
        .unwrap();
    let easy_axis = r.frame * Vec3::ith(easiest, 1.0);
    assert!(easy_axis.x.abs() > 0.99, "easiest axis {easy_axis}");
}

#[test]
fn the_rigid_pod_keeps_some_of_the_shell_spheres_and_no_kernel_sphere() {
    let (_, t, s) = coarse_pod();
    let r = rigid(&t, &s);
    let shell = t.summary().shell_spheres;
    assert!(r.members.iter().all(|m| m.layer == Layer::Shell));
    assert!(
        r.members.len() < shell,
        "{} members of {shell} shell spheres",
        r.members.len()
    );
}

/// Anything that comes at the pod from outside meets one of the rigid pod's spheres first: for
/// random probe spheres just outside the outer surface, the template sphere with the smallest
/// gap is a member; and every plane pushed against the pod touches a member first (the
/// support function of the member spheres equals the template's in every direction).
#[test]
fn whatever_touches_the_bonded_pod_first_is_a_member_of_the_rigid_pod() {
    let (_, t, s) = coarse_pod();
    let outer = outer_spheres(&t, &s);
    let is_member = {
        let mut m = vec![false; t.spheres.len()];
        for &i in &outer {
            m[i as usize] = true;
        }
        m
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let r_probe = t.shell.sphere_radius;
    let ext = t.dims.as_vec() * 0.6;
    let mut probes = 0;
    while probes < 2000 {
        let q = Vec3::from_fn(|a, _| rng.random_range(-ext[a]..ext[a]));
        let d = s.outer_distance(&q);
        if !(0.1 * r_probe..=r_probe).contains(&d) {
            continue;
        }
        probes += 1;
        let gap = |i: usize| (t.spheres[i].position - q).norm() - t.spheres[i].radius;
        let nearest = (0..t.spheres.len())
            .min_by(|&a, &b| gap(a).total_cmp(&gap(b)))
            .unwrap();
        let depth = -s.outer_distance(&t.spheres[nearest].position) / r_probe;
        assert!(
            is_member[nearest],
            "depth {depth} radii: probe at {q:?} ({d:e} m outside) meets sphere {nearest} first, not a member"
        );
    }
    for _ in 0..2000 {
        let n = Vec3::from_fn(|_, _| rng.random_range(-1.0..1.0)).normalize();
        let support = |i: usize| t.spheres[i].position.dot(&n) + t.spheres[i].radius;
        let first = (0..t.spheres.len())
            .max_by(|&a, &b| support(a).total_cmp(&support(b)))
            .unwrap();
        assert!(is_member[first], "a plane normal to {n:?} meets {first}");
    }
}

/// A free axisymmetric rigid body (I₁ = I₂ = I⊥, I₃): the angular momentum stays fixed, the
/// body-frame angular velocity turns about the symmetry axis at Ω = (I₃ − I⊥)/I⊥ · ω₃, and
/// the energy stays within the integrator's second-order error.
#[test]
fn a_free_symmetric_top_precesses_at_the_closed_form_rate() {
    let it = interaction(0.5, 0.3, 0.0, arachis::model::RollingModel::ConstantTorque);
    let (i_perp, i3) = (2.0e-8, 5.0e-8);
    let shape = RigidShape {
        members: vec![arachis::pod::TemplateSphere {
            position: Vec3::zeros(),
            radius: 1e-3,
            layer: Layer::Shell,
            part: 0,
        }],
        mass: 1e-3,
        inertia: Vec3::new(i_perp, i_perp, i3),
        centre: Vec3::zeros(),
        frame: UnitQuaternion::identity(),
    };
    let dt = 1e-4;
    let mut sim = empty_sim(&it, vec![], Vec3::zeros(), dt);
    let pose = (Vec3::zeros(), UnitQuaternion::identity(), Vec3::zeros());
    sim.rigid.add(&mut sim.particles, &shape, 0, pose, (0, 0));
    let omega0 = Vec3::new(30.0, 0.0, 50.0); // rad/s, body frame = world at the start
    sim.rigid.pods[0].momentum = omega0.component_mul(&shape.inertia);
    let (l0, e0) = (
        sim.rigid.pods[0].momentum,
        sim.rigid.pods[0].kinetic_energy(),
    );
    let steps = 2000;
    sim.run_steps(steps);
    let pod = &sim.rigid.pods[0];
    assert!((pod.momentum - l0).norm() < 1e-15 * l0.norm());
    let e = pod.kinetic_energy();
    assert!((e / e0 - 1.0).abs() < 1e-5, "energy {e} vs {e0}");
    let body = pod.orientation.inverse() * pod.omega();
    assert!((body.z - omega0.z).abs() < 1e-6 * omega0.z, "ω₃ {}", body.z);
    let rate = (i3 - i_perp) / i_perp * omega0.z;
    let expected = (rate * dt * steps as f64).rem_euclid(std::f64::consts::TAU);
    // The transverse part turns by Ω t about the symmetry axis (Euler's equations).
    let turned = body.y.atan2(body.x).rem_euclid(std::f64::consts::TAU);
    // Second order: the phase error is O((|ω|Δt)²) per radian of precession, ≈ 5e-4 rad here.
    assert!(
        (turned - expected).abs() < 5e-4,
        "turned {turned} rad, closed form {expected} rad"
    );
    // The member sphere sits at the centre and spins with the pod.
    assert!((sim.particles.omega[0] - pod.omega()).norm() < 1e-12);
}

/// A rigid pod dropped onto a plate comes to rest on it: the plate carries the whole pod's
/// weight, the members keep their distances, and two members of one pod never count as a
/// contact.
#[test]
fn a_rigid_pod_rests_on_a_plate_with_its_whole_weight() {
    let (_, t, s) = coarse_pod();
    let shape = rigid(&t, &s);
    let it = interaction(0.3, 0.5, 0.0, arachis::model::RollingModel::ConstantTorque);
    let g = Vec3::new(0.0, 0.0, -9.81);
    let mut sim = empty_sim(&it, vec![floor(0.0)], g, 2e-6);
    // Lying on its flattest side (the pod's width upright), where it has nowhere lower to
    // roll to; its principal frame turned from the template's.
    let q = UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0) * shape.frame;
    let pose = (Vec3::new(0.0, 0.0, 0.009), q, Vec3::zeros());
    sim.rigid.add(&mut sim.particles, &shape, 0, pose, (0, 0));
    let before: Vec<Vec3> = sim.particles.position.clone();
    sim.damping = 100.0; // only to bring the pod to rest sooner
    sim.run_steps(100_000);
    let pod = &sim.rigid.pods[0];
    assert!(
        pod.velocity.norm() < 1e-3,
        "still moving at {}",
        pod.velocity
    );
    let weight = shape.mass * 9.81;
    let reaction = sim.body_loads()[0].force.z;
    assert!(
        (reaction / -weight - 1.0).abs() < 0.01,
        "plate carries {reaction} N of {weight} N"
    );
    assert_eq!(sim.pair_contacts(), 0);
    let x = &sim.particles.position;
    for (a, b) in [(0, 1), (0, x.len() - 1), (x.len() / 2, x.len() / 3)] {
        let (d0, d1) = ((before[a] - before[b]).norm(), (x[a] - x[b]).norm());
        assert!((d1 - d0).abs() < 1e-12, "members {a}, {b}: {d0} → {d1} m");
    }
}

/// Two rigid pods in a glancing, spinning, frictional collision, with no gravity: the contact
/// loads are equal and opposite, so the total momentum is kept to rounding; the kinetic energy
/// can only fall (restitution 0.5, friction); and the pods part again.
#[test]
fn two_rigid_pods_collide_keeping_their_momentum() {
    let (_, t, s) = coarse_pod();
    let shape = rigid(&t, &s);
    let it = interaction(0.5, 0.5, 0.0, arachis::model::RollingModel::ConstantTorque);
    let mut sim = empty_sim(&it, vec![], Vec3::zeros(), 2e-6);
    let q = UnitQuaternion::from_euler_angles(0.4, -0.3, 1.1);
    let a = (
        Vec3::new(-0.012, 0.003, 0.0),
        UnitQuaternion::identity(),
        Vec3::new(1.0, 0.0, 0.0),
    );
    let b = (Vec3::new(0.012, 0.0, 0.002), q, Vec3::new(-1.0, 0.0, 0.0));
    sim.rigid.add(&mut sim.particles, &shape, 0, a, (0, 0));
    sim.rigid.add(&mut sim.particles, &shape, 1, b, (0, 0));
    sim.rigid.pods[0].momentum = Vec3::new(0.0, 2e-6, 1e-6);
    let momentum = |sim: &arachis::solver::Simulation| {
        sim.rigid
            .pods
            .iter()
            .map(|p| p.velocity * p.mass)
            .sum::<Vec3>()
    };
    let energy = |sim: &arachis::solver::Simulation| {
        sim.rigid
            .pods
            .iter()
            .map(|p| p.kinetic_energy())
            .sum::<f64>()
    };
    let (p0, e0) = (momentum(&sim), energy(&sim));
    let mut touched = false;
    for _ in 0..100 {
        sim.run_steps(100);
        touched |= sim.pair_contacts() > 0;
    }
    assert!(touched, "the pods never met");
    assert_eq!(sim.pair_contacts(), 0, "the pods did not part");
    let (p1, e1) = (momentum(&sim), energy(&sim));
    let scale = 2.0 * shape.mass * 1.0;
    assert!((p1 - p0).norm() < 1e-12 * scale, "momentum {p0} → {p1}");
    assert!(e1 < e0, "kinetic energy {e0} → {e1} J");
    assert!(
        e1 > 0.05 * e0,
        "kinetic energy {e0} → {e1} J: the pods stuck"
    );
}

/// The deepest overlap and the duration of a Hertz impact against an independent integration
/// of m* δ'' = −(4/3) E* √R* δ^1.5 (velocity Verlet, 10⁶ steps over the impact): both closed
/// forms to 10⁻⁴, at the pour's 4 m/s for a 0.9 g pod on steel through one 1 mm sphere.
#[test]
fn the_hertz_impact_closed_forms_match_an_integrated_impact() {
    use arachis::rigid::{hertz_overlap, hertz_time};
    let (m, r, e, v) = (0.9e-3, 1e-3, 4.9e7, 4.0);
    let (deepest, duration) = (hertz_overlap(m, r, e, v), hertz_time(m, r, e, v));
    let k = 4.0 / 3.0 * e * r.sqrt();
    let accel = |d: f64| -k * d.max(0.0).powf(1.5) / m;
    let dt = duration / 1e6;
    let (mut d, mut u, mut t, mut max) = (0.0_f64, v, 0.0, 0.0_f64);
    let mut a = accel(d);
    while d >= 0.0 {
        u += 0.5 * dt * a;
        d += dt * u;
        a = accel(d);
        u += 0.5 * dt * a;
        t += dt;
        max = max.max(d);
    }
    assert!(
        (max / deepest - 1.0).abs() < 1e-4,
        "{max} against {deepest}"
    );
    assert!((t / duration - 1.0).abs() < 1e-4, "{t} against {duration}");
    assert!(
        deepest > 0.5 * r,
        "the soft shell's impact overlap {deepest} m should exceed half a radius"
    );
}

/// The repose test's rest check counts a free sphere's ½mv² + ½Iω² and a rigid pod's
/// ½Mv² + ½ωᵀIω once each (not its member spheres again), and leaves out a pod whose centre is
/// above the riding height.
#[test]
fn the_pile_motion_counts_each_pod_once_and_leaves_out_the_rider() {
    use arachis::experiments::repose::pile_motion;
    let it = interaction(0.5, 0.3, 0.0, arachis::model::RollingModel::ConstantTorque);
    let (i_perp, i3) = (2.0e-8, 5.0e-8);
    let member = |y: f64| arachis::pod::TemplateSphere {
        position: Vec3::new(0.0, y, 0.0),
        radius: 1e-3,
        layer: Layer::Shell,
        part: 0,
    };
    let shape = RigidShape {
        members: vec![member(-2e-3), member(2e-3)],
        mass: 1e-3,
        inertia: Vec3::new(i_perp, i_perp, i3),
        centre: Vec3::zeros(),
        frame: UnitQuaternion::identity(),
    };
    let mut sim = empty_sim(&it, vec![], Vec3::zeros(), 1e-5);
    let free = arachis::particles::Sphere {
        position: Vec3::new(0.03, 0.002, 0.0),
        velocity: Vec3::new(0.0, 0.0, 0.004),
        omega: Vec3::new(3.0, 0.0, 0.0),
        radius: 1e-3,
        material: 0,
        cluster: arachis::particles::NO_CLUSTER,
        layer: Layer::Shell,
        part: 0,
    };
    sim.particles.push(&free, SHELL_DENSITY);
    let (m, i) = (sim.particles.mass[0], sim.particles.inertia[0]);
    let still = UnitQuaternion::identity();
    let (v, w3) = (Vec3::new(0.01, -0.02, 0.0), 40.0);
    sim.rigid.add(
        &mut sim.particles,
        &shape,
        0,
        (Vec3::new(0.0, 0.01, 0.0), still, v),
        (0, 0),
    );
    sim.rigid.pods[0].momentum = Vec3::new(0.0, 0.0, i3 * w3);
    let rider = (Vec3::new(0.0, 0.4, 0.0), still, Vec3::new(0.0, 0.02, 0.0));
    sim.rigid.add(&mut sim.particles, &shape, 1, rider, (0, 0));
    let expected = 0.5 * m * 0.004f64.powi(2)
        + 0.5 * i * 3.0f64.powi(2)
        + 0.5 * 1e-3 * v.norm_squared()
        + 0.5 * i3 * w3 * w3;
    let (e, mass) = pile_motion(&sim, 0.3);
    assert!(
        (e / expected - 1.0).abs() < 1e-12,
        "{e} J against {expected} J"
    );
    assert!((mass - (m + 1e-3)).abs() < 1e-15, "{mass} kg");
    let (_, all) = pile_motion(&sim, f64::INFINITY);
    assert!((all - (m + 2e-3)).abs() < 1e-15, "{all} kg with the rider");
}
