//! Energy balance in a drum turned by the motor drive: the motor's work equals the energy
//! dissipated in the contacts plus the change of the particles' energy (and of the rotor's
//! kinetic energy), over a full revolution.
//!
//! The three terms are measured independently:
//! - motor work: from rapier, Σ J ω̄ over the steps, J the motor's angular impulse of the step
//!   (read back from the revolute joint) and ω̄ the mean rotor speed over the step;
//! - dissipation: summed in the contact laws at every evaluation, from the power of the
//!   normal and tangential damping forces and of sliding friction (the work of the tangential
//!   force less the change of the tangential spring's energy), particle–particle and
//!   particle–drum alike;
//! - particle energy: kinetic, rotational and gravitational from the particle states, plus the
//!   elastic energy held in the contacts' normal overlaps and tangential springs.

mod machine_common;
use arachis::machine::drive::rpm_to_rad;
use arachis::machine::Drive;
use arachis::particles::Sphere;
use arachis::solver::Simulation;
use arachis::Vec3;
use machine_common::*;

struct Budget {
    motor: f64,
    dissipated: f64,
    particles: f64,
    rotor: f64,
}

fn budget(sim: &Simulation, inertia: f64) -> Budget {
    let m = sim.machine.as_ref().unwrap();
    let w = m.state(0).omega.y;
    Budget {
        motor: m.meters()[0].1.motor_work,
        dissipated: sim.dissipated_energy(),
        particles: sim.particles.kinetic_energy()
            + sim.particles.rotational_energy()
            + sim.potential_energy()
            + sim.elastic_energy(),
        rotor: 0.5 * inertia * w * w,
    }
}

fn drum_run(torque_limit: Option<f64>, curve: Option<Vec<(f64, f64)>>) {
    // Tolerance: |W_motor − (D + ΔE_particles + ΔE_rotor)| < 5 % of W_motor, over the
    // revolution that follows 0.15 s of spin-up and settling. The dissipated energy must also
    // be most of the motor's work (the balance is not met by a trivial zero).
    let (rd, l) = (0.04, 0.02);
    let r = 2.5e-3;
    let pitch = 5.2e-3;
    let mut spheres = Vec::new();
    for iy in 0..3 {
        for iz in 0..7 {
            for ix in -7..=7 {
                let p = Vec3::new(
                    ix as f64 * pitch,
                    0.0045 + iy as f64 * pitch,
                    -0.0026 - iz as f64 * pitch,
                );
                if Vec3::new(p.x, 0.0, p.z).norm() < rd - r - 1e-4 {
                    spheres.push(Sphere::new(p, r, 0));
                }
            }
        }
    }
    let inertia = 2e-4;
    let drive = Drive::Motor {
        rpm: 60.0,
        axis: Vec3::y(),
        centre: Vec3::zeros(),
        inertia,
        mass: 1.0,
        torque_limit,
        curve: curve.clone(),
        initial_rpm: 0.0,
    };
    let it = interaction(0.5, 0.5);
    let dt = 2e-5;
    let mut sim = machine_sim(
        &spheres,
        &it,
        vec![part("drum", &drum(rd, l, 32), drive)],
        Vec3::new(0.0, 0.0, -9.81),
        dt,
    );
    sim.track_energy = true;
    let settle = (0.15 / dt).round() as u64;
    sim.run_steps(settle);
    let b0 = budget(&sim, inertia);
    // One full revolution of the drum, however fast the load lets it turn.
    let mut turned = 0.0;
    while turned < 2.0 * std::f64::consts::PI {
        sim.step();
        turned += sim.machine.as_ref().unwrap().state(0).omega.y * dt;
    }
    let b1 = budget(&sim, inertia);
    let w = b1.motor - b0.motor;
    let d = b1.dissipated - b0.dissipated;
    let de = b1.particles - b0.particles;
    let dr = b1.rotor - b0.rotor;
    let speed = sim.machine.as_ref().unwrap().state(0).omega.y;
    eprintln!(
        "{} spheres: motor work {w:.6e} J, dissipated {d:.6e} J, Δ particle energy {de:.6e} J, \
         Δ rotor energy {dr:.6e} J, balance error {:.3} %, speed {speed:.4} rad/s",
        spheres.len(),
        100.0 * (w - d - de - dr) / w
    );
    assert!(spheres.len() > 100);
    if curve.is_none() {
        assert!(
            (speed / rpm_to_rad(60.0) - 1.0).abs() < 0.02,
            "speed {speed}"
        );
    } else {
        // The curve's torque cannot hold 60 rpm against the load: the drum runs slower.
        assert!(speed < 0.97 * rpm_to_rad(60.0), "speed {speed}");
    }
    assert!(w > 0.0 && d > 0.5 * w, "motor {w}, dissipated {d}");
    assert!(
        (w - (d + de + dr)).abs() < 0.05 * w,
        "motor work {w} vs dissipated {d} + particles {de} + rotor {dr}"
    );
}

#[test]
fn motor_work_equals_dissipation_plus_particle_energy_change_over_a_revolution() {
    // The motor holds 60 rpm (its 0.5 N·m limit is far above the load).
    drum_run(Some(0.5), None);
}

#[test]
fn energy_balance_holds_when_the_load_slows_a_torque_speed_curve_motor() {
    // A motor whose torque falls linearly from 0.05 N·m at stall to 0 at 60 rpm: the drum
    // turns where the curve meets the load, below 60 rpm, and its speed follows the load.
    drum_run(None, Some(vec![(0.0, 0.05), (60.0, 0.0)]));
}
