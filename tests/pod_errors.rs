//! Bad input: every inconsistency is a typed error whose message names the field.

use arachis::pod::{PodError, PodParams, PodTemplate};

fn build(f: impl FnOnce(&mut PodParams)) -> PodError {
    let mut p = PodParams::default();
    f(&mut p);
    PodTemplate::build(&p, 1).expect_err("should be refused")
}

#[test]
fn thickness_or_width_larger_than_length() {
    let e = build(|p| p.shape.thickness = 20e-3);
    assert!(
        matches!(
            e,
            PodError::LongerThanLength {
                field: "thickness",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("shape.thickness = 20.000 mm"), "{e}");
    assert!(e.to_string().contains("shape.length = 18.750 mm"), "{e}");
    let e = build(|p| p.shape.width = 19e-3);
    assert!(
        matches!(e, PodError::LongerThanLength { field: "width", .. }),
        "{e}"
    );
}

#[test]
fn non_positive_or_non_finite_values() {
    for (field, set) in [
        (
            "shape.length",
            (|p: &mut PodParams| p.shape.length = 0.0) as fn(&mut PodParams),
        ),
        ("shape.width", |p| p.shape.width = -1e-3),
        ("shape.thickness", |p| p.shape.thickness = f64::NAN),
        ("shell.thickness", |p| p.shell.thickness = 0.0),
        ("shell.sphere_radius", |p| p.shell.sphere_radius = 0.0),
        ("shell.sphere_radius", |p| {
            p.shell.sphere_radius = f64::INFINITY
        }),
        ("kernels.sphere_radius", |p| {
            p.kernels.sphere_radius = -0.5e-3
        }),
        ("shell.suture_strength", |p| p.shell.suture_strength = 0.0),
        ("shell.density", |p| p.shell.density = 0.0),
        ("kernels.density", |p| p.kernels.density = f64::NAN),
        ("shape.suture_ridge_width", |p| {
            p.shape.suture_ridge_width = 0.0
        }),
    ] {
        let e = build(set);
        assert!(matches!(e, PodError::NotPositive { .. }), "{field}: {e}");
        assert!(e.to_string().starts_with(field), "{field}: {e}");
    }
}

#[test]
fn values_out_of_range() {
    for (field, set) in [
        (
            "shape.waist",
            (|p: &mut PodParams| p.shape.waist = 1.2) as fn(&mut PodParams),
        ),
        ("shape.waist", |p| p.shape.waist = 0.1),
        ("shape.suture_ridge_height", |p| {
            p.shape.suture_ridge_height = -1e-4
        }),
        ("shell.contact_tolerance", |p| {
            p.shell.contact_tolerance = 0.5
        }),
        ("kernels.gap", |p| p.kernels.gap = -1e-4),
        ("kernels.bond_gap", |p| p.kernels.bond_gap = 0.05),
        ("kernels.count", |p| p.kernels.count = 9),
        ("shell.min_thickness_radii", |p| {
            p.shell.min_thickness_radii = 3.5
        }),
        ("shell.min_thickness_radii", |p| {
            p.shell.min_thickness_radii = f64::NAN
        }),
    ] {
        let e = build(set);
        assert!(matches!(e, PodError::OutOfRange { .. }), "{field}: {e}");
        assert!(e.to_string().starts_with(field), "{field}: {e}");
    }
    let e = build(|p| p.shape.suture_ridge_height = 4e-3);
    assert!(matches!(e, PodError::RidgeTooTall { .. }), "{e}");
}

#[test]
fn shell_spheres_larger_than_the_shell_thickness() {
    let e = build(|p| p.shell.sphere_radius = 1.2e-3);
    assert_eq!(
        e,
        PodError::ShellSpheresTooLarge {
            radius_mm: 1.2,
            thickness_mm: 1.0
        }
    );
    assert!(
        e.to_string().contains("shell.sphere_radius = 1.200 mm"),
        "{e}"
    );
    assert!(e.to_string().contains("shell.thickness = 1.000 mm"), "{e}");
    // At the limit (r = t) it builds, modelled κ r thick (5r by default, at least 4r).
    let mut p = PodParams::default();
    p.shell.thickness = 0.6e-3;
    p.shell.sphere_radius = 0.6e-3;
    let t = PodTemplate::build(&p, 1).unwrap();
    assert!((t.shell.model_thickness - 3.0e-3).abs() < 1e-15);
    p.shell.min_thickness_radii = 4.0;
    let t = PodTemplate::build(&p, 1).unwrap();
    assert!((t.shell.model_thickness - 2.4e-3).abs() < 1e-15);
}

#[test]
fn shell_that_fills_the_pod() {
    let e = build(|p| p.shell.thickness = 6.5e-3);
    assert!(matches!(e, PodError::ShellFillsPod { .. }), "{e}");
    assert!(e.to_string().starts_with("shell.thickness"), "{e}");
}

#[test]
fn kernels_that_do_not_fit_the_cavity() {
    // A gap that leaves no room at the lobe centre.
    let e = build(|p| p.kernels.gap = 5e-3);
    assert!(
        matches!(e, PodError::KernelDoesNotFit { kernel: 1, .. }),
        "{e}"
    );
    assert!(e.to_string().starts_with("kernels.gap = 5.000 mm"), "{e}");
    // Room, but less than one kernel sphere.
    let e = build(|p| {
        p.kernels.gap = 2.5e-3;
        p.kernels.sphere_radius = 2e-3;
    });
    assert!(matches!(e, PodError::KernelDoesNotFit { .. }), "{e}");
    assert!(
        e.to_string().contains("kernels.sphere_radius = 2.000 mm"),
        "{e}"
    );
}

#[test]
fn parameter_files_default_every_field_and_refuse_unknown_ones() {
    let p: PodParams =
        ron::from_str("(shell: (sphere_radius: 0.0004), kernels: (count: 1))").unwrap();
    assert_eq!(p.shell.sphere_radius, 0.0004);
    assert_eq!(p.kernels.count, 1);
    assert_eq!(p.shape, PodParams::default().shape);
    assert_eq!(p.shell.thickness, PodParams::default().shell.thickness);
    let e = ron::from_str::<PodParams>("(shell: (radius: 0.0004))").unwrap_err();
    assert!(e.to_string().contains("radius"), "{e}");
    let e = ron::from_str::<PodParams>("(colour: 1)").unwrap_err();
    assert!(e.to_string().contains("colour"), "{e}");
    // Round trip.
    let text = ron::to_string(&PodParams::default()).unwrap();
    assert_eq!(
        ron::from_str::<PodParams>(&text).unwrap(),
        PodParams::default()
    );
}
