//! The analytic pod surface: exact extents, waist, ridge, volume, and the exact signed distance
//! checked against brute force over a dense sampling of the surface.

use arachis::pod::{PodShape, PodSurface, ShapeParams};
use arachis::Vec3;
use rayon::prelude::*;

fn default_shape() -> PodShape {
    PodShape::new(&ShapeParams::default()).unwrap()
}

/// The surface point on the ray from `from` (inside) along unit `dir`: bisection on the
/// inside test, to 1e-17 m.
fn surface_along(shape: &PodShape, from: Vec3, dir: Vec3) -> Vec3 {
    let (mut lo, mut hi) = (0.0, 0.03);
    assert!(shape.implicit(&from) < 0.0);
    for _ in 0..52 {
        let mid = 0.5 * (lo + hi);
        if shape.implicit(&(from + dir * mid)) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    from + dir * lo
}

/// Surface points on rays from the x axis: `nx` cross-sections (at x = −L/2·cos θ, denser
/// towards the tips) × `nphi` angles, plus the tips.
fn dense_surface(shape: &PodShape, nx: usize, nphi: usize) -> Vec<Vec3> {
    let half = 0.5 * shape.dims().as_vec();
    let mut pts = vec![
        surface_along(shape, Vec3::zeros(), Vec3::x()),
        surface_along(shape, Vec3::zeros(), -Vec3::x()),
    ];
    let rings: Vec<Vec<Vec3>> = (1..nx)
        .into_par_iter()
        .map(|i| {
            let x = -half.x * (std::f64::consts::PI * i as f64 / nx as f64).cos();
            (0..nphi)
                .map(|j| {
                    let phi = std::f64::consts::TAU * j as f64 / nphi as f64;
                    let dir = Vec3::new(0.0, phi.sin(), phi.cos());
                    surface_along(shape, Vec3::new(x, 0.0, 0.0), dir)
                })
                .collect()
        })
        .collect();
    pts.extend(rings.into_iter().flatten());
    pts
}

#[test]
fn extents_equal_length_width_thickness() {
    // Tolerance: 1e-9 relative (the surface is found by bisection and a 1-D maximisation).
    for params in [
        ShapeParams::default(),
        ShapeParams {
            length: 20e-3,
            width: 11e-3,
            thickness: 16e-3,
            waist: 0.6,
            suture_ridge_height: 0.5e-3,
            suture_ridge_width: 2e-3,
        },
        ShapeParams {
            waist: 1.0,
            suture_ridge_height: 0.0,
            ..ShapeParams::default()
        },
    ] {
        let shape = PodShape::new(&params).unwrap();
        let b = shape.bounds();
        let dims = shape.dims().as_vec();
        assert!((b.extents() - dims).norm() < 1e-15);
        // The surface reaches the box: tips on x, ridge crest on z, the widest section on y.
        let tip = surface_along(&shape, Vec3::zeros(), Vec3::x());
        assert!(
            (tip.x - 0.5 * params.length).abs() < 1e-9 * params.length,
            "{tip:?}"
        );
        let lobe = shape.lobe_centres().map_or(Vec3::zeros(), |c| c[1]);
        let mut max_y: f64 = 0.0;
        let mut max_z: f64 = 0.0;
        for j in 0..=4000 {
            let phi = std::f64::consts::PI * j as f64 / 4000.0;
            let p = surface_along(&shape, lobe, Vec3::new(0.0, phi.sin(), phi.cos()));
            max_y = max_y.max(p.y);
            max_z = max_z.max(p.z.abs());
        }
        assert!(
            (max_y - 0.5 * params.width).abs() < 1e-6 * params.width,
            "{max_y}"
        );
        assert!(
            (max_z - 0.5 * params.thickness).abs() < 1e-9 * params.thickness,
            "{max_z}"
        );
        // Nothing of the surface is outside the box: the faces' centres and a grid on each
        // face are outside (or on) the surface.
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                for u in -10..=10 {
                    for v in -10..=10 {
                        let mut p = Vec3::zeros();
                        let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
                        p[axis] = sign * 0.5 * dims[axis] * (1.0 + 1e-9);
                        p[a1] = 0.05 * u as f64 * dims[a1];
                        p[a2] = 0.05 * v as f64 * dims[a2];
                        assert!(shape.implicit(&p) > 0.0, "{p:?} inside");
                    }
                }
            }
        }
    }
}

