//! Runs too large for the machine are refused before anything is allocated: one error line
//! giving the count and the memory estimate, exit code 2, no panic, no output directory.
//! Geometry checks that need no pod template (pods against the inlet) come before the size
//! check, which comes before the templates are built.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `arachis ARGS… --out OUT`; returns (exit code, stderr, OUT).
fn arachis(args: &[&str], env: &[(&str, &str)]) -> (i32, String, PathBuf) {
    let out = tempfile::tempdir().unwrap().keep().join("out");
    let mut c = Command::new(env!("CARGO_BIN_EXE_arachis"));
    c.current_dir(root()).args(args).arg("--out").arg(&out);
    for (k, v) in env {
        c.env(k, v);
    }
    let o = c.output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out,
    )
}

/// Exactly one `error:` line, exit 2, no panic, nothing written; returns the line.
fn refused(args: &[&str], env: &[(&str, &str)]) -> String {
    let (code, stderr, out) = arachis(args, env);
    assert_eq!(code, 2, "exit code; stderr: {stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("memory allocation"),
        "{stderr}"
    );
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "one error line: {stderr}");
    assert!(!out.exists(), "nothing half-written in {}", out.display());
    errors[0].to_string()
}

#[test]
fn a_settling_bed_in_a_ten_metre_box_is_refused_with_its_count_and_estimate() {
    let e = refused(
        &[
            "run",
            "--quiet",
            "examples/scenarios/settle.ron",
            "--set",
            "particles.0.region=Box(min: (0, 0, 0), max: (10, 10, 10))",
        ],
        &[],
    );
    // 10 m / 3.2 mm + 1 = 3126 lattice points a side.
    assert!(e.contains("settle.ron:14: particles.0"), "{e}");
    assert!(e.contains("3.055e10 spheres") && e.contains("TiB"), "{e}");
}

#[test]
fn max_particles_refuses_a_run_above_it_and_admits_one_below() {
    let e = refused(
        &[
            "run",
            "--quiet",
            "examples/scenarios/settle.ron",
            "--max-particles",
            "1000",
        ],
        &[],
    );
    assert!(
        e.contains("2.607e4 spheres") && e.contains("limit of 1000"),
        "{e}"
    );
    let e = refused(
        &["run", "--quiet", "examples/scenarios/settle.ron"],
        &[("ARACHIS_MAX_PARTICLES", "1000")],
    );
    assert!(e.contains("limit of 1000"), "{e}");
    let (code, stderr, _) = arachis(
        &[
            "run",
            "--quiet",
            "examples/scenarios/settle.ron",
            "--max-particles",
            "30000",
            "--set",
            "duration=4e-6",
            "--set",
            "output=(snapshot_every: 0.0)",
        ],
        &[],
    );
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn a_sheller_whose_pods_would_not_fit_memory_is_refused_before_building_them() {
    // 20 µm spheres: some 4e9 spheres over 50 pods; building them would take hours.
    let e = refused(
        &[
            "sheller",
            "--quiet",
            "examples/sheller.ron",
            "--set",
            "pod.shell.sphere_radius=0.00002",
            "--set",
            "pod.kernels.sphere_radius=0.00002",
            "--set",
            "pod.shell.form=Lattice",
        ],
        &[],
    );
    assert!(e.contains("sheller.ron") && e.contains("feed.count"), "{e}");
    assert!(e.contains("e9 spheres") && e.contains("TiB"), "{e}");
}

#[test]
fn pods_wider_than_the_inlet_are_refused_before_the_size_check_and_the_templates() {
    // 80 mm pods of 20 µm spheres: the inlet check answers first, from the drawn sizes.
    let e = refused(
        &[
            "sheller",
            "--quiet",
            "examples/sheller.ron",
            "--set",
            "feed.sizes=(length: (mean: 0.09, sd: 0.0), width: (mean: 0.08, sd: 0.0), \
             thickness: (mean: 0.08, sd: 0.0))",
            "--set",
            "feed.max=(200.0, 200.0, 300.0)",
            "--set",
            "pod.shape=(length: 0.09, width: 0.08, thickness: 0.08)",
            "--set",
            "pod.shell.sphere_radius=0.00002",
            "--set",
            "pod.kernels.sphere_radius=0.00002",
            "--set",
            "pod.shell.form=Lattice",
        ],
        &[],
    );
    assert!(e.contains("does not fit the 70.0 mm inlet"), "{e}");
}

#[test]
fn a_compression_pod_beyond_memory_is_refused_before_it_is_built() {
    let e = refused(
        &[
            "compress",
            "examples/compression.ron",
            "--set",
            "pod.shell.sphere_radius=0.00001",
            "--set",
            "pod.kernels.sphere_radius=0.00001",
        ],
        &[],
    );
    assert!(
        e.contains("compression.ron") && e.contains("pod") && e.contains("spheres"),
        "{e}"
    );
}

#[test]
fn the_pod_estimate_bounds_the_built_template_from_above() {
    use arachis::pod::{PodDims, PodParams, PodTemplate};
    for (shell, kernel) in [(0.0008, 0.0005), (0.0004, 0.0005)] {
        let mut p = PodParams::default();
        p.shell.sphere_radius = shell;
        p.kernels.sphere_radius = kernel;
        let built = PodTemplate::build(&p, 1).unwrap().spheres.len() as f64;
        let estimate = p.sphere_estimate(&PodDims::default());
        assert!(
            estimate >= built && estimate <= 6.0 * built,
            "shell {shell} m: estimate {estimate:.0} for {built} built"
        );
    }
}

#[test]
fn under_an_address_space_limit_the_run_is_refused_instead_of_aborting() {
    // 2 GB of address space (`ulimit -v`), a 0.4 m box of 3 mm spheres (2e6 of them): without
    // the check the allocation would abort the process.
    let out = tempfile::tempdir().unwrap().keep().join("out");
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 2000000 && exec '{}' run --quiet examples/scenarios/settle.ron --out '{}' \
             --set 'particles.0.region=Box(min: (0, 0, 0), max: (0.4, 0.4, 0.4))'",
            env!("CARGO_BIN_EXE_arachis"),
            out.display()
        ))
        .current_dir(root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("address-space limit") && stderr.contains("2.000e6 spheres"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("memory allocation") && !out.exists(),
        "{stderr}"
    );
}
