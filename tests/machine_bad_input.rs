//! Bad machine input: each a clear error naming the machine file and the part (and the line
//! and field where there is one); degenerate triangles are dropped with a warning.

use arachis::error::InputError;
use arachis::io::document::Override;
use arachis::scenario::Scenario;
use std::path::Path;

const SCENARIO: &str = r#"Scenario(
    materials: [(name: "glass", density: 2500.0, shear_modulus: 3.846e6, poisson: 0.3)],
    interactions: [(materials: ("glass", "glass"), restitution: 0.5, friction: 0.5)],
    particles: [
        List(material: "glass", spheres: [(position: (0, 0.01, -0.02), radius: 0.0015)]),
    ],
    machine: "machine.ron",
    step: 1e-5,
    duration: 0.01,
)"#;

/// An ASCII STL file of the triangles given by their corners' text.
fn stl(tris: &[[&str; 3]]) -> String {
    let mut s = String::from("solid t\n");
    for t in tris {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for v in t {
            s.push_str(&format!("   vertex {v}\n"));
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s + "endsolid t\n"
}

const GOOD: [&str; 3] = ["0 0 0", "1 0 0", "0 1 0"];
const GOOD_STL: &str = "solid t
 facet normal 0 0 0
  outer loop
   vertex 0 0 0
   vertex 1 0 0
   vertex 0 1 0
  endloop
 endfacet
endsolid t
";

fn machine(mesh: &str, drive: &str) -> String {
    format!(
        r#"Machine(
    parts: [
        (
            name: "floor",
            mesh: "good.stl",
            scale: 0.1,
            material: "glass",
            drive: Fixed,
        ),
        (
            name: "drum",
            mesh: "{mesh}",
            scale: 0.001,
            material: "glass",
            drive: {drive},
        ),
    ],
)"#
    )
}

const ROTATION: &str = "Rotation(rpm: 60.0, axis: (0, 1, 0), ramp: 0.5)";

fn prepare(dir: &Path, machine_text: &str, overrides: &[&str]) -> Result<Vec<String>, InputError> {
    std::fs::write(dir.join("scenario.ron"), SCENARIO).unwrap();
    std::fs::write(dir.join("good.stl"), GOOD_STL).unwrap();
    std::fs::write(dir.join("machine.ron"), machine_text).unwrap();
    let ov: Vec<Override> = overrides
        .iter()
        .map(|s| Override::parse(s).unwrap())
        .collect();
    let (s, doc) = Scenario::load(&dir.join("scenario.ron"), &ov)?;
    let prep = s.prepare(&doc)?;
    Ok(prep.sim.machine.unwrap().warnings().to_vec())
}

/// The error must name the machine file, the part and everything in `words`.
fn check(e: &InputError, dir: &Path, field: Option<&str>, words: &[&str]) {
    let text = e.to_string();
    assert_eq!(e.file, dir.join("machine.ron"), "{text}");
    assert!(text.contains("machine.ron"), "{text}");
    assert!(text.contains("part 'drum'"), "{text}");
    assert!(!text.contains("part 'floor'"), "{text}");
    assert!(e.line.is_some(), "no line: {text}");
    if let Some(f) = field {
        assert_eq!(e.field.as_deref(), Some(f), "{text}");
    }
    for w in words {
        assert!(text.contains(w), "'{w}' missing from: {text}");
    }
}

#[test]
fn missing_mesh_file() {
    let dir = tempfile::tempdir().unwrap();
    let e = prepare(dir.path(), &machine("nowhere/drum.stl", ROTATION), &[]).unwrap_err();
    check(
        &e,
        dir.path(),
        Some("parts.1.mesh"),
        &["drum.stl", "cannot read"],
    );
    // Line of the field: the second part's `mesh:`.
    assert_eq!(e.line, Some(12));
}

#[test]
fn mesh_with_nan() {
    let dir = tempfile::tempdir().unwrap();
    // ASCII (refused by the STL reader itself) and binary (refused by the import).
    std::fs::write(
        dir.path().join("nan.stl"),
        stl(&[GOOD, ["0 0 1", "nan 0 1", "0 1 1"]]),
    )
    .unwrap();
    let e = prepare(dir.path(), &machine("nan.stl", ROTATION), &[]).unwrap_err();
    check(
        &e,
        dir.path(),
        Some("parts.1.mesh"),
        &["nan.stl", "non-finite"],
    );
    let v = |x: f32, y: f32, z: f32| stl_io::Vertex::new([x, y, z]);
    let tris = [
        stl_io::Triangle {
            normal: stl_io::Normal::new([0.0; 3]),
            vertices: [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)],
        },
        stl_io::Triangle {
            normal: stl_io::Normal::new([0.0; 3]),
            vertices: [v(0.0, 0.0, 1.0), v(f32::NAN, 0.0, 1.0), v(0.0, 1.0, 1.0)],
        },
    ];
    let mut f = std::fs::File::create(dir.path().join("nan_binary.stl")).unwrap();
    stl_io::write_stl(&mut f, tris.iter()).unwrap();
    drop(f);
    let e = prepare(dir.path(), &machine("nan_binary.stl", ROTATION), &[]).unwrap_err();
    check(
        &e,
        dir.path(),
        Some("parts.1.mesh"),
        &["nan_binary.stl", "non-finite", "triangle 1"],
    );
}

