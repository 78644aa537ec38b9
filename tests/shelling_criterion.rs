//! The shelling criterion (src/experiments/release.rs) on the two shell forms: an intact pod
//! holds both its kernels — the lattice shell and the sheet shell, whose spheres stand apart
//! and alone would let a quarter of the rays through — and a kernel moved clear of its shell
//! is released.

use arachis::experiments::compression::build;
use arachis::experiments::compression_config::CompressionConfig;
use arachis::experiments::release::{kernel_release, HOLD_COVERAGE};
use arachis::particles::Layer;
use std::path::Path;

/// A compression test's simulation of the pod `pod` (RON) with the sheet's calibration.
fn pod_sim(pod: &str) -> arachis::solver::Simulation {
    let dir = tempfile::tempdir().unwrap();
    let materials =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("materials/peanut_calibrated_sheet_0.8mm.ron");
    let text = format!(
        "Compression(materials: \"{}\", pod: {pod}, snapshots: 0)",
        materials.display()
    );
    let path = dir.path().join("c.ron");
    std::fs::write(&path, text).unwrap();
    let (c, doc) = CompressionConfig::load(&path, &[]).unwrap();
    let prep = c.prepare(&doc, &[]).unwrap();
    build(&prep.pod, &prep.materials, &prep.config.test)
        .unwrap()
        .0
}

#[test]
fn an_intact_pod_holds_its_kernels_and_a_kernel_thrown_clear_is_released() {
    for pod in [
        "(shell: (sphere_radius: 0.0008, form: Sheet), kernels: (sphere_radius: 0.0008))",
        "(shell: (sphere_radius: 0.0008, min_thickness_radii: 4.0), kernels: (sphere_radius: 0.0005))",
    ] {
        let mut sim = pod_sim(pod);
        let held = kernel_release(&sim, 0);
        assert_eq!(held.len(), 2, "{pod}");
        for k in &held {
            assert!(
                !k.released && k.coverage > 0.95,
                "{pod}: intact pod, kernel {} covered {:.3} (held above {HOLD_COVERAGE})",
                k.kernel,
                k.coverage
            );
        }
        // Kernel 1 thrown 50 mm clear of the pod.
        for i in 0..sim.particles.len() {
            if sim.particles.layer[i] == Layer::Kernel && sim.particles.part[i] == 1 {
                sim.particles.position[i].x += 0.05;
            }
        }
        let after = kernel_release(&sim, 0);
        // From 50 mm the pod subtends a ray or two.
        assert!(after[0].released && after[0].coverage < 0.05, "{pod}: {after:?}");
        assert!(!after[1].released, "{pod}: kernel 2 stays held: {after:?}");
    }
}
