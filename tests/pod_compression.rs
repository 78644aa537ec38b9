//! The virtual compression test: rate independence (the paper's pod, the sheller's sheet pod
//! and the earlier 0.8 mm lattice pod), the shipped calibrations' loads, and at
//! a coarse resolution (0.6 mm shell spheres, with the coarse-graining rule) the effect of the
//! shell's bond strength, the release of both kernels after failure, and bad pod input.

use arachis::experiments::compression_config::compress;
use arachis::experiments::response::compress_oriented;
use arachis::io::document::Override;
use std::path::{Path, PathBuf};

/// A compression file in `dir` for the pod `pod` (RON) with the materials file `materials`
/// (under the project root).
fn config(dir: &Path, materials: &str, pod: &str) -> PathBuf {
    let materials = Path::new(env!("CARGO_MANIFEST_DIR")).join(materials);
    let text = format!(
        r#"Compression(
    materials: "{}",
    pod: {pod},
    test: (plate_speed: 0.1, max_displacement: 0.002, drop_fraction: 0.3,
           initial_gap: 0.00002, bond_step_fraction: 0.1, records_per_mm: 400.0),
    snapshots: 0,
)"#,
        materials.display()
    );
    let path = dir.join("compression.ron");
    std::fs::write(&path, text).unwrap();
    path
}

/// The critical load (N) and the kernels' release of a pod built from `pod` with `materials`
/// and `set` overrides.
fn critical_load_of(materials: &str, pod: &str, set: &[&str]) -> (f64, Vec<bool>) {
    let dir = tempfile::tempdir().unwrap();
    let path = config(dir.path(), materials, pod);
    let ov: Vec<Override> = set.iter().map(|s| Override::parse(s).unwrap()).collect();
    let (_, r) = compress(&path, &ov, &dir.path().join("out")).unwrap();
    (
        r.critical_load.expect("the shell should fail"),
        r.result.kernels.iter().map(|k| k.released).collect(),
    )
}

/// The same for the coarse pod of most tests here: 0.6 mm shell spheres, the paper's bonds.
fn critical_load(set: &[&str]) -> (f64, Vec<bool>) {
    critical_load_of(
        "materials/peanut.ron",
        "(shell: (sphere_radius: 0.0006))",
        set,
    )
}

// Plate speed. Tolerance: 3 % between two speeds (the paper's 2 mm/min is too slow to
// simulate). Checked on the pods that matter: the paper's (0.2 mm spheres, its bonds) and
// the sheller's (a sheet of 0.8 mm spheres, its calibrated bonds; and the earlier 0.8 mm lattice pod). The weak coarse pod of the tests below is not
// rate-independent to 3 %: with the paper's bonds at 0.6 mm (shell modelled 4 radii thick,
// the earlier rule) its failure was the crushing of a few spheres under the plate, 0.162 N at
// 0.05 m/s against 0.145 N at 0.1 m/s (docs/calibration.md); not remeasured with κ = 5.

/// Asserts that the critical loads at plate speeds `slow` and `fast` (m/s) agree within 3 %.
fn assert_rate_independent(materials: &str, pod: &str, set: &[&str], slow: &str, fast: &str) {
    let load = |speed: &str| {
        let speed = format!("test.plate_speed={speed}");
        let all: Vec<&str> = set.iter().copied().chain([speed.as_str()]).collect();
        critical_load_of(materials, pod, &all).0
    };
    let (at_slow, at_fast) = (load(slow), load(fast));
    assert!(
        (at_fast / at_slow - 1.0).abs() < 0.03,
        "{slow} m/s: {at_slow} N, {fast} m/s: {at_fast} N"
    );
}

#[test]
fn plate_speed_does_not_change_the_critical_load_of_the_paper_pod() {
    assert_rate_independent(
        "materials/peanut.ron",
        "(shell: (sphere_radius: 0.0002))",
        &["test.max_displacement=0.0004"],
        "0.05",
        "0.1",
    );
}

/// The sheller's pod: a sheet of 0.8 mm shell spheres, 0.8 mm kernel spheres.
const SHEET_POD: &str =
    "(shell: (sphere_radius: 0.0008, form: Sheet), kernels: (sphere_radius: 0.0008))";
/// Its calibration.
const SHEET_MATERIALS: &str = "materials/peanut_calibrated_sheet_0.8mm.ron";

