//! The virtual compression test of one pod between steel plates (paper Figures 5–6), from
//! `examples/compression.ron`; outputs in `out/compression`.
//!
//! `cargo run --release --example compression [-- --set pod.shell.sphere_radius=0.0004]`

use arachis::experiments::compression_config::compress;
use arachis::io::document::Override;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args: Vec<String> = std::env::args().skip(1).collect();
    let overrides = match Override::parse_args(&args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let run = || {
        compress(
            &root.join("examples/compression.ron"),
            &overrides,
            Path::new("out/compression"),
        )
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .expect("thread pool");
    match pool.install(run) {
        Ok((prep, report)) => {
            print!("{}", prep.summary(&report));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
