//! The core example: the LIGGGHTS `settle.in` bed (26 071 spheres falling into a box) run
//! through the library, with its outputs in `out/settle`.
//!
//! `cargo run --release --example settle`

use arachis::io::progress::ProgressMode;
use arachis::run::Runner;
use arachis::scenario::Scenario;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/settle.ron");
    let out = Path::new("out/settle");
    let result = Scenario::load(&path, &[])
        .map_err(arachis::error::Error::from)
        .and_then(|(sc, doc)| Ok(sc.prepare(&doc)?))
        .and_then(|prep| Runner::new(prep, out))
        .and_then(|mut r| {
            let s = r.run(ProgressMode::Auto)?;
            let p = &r.sim().particles;
            let top = p
                .position
                .iter()
                .zip(&p.radius)
                .map(|(x, r)| x.z + r)
                .fold(0.0, f64::max);
            println!(
                "{} spheres settled for {:.3} s in {:.1} s ({:.2} M particle-steps/s); \
                 kinetic energy {:.3e} J; bed top {:.1} mm; outputs in {}",
                s.particles,
                r.sim().time,
                s.wall_seconds,
                s.particle_steps_per_second / 1e6,
                p.kinetic_energy(),
                top * 1e3,
                out.display()
            );
            Ok(())
        });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
