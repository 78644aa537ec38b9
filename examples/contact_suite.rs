//! Single-contact cases of the side-by-side suite against LIGGGHTS
//! (`bench/contacts_vs_liggghts.sh` runs them in both codes and prints the table):
//!
//! - `impact`: a sphere strikes a plane of its own material, or an equal sphere at rest, at
//!   `--speed` m/s and `--angle` degrees from the normal; prints the striker's tangential and
//!   normal velocity and its spin × R after the contact (no gravity).
//! - `roll`: a sphere rolls on a plane of its own material under gravity with type A rolling
//!   friction; prints its deceleration over `--time` seconds (least-squares slope of v(t)).
//!
//! ```sh
//! cargo run --release --example contact_suite -- impact --target plane --angle 75
//! cargo run --release --example contact_suite -- roll --rolling-friction 0.1
//! ```

use arachis::boundary::{Body, Surface};
use arachis::model::{Interaction, InteractionTable, Material, RollingModel};
use arachis::particles::{Particles, Sphere};
use arachis::solver::Simulation;
use arachis::walls::HalfSpace;
use arachis::Vec3;
use clap::{Args, Parser, Subcommand};

#[derive(Parser)]
#[command(about = "Single-contact cases of the LIGGGHTS side-by-side suite")]
struct Cli {
    #[command(subcommand)]
    case: Case,
}

#[derive(Subcommand)]
enum Case {
    /// Oblique impact on a plane or on an equal sphere at rest.
    Impact {
        #[command(flatten)]
        sphere: SphereArgs,
        /// What the sphere strikes: `plane` or `sphere`.
        #[arg(long, default_value = "plane")]
        target: String,
        /// Impact speed, m/s.
        #[arg(long, default_value_t = 3.9)]
        speed: f64,
        /// Angle of the velocity from the contact normal, degrees.
        #[arg(long, default_value_t = 75.0)]
        angle: f64,
    },
    /// Rolling on a plane under gravity with type A rolling friction.
    Roll {
        #[command(flatten)]
        sphere: SphereArgs,
        /// Initial speed (rolling without slip), m/s.
        #[arg(long, default_value_t = 0.1)]
        speed: f64,
        /// Time over which the deceleration is fitted, s.
        #[arg(long, default_value_t = 0.05)]
        time: f64,
    },
}

/// The sphere, its material and the contact's coefficients.
#[derive(Args)]
struct SphereArgs {
    /// Radius, m.
    #[arg(long, default_value_t = 5e-3)]
    radius: f64,
    /// Young's modulus, Pa.
    #[arg(long, default_value_t = 4.8e10)]
    young: f64,
    /// Poisson ratio.
    #[arg(long, default_value_t = 0.2)]
    poisson: f64,
    /// Density, kg/m³.
    #[arg(long, default_value_t = 2800.0)]
    density: f64,
    /// Coefficient of restitution.
    #[arg(long, default_value_t = 0.5)]
    restitution: f64,
    /// Sliding friction coefficient.
    #[arg(long, default_value_t = 0.35)]
    friction: f64,
    /// Rolling friction coefficient (type A).
    #[arg(long, default_value_t = 0.0)]
    rolling_friction: f64,
    /// Time step, s.
    #[arg(long, default_value_t = 1e-8)]
    step: f64,
}

impl SphereArgs {
    fn material(&self) -> Material {
        Material {
            name: "m".into(),
            density: self.density,
            shear_modulus: self.young / (2.0 * (1.0 + self.poisson)),
            poisson: self.poisson,
        }
    }

    /// A simulation of `spheres` among `bodies`, all of the one material.
    fn simulation(&self, spheres: &[Sphere], bodies: Vec<Body>, gravity: Vec3) -> Simulation {
        let it = Interaction {
            materials: ("m".into(), "m".into()),
            restitution: self.restitution,
            friction: self.friction,
            rolling_friction: self.rolling_friction,
            rolling: RollingModel::ConstantTorque,
            bond: None,
        };
        let mats = vec![self.material()];
        let table = InteractionTable::new(&mats, &[((0, 0), &it)]);
        let mut p = Particles::default();
        for s in spheres {
            p.push(s, self.density);
        }
        Simulation::new(mats, table, p, bodies, gravity, self.step, None)
    }
}

