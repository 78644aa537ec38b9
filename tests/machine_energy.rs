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

#[test]
fn motor_work_equals_dissipation_plus_particle_energy_change_over_a_revolution() {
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
        torque_limit: Some(0.5),
        curve: None,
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
    let settle = (0.15 / dt).round() as usize;
    let revolution = (1.0 / dt).round() as usize; // 60 rpm
    sim.run_steps(settle as u64);
    let b0 = budget(&sim, inertia);
    sim.run_steps(revolution as u64);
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
    assert!((speed / rpm_to_rad(60.0) - 1.0).abs() < 0.02, "speed {speed}");
    assert!(w > 0.0 && d > 0.5 * w, "motor {w}, dissipated {d}");
    assert!(
        (w - (d + de + dr)).abs() < 0.05 * w,
        "motor work {w} vs dissipated {d} + particles {de} + rotor {dr}"
    );
}
