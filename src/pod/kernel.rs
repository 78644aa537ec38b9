//! The kernels by automatic filling: ellipsoids fitted into the cavity, filled with spheres.
//!
//! # Fitting
//! Kernel k is seated at [`PodSurface::kernel_seats`] (the lobe centres for the analytic pod)
//! and confined to its **room**: points at least t_m + g below the outer surface (t_m the
//! modelled shell thickness, g the gap) and at least g/2 from the plane x = const halfway to
//! each neighbouring seat. The room's extents along ±x, ±y, ±z from the seat give a first
//! ellipsoid (centred between them). Any candidate ellipsoid is made to fit by shrinking it
//! about its centre until evenly spread surface points lie in the room; a pattern search over
//! the two axis ratios and the centre's x then looks for the largest fitting one (it gains 9 %
//! of volume over the first ellipsoid at the defaults, 20 % with 0.6 mm shell spheres: the
//! axis rays overestimate the room where they run under the suture ridge or towards the
//! waist). The result is an axis-aligned ellipsoid in the lobe's cavity with the gap all
//! round — the "smooth ellipsoid-like body" of a kernel. It is checked on 512 surface points;
//! the spheres that fill it are each checked exactly (below).
//!
//! # Filling
//! A face-centred cubic lattice of nearest-neighbour distance 2r(1 + j) with a seeded random
//! orientation and offset, each site jittered by a seeded random vector of length ≤ j·r,
//! j = [`KERNEL_JITTER`]. Sites are kept when the whole sphere lies in the ellipsoid (exact
//! distance) and in the room (exact distance to the outer surface), so every kernel sphere is
//! at least g from the cavity wall and from the other kernels' spheres. Neighbours end up
//! between 0 and 4j·r = 0.08r apart (never overlapping), next neighbours ≈ 0.88r: a surface
//! gap of [`DEFAULT_KERNEL_BOND_GAP`]·r = 0.1r as the bond criterion (EDEM's contact radius
//! 1.05 r) bonds exactly the lattice neighbours, so the kernel is one piece by construction
//! (checked when the template is built). The solid fraction of the body is about 0.5 at the
//! defaults (0.69 for the expanded lattice, less the partial layer at the boundary).

use nalgebra::{Quaternion, UnitQuaternion};
use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::ellipsoid::{fibonacci_directions, Ellipsoid};
use super::error::{in_range, positive, PodError};
use super::lattice::fcc_sites;
use super::shell::ShellLayer;
use super::surface::PodSurface;
use crate::Vec3;

/// Default number of kernels ("Dabaisha" is a two-seeded variety).
pub const DEFAULT_KERNEL_COUNT: u8 = 2;
/// Default kernel sphere radius, m. An assumption (the paper's automatic filling gives no
/// size): 0.5 mm puts about 10–13 spheres across a kernel, enough for a smooth body, at a few
/// hundred spheres per kernel.
pub const DEFAULT_KERNEL_SPHERE_RADIUS: f64 = 0.5e-3;
/// Default gap between kernel and shell (and between kernels), m. An assumption: a dry
/// kernel rattles in its hull; 0.3 mm is a small clearance that keeps the kernel from touching
/// the shell at rest.
pub const DEFAULT_KERNEL_GAP: f64 = 0.3e-3;
/// Default kernel bond gap, as a fraction of the smaller radius: kernel spheres bond when
/// their surfaces are at most this far apart (module docs).
pub const DEFAULT_KERNEL_BOND_GAP: f64 = 0.1;
/// Kernel density, kg/m³ (paper Table 1).
pub const KERNEL_DENSITY: f64 = 1030.0;
/// Relative lattice expansion and jitter amplitude of the kernel packing.
pub const KERNEL_JITTER: f64 = 0.02;

