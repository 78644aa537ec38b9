//! The seeded short fuzz run: mutated copies of the project's own files (scenarios, machines,
//! materials, sheller, STL and OBJ meshes) with random `--set` overrides, fed to every reader
//! through the harness the cargo-fuzz targets use (fuzz/harness.rs). No input may panic.
//! A fixed seed makes it reproducible; `ARACHIS_FUZZ_RUNS` sets the inputs per target
//! (default 5 000). The long, coverage-guided run is `cargo +nightly fuzz run TARGET`.

#[path = "../fuzz/harness.rs"]
mod harness;

use harness::Target;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn file(rel: &str) -> Vec<u8> {
    std::fs::read(root().join(rel)).unwrap()
}

/// A unit cube as an ASCII STL.
fn cube_stl() -> Vec<u8> {
    let v = |i: usize| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
    let faces = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mut s = String::from("solid cube\n");
    for f in faces {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for i in f {
            let p = v(i);
            s.push_str(&format!("   vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s.push_str("endsolid cube\n");
    s.into_bytes()
}

const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n\
f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\n\
f 2 4 6\nf 4 8 6\n";

const SMALL_SCENARIO: &str = r#"Scenario(
    materials: [
        (name: "glass", density: 2500.0, shear_modulus: 1.9e7, poisson: 0.3),
    ],
    interactions: [
        (materials: ("glass", "glass"), restitution: 0.5, friction: 0.5, rolling_friction: 0.1,
         bond: (normal_stiffness: 7.81e10, shear_stiffness: 9.0e8, normal_strength: 2.17e5,
                shear_strength: 2.25e5)),
    ],
    particles: [
        List(material: "glass", spheres: [(position: (0, 0, 0.01), radius: 0.001)]),
        Block(material: "glass", corner: (0.0, 0.0, 0.004), counts: (3, 2, 2), radius: 0.0005),
        Random(material: "glass", region: Box(min: (-0.01, -0.01, 0), max: (0.01, 0.01, 0.003)),
               count: 20, radius: Uniform(min: 0.0004, max: 0.0006), seed: 3),
    ],
    walls: [Plane(name: "floor", point: (0, 0, 0), normal: (0, 0, 1), material: "glass")],
    duration: 0.001,
    output: (snapshot_every: 0),
)
"#;

/// The seeds of a target: the project's files of that kind.
fn seeds(target: Target, cube: &Path) -> Vec<Vec<u8>> {
    match target {
        Target::Scenario => vec![
            SMALL_SCENARIO.as_bytes().to_vec(),
            file("examples/scenarios/bonded_drop.ron"),
            file("examples/scenarios/settle.ron"),
            file("examples/scenarios/drum.ron"),
        ],
        Target::Machine => {
            // Meshes that resolve from the scratch directory: the cube, by absolute path.
            let cube = cube.display().to_string();
            ["machines/at60.ron", "machines/liggghts_drum.ron"]
                .iter()
                .map(|f| {
                    let text = String::from_utf8(file(f)).unwrap();
                    regex_free_replace(&text, "../meshes/", &cube).into_bytes()
                })
                .collect()
        }
        Target::Materials => vec![
            file("materials/peanut.ron"),
            file("materials/peanut_calibrated_0.8mm.ron"),
        ],
        Target::Sheller => vec![file("examples/sheller.ron")],
        Target::Stl => vec![cube_stl(), file("meshes/at60/casing.stl")],
        Target::Obj => vec![CUBE_OBJ.as_bytes().to_vec()],
    }
}

/// `text` with every mesh path `dir…NAME.stl` pointing at `cube`.
fn regex_free_replace(text: &str, dir: &str, cube: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(dir) {
        out.push_str(&rest[..i]);
        let tail = &rest[i + dir.len()..];
        let end = tail.find(".stl").map_or(0, |e| e + 4);
        out.push_str(cube);
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// Tokens mutations insert: RON syntax and extreme values.
const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "Some(",
    "None",
    "-",
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "inf",
    "-inf",
    "18446744073709551615",
    "4294967296",
    "65536",
    "true",
    "//",
    "/*",
    "\n",
    "\u{e9}",
    "\0",
    "List(",
    "Box(",
    "Cylinder(",
    "Uniform(",
    "solid",
    "facet normal",
    "vertex",
    "endloop",
    "v ",
    "f ",
    "f 1 2 99",
    "vt 0 0",
    "o x",
    "#",
];

/// Override paths and values the mutations append.
const PATHS: &[&str] = &[
    "duration",
    "step",
    "seed",
    "skin",
    "gravity",
    "particles.0.count",
    "particles.0.radius",
    "particles.1.counts",
    "particles.0.region",
    "particles.9",
    "interactions.0.restitution",
    "interactions.0.friction",
    "materials.0.density",
    "materials.0.poisson",
    "walls.0.normal",
    "parts.0.scale",
    "parts.0.drive",
    "parts.0.mesh",
    "window",
    "feed.count",
    "feed.sizes",
    "pod.shell.sphere_radius",
    "drum_rpm",
    "bonds.time",
    "output.series_every",
    "guards",
    "interactions.0.bond.normal_strength",
    "checkpoint.keep",
    "a..b",
    "0",
];
const VALUES: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "NaN",
    "inf",
    "-inf",
    "()",
    "[]",
    "Some(0)",
    "None",
    "\"x\"",
    "(0, 0, 0)",
    "(1e308, 1e308, 1e308)",
    "Fixed(0)",
    "Uniform(min: 1, max: 0)",
    "Box(min: (0, 0, 0), max: (1e9, 1e9, 1e9))",
    "18446744073709551615",
    "(",
    "1e-320",
];

fn pick<'a, T>(rng: &mut ChaCha8Rng, v: &'a [T]) -> &'a T {
    &v[rng.random_range(0..v.len())]
}

/// One to four random edits of `seed`, then zero to two overrides.
fn mutate(rng: &mut ChaCha8Rng, seed: &[u8]) -> Vec<u8> {
    let mut d = seed.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let at = rng.random_range(0..=d.len());
        match rng.random_range(0..5) {
            0 if !d.is_empty() => {
                let i = at.min(d.len() - 1);
                d[i] = rng.random();
            }
            1 => {
                let t = pick(rng, TOKENS).as_bytes();
                d.splice(at..at, t.iter().copied());
            }
            2 => {
                let end = (at + rng.random_range(1..=32)).min(d.len());
                d.drain(at..end);
            }
            3 => {
                let end = (at + rng.random_range(1..=64)).min(d.len());
                let copy = d[at..end].to_vec();
                let to = rng.random_range(0..=d.len());
                d.splice(to..to, copy);
            }
            _ => {
                // A number replaced by an extreme value.
                let digits = d[at..].iter().position(|b| b.is_ascii_digit());
                if let Some(off) = digits {
                    let s = at + off;
                    let e = s + d[s..]
                        .iter()
                        .position(|b| !(b.is_ascii_digit() || b"e.-+".contains(b)))
                        .unwrap_or(d.len() - s);
                    let v = pick(rng, VALUES).as_bytes();
                    d.splice(s..e, v.iter().copied());
                }
            }
        }
    }
    for _ in 0..rng.random_range(0..=2) {
        d.push(0);
        d.extend_from_slice(format!("{}={}", pick(rng, PATHS), pick(rng, VALUES)).as_bytes());
    }
    d
}

