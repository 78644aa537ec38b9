//! The fuzz harness, shared by the cargo-fuzz targets (`fuzz/fuzz_targets/*.rs`) and the
//! seeded short run of the test suite (`tests/fuzz_inputs.rs`). Each target takes arbitrary
//! bytes, hands them to one of Arachis's readers as a user's file would reach it, with
//! `--set` overrides, and goes as far as the input allows; any panic or abort is a failure,
//! an error returned is the expected outcome of bad input.
//!
//! Input layout: for RON documents, the file's bytes, then zero or more `--set` overrides,
//! each after a NUL byte; for meshes (binary STL holds NUL bytes), the file's bytes alone.

// Each user (a fuzz target, the test) takes what it needs.
#![allow(dead_code)]

use arachis::io::document::Override;
use std::path::PathBuf;

/// What a fuzz input is fed to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// A scenario file: load, validate and, when small, prepare and step.
    Scenario,
    /// A machine file: load, validate and read its meshes.
    Machine,
    /// A material file: load and validate, then the interaction table.
    Materials,
    /// A sheller file: load and validate.
    Sheller,
    /// An STL mesh (binary or ASCII): import, weld, build the contact mesh.
    Stl,
    /// An OBJ mesh.
    Obj,
}

/// Largest scenario (estimated spheres) that is also prepared and stepped.
const SMALL_SCENARIO: f64 = 300.0;
/// Steps a small scenario runs.
const STEPS: usize = 5;

impl Target {
    /// Every target.
    pub const ALL: [Target; 6] = [
        Target::Scenario,
        Target::Machine,
        Target::Materials,
        Target::Sheller,
        Target::Stl,
        Target::Obj,
    ];

    fn extension(self) -> &'static str {
        match self {
            Target::Stl => "stl",
            Target::Obj => "obj",
            _ => "ron",
        }
    }
}

/// The document and the overrides of an input.
fn split(data: &[u8]) -> (&[u8], Vec<Override>) {
    let mut parts = data.split(|&b| b == 0);
    let doc = parts.next().unwrap_or_default();
    let overrides = parts
        .filter_map(|p| Override::parse(&String::from_utf8_lossy(p)).ok())
        .collect();
    (doc, overrides)
}

/// A scratch file of this thread for the input (the readers take paths, as the CLI does).
fn scratch(ext: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "arachis-fuzz-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir.join(format!("input.{ext}"))
}

/// Feeds `data` to `target`. Returns whether the input was accepted (no error).
pub fn run(target: Target, data: &[u8]) -> bool {
    let (doc, overrides) = match target {
        Target::Stl | Target::Obj => (data, Vec::new()),
        _ => split(data),
    };
    let path = scratch(target.extension());
    std::fs::write(&path, doc).expect("scratch file");
    match target {
        Target::Scenario => scenario(&path, &overrides),
        Target::Machine => arachis::machine::spec::load_machine(&path, &overrides).is_ok(),
        Target::Materials => arachis::scenario::MaterialSet::load(&path, &overrides)
            .map(|(set, _)| set.table())
            .is_ok(),
        Target::Sheller => arachis::sheller::config::ShellerConfig::load(&path, &overrides).is_ok(),
        Target::Stl | Target::Obj => arachis::geometry::mesh_import::load_mesh(&path, 1e-3).is_ok(),
    }
}

fn scenario(path: &std::path::Path, overrides: &[Override]) -> bool {
    let Ok((sc, doc)) = arachis::scenario::Scenario::load(path, overrides) else {
        return false;
    };
    if sc.validate(&doc).is_err() {
        return false;
    }
    let spheres: f64 = sc.particles.iter().map(|s| s.count_estimate()).sum();
    // NaN counts as too large.
    if sc.machine.is_some() || spheres.is_nan() || spheres > SMALL_SCENARIO {
        return true;
    }
    match sc.prepare(&doc) {
        Ok(mut prep) => {
            for _ in 0..STEPS {
                prep.sim.step();
            }
            true
        }
        Err(_) => false,
    }
}
