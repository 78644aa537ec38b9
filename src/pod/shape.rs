//! The analytic two-lobed pod surface.
//!
//! # Frame and dimensions
//! Pod frame, m, origin at the pod's centre (its centroid: the shape is symmetric under
//! x → −x, y → −y and z → −z): **length L along x**, **width W along y**, **thickness T along
//! z**. (The paper's Figure 1 caption swaps the letters W and T; the numbers used here are
//! its section 2.1 means, L 18.75, W 12.54, T 14.44 mm.) The bounding box is exactly
//! [−L/2, L/2] × [−W/2, W/2] × [−T/2, T/2]: the extents are what a caliper measures.
//!
//! # Construction
//! In normalised coordinates q = (X, Y, Z) = (x/s_x, y/s_y, z/s_z) the pod is a Cassini
//! surface of revolution about the X axis — the set of points whose distances d₁, d₂ to the
//! foci (±1, 0, 0) multiply to a² — with a suture ridge added around the seam:
//!
//! ```text
//! ρ²(X) = √(a⁴ + 4X²) − X² − 1              cross-section radius² of the Cassini oval
//! f(φ)  = 1 + κ·exp(−sin²φ / w²)            ridge: φ = angle about X measured from +Z
//! F(q)  = Y² + Z² − ρ²(X)·f(φ)²             F < 0 inside (the smooth inside test)
//! ```
//!
//! For 1 < a < √2 the oval has two lobes (at X = ±√(1 − a⁴/4), radius a²/2) and a waist at
//! X = 0 (radius √(a² − 1)); a is set from the **waist ratio** ω = waist radius / lobe radius,
//! a² = 2(1 − √(1 − ω²))/ω². The ridge runs along the seam where the suture plane y = 0 meets
//! the surface (top and bottom, z ≷ 0, round both tips), κ and w set from the ridge height and
//! half-width at the widest section. The scales s_x, s_y, s_z are chosen (in closed form, up
//! to a 1-D maximisation over φ) so that the extents are exactly L, W and T, the ridge
//! included in T.
//!
//! # Distances
//! [`PodShape::outer_distance`] is the exact Euclidean signed distance: the closest surface
//! point is found by the foot-point iteration (Newton projection onto F = 0, then repeated
//! tangent-plane steps, with a curvature correction of their length, until p − q is normal to
//! the surface within 1e-8 m, which leaves a distance error of ~(1e-8 m)²/(2|d|), below a
//! nanometre even 0.1 µm from the surface). It starts from
//! the radial projection of p in its cross-section, and for points more than 0.2·min(W, T)/2
//! from the surface also from the nearest of 530 coarse surface samples, keeping the closer
//! result (deep inside, the radial start can sit on a stationary point that is not the
//! minimum). `tests/pod_shape.rs` checks it against brute force over 700 000 surface points.
//! Cost: about 1 µs near the surface, a few µs deep inside.

use crate::Vec3;
use serde::{Deserialize, Serialize};

use super::error::{in_range, positive, PodError};
use super::nearest::NearestPoint;
use super::size::PodDims;
use super::surface::{Aabb, PodSurface};

/// Default waist ratio: waist cross-section / lobe cross-section. An assumption — the paper
/// gives no value; 0.8 gives the clear but moderate constriction of a two-seeded pod.
pub const DEFAULT_WAIST: f64 = 0.8;
/// Default suture ridge height at the widest section, m. An assumption ("small ridge"):
/// 0.25 mm, a quarter of the shell thickness.
pub const DEFAULT_RIDGE_HEIGHT: f64 = 0.25e-3;
/// Default suture ridge half-width (1/e) at the widest section, m. An assumption: 1.5 mm keeps
/// the ridge crest's radius of curvature (≈ 2.8 mm) above the shell thickness, so the cavity
/// (the inward offset) stays smooth.
pub const DEFAULT_RIDGE_WIDTH: f64 = 1.5e-3;