/// Surface points on which the fitted ellipsoid is checked against the room.
const FIT_DIRECTIONS: usize = 512;
/// Fewer points for the candidates of the shape search.
const SEARCH_DIRECTIONS: usize = 64;
/// Sphere tracing stops when the step is below this, m.
const TRACE_TOL: f64 = 1e-8;

/// Parameters of the kernels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KernelParams {
    /// Number of kernels, 0–8 (default [`DEFAULT_KERNEL_COUNT`]).
    pub count: u8,
    /// Kernel sphere radius, m (default [`DEFAULT_KERNEL_SPHERE_RADIUS`]).
    pub sphere_radius: f64,
    /// Gap to the inner shell surface and between kernels, m, ≥ 0
    /// (default [`DEFAULT_KERNEL_GAP`]).
    pub gap: f64,
    /// Bond gap as a fraction of the smaller radius, in [4·[`KERNEL_JITTER`], 0.5]
    /// (default [`DEFAULT_KERNEL_BOND_GAP`]).
    pub bond_gap: f64,
    /// Density of kernel spheres, kg/m³, used for the template's mass
    /// (default [`KERNEL_DENSITY`]).
    pub density: f64,
}

impl Default for KernelParams {
    fn default() -> Self {
        KernelParams {
            count: DEFAULT_KERNEL_COUNT,
            sphere_radius: DEFAULT_KERNEL_SPHERE_RADIUS,
            gap: DEFAULT_KERNEL_GAP,
            bond_gap: DEFAULT_KERNEL_BOND_GAP,
            density: KERNEL_DENSITY,
        }
    }
}

impl KernelParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), PodError> {
        in_range(
            "kernels.count",
            self.count as f64,
            0.0,
            8.0,
            "0 to 8 kernels",
        )?;
        positive("kernels.sphere_radius", self.sphere_radius)?;
        in_range(
            "kernels.gap",
            self.gap,
            0.0,
            f64::INFINITY,
            "a non-negative length",
        )?;
        in_range(
            "kernels.bond_gap",
            self.bond_gap,
            4.0 * KERNEL_JITTER,
            0.5,
            "between 0.08 (the largest neighbour gap of the packing) and 0.5",
        )?;
        positive("kernels.density", self.density)?;
        Ok(())
    }
}

/// The room of one kernel: deep enough below the outer surface and between its x limits.
struct Room<'a, S: PodSurface + ?Sized> {
    surface: &'a S,
    /// Minimum depth below the outer surface, m.
    depth: f64,
    /// Allowed x range, m.
    x: (f64, f64),
}

impl<S: PodSurface + ?Sized> Room<'_, S> {
    /// ≤ 0 inside the room; 1-Lipschitz (a max of distances).
    fn margin(&self, p: &Vec3) -> f64 {
        (self.surface.outer_distance(p) + self.depth)
            .max(self.x.0 - p.x)
            .max(p.x - self.x.1)
    }

    /// Distance from `from` (inside) along unit `dir` to the room's boundary, m.
    fn exit(&self, from: &Vec3, dir: &Vec3) -> f64 {
        let mut t = 0.0;
        let mut last_inside = 0.0;
        for _ in 0..400 {
            let m = self.margin(&(from + dir * t));
            if m > 0.0 {
                // Overshot (the distance is only exact near the surface): bisect back.
                let (mut lo, mut hi) = (last_inside, t);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if self.margin(&(from + dir * mid)) > 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return lo;
            }
            last_inside = t;
            let step = -m;
            if step < TRACE_TOL {
                return t;
            }
            t += step;
        }
        t
    }
}

/// A fitted kernel: its body and its x limits (the planes towards its neighbours).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KernelBody {
    /// The ellipsoid, m.
    pub body: Ellipsoid,
    /// Allowed x range of the kernel's spheres (±∞ at the pod's ends), m.
    pub x_limits: (f64, f64),
}

