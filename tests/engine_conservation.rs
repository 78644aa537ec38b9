//! Energy conservation of an elastic, frictionless gas, and bitwise determinism across
//! thread counts.

mod common;
use common::*;

const GAS: &str = r#"Scenario(
    materials: [(name: "a", density: 2500.0, shear_modulus: 3.846e6, poisson: 0.3)],
    interactions: [(materials: ("a", "a"), restitution: 1.0, friction: 0.0)],
    particles: [Random(material: "a", region: Box(min: (0, 0, 0), max: (0.03, 0.03, 0.03)),
        count: 1000, radius: Uniform(min: 0.0008, max: 0.0012), seed: 7)],
    walls: [Box(name: "box", min: (0, 0, 0), max: (0.03, 0.03, 0.03), material: "a")],
    gravity: (0, 0, 0),
    step_fraction: 0.025,
    duration: 1.0,
)"#;

#[test]
fn elastic_frictionless_gas_keeps_its_energy() {
    // Tolerance: total energy (kinetic + Hertz elastic) within 1e-5 relative over 10 000 steps.
    // Impacts reach 1.7 m/s, so the step is 2.5 % of the Rayleigh limit (at 5 % the
    // velocity-Verlet error measured 2.4e-5).
    let (_dir, mut prep) = prepare_scenario(GAS);
    let s = &mut prep.sim;
    // Seeded random velocities, ±1 m/s per component.
    let mut state = 12345u64;
    for v in s.particles.velocity.iter_mut() {
        for c in v.iter_mut() {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *c = ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0;
        }
    }
    s.step_forces_only();
    let energy = |s: &arachis::solver::Simulation| {
        s.particles.kinetic_energy() + s.particles.rotational_energy() + s.contact_energy()
    };
    let e0 = energy(s);
    let mut max_dev: f64 = 0.0;
    let mut collisions = 0;
    for k in 0..10_000 {
        s.step();
        collisions += s.pair_contacts();
        if k % 100 == 99 {
            max_dev = max_dev.max((energy(s) / e0 - 1.0).abs());
        }
    }
    assert!(
        collisions > 1000,
        "too few collisions ({collisions}) to test anything"
    );
    assert!(max_dev < 1e-5, "energy drift {max_dev:e}");
}

const BED: &str = r#"Scenario(
    materials: [(name: "a", density: 2500.0, shear_modulus: 3.846e6, poisson: 0.3)],
    interactions: [(materials: ("a", "a"), restitution: 0.5, friction: 0.5, rolling_friction: 0.1)],
    particles: [Random(material: "a", region: Box(min: (0, 0, 0), max: (0.04, 0.04, 0.06)),
        count: 2000, radius: Normal(mean: 0.001, std: 0.0002, min: 0.0006, max: 0.0014),
        velocity: (0.2, -0.1, -0.5), seed: 3)],
    walls: [Box(name: "box", min: (0, 0, 0), max: (0.04, 0.04, 0.06), material: "a")],
    step_fraction: 0.2,
    duration: 1.0,
)"#;

fn run_bed(threads: usize) -> Vec<u64> {
    with_threads(threads, || {
        let (_dir, mut prep) = prepare_scenario(BED);
        // 4000 steps: the bed has landed (about 1000 contacts; at 3000 it is still landing,
        // 460–530 contacts depending on the details).
        prep.sim.run_steps(4000);
        let p = &prep.sim.particles;
        assert!(
            prep.sim.pair_contacts() > 500,
            "the bed should be in contact ({})",
            prep.sim.pair_contacts()
        );
        state_bits(p)
    })
}

/// The bits of every position, velocity and angular velocity.
fn state_bits(p: &arachis::particles::Particles) -> Vec<u64> {
    p.position
        .iter()
        .chain(&p.velocity)
        .chain(&p.omega)
        .flat_map(|v| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
        .collect()
}

#[test]
fn two_thousand_spheres_give_the_same_bits_on_one_and_two_threads() {
    let one = run_bed(1);
    let two = run_bed(2);
    let again = run_bed(2);
    assert_eq!(one, two, "1 vs 2 threads differ");
    assert_eq!(two, again, "two runs on 2 threads differ");
}

/// Positions, velocities and angular velocities of the bed after 1 500 steps, taken one full
/// step at a time or with each closing kick deferred to the next step, with background damping
/// on (the deferred kick must add it from the same half-step velocity).
fn bed_bits(deferred: bool) -> Vec<u64> {
    let (_dir, mut prep) = prepare_scenario(BED);
    let s = &mut prep.sim;
    s.damping = 20.0;
    if deferred {
        s.run_steps(1500);
    } else {
        for _ in 0..1500 {
            s.step();
        }
    }
    assert!(!s.kick_pending());
    state_bits(&s.particles)
}

#[test]
fn deferred_closing_kicks_give_the_same_bits_as_full_steps() {
    assert_eq!(bed_bits(true), bed_bits(false));
}