/// Parameters of the outer surface (all lengths in m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShapeParams {
    /// Extent along x, m (default 18.75 mm, paper section 2.1).
    pub length: f64,
    /// Extent along y, m (default 12.54 mm, paper section 2.1).
    pub width: f64,
    /// Extent along z, ridge included, m (default 14.44 mm, paper section 2.1).
    pub thickness: f64,
    /// Waist ratio in [0.2, 1]: cross-section size at the waist (x = 0) over that at the
    /// lobes; 1 is an oval without waist (default [`DEFAULT_WAIST`]).
    pub waist: f64,
    /// Suture ridge height at the widest section, m, ≥ 0 and below T/4
    /// (default [`DEFAULT_RIDGE_HEIGHT`]).
    pub suture_ridge_height: f64,
    /// Suture ridge half-width (1/e) at the widest section, m, in (0, W/2]
    /// (default [`DEFAULT_RIDGE_WIDTH`]).
    pub suture_ridge_width: f64,
}

impl Default for ShapeParams {
    fn default() -> Self {
        let d = PodDims::default();
        ShapeParams {
            length: d.length,
            width: d.width,
            thickness: d.thickness,
            waist: DEFAULT_WAIST,
            suture_ridge_height: DEFAULT_RIDGE_HEIGHT,
            suture_ridge_width: DEFAULT_RIDGE_WIDTH,
        }
    }
}

impl ShapeParams {
    /// The three dimensions.
    pub fn dims(&self) -> PodDims {
        PodDims {
            length: self.length,
            width: self.width,
            thickness: self.thickness,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), PodError> {
        self.dims().validate()?;
        in_range("shape.waist", self.waist, 0.2, 1.0, "between 0.2 and 1")?;
        let h = self.suture_ridge_height;
        in_range(
            "shape.suture_ridge_height",
            h,
            0.0,
            f64::INFINITY,
            "a non-negative length",
        )?;
        if h >= 0.25 * self.thickness {
            return Err(PodError::RidgeTooTall {
                height_mm: h * 1e3,
                limit_mm: 0.25 * self.thickness * 1e3,
            });
        }
        positive("shape.suture_ridge_width", self.suture_ridge_width)?;
        in_range(
            "shape.suture_ridge_width",
            self.suture_ridge_width,
            0.0,
            0.5 * self.width,
            "at most half the pod width",
        )?;
        Ok(())
    }
}

/// Regularisation of sin²φ = Y²/(Y² + Z²) on the axis (normalised units²).
const AXIS_EPS: f64 = 1e-24;
/// Coarse surface samples per axis (cross-sections × angles).
const SAMPLES_PER_AXIS: usize = 24;
/// Foot-point iteration: tangent steps at most.
const MAX_TANGENT_STEPS: usize = 60;
/// Newton projection steps at most.
const MAX_NEWTON_STEPS: usize = 12;
/// Convergence: tangential residual below this, m. The distance error is second order in
/// it (≈ tol²/(2|d|)), far below a nanometre.
const FOOT_TOL: f64 = 1e-8;
/// Newton projection stops when its step is below this, m (the error is then ~tol²·κ).
const NEWTON_TOL: f64 = 1e-12;

/// The analytic two-lobed pod surface (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct PodShape {
    params: ShapeParams,
    /// Cassini constant a (foci at ±1).
    a: f64,
    /// Ridge amplitude κ (relative to the cross-section radius).
    kappa: f64,
    /// Ridge angular half-width w, rad (in normalised coordinates).
    w: f64,
    /// Scales from normalised to pod coordinates, m.
    s: Vec3,
    /// Tip position X_m = √(a² + 1).
    x_tip: f64,
    /// Lobe centre X_l (0 when there is no waist).
    x_lobe: f64,
    /// Largest cross-section radius ρ_max.
    rho_max: f64,
    /// Coarse surface samples (a start for the foot-point iteration of deep points), m.
    samples: NearestPoint,
    /// Distance within which the radial start alone is trusted, m.
    radial_trust: f64,
}