/// The plane z = 0, of material 0, facing +z.
fn floor() -> Body {
    Body {
        name: "floor".into(),
        material: 0,
        surface: Surface::Planes(vec![HalfSpace {
            point: Vec3::zeros(),
            normal: Vec3::z(),
            velocity: Vec3::zeros(),
        }]),
        reference: Vec3::zeros(),
        velocity: Vec3::zeros(),
        omega: Vec3::zeros(),
    }
}

/// Runs the impact until the spheres part; prints the striker's velocities in the contact
/// frame (normal +z for the plane, the line of centres for the sphere).
fn impact(a: &SphereArgs, target: &str, speed: f64, angle: f64) -> Result<(), String> {
    let r = a.radius;
    let th = angle.to_radians();
    let v = Vec3::new(speed * th.sin(), 0.0, -speed * th.cos());
    let gap = 1e-4 * r;
    let mut striker = Sphere::new(Vec3::new(0.0, 0.0, r + gap), r, 0);
    striker.velocity = v;
    let mut sim = match target {
        "plane" => a.simulation(&[striker], vec![floor()], Vec3::zeros()),
        "sphere" => {
            // The target sits below the striker on the line of centres (−z), at rest.
            striker.position = Vec3::new(0.0, 0.0, 2.0 * r + gap);
            let rest = Sphere::new(Vec3::zeros(), r, 0);
            a.simulation(&[striker, rest], vec![], Vec3::zeros())
        }
        other => return Err(format!("--target must be plane or sphere, got {other}")),
    };
    let mut touched = false;
    for _ in 0..100_000_000u64 {
        sim.step();
        let touching = sim.boundary_contacts() + sim.pair_contacts() > 0;
        if touching {
            touched = true;
        } else if touched {
            break;
        }
    }
    if !touched {
        return Err("the spheres never touched".into());
    }
    let (vel, w) = (sim.particles.velocity[0], sim.particles.omega[0]);
    println!("vt={:.6} vn={:.6} spinR={:.6}", vel.x, vel.z, w.y * r);
    Ok(())
}

/// Rolls the sphere from its static overlap and fits the deceleration.
fn roll(a: &SphereArgs, speed: f64, time: f64) -> Result<(), String> {
    let (r, g) = (a.radius, 9.81);
    let mat = a.material();
    let m = a.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    // Static overlap on a plane of the same material: mg = (4/3) E* √R δ^{3/2}, with
    // 1/E* = 2(1 − ν²)/E.
    let e_star = mat.young() / (2.0 * (1.0 - mat.poisson.powi(2)));
    let d = (3.0 * m * g / (4.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    let mut s = Sphere::new(Vec3::new(0.0, 0.0, r - d), r, 0);
    s.velocity = Vec3::new(speed, 0.0, 0.0);
    s.omega = Vec3::new(0.0, speed / r, 0.0);
    let mut sim = a.simulation(&[s], vec![floor()], Vec3::new(0.0, 0.0, -g));
    let mut samples = Vec::new();
    let every = ((time / a.step) as u64 / 200).max(1);
    while sim.time < time {
        sim.step();
        if sim.steps.is_multiple_of(every) {
            samples.push((sim.time, sim.particles.velocity[0].x));
        }
    }
    let n = samples.len() as f64;
    let mt = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let mv = samples.iter().map(|s| s.1).sum::<f64>() / n;
    let (num, den) = samples.iter().fold((0.0, 0.0), |(a, b), (t, v)| {
        (a + (t - mt) * (v - mv), b + (t - mt).powi(2))
    });
    println!(
        "decel={:.6} v_end={:.6}",
        -num / den,
        sim.particles.velocity[0].x
    );
    Ok(())
}

fn main() {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let cli = Cli::parse();
    let result = match &cli.case {
        Case::Impact {
            sphere,
            target,
            speed,
            angle,
        } => impact(sphere, target, *speed, *angle),
        Case::Roll {
            sphere,
            speed,
            time,
        } => roll(sphere, *speed, *time),
    };
    if let Err(e) = result {
        eprintln!("contact_suite: {e}");
        std::process::exit(2);
    }
}