#[test]
fn mesh_with_only_zero_area_faces() {
    let dir = tempfile::tempdir().unwrap();
    // Two triangles: collinear corners, and a repeated corner.
    let flat = stl(&[["0 0 0", "1 0 0", "2 0 0"], ["0 0 0", "0 0 0", "0 1 0"]]);
    std::fs::write(dir.path().join("flat.stl"), flat).unwrap();
    let e = prepare(dir.path(), &machine("flat.stl", ROTATION), &[]).unwrap_err();
    check(
        &e,
        dir.path(),
        Some("parts.1.mesh"),
        &["flat.stl", "no valid triangle", "zero area"],
    );
}

#[test]
fn degenerate_triangles_are_dropped_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let mixed = stl(&[GOOD, ["0 0 0", "1 0 0", "2 0 0"]]);
    std::fs::write(dir.path().join("mixed.stl"), mixed).unwrap();
    let warnings = prepare(dir.path(), &machine("mixed.stl", ROTATION), &[]).unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("mixed.stl") && warnings[0].contains("dropped 1 degenerate"));
}

#[test]
fn unknown_drive_kind() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("drum.stl"), GOOD_STL).unwrap();
    let e = prepare(
        dir.path(),
        &machine("drum.stl", "Spin(rpm: 60.0, axis: (0, 1, 0))"),
        &[],
    )
    .unwrap_err();
    check(
        &e,
        dir.path(),
        Some("parts.1.drive"),
        &["Spin", "drive", "Rotation", "Motor"],
    );
    assert_eq!(e.line, Some(15));
}

#[test]
fn negative_rpm_ramp() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("drum.stl"), GOOD_STL).unwrap();
    let bad = machine(
        "drum.stl",
        "Rotation(rpm: 60.0, axis: (0, 1, 0), ramp: -0.5)",
    );
    let e = prepare(dir.path(), &bad, &[]).unwrap_err();
    check(
        &e,
        dir.path(),
        Some("parts.1.drive.ramp"),
        &["ramp", "-0.5"],
    );
    assert_eq!(e.line, Some(15));
    // The same through a command-line override of the machine file.
    let e = prepare(
        dir.path(),
        &machine("drum.stl", ROTATION),
        &["machine.parts.1.drive.ramp=-0.5"],
    )
    .unwrap_err();
    check(
        &e,
        dir.path(),
        Some("parts.1.drive.ramp"),
        &["ramp", "-0.5"],
    );
    // And an override that is fine reaches the machine too.
    prepare(
        dir.path(),
        &machine("drum.stl", ROTATION),
        &["machine.parts.1.drive.rpm=120"],
    )
    .unwrap();
}

#[test]
fn the_repository_meshes_import_cleanly() {
    // Every mesh under meshes/ loads without a warning and builds its contact surface.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes");
    let mut files = Vec::new();
    for entry in walk(&dir) {
        let ext = entry
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase());
        if matches!(ext.as_deref(), Some("stl") | Some("obj")) {
            files.push(entry);
        }
    }
    assert!(!files.is_empty());
    for f in files {
        let m = arachis::geometry::load_mesh(&f, 1.0).unwrap_or_else(|e| panic!("{e}"));
        assert!(m.warnings.is_empty(), "{}: {:?}", f.display(), m.warnings);
        let mut s = arachis::geometry::MeshSurface::new(&m.mesh, arachis::geometry::Side::Both);
        s.build_index(5e-3);
        assert!(s.triangle_count() > 0);
    }
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}
