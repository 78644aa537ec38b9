//! An axis-aligned ellipsoid with an exact signed distance: the kernel body.

use crate::Vec3;
use serde::{Deserialize, Serialize};

/// Relative perturbation of a zero coordinate, which removes the degenerate case of the
/// closest-point equation; the distance is 1-Lipschitz, so this changes it by at most
/// `1e-7 · semi-axis` (sub-nanometre for millimetre kernels).
const DEGENERATE_EPS: f64 = 1e-7;

/// An ellipsoid whose axes are the pod's x, y, z axes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ellipsoid {
    /// Centre, m.
    pub centre: Vec3,
    /// Semi-axes along x, y, z, m.
    pub semi_axes: Vec3,
}

impl Ellipsoid {
    /// Volume, m³.
    pub fn volume(&self) -> f64 {
        4.0 / 3.0 * std::f64::consts::PI * self.semi_axes.product()
    }

    /// `‖(p − c) ⊘ e‖`: below 1 inside, 1 on the surface.
    pub fn norm(&self, p: &Vec3) -> f64 {
        (p - self.centre).component_div(&self.semi_axes).norm()
    }

    /// The surface point in direction `u` (a unit vector) of the unit sphere mapped onto the
    /// ellipsoid: `c + e ⊙ u`.
    pub fn surface_point(&self, u: &Vec3) -> Vec3 {
        self.centre + self.semi_axes.component_mul(u)
    }

    /// Exact signed Euclidean distance to the surface, m (negative inside). Solves
    /// Σ (eᵢ yᵢ / (t + eᵢ²))² = 1 for the closest point's Lagrange multiplier t by bisection.
    pub fn signed_distance(&self, p: &Vec3) -> f64 {
        let e = self.semi_axes;
        let d = p - self.centre;
        let mut y = d.abs();
        for i in 0..3 {
            y[i] = y[i].max(DEGENERATE_EPS * e[i]);
        }
        let e2 = e.component_mul(&e);
        let ey = e.component_mul(&y);
        let g = |t: f64| -> f64 {
            let mut s = 0.0;
            for i in 0..3 {
                let r = ey[i] / (t + e2[i]);
                s += r * r;
            }
            s - 1.0
        };
        let inside = g(0.0) < 0.0;
        let (mut lo, mut hi) = if inside {
            (-e2.min(), 0.0)
        } else {
            (0.0, e.max() * y.norm())
        };
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if g(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let t = 0.5 * (lo + hi);
        let mut x = Vec3::zeros();
        for i in 0..3 {
            x[i] = e2[i] * y[i] / (t + e2[i]);
        }
        let dist = (x - y).norm();
        if inside {
            -dist
        } else {
            dist
        }
    }

    /// `true` when the ball of radius `r` about `p` lies inside.
    pub fn contains_ball(&self, p: &Vec3, r: f64) -> bool {
        // Cheap rejection first: outside the ellipsoid itself.
        self.norm(p) < 1.0 && self.signed_distance(p) <= -r
    }
}

/// `n` nearly uniform unit vectors (Fibonacci sphere), deterministic.
pub fn fibonacci_directions(n: usize) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}