impl PodShape {
    /// Builds the shape; the extents equal the requested length, width and thickness.
    pub fn new(params: &ShapeParams) -> Result<Self, PodError> {
        params.validate()?;
        let omega = params.waist;
        let a2 = if omega >= 1.0 {
            2.0
        } else {
            2.0 * (1.0 - (1.0 - omega * omega).sqrt()) / (omega * omega)
        };
        let a = a2.sqrt();
        let x_tip = (a2 + 1.0).sqrt();
        let (x_lobe, rho_max) = if a2 < 2.0 {
            ((1.0 - a2 * a2 / 4.0).max(0.0).sqrt(), a2 / 2.0)
        } else {
            (0.0, (a2 - 1.0).sqrt())
        };
        let half = 0.5 * params.dims().as_vec();
        let h = params.suture_ridge_height;
        // The ridge adds κ·ρ_max·s_z at the widest section, and T/2 = s_z·ρ_max·(1 + κ).
        let kappa = h / (half.z - h);
        // Angular width from the metric half-width at the widest section (y ≈ s_y·ρ_max·φ);
        // s_y depends weakly on w through m_y, so iterate.
        let mut w = params.suture_ridge_width / half.y;
        let mut m_y = 1.0;
        for _ in 0..4 {
            m_y = max_over_phi(|phi| ridge(kappa, w, phi.sin().powi(2)) * phi.sin().abs());
            w = params.suture_ridge_width * m_y / half.y;
        }
        let m_z = max_over_phi(|phi| ridge(kappa, w, phi.sin().powi(2)) * phi.cos().abs());
        let s = Vec3::new(
            half.x / x_tip,
            half.y / (rho_max * m_y),
            half.z / (rho_max * m_z),
        );
        let mut shape = PodShape {
            params: *params,
            a,
            kappa,
            w,
            s,
            x_tip,
            x_lobe,
            rho_max,
            samples: NearestPoint::new(&[]),
            radial_trust: 0.2 * half.y.min(half.z),
        };
        shape.samples = NearestPoint::new(&shape.surface_samples());
        Ok(shape)
    }

    /// The parameters it was built from.
    pub fn params(&self) -> &ShapeParams {
        &self.params
    }

    /// The three dimensions (extents), m.
    pub fn dims(&self) -> PodDims {
        self.params.dims()
    }

    /// Centres of the two lobes, m (on the x axis); `None` without a waist.
    pub fn lobe_centres(&self) -> Option<[Vec3; 2]> {
        (self.x_lobe > 0.0).then(|| {
            let x = self.x_lobe * self.s.x;
            [Vec3::new(-x, 0.0, 0.0), Vec3::new(x, 0.0, 0.0)]
        })
    }

    /// Half-sizes of the cross-section at the lobe centres (y, z without the ridge), m.
    pub fn lobe_half_sizes(&self) -> (f64, f64) {
        (self.rho_max * self.s.y, self.rho_max * self.s.z)
    }

    /// Half-sizes of the cross-section at the waist x = 0 (y, z without the ridge), m.
    pub fn waist_half_sizes(&self) -> (f64, f64) {
        let rho = self.rho2(0.0).sqrt();
        (rho * self.s.y, rho * self.s.z)
    }

    /// The smooth inside test F (normalised units², negative inside, zero on the surface).
    /// Not a distance; see [`PodShape::outer_distance`] for that.
    pub fn implicit(&self, p: &Vec3) -> f64 {
        self.eval(p).0
    }

    /// Volume enclosed by the outer surface, m³ (numerical quadrature, relative error ~1e-9).
    pub fn volume(&self) -> f64 {
        // V = s_x s_y s_z · ∫ρ²(X) dX · ½∫f(φ)² dφ, both by composite Simpson.
        let ix = simpson(|x| self.rho2(x).max(0.0), -self.x_tip, self.x_tip, 4000);
        let iphi = 0.5
            * simpson(
                |phi| ridge(self.kappa, self.w, phi.sin().powi(2)).powi(2),
                0.0,
                std::f64::consts::TAU,
                4000,
            );
        self.s.x * self.s.y * self.s.z * ix * iphi
    }

    /// The closest point of the outer surface to `p`, m.
    pub fn closest_point(&self, p: &Vec3) -> Vec3 {
        let q = self.descend(p, self.initial_guess(p));
        let d2 = (p - q).norm_squared();
        if d2 <= self.radial_trust * self.radial_trust {
            return q;
        }
        // Deeper (or farther) points may have several stationary distances (near the medial
        // axis the radial start can even sit on a local maximum): also start from the nearest
        // of the coarse surface samples, and keep the closer result.
        let start = self.samples.nearest(p).unwrap_or(q);
        let q2 = self.descend(p, start);
        if (p - q2).norm_squared() < d2 {
            q2
        } else {
            q
        }
    }