#[test]
fn plate_speed_does_not_change_the_critical_load_of_the_sheller_pod() {
    assert_rate_independent(SHEET_MATERIALS, SHEET_POD, &[], "0.05", "0.2");
}

#[test]
fn the_sheller_pod_fails_on_average_at_the_load_it_was_calibrated_to() {
    // The shipped calibration was fitted so that the mean critical load of the sheller's pod
    // over the lattice orientations 0–7 is the paper's physical 41.85 N. Any change to the
    // contact or bond laws, or to the sheet, that moves it needs a recalibration. Tolerance
    // 5 % (issue 21), and every orientation must fail with a sharp drop.
    let dir = tempfile::tempdir().unwrap();
    let path = config(dir.path(), SHEET_MATERIALS, SHEET_POD);
    let (mean, sharp, each) = compress_oriented(&path, &[], &dir.path().join("out"), 8).unwrap();
    eprintln!("sheller pod: mean critical load {mean:.2} N over {each:.2?}");
    assert!(
        sharp,
        "an orientation did not fail with a sharp drop: {each:?}"
    );
    assert!(
        (mean / 41.85 - 1.0).abs() < 0.05,
        "mean critical load {mean} N, calibrated to 41.85 N"
    );
}

#[test]
fn plate_speed_does_not_change_the_critical_load_of_the_lattice_pod() {
    assert_rate_independent(
        "materials/peanut_calibrated_0.8mm.ron",
        "(shell: (sphere_radius: 0.0008, min_thickness_radii: 4.0), kernels: (sphere_radius: 0.0005))",
        &["coarse_graining.match_kernel_mass=false"],
        "0.05",
        "0.2",
    );
}

#[test]
fn the_lattice_pod_fails_at_the_load_it_was_calibrated_to() {
    // The earlier calibration (materials/peanut_calibrated_0.8mm.ron) was fitted so that the
    // 0.8 mm lattice pod, lattice along its axes, fails at the paper's physical 41.85 N. Any change
    // to the contact or bond laws that moves this load needs a recalibration. Tolerance: 3 %.
    let (load, _) = critical_load_of(
        "materials/peanut_calibrated_0.8mm.ron",
        "(shell: (sphere_radius: 0.0008, min_thickness_radii: 4.0), kernels: (sphere_radius: 0.0005))",
        &["coarse_graining.match_kernel_mass=false"],
    );
    eprintln!("sheller pod critical load {load} N");
    assert!(
        (load / 41.85 - 1.0).abs() < 0.03,
        "critical load {load} N, calibrated to 41.85 N"
    );
}

#[test]
fn critical_load_rises_with_the_shell_bond_strength() {
    let loads: Vec<f64> = ["1.085e5", "2.17e5", "4.34e5"]
        .iter()
        .map(|s| {
            critical_load(&[
                &format!("materials.interactions.2.bond.normal_strength={s}"),
                &format!("materials.interactions.2.bond.shear_strength={s}"),
            ])
            .0
        })
        .collect();
    assert!(
        loads[0] < loads[1] && loads[1] < loads[2],
        "critical loads {loads:?}"
    );
}

#[test]
fn both_kernels_are_released_after_failure() {
    let (_, released) = critical_load(&[]);
    assert_eq!(released, vec![true, true]);
}

#[test]
fn bad_pod_input_is_refused_with_file_line_and_field() {
    let cases = [
        (
            "(shell: (thickness: 0.001, sphere_radius: 0.0015))",
            "shell.sphere_radius",
        ),
        (
            "(shell: (sphere_radius: 0.0006), shape: (length: 0.01, width: 0.012))",
            "shape.width",
        ),
        (
            "(shell: (sphere_radius: 0.0006), kernels: (gap: 0.005))",
            "kernels.gap",
        ),
    ];
    for (pod, field) in cases {
        let dir = tempfile::tempdir().unwrap();
        let path = config(dir.path(), "materials/peanut.ron", pod);
        let err = compress(&path, &[], &dir.path().join("out"))
            .err()
            .expect("should be refused")
            .to_string();
        assert!(
            err.contains("compression.ron:3"),
            "'{err}' should name the file and line"
        );
        assert!(err.contains(field), "'{err}' should name {field}");
    }
}
