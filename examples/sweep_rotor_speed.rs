//! The rotor-speed sweep of `examples/sweep_rotor_speed.ron`: every (speed, seed) point a full
//! sheller run, two at a time, finished points kept in `out/sweep/points` (a rerun continues);
//! then the table (mean ± std over seeds) and the PNG plots.
//!
//! `cargo run --release --example sweep_rotor_speed [-- --set 'rpm=[300.0, 400.0]']`

use arachis::io::document::Override;
use arachis::sheller::sweep::Sweep;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let overrides = match Override::parse_args(&args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sweep_rotor_speed.ron");
    let out = Path::new("out/sweep");
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .expect("thread pool");
    let result = pool.install(|| {
        let sweep = Sweep::load(&path, &overrides)?;
        let failures = sweep.run_missing(out, false)?;
        let (table, files) = sweep.collect(out)?;
        Ok::<_, arachis::error::Error>((table, files, failures))
    });
    match result {
        Ok((table, files, failures)) => {
            print!("{table}");
            for f in files {
                println!("wrote {}", f.display());
            }
            for (k, m) in &failures {
                eprintln!("point {k} failed: {m}");
            }
            if failures.is_empty() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
