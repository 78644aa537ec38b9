//! A bonded wheel of small shell spheres (a ring of touching spheres in the vertical plane, a
//! stand-in for a pod's shell in its cross-section) rolling down a steel incline with type A
//! rolling friction, against the closed form of EDEM's constant directional torque: each
//! contact sphere resists with μr·Fn·r, so the wheel loses the moment μr·r·M g cos θ and rolls
//! at a = g (sin θ − μr (r/R) cos θ) / (1 + I/(M R²)), R the distance from its centre to the
//! plane. Prints the fitted acceleration with and without rolling friction and the closed forms.
//! The ring lies in the x–z plane and all loads stay in it, so it cannot fall over.
//!
//! ```sh
//! cargo run --release --example rolling_cluster                  # the paper's 0.2 mm spheres
//! cargo run --release --example rolling_cluster -- --radius 8e-4 --ring 1.2e-2 --angle 8
//! cargo run --release --example rolling_cluster -- --uncapped    # EDEM's type A, no cap
//! ```

use arachis::bonds::BondCreation;
use arachis::boundary::{Body, Surface};
use arachis::model::{BondParams, Interaction, InteractionTable, Material, RollingModel};
use arachis::particles::{Particles, Sphere};
use arachis::solver::Simulation;
use arachis::walls::HalfSpace;
use arachis::Vec3;
use clap::Parser;

#[derive(Parser)]
#[command(about = "A bonded wheel rolling down an incline with type A rolling friction")]
struct Cli {
    /// Incline angle, degrees.
    #[arg(long, default_value_t = 5.0)]
    angle: f64,
    /// Rolling friction of shell spheres on steel (the paper's shell–steel value).
    #[arg(long, default_value_t = 0.128)]
    rolling_friction: f64,
    /// Rolling friction between the wheel's own (bonded, touching) spheres (the paper's
    /// shell–shell value).
    #[arg(long, default_value_t = 0.33)]
    pair_rolling_friction: f64,
    /// Sphere radius, m (the paper's shell spheres).
    #[arg(long, default_value_t = 2e-4)]
    radius: f64,
    /// Radius of the ring of sphere centres, m (about a pod's half width).
    #[arg(long, default_value_t = 6e-3)]
    ring: f64,
    /// EDEM's type A without the cap (`ConstantTorqueUncapped`) instead of the default, which
    /// caps it at pods.
    #[arg(long)]
    uncapped: bool,
    /// Time rolled, s (the acceleration is fitted over its second half).
    #[arg(long, default_value_t = 0.2)]
    time: f64,
}

/// The ball's rolling: fitted acceleration along the slope (m/s²), mass (kg), moment of
/// inertia about its centre (kg·m², the mean over axes) and the number of spheres.
struct Rolled {
    accel: f64,
    mass: f64,
    inertia: f64,
    spheres: usize,
}

/// Rolls the wheel of `c` down the incline with rolling friction `mu_r` on steel.
fn roll(c: &Cli, mu_r: f64) -> Rolled {
    let (mats, table) = materials(c, mu_r);
    let th = c.angle.to_radians();
    let normal = Vec3::new(-th.sin(), 0.0, th.cos());
    let p = ring(c, normal);
    let (mass, inertia) = mass_and_inertia(&p);
    let g = Vec3::new(0.0, 0.0, -9.81);
    let m_min = p.mass.iter().cloned().fold(f64::INFINITY, f64::min);
    let kn_a = 7.81e10 * std::f64::consts::PI * c.radius * c.radius;
    let dt = 0.1 * 2.0 * (m_min / kn_a).sqrt();
    let spheres = p.len();
    let mut sim = Simulation::new(mats, table, p, vec![incline(normal)], g, dt, None);
    // Neighbours sit a hair more than 2r apart (the ring's count is rounded down): bond
    // what lies within 1 % of touching, which reaches no second neighbour.
    let bonds = sim.create_bonds(
        &BondCreation {
            time: 0.0,
            contact_radius_factor: 1.01,
        },
        1,
    );
    assert_eq!(bonds, spheres, "the ring must close: one bond per sphere");
    Rolled {
        accel: slope_acceleration(&mut sim, c, mass),
        mass,
        inertia,
        spheres,
    }
}

/// The shell and steel materials and their interactions: unbreakable bonds between shell
/// spheres, rolling friction `mu_r` on steel.
fn materials(c: &Cli, mu_r: f64) -> (Vec<Material>, InteractionTable) {
    let shell = Material {
        name: "shell".into(),
        density: 1400.0,
        shear_modulus: 1.589e7,
        poisson: 0.35,
    };
    let steel = Material {
        name: "steel".into(),
        density: 7800.0,
        shear_modulus: 7.1e10,
        poisson: 0.3,
    };
    let model = if c.uncapped {
        RollingModel::ConstantTorqueUncapped
    } else {
        RollingModel::ConstantTorque
    };
    // Unbreakable bonds of the paper's stiffness: the ball stays one rigid body.
    let bonded = Interaction {
        materials: ("shell".into(), "shell".into()),
        restitution: 0.38,
        friction: 0.42,
        rolling_friction: c.pair_rolling_friction,
        rolling: model,
        bond: Some(BondParams {
            normal_stiffness: 7.81e10,
            shear_stiffness: 9.0e8,
            normal_strength: 1e15,
            shear_strength: 1e15,
            disk_scale: 1.0,
            scatter: None,
        }),
    };
    let on_steel = Interaction {
        materials: ("shell".into(), "steel".into()),
        restitution: 0.57,
        friction: 0.378,
        rolling_friction: mu_r,
        rolling: model,
        bond: None,
    };
    let mats = vec![shell, steel];
    let table = InteractionTable::new(&mats, &[((0, 0), &bonded), ((0, 1), &on_steel)]);
    (mats, table)
}

