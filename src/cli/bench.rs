//! `arachis bench`: bond updates per second on a bonded block (the Yade anchor's geometry,
//! scaled to the requested bond count), memory per particle, and the step of a stored run
//! (a checkpoint) phase by phase.

use arachis::error::Error;
use arachis::io::document::Override;
use arachis::run::RunState;
use arachis::scenario::Scenario;
use arachis::solver::phase_clock::Phase;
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
    /// Memory per particle: a settling lattice bed of about `particles` spheres (the
    /// `settle` scenario's spheres and spacing) after `steps` steps; reports the solver's own
    /// accounting and the process's peak resident memory.
    Memory {
        /// Approximate number of particles.
        #[arg(long, default_value_t = 1_000_000)]
        particles: usize,
        /// Steps to run before measuring.
        #[arg(long, default_value_t = 20)]
        steps: u64,
    },
    /// The step of a stored run, phase by phase: reads a checkpoint (for example one of the
    /// sheller's, `out/sheller/checkpoints/ckpt_*.bin`), takes `warmup` steps, then times
    /// `steps` steps and prints particle-steps per second and the wall time of each phase.
    /// Nothing is written; pods still to be fed are not fed.
    Checkpoint {
        /// The checkpoint file.
        path: std::path::PathBuf,
        /// Steps to time.
        #[arg(long, default_value_t = 2000)]
        steps: u64,
        /// Steps taken before timing (the first rebuilds the schedules' caches).
        #[arg(long, default_value_t = 50)]
        warmup: u64,
    },
}

/// Runs the command.
pub fn run(a: BenchArgs) -> Result<(), Error> {
    match a.what {
        BenchKind::Bonds { bonds, steps } => bench_bonds(bonds, steps),
        BenchKind::Memory { particles, steps } => bench_memory(particles, steps),
        BenchKind::Checkpoint {
            path,
            steps,
            warmup,
        } => bench_checkpoint(&path, steps, warmup),
    }
}

/// Builds the simulation of a scenario given as text.
fn prepare(text: &str) -> Result<arachis::solver::Simulation, Error> {
    let dir = std::env::temp_dir().join(format!("arachis-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let path = dir.join("bench.ron");
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    let loaded = Scenario::load(&path, &[] as &[Override]);
    let _ = std::fs::remove_dir_all(&dir);
    let (sc, doc) = loaded?;
    Ok(sc.prepare(&doc)?.sim)
}

/// Peak resident memory of this process, bytes (Linux; 0 elsewhere).
fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

fn bench_memory(particles: usize, steps: u64) -> Result<(), Error> {
    // A square bed of the settle scenario's lattice (pitch 3.2 mm, 31 layers high).
    let side = ((particles as f64 / 31.0).sqrt().ceil() as usize).max(2);
    let w = 0.0032 * (side as f64 + 1.0);
    let text = format!(
        r#"Scenario(
    materials: [(name: "glass", density: 2500.0, shear_modulus: 1.923076923076923e7, poisson: 0.3)],
    interactions: [(materials: ("glass", "glass"), restitution: 0.5, friction: 0.5)],
    particles: [Lattice(material: "glass", region: Box(min: (0.0016, 0.0016, 0.0016), max: ({m}, {m}, 0.1)),
        spacing: 0.0032, radius: Fixed(0.0015), velocity: (0, 0, -0.1))],
    walls: [Box(name: "box", min: (0, 0, 0), max: ({w}, {w}, 0.3), material: "glass")],
    step: 2e-6, duration: 1.0, skin: 0.0006,
)"#,
        m = w - 0.0016
    );
    let mut sim = prepare(&text)?;
    sim.run_steps(steps);
    let n = sim.particles.len();
    println!(
        "BENCH memory particles={n} pairs={} solver_bytes_per_particle={:.0} peak_rss_bytes_per_particle={:.0}",
        sim.pair_count(),
        sim.memory_bytes() as f64 / n as f64,
        peak_rss() as f64 / n as f64
    );
    Ok(())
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
    let mut sim = prepare(&text)?;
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

fn bench_checkpoint(path: &std::path::Path, steps: u64, warmup: u64) -> Result<(), Error> {
    let state: RunState = arachis::checkpoint::read(path)?;
    let mut sim = state.sim;
    sim.restore_schedules();
    sim.run_steps(warmup);
    sim.time_phases();
    let rebuilds = sim.rebuilds();
    let start = Instant::now();
    sim.run_steps(steps);
    let wall = start.elapsed().as_secs_f64();
    let n = sim.particles.len();
    println!(
        "BENCH checkpoint particles={n} bonds_intact={} pair_contacts={} steps={steps} \
         rebuilds={} dt={:.3e} threads={} wall={wall:.3} s particle_steps_per_s={:.3e}",
        sim.bonds.intact(),
        sim.pair_contacts(),
        sim.rebuilds() - rebuilds,
        sim.dt,
        rayon::current_num_threads(),
        n as f64 * steps as f64 / wall
    );
    let (strips, far_bonds) = sim.bonds.strips.shape();
    let (_, far_pairs) = sim.pair_strips().shape();
    println!(
        "strips={strips} far_bonds={far_bonds} of {} far_pairs={far_pairs} of {}",
        sim.bonds.len(),
        sim.pair_count()
    );
    let clock = sim.phase_times().expect("timed");
    println!("| phase | wall s | share |");
    println!("|---|---|---|");
    for phase in Phase::ALL {
        let s = clock.spent(phase).as_secs_f64();
        println!("| {} | {s:.3} | {:.1} % |", phase.name(), 100.0 * s / wall);
    }
    Ok(())
}
