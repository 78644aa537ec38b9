//! Builds pod templates at three shell sphere radii and prints their counts and build times.
//!
//! `cargo run --example pod_template` (the dev profile is optimised). Optional arguments: shell
//! sphere radii in mm, e.g. `cargo run --example pod_template -- 0.2 0.3`.

use std::time::Instant;

use arachis::pod::{PodParams, PodShape, PodTemplate};

fn main() {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let radii: Vec<f64> = {
        let args: Vec<f64> = std::env::args()
            .skip(1)
            .map(|a| a.parse().expect("a radius in mm"))
            .collect();
        if args.is_empty() {
            vec![0.2, 0.4, 0.6]
        } else {
            args
        }
    };
    let threads = rayon::current_num_threads();
    println!("pod templates (default parameters, seed 1, {threads} threads)");
    for r in radii {
        let mut params = PodParams::default();
        params.shell.sphere_radius = r * 1e-3;
        // Warm up (thread pool, page faults), then time the best of three builds.
        let mut best = f64::INFINITY;
        let mut template = None;
        for _ in 0..3 {
            let t0 = Instant::now();
            match PodTemplate::build(&params, 1) {
                Ok(t) => {
                    best = best.min(t0.elapsed().as_secs_f64());
                    template = Some(t);
                }
                Err(e) => {
                    println!("r_s = {r} mm: {e}");
                    break;
                }
            }
        }
        let Some(template) = template else { continue };
        let s = template.summary();
        let shape = PodShape::new(&params.shape).expect("valid shape");
        let envelope = shape.volume();
        println!(
            "r_s = {r:.2} mm: build {:.1} ms\n  {}\n  pod envelope {:.1} mm³ → bulk density {:.1} kg/m³ \
             (paper Table 1: 499.6); kernels {}",
            best * 1e3,
            s.to_string().replace('\n', "\n  "),
            envelope * 1e9,
            s.mass / envelope,
            template
                .kernels
                .iter()
                .map(|k| format!(
                    "{:.2} × {:.2} × {:.2} mm at x = {:+.2} mm",
                    2e3 * k.semi_axes.x,
                    2e3 * k.semi_axes.y,
                    2e3 * k.semi_axes.z,
                    1e3 * k.centre.x
                ))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}
