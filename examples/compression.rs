//! The virtual compression test of one pod between steel plates (paper Figures 5–6).
//!
//! `cargo run --release --example compression [-- SHELL_RADIUS_MM [PLATE_SPEED_M_S]]`

use arachis::experiments::compression::{run, CompressionSpec, PodInstance};
use arachis::pod::{PodParams, PodTemplate};
use arachis::scenario::MaterialSet;
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let r_mm: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.2);
    let speed: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.05);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (mats, _) = MaterialSet::load(&root.join("materials/peanut.ron"), &[]).unwrap();
    let mut params = PodParams::default();
    params.shell.sphere_radius = r_mm * 1e-3;
    let t = std::time::Instant::now();
    let template = PodTemplate::build(&params, 1).unwrap();
    eprintln!("template in {:.2} s", t.elapsed().as_secs_f64());
    let pod = PodInstance::from_template(
        &template.spheres,
        &template.bonds,
        mats.index("shell").unwrap(),
        mats.index("kernel").unwrap(),
        0,
    );
    let spec = CompressionSpec {
        plate_speed: speed,
        ..CompressionSpec::default()
    };
    let t = std::time::Instant::now();
    let res = run(&pod, &mats, &spec, |_, _| {}).unwrap();
    eprintln!(
        "{} particles, {} bonds, {} steps of {:.3e} s in {:.1} s",
        res.particles,
        res.bonds,
        res.steps,
        res.dt,
        t.elapsed().as_secs_f64()
    );
    for p in res.curve.iter().step_by(20) {
        println!(
            "{:.4} mm  {:.3} N  shell broken {}  kernel broken {}",
            p.displacement * 1e3,
            p.force,
            p.broken_shell,
            p.broken_kernel
        );
    }
    println!(
        "critical load {:?} N at {:?} mm; kernels {:?}",
        res.critical_load,
        res.failure_displacement.map(|d| d * 1e3),
        res.kernels
    );
}
