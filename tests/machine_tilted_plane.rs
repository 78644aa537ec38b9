//! A sphere that cannot turn (a sliding block) on a tilted mesh plane sticks below
//! tan θ = μs and slides above it, exactly as on the analytic plane.

mod machine_common;
use arachis::boundary::{Body, Surface};
use arachis::machine::Drive;
use arachis::particles::Sphere;
use arachis::solver::Simulation;
use arachis::walls::HalfSpace;
use arachis::Vec3;
use machine_common::*;

const R: f64 = 2e-3;
const MU: f64 = 0.5;
const G: f64 = 9.81;
const DT: f64 = 1e-5;
const STEPS: usize = 10_000;

/// Positions and velocities every 100 steps of a block on a plane tilted by `theta` about y,
/// on the mesh (8 × 8 quads of 2.5 mm, so the sphere crosses edges and vertices) or on the
/// analytic plane.
fn run(theta: f64, on_mesh: bool) -> Vec<(Vec3, Vec3)> {
    let it = interaction(0.5, MU);
    let rot = rotation(Vec3::y(), theta);
    let n = rot * Vec3::z();
    // Start resting at the Hertz overlap of the weight's normal component.
    let delta = hertz_overlap(mass(R) * G * theta.cos(), R);
    let s = Sphere::new(n * (R - delta) + rot * Vec3::new(-0.004, 0.0013, 0.0), R, 0);
    let gravity = Vec3::new(0.0, 0.0, -G);
    let mut sim = if on_mesh {
        machine_sim(
            &[s],
            &it,
            vec![part("plane", &grid_plane(8, 0.02, &rot), Drive::Fixed)],
            gravity,
            DT,
        )
    } else {
        let (mats, table) = table(&it);
        let mut p = arachis::particles::Particles::default();
        p.push(&s, mats[0].density);
        let plane = Body {
            name: "plane".into(),
            material: 0,
            surface: Surface::Planes(vec![HalfSpace {
                point: Vec3::zeros(),
                normal: n,
                velocity: Vec3::zeros(),
            }]),
            reference: Vec3::zeros(),
            velocity: Vec3::zeros(),
            omega: Vec3::zeros(),
        };
        Simulation::new(mats, table, p, vec![plane], gravity, DT, None)
    };
    sim.particles.fixity[0].rotation = true;
    let mut out = Vec::new();
    for k in 0..STEPS {
        sim.step();
        if k % 100 == 99 {
            out.push((sim.particles.position[0], sim.particles.velocity[0]));
        }
    }
    out
}

#[test]
fn a_block_sticks_below_the_friction_angle_and_slides_above_it_as_on_a_plane() {
    // Tolerances: mesh and analytic runs agree to 1e-9 m and 1e-9 m/s at every sample (the
    // mesh adds only rounding); below the friction angle the block moves less than 1 µm in
    // 0.1 s; above it, the acceleration down the slope is g(sin θ − μ cos θ) within 1 %.
    let down = |theta: f64| rotation(Vec3::y(), theta) * Vec3::x();
    for (deg, sticks) in [(20.0_f64, true), (35.0, false)] {
        let theta = deg.to_radians();
        assert_eq!(sticks, theta.tan() < MU);
        let mesh = run(theta, true);
        let plane = run(theta, false);
        for (k, ((xm, vm), (xp, vp))) in mesh.iter().zip(&plane).enumerate() {
            assert!(
                (xm - xp).norm() < 1e-9 && (vm - vp).norm() < 1e-9,
                "θ = {deg}°, sample {k}: mesh {xm:?} {vm:?}, plane {xp:?} {vp:?}"
            );
        }
        let travel = (mesh.last().unwrap().0 - mesh[0].0).dot(&down(theta));
        if sticks {
            assert!(travel.abs() < 1e-6, "θ = {deg}°: moved {travel} m");
        } else {
            // Velocity gained down the slope between samples 20 and 99 (t = 0.021 s … 0.1 s).
            let dv = (mesh[99].1 - mesh[20].1).dot(&down(theta));
            let a = dv / (79.0 * 100.0 * DT);
            let expected = G * (theta.sin() - MU * theta.cos());
            assert!(
                (a / expected - 1.0).abs() < 0.01,
                "θ = {deg}°: acceleration {a} vs {expected}"
            );
        }
    }
}