/// Touching spheres around the ring, the lowest one resting on the incline of unit `normal`.
fn ring(c: &Cli, normal: Vec3) -> Particles {
    let (r, rc) = (c.radius, c.ring);
    let count = (std::f64::consts::PI / (r / rc).asin()).floor() as usize;
    let mut p = Particles::default();
    let centre = normal * (rc + r * (1.0 - 1e-4));
    for k in 0..count {
        let phi = 2.0 * std::f64::consts::PI * k as f64 / count as f64;
        let mut s = Sphere::new(centre + Vec3::new(phi.sin(), 0.0, -phi.cos()) * rc, r, 0);
        s.cluster = 0;
        p.push(&s, 1400.0);
    }
    p
}

/// The wheel's mass (kg) and moment of inertia about its axis (y) through its centre of mass
/// (kg·m²).
fn mass_and_inertia(p: &Particles) -> (f64, f64) {
    let (mass, com) = {
        let m: f64 = p.mass.iter().sum();
        let x: Vec3 = p.position.iter().zip(&p.mass).map(|(x, m)| x * *m).sum();
        (m, x / m)
    };
    let inertia = p
        .position
        .iter()
        .zip(p.mass.iter().zip(&p.inertia))
        .map(|(x, (m, i))| {
            let d = x - com;
            i + m * (d.x * d.x + d.z * d.z)
        })
        .sum::<f64>();
    (mass, inertia)
}

/// The steel incline through the origin, of unit `normal`.
fn incline(normal: Vec3) -> Body {
    Body {
        name: "incline".into(),
        material: 1,
        surface: Surface::Planes(vec![HalfSpace {
            point: Vec3::zeros(),
            normal,
            velocity: Vec3::zeros(),
        }]),
        reference: Vec3::zeros(),
        velocity: Vec3::zeros(),
        omega: Vec3::zeros(),
    }
}

/// Rolls `sim` for the time of `c`; the acceleration down the slope (m/s²), a least-squares
/// fit of the wheel's velocity (total `mass`, kg) over the second half.
fn slope_acceleration(sim: &mut Simulation, c: &Cli, mass: f64) -> f64 {
    let th = c.angle.to_radians();
    // Down the slope: −x tilted by θ.
    let down = Vec3::new(-th.cos(), 0.0, -th.sin());
    let mut samples = Vec::new();
    while sim.time < c.time {
        sim.run_steps(200);
        let p = &sim.particles;
        let v: Vec3 = p
            .velocity
            .iter()
            .zip(&p.mass)
            .map(|(v, m)| v * *m)
            .sum::<Vec3>()
            / mass;
        if sim.time > 0.5 * c.time {
            samples.push((sim.time, v.dot(&down)));
        }
    }
    let k = samples.len() as f64;
    let mt = samples.iter().map(|s| s.0).sum::<f64>() / k;
    let mv = samples.iter().map(|s| s.1).sum::<f64>() / k;
    let (num, den) = samples.iter().fold((0.0, 0.0), |(a, b), (t, v)| {
        (a + (t - mt) * (v - mv), b + (t - mt).powi(2))
    });
    num / den
}

fn main() {
    let c = Cli::parse();
    let with = roll(&c, c.rolling_friction);
    let without = roll(&c, 0.0);
    let th = c.angle.to_radians();
    let arm = c.ring + c.radius;
    let k = with.inertia / (with.mass * arm * arm);
    let g = 9.81;
    let free = g * th.sin() / (1.0 + k);
    let resisted = g * (th.sin() - c.rolling_friction * (c.radius / arm) * th.cos()) / (1.0 + k);
    println!(
        "wheel: {} spheres of {} mm on a {} mm ring, I/(M R²) {:.3}; incline {}°",
        with.spheres,
        c.radius * 1e3,
        c.ring * 1e3,
        k,
        c.angle
    );
    println!(
        "acceleration without rolling friction: {:.5} m/s² (closed form, round wheel: {:.5})",
        without.accel, free
    );
    println!(
        "acceleration with μr {}: {:.5} m/s² (closed form, constant torque: {:.5})",
        c.rolling_friction, with.accel, resisted
    );
    println!(
        "slowing by rolling friction: {:.5} m/s² (closed form {:.5}), ratio {:.3}",
        without.accel - with.accel,
        free - resisted,
        (without.accel - with.accel) / (free - resisted)
    );
}