#[test]
fn waist_ratio_and_ridge_height() {
    // A narrow ridge (0.5 mm) so that its tail is negligible (exp(−16)) 2 mm off the seam.
    let params = ShapeParams {
        suture_ridge_width: 0.5e-3,
        ..ShapeParams::default()
    };
    let shape = PodShape::new(&params).unwrap();
    let lobe = shape.lobe_centres().unwrap()[1];
    // Waist: the width at x = 0 over the width at the lobe (1e-6: the ridge's tail at 90°
    // from the seam is exp(−1/w²) ≈ 1e-8).
    let yw = surface_along(&shape, Vec3::zeros(), Vec3::y()).y;
    let yl = surface_along(&shape, lobe, Vec3::y()).y;
    assert!((yw / yl - params.waist).abs() < 1e-6, "{}", yw / yl);
    // Ridge: far from the seam (|y| ≥ 4 ridge widths) the lobe section is the ellipse of
    // half-axes W/2 and T/2 − h; on the seam it reaches T/2.
    let h = params.suture_ridge_height;
    let (a, b) = (0.5 * params.width, 0.5 * params.thickness - h);
    for deg in [30.0f64, 45.0, 60.0, 75.0] {
        let phi = deg.to_radians();
        let p = surface_along(&shape, lobe, Vec3::new(0.0, phi.sin(), phi.cos()));
        assert!(p.y > 4.0 * params.suture_ridge_width);
        let e = (p.y / a).powi(2) + (p.z / b).powi(2);
        assert!((e - 1.0).abs() < 1e-6, "{deg}°: {e}");
    }
    let top = surface_along(&shape, lobe, Vec3::z());
    assert!((top.z - 0.5 * params.thickness).abs() < 1e-12);
}

#[test]
fn volume_matches_a_voxel_count() {
    // Midpoint voxel count on a 160 × 110 × 125 grid; tolerance 0.5 % (surface voxels).
    let shape = default_shape();
    let b = shape.bounds();
    let n = [160usize, 110, 125];
    let h = b
        .extents()
        .component_div(&Vec3::new(n[0] as f64, n[1] as f64, n[2] as f64));
    let mut inside = 0usize;
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let p = b.min
                    + Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5).component_mul(&h);
                inside += (shape.implicit(&p) < 0.0) as usize;
            }
        }
    }
    let voxels = inside as f64 * h.product();
    let v = shape.volume();
    assert!(
        (voxels / v - 1.0).abs() < 5e-3,
        "voxels {voxels:e} vs {v:e}"
    );
}

#[test]
fn signed_distance_is_exact_against_brute_force() {
    // Dense sampling ≤ 0.042 mm apart; the brute-force distance to the samples is at least the
    // true one and at most ~spacing/√2 above it. The foot-point distance must never be worse
    // than brute force (1e-9 m) and be within 0.04 mm of it; its foot lies on the surface
    // (|F| small) with p − q along the normal (tangential part below 2e-8 m).
    let shape = default_shape();
    let surface = dense_surface(&shape, 700, 1000);
    let half = 0.5 * shape.dims().as_vec();
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for i in 0..250 {
        let t = i as f64;
        // Points in a shell from 1.5 mm outside to the centre, spread over the pod.
        let u = Vec3::new((t * 0.731).sin(), (t * 1.377).cos(), (t * 0.193).sin());
        let s = 1.1 - 0.9 * ((t * 0.917).sin() * 0.5 + 0.5);
        let p = u.component_mul(&half) * s;
        let d = shape.outer_distance(&p);
        let brute = surface
            .iter()
            .map(|q| (p - q).norm_squared())
            .fold(f64::INFINITY, f64::min)
            .sqrt();
        assert!(d.abs() <= brute + 1e-9, "{p:?}: {d} vs brute {brute}");
        assert!(brute - d.abs() < 4e-5, "{p:?}: {d} vs brute {brute}");
        assert_eq!(d < 0.0, shape.implicit(&p) < 0.0);
        let q = shape.closest_point(&p);
        assert!(shape.implicit(&q).abs() < 1e-12, "foot off the surface");
        {
            let g = {
                let e = 1e-8;
                Vec3::new(
                    shape.implicit(&(q + Vec3::x() * e)) - shape.implicit(&(q - Vec3::x() * e)),
                    shape.implicit(&(q + Vec3::y() * e)) - shape.implicit(&(q - Vec3::y() * e)),
                    shape.implicit(&(q + Vec3::z() * e)) - shape.implicit(&(q - Vec3::z() * e)),
                )
                .normalize()
            };
            // Tangential residual of p − q: the iteration stops below 1e-8 m.
            let v = p - q;
            let vt = v - g * v.dot(&g);
            assert!(
                vt.norm() < 2e-8,
                "{p:?}: foot not normal ({:e} m)",
                vt.norm()
            );
        }
        worst = worst.max(brute - d.abs());
        count += 1;
    }
    assert_eq!(count, 250);
    assert!(worst > 0.0);
}

#[test]
fn distance_is_one_lipschitz_near_the_surface() {
    // |d(p) − d(p')| ≤ |p − p'| (+1e-12 m) on pairs 0.1 mm apart across the shell layer.
    let shape = default_shape();
    let half = 0.5 * shape.dims().as_vec();
    for i in 0..2000 {
        let t = i as f64;
        let u = Vec3::new((t * 0.31).sin(), (t * 0.77).cos(), (t * 1.91).sin());
        let p = u.normalize().component_mul(&half) * (0.85 + 0.1 * (t * 0.13).sin());
        let dp = Vec3::new((t * 2.1).cos(), (t * 0.4).sin(), (t * 1.2).cos()).normalize() * 1e-4;
        let a = shape.outer_distance(&p);
        let b = shape.outer_distance(&(p + dp));
        assert!((a - b).abs() <= dp.norm() + 1e-12, "{p:?}: {a} {b}");
    }
}
