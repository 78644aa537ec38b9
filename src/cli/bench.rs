//! `arachis bench bonds`: bond updates per second on a bonded block (the Yade anchor's
//! geometry, scaled to the requested bond count).

use arachis::error::Error;
use arachis::io::document::Override;
use arachis::scenario::Scenario;
use clap::{Args, Subcommand};
use std::time::Instant;

/// Arguments of `arachis bench`.
#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchKind,
}

/// What to benchmark.
#[derive(Subcommand)]
pub enum BenchKind {
    /// A simple-cubic block of bonded spheres (r = 1 mm, ρ = 1400 kg/m³, E = 50 MPa) falling
    /// onto a plate, as in the Yade anchor; reports bond updates and particle-steps per second.
    Bonds {
        /// Approximate number of bonds (the block is n³ spheres with 3n²(n − 1) bonds).
        #[arg(long, default_value_t = 100_000)]
        bonds: usize,
        /// Steps to time (after 10 warm-up steps).
        #[arg(long, default_value_t = 200)]
        steps: u64,
    },
}

/// Runs the command.
pub fn run(a: BenchArgs) -> Result<(), Error> {
    match a.what {
        BenchKind::Bonds { bonds, steps } => bench_bonds(bonds, steps),
    }
}

fn bench_bonds(bonds: usize, steps: u64) -> Result<(), Error> {
    let mut n = 2usize;
    while 3 * n * n * (n - 1) < bonds {
        n += 1;
    }
    let text = format!(
        r#"Scenario(
    materials: [
        (name: "m", density: 1400.0, shear_modulus: 1.923e7, poisson: 0.3),
        (name: "plate", density: 7800.0, shear_modulus: 7.7e10, poisson: 0.3),
    ],
    interactions: [
        (materials: ("m", "m"), restitution: 0.5, friction: 0.4,
         bond: (normal_stiffness: 2.5e10, shear_stiffness: 1e10, normal_strength: 2e5, shear_strength: 2e5)),
        (materials: ("m", "plate"), restitution: 0.5, friction: 0.4),
    ],
    particles: [Block(material: "m", corner: (0, 0, 0.006), counts: ({n}, {n}, {n}), radius: 0.001)],
    walls: [Plane(name: "plate", point: (0, 0, 0), normal: (0, 0, 1), material: "plate")],
    duration: 1.0,
    output: (snapshot_every: 0),
)"#
    );
    let dir = std::env::temp_dir().join(format!("arachis-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let path = dir.join("bonded_block.ron");
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    let (sc, doc) = Scenario::load(&path, &[] as &[Override])?;
    let mut sim = sc.prepare(&doc)?.sim;
    let _ = std::fs::remove_dir_all(&dir);
    sim.run_steps(10);
    let start = Instant::now();
    sim.run_steps(steps);
    let wall = start.elapsed().as_secs_f64();
    let nb = sim.bonds.intact();
    println!(
        "BENCH bonds spheres={} bonds={} steps={steps} dt={:.3e} threads={} wall={wall:.3} s \
         bond_updates_per_s={:.3e} particle_steps_per_s={:.3e}",
        sim.particles.len(),
        nb,
        sim.dt,
        rayon::current_num_threads(),
        nb as f64 * steps as f64 / wall,
        sim.particles.len() as f64 * steps as f64 / wall
    );
    Ok(())
}
