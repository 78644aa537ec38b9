//! The step check (docs/physics.md, "The step check") against the closed-form critical steps
//! of two equal spheres joined by one element of each stiff mode, and the dynamics: a step just
//! above a mode's closed-form limit blows that mode up; the check's own limit (2 % inside it) holds.
//!
//! Closed forms, two equal free spheres (mass m, inertia I = 0.4 m R²) or one sphere on a fixed
//! mesh, undamped (restitution 1): Δt_c = 2/ω with
//! - bond normal ω² = 2 kn A / m, bond twist ω² = 2 kt J / I, bond bending ω² = 2 kn I_b / I;
//! - bond shear (the spring at the contact point, lever a = R): ω² = 2 kt A (1/m + a²/I);
//! - Hertz normal ω² = 2 Sn / m, Sn = 2E*√(R*δ); Mindlin tangential ω² = 2 St (1/m + a²/I),
//!   St = 8G*√(R*δ), a = R − δ/2; on a mesh the partner does not move (ω² = S/m, S (1/m + a²/I)).
//!
//! The check is exact for the modes along one axis; for the shear modes it bounds the
//! coupled translation–rotation block by its row sums, within 16 % below the closed form.

mod machine_common;
use arachis::bonds::BondCreation;
use arachis::machine::Drive;
use arachis::model::{BondParams, Interaction, InteractionTable, Material, RollingModel};
use arachis::particles::{Particles, Sphere};
use arachis::solver::stability::{check_step, critical_step, StiffMode};
use arachis::solver::Simulation;
use arachis::Vec3;
use machine_common::{e_star_wall, grid_plane, machine_sim, part, soft};
use nalgebra::Rotation3;
use std::f64::consts::PI;

const R: f64 = 1e-3;
const RHO: f64 = 1000.0;

fn mass() -> f64 {
    RHO * 4.0 / 3.0 * PI * R.powi(3)
}

fn inertia() -> f64 {
    0.4 * mass() * R * R
}

fn bonded_material() -> Material {
    Material {
        name: "m".into(),
        density: RHO,
        shear_modulus: 1e7,
        poisson: 0.25,
    }
}

/// Two touching spheres along x joined by one bond (R_B = R), undamped.
fn bonded_pair(kn: f64, kt: f64) -> Simulation {
    let mats = vec![bonded_material()];
    let it = Interaction {
        materials: ("m".into(), "m".into()),
        restitution: 1.0,
        friction: 0.5,
        rolling_friction: 0.0,
        rolling: RollingModel::ConstantTorque,
        bond: Some(BondParams {
            normal_stiffness: kn,
            shear_stiffness: kt,
            normal_strength: 1e30,
            shear_strength: 1e30,
            disk_scale: 1.0,
            scatter: None,
        }),
    };
    let table = InteractionTable::new(&mats, &[((0, 0), &it)]);
    let mut p = Particles::default();
    for x in [0.0, 2.0 * R] {
        let mut s = Sphere::new(Vec3::new(x, 0.0, 0.0), R, 0);
        s.cluster = 0;
        p.push(&s, RHO);
    }
    let mut sim = Simulation::new(mats, table, p, vec![], Vec3::zeros(), 1e-9, None);
    assert_eq!(sim.create_bonds(&BondCreation::default(), 0), 1);
    sim
}

/// Two spheres of the soft material overlapping by `delta` along x (no bond), undamped.
fn contact_pair(delta: f64) -> Simulation {
    let it = machine_common::interaction(1.0, 0.5);
    let (mats, table) = machine_common::table(&it);
    let mut p = Particles::default();
    for x in [0.0, 2.0 * R - delta] {
        p.push(&Sphere::new(Vec3::new(x, 0.0, 0.0), R, 0), mats[0].density);
    }
    Simulation::new(mats, table, p, vec![], Vec3::zeros(), 1e-9, None)
}

/// One sphere of the soft material pressed `delta` into a fixed mesh plate (z = 0).
fn mesh_contact(delta: f64) -> Simulation {
    let it = machine_common::interaction(1.0, 0.5);
    let plate = grid_plane(2, 0.02, &Rotation3::identity());
    let mut sim = machine_sim(
        &[Sphere::new(Vec3::new(0.001, 0.002, R - delta), R, 0)],
        &it,
        vec![part("plate", &plate, Drive::Fixed)],
        Vec3::zeros(),
        1e-9,
    );
    sim.step_forces_only();
    assert_eq!(sim.boundary_contacts(), 1);
    sim
}

