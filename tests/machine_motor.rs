//! The motor drive: a rapier dynamic body on a revolute joint, turned by a velocity motor with
//! a torque limit or a torque–speed curve; the particles' reaction slows it.

mod machine_common;
use arachis::machine::drive::rpm_to_rad;
use arachis::machine::Drive;
use arachis::particles::Sphere;
use arachis::Vec3;
use machine_common::*;

fn motor(rpm: f64, inertia: f64, limit: Option<f64>, curve: Option<Vec<(f64, f64)>>) -> Drive {
    Drive::Motor {
        rpm,
        axis: Vec3::y(),
        centre: Vec3::zeros(),
        inertia,
        mass: 1.0,
        torque_limit: limit,
        curve,
        initial_rpm: 0.0,
    }
}

#[test]
fn an_unloaded_motor_spins_up_at_its_torque_limit_and_holds_its_target() {
    // No particles: ω(t) = τ t / I until the target speed, then the target. Tolerances: speed
    // within 0.1 % of τt/I during the spin-up and of the target after it; the motor's work
    // equals the rotor's kinetic energy ½Iω² within 0.1 %; the reported motor torque is the
    // limit during the spin-up.
    let (inertia, tau) = (2e-4, 0.01);
    let target = rpm_to_rad(60.0);
    let dt = 1e-4;
    let it = interaction(0.5, 0.5);
    let mut sim = machine_sim(
        &[],
        &it,
        vec![part(
            "rotor",
            &drum(0.04, 0.02, 16),
            motor(60.0, inertia, Some(tau), None),
        )],
        Vec3::zeros(),
        dt,
    );
    let t_up = target * inertia / tau; // 0.126 s
    for k in 1..=3000 {
        sim.step();
        let m = sim.machine.as_ref().unwrap();
        let w = m.state(0).omega.y;
        let t = k as f64 * dt;
        let expected = (tau * t / inertia).min(target);
        if (t - t_up).abs() > 2.0 * dt {
            assert!(
                (w - expected).abs() < 1e-3 * target,
                "t = {t}: ω {w} vs {expected}"
            );
        }
        let meter = m.meters()[0].1;
        let ke = 0.5 * inertia * w * w;
        assert!(
            (meter.motor_work - ke).abs() <= 1e-3 * ke + 1e-12,
            "t = {t}: work {} vs {ke}",
            meter.motor_work
        );
        if t < t_up - 2.0 * dt {
            assert!(
                (meter.last.motor_torque - tau).abs() < 1e-9 * tau,
                "{}",
                meter.last.motor_torque
            );
        }
    }
    // The body turned through the angle of the speed history, about the axis only.
    let q = sim.machine.as_ref().unwrap().state(0).rotation;
    let axis = q.axis().map_or(Vec3::y(), |a| a.into_inner());
    assert!(axis.y.abs() > 1.0 - 1e-9, "axis {axis:?}");
}

#[test]
fn a_loaded_drum_slows_to_where_the_torque_speed_curve_meets_the_load() {
    // Spheres in a drum turned by a motor whose torque falls from 0.04 N·m at stall to 0 at
    // 60 rpm. The drum settles below 60 rpm; on average over the last 0.3 s the motor torque
    // equals minus the particles' torque about the axis (the rotor barely accelerates) within
    // 5 %, the motor torque lies on the curve at the drum's speed within 5 %, and the power
    // drawn by the particles equals torque × speed within 5 % of the motor's power.
    let (rd, l, r) = (0.04, 0.02, 2.5e-3);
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
    let curve = vec![(0.0, 0.04), (60.0, 0.0)];
    let it = interaction(0.5, 0.5);
    let dt = 2e-5;
    let mut sim = machine_sim(
        &spheres,
        &it,
        vec![part(
            "drum",
            &drum(rd, l, 32),
            motor(60.0, 2e-4, None, Some(curve.clone())),
        )],
        Vec3::new(0.0, 0.0, -9.81),
        dt,
    );
    sim.run_steps((0.5 / dt) as u64);
    let (mut motor_t, mut load_t, mut speed, mut power, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for _ in 0..(0.3 / dt) as u64 {
        sim.step();
        let m = sim.machine.as_ref().unwrap();
        let s = m.meters()[0].1.last;
        motor_t += s.motor_torque;
        load_t += s.axis_torque;
        speed += s.axis_speed;
        power += s.power;
        n += 1.0;
    }
    let (motor_t, load_t, speed, power) = (motor_t / n, load_t / n, speed / n, power / n);
    let rpm = speed * 60.0 / (2.0 * std::f64::consts::PI);
    eprintln!("motor {motor_t:.4e} N·m, load {load_t:.4e} N·m, {rpm:.2} rpm, power {power:.4e} W");
    assert!(rpm < 58.0 && rpm > 10.0, "{rpm} rpm");
    assert!(
        (motor_t + load_t).abs() < 0.05 * motor_t,
        "motor {motor_t} vs load {load_t}"
    );
    let on_curve = 0.04 * (1.0 - rpm / 60.0);
    assert!(
        (motor_t - on_curve).abs() < 0.05 * on_curve,
        "motor {motor_t} vs curve {on_curve}"
    );
    assert!(
        (power + motor_t * speed).abs() < 0.05 * motor_t * speed,
        "power {power}"
    );
}