    /// Foot-point iteration from `start`: converges to a surface point where p − q is normal.
    fn descend(&self, p: &Vec3, start: Vec3) -> Vec3 {
        let (mut q, mut g) = self.newton(start);
        let max_step = 0.05 * self.params.width;
        // Normal curvature along the last step (estimated from the change of the normal), for
        // the step-length correction 1/(1 + κ·h), h the height of p above the tangent plane:
        // exact for a sphere, it turns the linear convergence of plain tangent steps
        // (factor ≈ κ·h per step) into a few steps.
        let mut prev: Option<(Vec3, Vec3)> = None;
        for _ in 0..MAX_TANGENT_STEPS {
            let gn = g.norm();
            if gn == 0.0 {
                break;
            }
            let n = g / gn;
            let v = p - q;
            let h = v.dot(&n);
            let mut vt = v - n * h;
            if vt.norm() <= FOOT_TOL {
                break;
            }
            if let Some((q0, n0)) = prev {
                let dq = q - q0;
                let dl2 = dq.norm_squared();
                if dl2 > 0.0 {
                    let kappa = (n - n0).dot(&dq) / dl2;
                    vt /= (1.0 + kappa * h).clamp(0.25, 4.0);
                }
            }
            let len = vt.norm();
            if len > max_step {
                vt *= max_step / len;
            }
            prev = Some((q, n));
            (q, g) = self.newton(q + vt);
        }
        q
    }

    /// About [`SAMPLES_PER_AXIS`]² points on the surface: cross-sections at X = X_m·cos θ
    /// (denser towards the tips), angles evenly spaced.
    fn surface_samples(&self) -> Vec<Vec3> {
        let n = SAMPLES_PER_AXIS;
        let mut out = vec![
            Vec3::new(-self.x_tip * self.s.x, 0.0, 0.0),
            Vec3::new(self.x_tip * self.s.x, 0.0, 0.0),
        ];
        for i in 1..n - 1 {
            let x = self.x_tip * (std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
            let rho = self.rho2(x).max(0.0).sqrt();
            for j in 0..n {
                let phi = std::f64::consts::TAU * j as f64 / n as f64;
                let (sy, cz) = phi.sin_cos();
                let r = rho * ridge(self.kappa, self.w, sy * sy);
                out.push(Vec3::new(
                    x * self.s.x,
                    r * sy * self.s.y,
                    r * cz * self.s.z,
                ));
            }
        }
        out
    }

    /// ρ²(X) of the Cassini oval (foci ±1).
    #[inline]
    fn rho2(&self, x: f64) -> f64 {
        let a2 = self.a * self.a;
        (a2 * a2 + 4.0 * x * x).sqrt() - x * x - 1.0
    }

    /// F and its gradient with respect to the pod coordinates.
    #[inline]
    fn eval(&self, p: &Vec3) -> (f64, Vec3) {
        let (x, y, z) = (p.x / self.s.x, p.y / self.s.y, p.z / self.s.z);
        let a2 = self.a * self.a;
        let root = (a2 * a2 + 4.0 * x * x).sqrt();
        let rho2 = root - x * x - 1.0;
        let drho2 = 4.0 * x / root - 2.0 * x;
        let r2 = y * y + z * z;
        let den = r2 + AXIS_EPS;
        let sin2 = y * y / den;
        let w2 = self.w * self.w;
        let g = (-sin2 / w2).exp();
        let f = 1.0 + self.kappa * g;
        let value = r2 - rho2 * f * f;
        // ∂F/∂S with S = sin²φ, then ∂S/∂Y, ∂S/∂Z.
        let df_ds = -rho2 * 2.0 * f * self.kappa * g * (-1.0 / w2);
        let ds_dy = 2.0 * y * (z * z + AXIS_EPS) / (den * den);
        let ds_dz = -2.0 * y * y * z / (den * den);
        let grad = Vec3::new(
            -drho2 * f * f / self.s.x,
            (2.0 * y + df_ds * ds_dy) / self.s.y,
            (2.0 * z + df_ds * ds_dz) / self.s.z,
        );
        (value, grad)
    }

    /// Radial projection of p onto the surface in its cross-section (the tip beyond the ends).
    fn initial_guess(&self, p: &Vec3) -> Vec3 {
        let x = p.x / self.s.x;
        if x.abs() >= self.x_tip {
            return Vec3::new(self.x_tip.copysign(x) * self.s.x, 0.0, 0.0);
        }
        let (y, z) = (p.y / self.s.y, p.z / self.s.z);
        let r = (y * y + z * z).sqrt();
        let (cy, cz) = if r > 1e-12 {
            (y / r, z / r)
        } else {
            (0.0, 1.0)
        };
        let rho = self.rho2(x).max(0.0).sqrt() * ridge(self.kappa, self.w, cy * cy);
        Vec3::new(p.x, rho * cy * self.s.y, rho * cz * self.s.z)
    }

    /// Newton projection onto F = 0 along the gradient; returns the point and the gradient
    /// at the last evaluation (at most [`NEWTON_TOL`] away).
    fn newton(&self, mut q: Vec3) -> (Vec3, Vec3) {
        let mut grad = Vec3::zeros();
        for _ in 0..MAX_NEWTON_STEPS {
            let (f, g) = self.eval(&q);
            grad = g;
            let gg = g.norm_squared();
            if gg == 0.0 {
                break;
            }
            let step = g * (f / gg);
            q -= step;
            if step.norm() < NEWTON_TOL {
                break;
            }
        }
        (q, grad)
    }
}

impl PodSurface for PodShape {
    fn outer_distance(&self, p: &Vec3) -> f64 {
        let f = self.implicit(p);
        if f == 0.0 {
            return 0.0;
        }
        let d = (p - self.closest_point(p)).norm();
        if f < 0.0 {
            -d
        } else {
            d
        }
    }