/// Fits `params.count` kernel ellipsoids into the cavity (module docs).
pub fn fit_kernels(
    surface: &(impl PodSurface + ?Sized),
    layer: &ShellLayer,
    params: &KernelParams,
) -> Result<Vec<KernelBody>, PodError> {
    let n = params.count as usize;
    let seats = surface.kernel_seats(n);
    let depth = layer.model_thickness + params.gap;
    let gap_mm = params.gap * 1e3;
    let dirs = mirrored_directions(FIT_DIRECTIONS);
    let outward_of = surface.bounds().centre().x;
    let mut out = Vec::with_capacity(n);
    for (k, seat) in seats.iter().enumerate() {
        let kernel = (k + 1) as u8;
        let lo = if k == 0 {
            f64::NEG_INFINITY
        } else {
            0.5 * (seats[k - 1].x + seat.x) + 0.5 * params.gap
        };
        let hi = if k + 1 == n {
            f64::INFINITY
        } else {
            0.5 * (seat.x + seats[k + 1].x) - 0.5 * params.gap
        };
        let room = Room {
            surface,
            depth,
            x: (lo, hi),
        };
        let m = room.margin(seat);
        if m >= 0.0 {
            return Err(PodError::KernelDoesNotFit {
                kernel,
                gap_mm,
                reason: format!(
                    "its seat ({:.3}, {:.3}, {:.3}) mm is {:.3} mm below the outer surface, \
                     less than the shell ({:.3} mm as modelled) plus the gap",
                    seat.x * 1e3,
                    seat.y * 1e3,
                    seat.z * 1e3,
                    -surface.outer_distance(seat) * 1e3,
                    layer.model_thickness * 1e3
                ),
            });
        }
        let outward = if seat.x >= outward_of { 1.0 } else { -1.0 };
        let body = fit_one(&room, seat, outward, &dirs).unwrap_or(Ellipsoid {
            centre: *seat,
            semi_axes: Vec3::zeros(),
        });
        let smallest = body.semi_axes.min();
        if smallest.is_nan() || smallest < params.sphere_radius {
            return Err(PodError::KernelDoesNotFit {
                kernel,
                gap_mm,
                reason: format!(
                    "the room left by the shell ({:.3} mm as modelled) and the gap holds an \
                     ellipsoid of semi-axes {:.3} × {:.3} × {:.3} mm at most, thinner than one \
                     kernel sphere (kernels.sphere_radius = {:.3} mm)",
                    layer.model_thickness * 1e3,
                    body.semi_axes.x * 1e3,
                    body.semi_axes.y * 1e3,
                    body.semi_axes.z * 1e3,
                    params.sphere_radius * 1e3
                ),
            });
        }
        out.push(KernelBody {
            body,
            x_limits: (lo, hi),
        });
    }
    Ok(out)
}

/// Fills one fitted kernel with spheres (module docs); consumes random numbers from `rng` in
/// a fixed order, so the result depends only on the generator's state.
pub fn fill_kernel<R: Rng + ?Sized>(
    surface: &(impl PodSurface + ?Sized),
    layer: &ShellLayer,
    params: &KernelParams,
    kernel: &KernelBody,
    rng: &mut R,
) -> Vec<Vec3> {
    let r = params.sphere_radius;
    let spacing = 2.0 * r * (1.0 + KERNEL_JITTER);
    let cube = std::f64::consts::SQRT_2 * spacing;
    // Uniformly random orientation: a normalised 4-D Gaussian.
    let q: [f64; 4] = std::array::from_fn(|_| StandardNormal.sample(rng));
    let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
    let offset = Vec3::new(
        rng.random_range(0.0..cube),
        rng.random_range(0.0..cube),
        rng.random_range(0.0..cube),
    );
    let body = &kernel.body;
    let reach = body.semi_axes.max() + spacing;
    let sites = fcc_sites(spacing, offset, Vec3::repeat(-reach), Vec3::repeat(reach));
    let jitter_max = KERNEL_JITTER * r;
    let candidates: Vec<Vec3> = sites
        .iter()
        .map(|s| {
            // One jitter per site, drawn whether or not the site is kept.
            let j = loop {
                let v = Vec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                if v.norm_squared() <= 1.0 {
                    break v * jitter_max;
                }
            };
            body.centre + rotation * s + j
        })
        .collect();
    let room = Room {
        surface,
        depth: layer.model_thickness + params.gap,
        x: kernel.x_limits,
    };
    candidates
        .into_par_iter()
        .filter(|p| body.contains_ball(p, r) && room.margin(p) <= -r)
        .collect()
}