#[test]
fn mutated_inputs_never_panic_any_reader() {
    let runs: usize = std::env::var("ARACHIS_FUZZ_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5000);
    let dir = tempfile::tempdir().unwrap();
    let cube = dir.path().join("cube.stl");
    std::fs::write(&cube, cube_stl()).unwrap();
    let mut failures = Vec::new();
    for (t, target) in Target::ALL.into_iter().enumerate() {
        let seeds = seeds(target, &cube);
        for s in &seeds {
            assert!(
                harness::run(target, s),
                "{target:?}: a seed must be accepted as it is"
            );
        }
        // A panic is caught quietly, its input saved for `cargo fuzz run TARGET FILE`, and
        // the test fails.
        let hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let mut rng = ChaCha8Rng::seed_from_u64(2026_1217 + t as u64);
        let mut accepted = 0;
        for k in 0..runs {
            let seed = seeds[rng.random_range(0..seeds.len())].clone();
            let input = mutate(&mut rng, &seed);
            if std::env::var("FUZZ_TRACE").is_ok() {
                std::fs::write("/tmp/fuzz_current", &input).unwrap();
            }
            let t0 = std::time::Instant::now();
            let r = std::panic::catch_unwind(|| harness::run(target, &input));
            if std::env::var("FUZZ_TRACE").is_ok() && t0.elapsed().as_secs_f64() > 0.05 {
                std::fs::write(format!("/tmp/fuzz_slow_{target:?}_{k}"), &input).unwrap();
                eprintln!("{target:?} {k} slow {:.2}", t0.elapsed().as_secs_f64());
            }
            match r {
                Ok(ok) => accepted += ok as usize,
                Err(_) => {
                    let saved = std::env::temp_dir().join(format!("arachis_fuzz_{target:?}_{k}"));
                    std::fs::write(&saved, &input).unwrap();
                    failures.push(format!(
                        "{target:?} input {k} panicked (saved in {})",
                        saved.display()
                    ));
                }
            }
        }
        std::panic::set_hook(hook);
        eprintln!("{target:?}: {runs} inputs, {accepted} accepted, the rest refused");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