/// The check's limit for `mode` alone.
fn limit(sim: &mut Simulation, mode: StiffMode) -> f64 {
    sim.step_forces_only();
    critical_step(sim, Some(mode))
        .expect("a stiff element")
        .step
}

/// The check refuses a step 1 % above `closed` (the mode's own closed-form limit) and accepts
/// the check's whole-state limit.
fn refuses_above(sim: &mut Simulation, closed: f64) {
    sim.dt = 1.01 * closed;
    let e = check_step(sim).expect_err("a step above the mode's limit must be refused");
    assert!(e.contains("exceeds the critical step"), "{e}");
    sim.step_forces_only();
    let all = critical_step(sim, None).unwrap().step;
    assert!(
        all <= closed * (1.0 + 1e-12),
        "whole-state {all} > mode {closed}"
    );
    sim.dt = all;
    check_step(sim).expect("the check's own limit is accepted");
}

/// Largest kinetic energy over `steps` steps of `dt` relative to the first (counted up to
/// 10⁶), infinite when a value stops being finite.
fn energy_growth(mut sim: Simulation, dt: f64, steps: usize) -> f64 {
    sim.dt = dt;
    let e0 = sim.particles.kinetic_energy() + sim.particles.rotational_energy();
    let mut worst: f64 = 1.0;
    for _ in 0..steps {
        sim.step();
        let e = sim.particles.kinetic_energy() + sim.particles.rotational_energy();
        if !e.is_finite() {
            return f64::INFINITY;
        }
        worst = worst.max(e / e0);
        if worst > 1e6 {
            break;
        }
    }
    worst
}

/// `make` builds the excited pair afresh for each run.
fn assert_blows_up_above_and_holds_at_check(make: impl Fn() -> Simulation, closed: f64) {
    let mut probe = make();
    probe.step_forces_only();
    let check = critical_step(&probe, None).unwrap().step;
    let above = energy_growth(make(), 1.05 * closed, 3000);
    assert!(
        above > 1e6,
        "1.05 × the closed-form step: energy grew only {above}×"
    );
    // At exactly 2/ω velocity Verlet is marginal (amplitudes grow linearly): 2 % below.
    let at = energy_growth(make(), 0.98 * check, 3000);
    assert!(at < 2.0, "at 0.98 × the check's step: energy grew {at}×");
}

#[test]
fn bond_normal_limit_is_the_closed_form() {
    let (kn, kt) = (1e10, 1e8);
    let mut sim = bonded_pair(kn, kt);
    let a = PI * R * R;
    let closed = 2.0 / (2.0 * kn * a / mass()).sqrt();
    let got = limit(&mut sim, StiffMode::BondNormal);
    assert!((got / closed - 1.0).abs() < 1e-9, "{got} vs {closed}");
    refuses_above(&mut sim, closed);
    let excited = || {
        let mut sim = bonded_pair(kn, kt);
        sim.particles.velocity[0] = Vec3::new(-0.01, 0.0, 0.0);
        sim.particles.velocity[1] = Vec3::new(0.01, 0.0, 0.0);
        sim
    };
    assert_blows_up_above_and_holds_at_check(excited, closed);
}

#[test]
fn bond_shear_limit_is_within_the_row_sum_bound_of_the_closed_form() {
    let (kn, kt) = (1e9, 1e11);
    let mut sim = bonded_pair(kn, kt);
    let a = PI * R * R;
    let closed = 2.0 / (2.0 * kt * a * (1.0 / mass() + R * R / inertia())).sqrt();
    let got = limit(&mut sim, StiffMode::BondShear);
    assert!(
        got <= closed && got > 0.84 * closed,
        "{got} vs closed form {closed}"
    );
    refuses_above(&mut sim, closed);
    let excited = || {
        let mut sim = bonded_pair(kn, kt);
        sim.particles.velocity[0] = Vec3::new(0.0, -0.01, 0.0);
        sim.particles.velocity[1] = Vec3::new(0.0, 0.01, 0.0);
        sim
    };
    assert_blows_up_above_and_holds_at_check(excited, closed);
}

#[test]
fn bond_twist_limit_is_the_closed_form() {
    let (kn, kt) = (1e10, 1e10);
    let mut sim = bonded_pair(kn, kt);
    let j = PI * R.powi(4) / 2.0;
    let closed = 2.0 / (2.0 * kt * j / inertia()).sqrt();
    let got = limit(&mut sim, StiffMode::BondTwist);
    assert!((got / closed - 1.0).abs() < 1e-9, "{got} vs {closed}");
    refuses_above(&mut sim, closed);
    let excited = || {
        let mut sim = bonded_pair(kn, kt);
        sim.particles.omega[0] = Vec3::new(-1.0, 0.0, 0.0);
        sim.particles.omega[1] = Vec3::new(1.0, 0.0, 0.0);
        sim
    };
    assert_blows_up_above_and_holds_at_check(excited, closed);
}