    /// The exact foot point, and the normal from the gradient of the inside test there.
    fn outer_foot(&self, p: &Vec3) -> (Vec3, Vec3) {
        let q = self.closest_point(p);
        let n = self.eval(&q).1.try_normalize(0.0).unwrap_or_else(Vec3::z);
        (q, n)
    }

    fn bounds(&self) -> Aabb {
        let half = 0.5 * self.dims().as_vec();
        Aabb {
            min: -half,
            max: half,
        }
    }

    /// Two kernels sit at the lobe centres; other counts (or no waist) use the default.
    fn kernel_seats(&self, count: usize) -> Vec<Vec3> {
        match (count, self.lobe_centres()) {
            (2, Some(c)) => c.to_vec(),
            _ => {
                let b = self.bounds();
                let len = b.extents().x;
                (0..count)
                    .map(|k| Vec3::new(b.min.x + (k as f64 + 0.5) * len / count as f64, 0.0, 0.0))
                    .collect()
            }
        }
    }
}

/// The ridge factor f = 1 + κ·exp(−sin²φ/w²).
#[inline]
fn ridge(kappa: f64, w: f64, sin2: f64) -> f64 {
    1.0 + kappa * (-sin2 / (w * w)).exp()
}

/// Maximum of a smooth function of φ over [0, π/2] ∪ symmetric copies: dense scan, then
/// golden-section refinement around the best sample.
fn max_over_phi(f: impl Fn(f64) -> f64) -> f64 {
    let n = 2000;
    let h = std::f64::consts::FRAC_PI_2 / n as f64;
    let (mut best_i, mut best) = (0, f(0.0));
    for i in 1..=n {
        let v = f(i as f64 * h);
        if v > best {
            best = v;
            best_i = i;
        }
    }
    let (mut lo, mut hi) = ((best_i as f64 - 1.0) * h, (best_i as f64 + 1.0) * h);
    lo = lo.max(0.0);
    hi = hi.min(std::f64::consts::FRAC_PI_2);
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let m1 = hi - gr * (hi - lo);
        let m2 = lo + gr * (hi - lo);
        if f(m1) < f(m2) {
            lo = m1;
        } else {
            hi = m2;
        }
    }
    best.max(f(0.5 * (lo + hi)))
}

/// Composite Simpson's rule with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut sum = f(a) + f(b);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(a + i as f64 * h);
    }
    sum * h / 3.0
}
