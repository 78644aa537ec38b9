//! Generates the AT60-type sheller's part meshes (binary STL, millimetres) into `meshes/at60/`.
//!
//! `cargo run --example make_at60_meshes [-- DIMENSIONS.ron]`: with a RON file of
//! `At60Dimensions` (any subset of fields), other dimensions; without, the documented defaults.

use arachis::sheller::at60::At60Dimensions;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let dims: At60Dimensions = match std::env::args().nth(1) {
        Some(path) => match std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(|t| ron::from_str(&t).map_err(|e| e.to_string()))
        {
            Ok(d) => d,
            Err(e) => {
                eprintln!("error: {path}: {e}");
                return ExitCode::from(2);
            }
        },
        None => At60Dimensions::default(),
    };
    if let Err(e) = dims.validate() {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/at60");
    let alt = if dims.bar_count == 4 { 6 } else { 4 };
    match dims.write_meshes(&dir, alt) {
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
