//! The resolution study's parts: uniformly random lattice orientations, the coarse-graining
//! rule's factors, and a small study extended by one orientation (it reuses the stored points).

use arachis::experiments::resolution::{lattice_rotation, ResolutionSpec};
use arachis::pod::{CoarseGraining, PodParams, PodTemplate, ShellParams};
use arachis::Vec3;

fn rotation(k: usize) -> nalgebra::Rotation3<f64> {
    ShellParams {
        lattice_rotation: lattice_rotation(k),
        ..ShellParams::default()
    }
    .lattice_orientation()
}

/// Haar-uniform rotations: the rotation angle θ has the distribution function
/// (θ − sin θ)/π, and a turned axis points anywhere (mean zero).
#[test]
fn lattice_orientations_are_uniform_and_repeatable() {
    assert_eq!(lattice_rotation(3), lattice_rotation(3));
    assert_ne!(lattice_rotation(3), lattice_rotation(4));
    let n = 4000;
    let mut angles: Vec<f64> = (0..n).map(|k| rotation(k).angle()).collect();
    angles.sort_by(f64::total_cmp);
    let cdf = |t: f64| (t - t.sin()) / std::f64::consts::PI;
    let ks = angles
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            (cdf(t) - i as f64 / n as f64)
                .abs()
                .max((cdf(t) - (i + 1) as f64 / n as f64).abs())
        })
        .fold(0.0, f64::max);
    // Kolmogorov–Smirnov: 1.63/√n is the 1 % critical value.
    assert!(ks < 1.63 / (n as f64).sqrt(), "KS distance {ks:.4}");
    let mean: Vec3 = (0..n).map(|k| rotation(k) * Vec3::z()).sum::<Vec3>() / n as f64;
    // Each component has variance 1/3; four standard errors.
    assert!(
        mean.norm() < 4.0 * (1.0 / 3.0 / n as f64).sqrt() * 3f64.sqrt(),
        "{mean:?}"
    );
}

/// The rule's factors at the reference are 1, and at a coarse radius they are the documented
/// ones: strength × (w₀/w)², stiffness × (r₀/r)(w₀/w)², with w the band of centre depths.
#[test]
fn the_rule_keeps_the_band_of_centres_equivalent() {
    let cg = CoarseGraining::default();
    let params = PodParams::default();
    let t = PodTemplate::build(&params, 1).unwrap();
    let f = cg.factors(&params, &t, 1).unwrap();
    assert_eq!(f.shell_strength, 1.0);
    assert_eq!(f.shell_stiffness, 1.0);
    for r_mm in [0.25, 0.4, 0.8] {
        let mut coarse = params;
        coarse.shell.sphere_radius = r_mm * 1e-3;
        coarse.kernels.sphere_radius = 0.5e-3;
        let t = PodTemplate::build(&coarse, 1).unwrap();
        let f = cg.factors(&coarse, &t, 1).unwrap();
        let r = r_mm * 1e-3;
        let w0 = 1.0e-3 - 2.0 * 0.2e-3;
        let kappa = ShellParams::default().min_thickness_radii;
        let w = 1.0e-3f64.max(kappa * r) - 2.0 * r;
        let thin = (w0 / w).powi(2);
        assert!(
            (f.shell_strength / thin - 1.0).abs() < 1e-12,
            "{r_mm} mm: {f:?}"
        );
        assert!((f.shell_stiffness / (0.2 / r_mm * thin) - 1.0).abs() < 1e-12);
        // The shell's mass is kept: the density falls as the layer's volume grows, about as
        // for a spherical shell of the pod's mean semi-axis R (within 10 %: the pod is not a
        // sphere, and a lattice fills a band only on average).
        let s = &coarse.shape;
        let big_r = (s.length + s.width + s.thickness) / 6.0;
        let layer = |t: f64| big_r.powi(3) - (big_r - t).powi(3);
        let expected = layer(1.0e-3) / layer(t.shell.model_thickness);
        assert!(
            (f.shell_density / expected - 1.0).abs() < 0.1,
            "{r_mm} mm: density × {}, spherical shell {expected}",
            f.shell_density
        );
    }
}

#[test]
fn a_small_study_runs_and_continues_from_its_stored_points() {
    let dir = tempfile::tempdir().unwrap();
    let spec = ResolutionSpec {
        experiment: concat!(env!("CARGO_MANIFEST_DIR"), "/examples/compression.ron").into(),
        set: vec!["test.max_displacement=0.0003".into()],
        radii: vec![0.8e-3, 0.6e-3],
        orientations: 2,
        concurrent: 2,
    };
    let (first, files) = spec.run(dir.path(), true).unwrap();
    assert_eq!(first.len(), 2);
    assert!(first.iter().all(|s| s.runs == 2));
    for f in &files {
        assert!(f.exists(), "{}", f.display());
    }
    let loads = std::fs::read_to_string(dir.path().join("resolution_loads.csv")).unwrap();
    assert_eq!(loads.lines().count(), 1 + 4);
    // The orientations are the same at both radii and differ from each other.
    let rows: Vec<Vec<&str>> = loads
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows[0][2..5], rows[2][2..5]);
    assert_ne!(rows[0][2..5], rows[1][2..5]);
    let stamp = |k: usize| {
        std::fs::metadata(dir.path().join(format!("points/{k:03}/result.ron")))
            .unwrap()
            .modified()
            .unwrap()
    };
    let before: Vec<_> = (0..4).map(stamp).collect();
    // Run again with one more orientation: the four points are reused, two are added.
    let more = ResolutionSpec {
        orientations: 3,
        ..spec.clone()
    };
    let (again, _) = more.run(dir.path(), true).unwrap();
    assert_eq!(
        (0..4).map(stamp).collect::<Vec<_>>(),
        before,
        "points were run again"
    );
    assert!(again.iter().all(|s| s.runs == 3));
    for (a, b) in first.iter().zip(&again) {
        assert_eq!(a.peaks[..], b.peaks[..2]);
    }
}