#[test]
fn bond_bending_limit_is_the_closed_form() {
    let (kn, kt) = (1e10, 1e8);
    let mut sim = bonded_pair(kn, kt);
    let i_b = PI * R.powi(4) / 4.0;
    let closed = 2.0 / (2.0 * kn * i_b / inertia()).sqrt();
    let got = limit(&mut sim, StiffMode::BondBending);
    assert!((got / closed - 1.0).abs() < 1e-9, "{got} vs {closed}");
    refuses_above(&mut sim, closed);
    let excited = || {
        let mut sim = bonded_pair(kn, kt);
        sim.particles.omega[0] = Vec3::new(0.0, 0.0, -1.0);
        sim.particles.omega[1] = Vec3::new(0.0, 0.0, 1.0);
        sim
    };
    assert_blows_up_above_and_holds_at_check(excited, closed);
}

/// E* and G* of two spheres of the soft material: E/(2(1 − ν²)), G/(2(2 − ν)).
fn soft_stars() -> (f64, f64) {
    let m = soft("a");
    (
        m.young() / (2.0 * (1.0 - m.poisson * m.poisson)),
        m.shear_modulus / (2.0 * (2.0 - m.poisson)),
    )
}

#[test]
fn hertz_normal_limit_is_the_closed_form_at_the_overlap_reached() {
    let delta = 0.05 * R;
    let mut sim = contact_pair(delta);
    let (e_star, _) = soft_stars();
    let m = sim.particles.mass[0];
    let sn = 2.0 * e_star * (0.5 * R * delta).sqrt();
    let closed = 2.0 / (2.0 * sn / m).sqrt();
    let got = limit(&mut sim, StiffMode::ContactNormal);
    assert!((got / closed - 1.0).abs() < 1e-9, "{got} vs {closed}");
    // Deeper overlaps are stiffer: the limit falls as δ^-1/4.
    let mut deeper = contact_pair(16.0 * delta);
    let deep = limit(&mut deeper, StiffMode::ContactNormal);
    assert!(
        (deep / (0.5 * closed) - 1.0).abs() < 1e-9,
        "{deep} vs {}",
        0.5 * closed
    );
    refuses_above(&mut sim, closed);
}

#[test]
fn mindlin_tangential_limit_is_within_the_row_sum_bound_of_the_closed_form() {
    let delta = 0.05 * R;
    let mut sim = contact_pair(delta);
    let (_, g_star) = soft_stars();
    let (m, i) = (sim.particles.mass[0], sim.particles.inertia[0]);
    let st = 8.0 * g_star * (0.5 * R * delta).sqrt();
    let a = R - 0.5 * delta;
    let closed = 2.0 / (2.0 * st * (1.0 / m + a * a / i)).sqrt();
    let got = limit(&mut sim, StiffMode::ContactTangential);
    assert!(
        got <= closed && got > 0.84 * closed,
        "{got} vs closed form {closed}"
    );
    refuses_above(&mut sim, closed);
}

#[test]
fn mesh_contact_normal_limit_is_the_closed_form() {
    let delta = 0.05 * R;
    let mut sim = mesh_contact(delta);
    let m = sim.particles.mass[0];
    let sn = 2.0 * e_star_wall() * (R * delta).sqrt();
    let closed = 2.0 / (sn / m).sqrt();
    let got = limit(&mut sim, StiffMode::BoundaryNormal);
    assert!((got / closed - 1.0).abs() < 1e-6, "{got} vs {closed}");
    refuses_above(&mut sim, closed);
}

#[test]
fn mesh_contact_tangential_limit_is_within_the_row_sum_bound_of_the_closed_form() {
    let delta = 0.05 * R;
    let mut sim = mesh_contact(delta);
    let (_, g_star) = soft_stars();
    let (mass, i) = (sim.particles.mass[0], sim.particles.inertia[0]);
    let st = 8.0 * g_star * (R * delta).sqrt();
    let a = R - delta;
    let closed = 2.0 / (st * (1.0 / mass + a * a / i)).sqrt();
    let got = limit(&mut sim, StiffMode::BoundaryTangential);
    assert!(
        got <= closed * (1.0 + 1e-6) && got > 0.84 * closed,
        "{got} vs closed form {closed}"
    );
    refuses_above(&mut sim, closed);
}