/// The largest copy of the ellipsoid (`centre`, `semi`) scaled about its centre whose sample
/// points (`semi ⊙ u` for the unit vectors `dirs`) lie in the room; `None` if the centre is
/// outside it.
fn shrink<S: PodSurface + ?Sized>(
    room: &Room<'_, S>,
    centre: &Vec3,
    semi: &Vec3,
    dirs: &[Vec3],
) -> Option<Ellipsoid> {
    if room.margin(centre) >= 0.0 {
        return None;
    }
    let lambda = dirs
        .par_iter()
        .map(|u| {
            let v = semi.component_mul(u);
            let len = v.norm();
            room.exit(centre, &(v / len)) / len
        })
        .reduce(|| f64::INFINITY, f64::min);
    Some(Ellipsoid {
        centre: *centre,
        semi_axes: semi * lambda * (1.0 - 1e-9),
    })
}

/// Fits one kernel (module docs): extents through the seat, then a pattern search over the
/// axis ratios and the centre's x, each candidate shrunk to fit on [`SEARCH_DIRECTIONS`]
/// directions, the winner on `dirs`.
///
/// The centre's shift is measured along `outward` (±1, away from the pod's centre) and the
/// direction sets are mirror-symmetric in x, so mirror-image rooms give mirror-image kernels.
fn fit_one<S: PodSurface + ?Sized>(
    room: &Room<'_, S>,
    seat: &Vec3,
    outward: f64,
    dirs: &[Vec3],
) -> Option<Ellipsoid> {
    let mut centre = *seat;
    let mut semi = Vec3::zeros();
    for axis in 0..3 {
        let mut dir = Vec3::zeros();
        dir[axis] = 1.0;
        let plus = room.exit(seat, &dir);
        let minus = room.exit(seat, &-dir);
        centre[axis] = seat[axis] + 0.5 * (plus - minus);
        semi[axis] = 0.5 * (plus + minus);
    }
    if room.margin(&centre) >= 0.0 {
        centre = *seat;
    }
    let few = mirrored_directions(SEARCH_DIRECTIONS);
    // p = (ln of the y/x ratio change, ln of the z/x ratio change, centre shift in x / size).
    let size = semi.max();
    let make = |p: [f64; 3]| {
        (
            Vec3::new(centre.x + outward * p[2] * size, centre.y, centre.z),
            Vec3::new(semi.x, semi.y * p[0].exp(), semi.z * p[1].exp()),
        )
    };
    let volume = |p: [f64; 3]| {
        let (c, e) = make(p);
        shrink(room, &c, &e, &few).map_or(0.0, |e| e.volume())
    };
    let mut best = [0.0; 3];
    let mut best_v = volume(best);
    let mut step = 0.1;
    while step > 0.01 {
        let mut improved = false;
        for k in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut trial = best;
                trial[k] += sign * step;
                let v = volume(trial);
                if v > best_v {
                    best_v = v;
                    best = trial;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    let (c, e) = make(best);
    shrink(room, &c, &e, dirs)
}

/// `n` (even) nearly uniform unit vectors, symmetric under x → −x: a Fibonacci set of n/2 and
/// its mirror image.
fn mirrored_directions(n: usize) -> Vec<Vec3> {
    let half = fibonacci_directions(n / 2);
    let mirror = half.iter().map(|u| Vec3::new(-u.x, u.y, u.z));
    half.iter().copied().chain(mirror).collect()
}
