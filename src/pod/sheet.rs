//! The shell as one sheet of spheres that follows the outer surface (for coarse spheres).
//!
//! # Why
//! A clipped lattice ([`ShellLayer::sphere_centres`](super::ShellLayer::sphere_centres)) needs
//! a band of centres at least one diameter wide to stay one closed piece, so its shell is at
//! least 4 radii thick, modelled inwards: at 0.8 mm spheres 3.2 mm instead of the pod's 1 mm,
//! which shrinks the cavity and the kernels, and its discrete planes fall short of the pod's
//! extremes by up to a plane spacing (the 0.8 mm lattice pod is 6–11 % smaller than drawn in
//! each dimension). A sheet is one layer of spheres whose centres all lie on the surface one
//! radius below the outer surface: every sphere touches the outer surface from inside, the
//! shell is 2r thick, and the cavity starts 2r deep.
//!
//! # Method
//! 1. **Samples of the centre surface** (depth r): the sites of a fine FCC lattice
//!    (nearest-neighbour distance r, turned by the shell's lattice rotation) within r/2 of
//!    it, each projected onto it (the outer surface's foot point, moved a radius inwards along its normal). Their count
//!    times the site volume r³/√2 over the band's width r estimates the surface's area A.
//! 2. **Count**: N = A / (√3/2 · s²), the number of spheres a hexagonal sheet of spacing
//!    s = 2r(1 + [`SHEET_GAP`]) puts on A; after each spread (3, 4) N is corrected by the
//!    square of the mean nearest-neighbour distance over s, until it no longer changes (the
//!    sampled area is only a first guess: at 0.8 mm it came out about 20 % high).
//! 3. **First spread**: farthest-point sampling of N samples, starting from the six samples
//!    furthest along ±x, ±y, ±z (the pod's extremes, so the sheet reaches them). These six
//!    stay fixed from here on.
//! 4. **Relaxation**: [`RELAX_STEPS`] Jacobi steps of a short-range repulsion (each sphere
//!    moves along the surface away from the neighbours within 1.5 s, weighted (1 − ρ/1.5s)²),
//!    each followed by a projection back onto the centre surface. The spheres even out to
//!    a nearly hexagonal order with the five- and seven-neighbour defects a closed surface
//!    must have: nearest neighbours at 0.91–1.08 s (0.8 mm spheres, mean pod). The gap of
//!    10 % keeps even the closest pair apart (0.91 s > 2r).
//! 5. **No overlap**: any pair still closer than 2r is pushed apart and reprojected until
//!    none is closer than 2r(1 − 1e-9), so no Hertz force acts at creation.
//!
//! Bonds join spheres whose centres are within [`SHEET_BOND_SPAN`] · s: the first ring of
//! neighbours (0.9–1.3 s), not the second (from 1.6 s); at 0.8 mm the distances between
//! 1.3 and 1.6 s hold 6 % as many pairs as the first ring (the diagonals of the rhombi at
//! defects). Each sphere gets 5 to 7 bonds.
//! Everything runs in a fixed order, so the sheet is the same bits whatever the thread count.

use rayon::prelude::*;
use rustc_hash::FxHashMap;

use super::lattice::PlacedLattice;
use super::surface::PodSurface;
use crate::Vec3;

/// Relative gap of the sheet's target spacing: s = 2r(1 + gap), m.
pub const SHEET_GAP: f64 = 0.10;
/// Bond span of sheet spheres, in target spacings s: bonded when |xᵢ − xⱼ| ≤ span · s.
pub const SHEET_BOND_SPAN: f64 = 1.3;
/// The bond span as the template's relative reach: bonded when |xᵢ − xⱼ| ≤ 2r(1 + reach).
pub const SHEET_BOND_REACH: f64 = SHEET_BOND_SPAN * (1.0 + SHEET_GAP) - 1.0;
/// Relaxation steps.
const RELAX_STEPS: usize = 400;
/// Step of the relaxation, in target spacings per unit of summed weight.
const RELAX_RATE: f64 = 0.5;
/// Range of the repulsion, in target spacings.
const RELAX_RANGE: f64 = 1.5;
/// Corrections of the sphere count at most (each a new spread).
const COUNT_PASSES: usize = 3;
/// Passes of the overlap removal at most.
const SEPARATION_PASSES: usize = 200;

/// Centres of the sheet spheres of radius `r` (m) under `surface`, in a fixed order, for a
/// fine lattice turned by `rotation`.
pub fn sheet_centres(
    surface: &(impl PodSurface + ?Sized),
    r: f64,
    rotation: nalgebra::Rotation3<f64>,
) -> Vec<Vec3> {
    let centre_surface = CentreSurface { surface, depth: r };
    let bounds = surface.bounds();
    let fine = PlacedLattice {
        spacing: r,
        offset: bounds.centre(),
        rotation,
    };
    let near: Vec<Vec3> = fine
        .sites(bounds.min, bounds.max)
        .into_par_iter()
        .filter(|p| centre_surface.offset(p).abs() <= 0.5 * r)
        .collect();
    let site_volume = r.powi(3) / std::f64::consts::SQRT_2;
    let area = near.len() as f64 * site_volume / r;
    let samples: Vec<Vec3> = near
        .into_par_iter()
        .map(|p| centre_surface.project(&p).0)
        .collect();
    let s = 2.0 * r * (1.0 + SHEET_GAP);
    let mut count = ((area / (0.5 * 3f64.sqrt() * s * s)).round() as usize).clamp(6, samples.len());
    let mut sheet = spread(&centre_surface, &samples, count, s);
    for _ in 0..COUNT_PASSES {
        let spacing = mean_nearest(&sheet.0);
        let next =
            ((count as f64 * (spacing / s).powi(2)).round() as usize).clamp(6, samples.len());
        if next == count {
            break;
        }
        count = next;
        sheet = spread(&centre_surface, &samples, count, s);
    }
    let (mut points, pinned) = sheet;
    separate(&centre_surface, &mut points, pinned, 2.0 * r);
    points
}

/// `count` samples spread by farthest-point sampling and relaxed at spacing `s` (m), and the
/// number of leading points held fixed.
fn spread<S: PodSurface + ?Sized>(
    surface: &CentreSurface<'_, S>,
    samples: &[Vec3],
    count: usize,
    s: f64,
) -> (Vec<Vec3>, usize) {
    let (mut points, pinned) = farthest_points(samples, count);
    relax(surface, &mut points, pinned, s);
    (points, pinned)
}

/// Mean distance from each point to its nearest other point, m.
fn mean_nearest(points: &[Vec3]) -> f64 {
    let far = f64::INFINITY;
    let sum: f64 = points
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            points
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, q)| (p - q).norm())
                .fold(far, f64::min)
        })
        .collect::<Vec<f64>>()
        .iter()
        .sum();
    sum / points.len() as f64
}

/// The surface a given depth below the outer surface.
struct CentreSurface<'a, S: PodSurface + ?Sized> {
    surface: &'a S,
    /// Depth below the outer surface, m.
    depth: f64,
}

impl<S: PodSurface + ?Sized> CentreSurface<'_, S> {
    /// Signed distance from `p` to this surface, m (negative deeper).
    fn offset(&self, p: &Vec3) -> f64 {
        self.surface.outer_distance(p) + self.depth
    }

    /// The point of this surface under `p` (the outer foot point moved the depth inwards) and
    /// the outward unit normal there.
    fn project(&self, p: &Vec3) -> (Vec3, Vec3) {
        let (q, n) = self.surface.outer_foot(p);
        (q - self.depth * n, n)
    }
}

/// `count` of `samples` spread by farthest-point sampling from the six extremes along ±x,
/// ±y, ±z, and how many leading points are those extremes (kept fixed afterwards).
fn farthest_points(samples: &[Vec3], count: usize) -> (Vec<Vec3>, usize) {
    let mut chosen: Vec<usize> = Vec::with_capacity(count);
    for k in 0..3 {
        for sign in [1.0, -1.0] {
            let best = (0..samples.len())
                .max_by(|&a, &b| (sign * samples[a][k]).total_cmp(&(sign * samples[b][k])))
                .expect("samples");
            if !chosen.contains(&best) {
                chosen.push(best);
            }
        }
    }
    let pinned = chosen.len().min(count);
    chosen.truncate(pinned);
    let mut gap: Vec<f64> = samples
        .par_iter()
        .map(|p| {
            chosen
                .iter()
                .map(|&c| (p - samples[c]).norm_squared())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    while chosen.len() < count {
        let next = (0..samples.len())
            .max_by(|&a, &b| gap[a].total_cmp(&gap[b]).then(b.cmp(&a)))
            .expect("samples");
        chosen.push(next);
        let q = samples[next];
        gap.par_iter_mut()
            .zip(samples.par_iter())
            .for_each(|(g, p)| *g = g.min((p - q).norm_squared()));
    }
    (chosen.into_iter().map(|i| samples[i]).collect(), pinned)
}

/// For each point, the indices of the others within `range` (m), ascending.
fn neighbours(points: &[Vec3], range: f64) -> Vec<Vec<usize>> {
    let key = |p: &Vec3| {
        (
            (p.x / range).floor() as i64,
            (p.y / range).floor() as i64,
            (p.z / range).floor() as i64,
        )
    };
    let mut grid: FxHashMap<(i64, i64, i64), Vec<usize>> = FxHashMap::default();
    for (i, p) in points.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    points
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let (x, y, z) = key(p);
            let mut out = Vec::new();
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        if let Some(cell) = grid.get(&(x + dx, y + dy, z + dz)) {
                            out.extend(
                                cell.iter()
                                    .copied()
                                    .filter(|&j| j != i && (points[j] - p).norm() < range),
                            );
                        }
                    }
                }
            }
            out.sort_unstable();
            out
        })
        .collect()
}

/// Evens out `points` on the centre surface by a short-range repulsion at target spacing `s`
/// (m); the first `pinned` stay.
fn relax<S: PodSurface + ?Sized>(
    surface: &CentreSurface<'_, S>,
    points: &mut [Vec3],
    pinned: usize,
    s: f64,
) {
    let range = RELAX_RANGE * s;
    let mut normals: Vec<Vec3> = points.par_iter().map(|p| surface.project(p).1).collect();
    for _ in 0..RELAX_STEPS {
        let near = neighbours(points, range);
        let moved: Vec<(Vec3, Vec3)> = points
            .par_iter()
            .zip(normals.par_iter())
            .enumerate()
            .map(|(i, (p, n))| {
                if i < pinned {
                    return (*p, *n);
                }
                let mut push = Vec3::zeros();
                for &j in &near[i] {
                    let d = p - points[j];
                    let rho = d.norm();
                    let w = 1.0 - rho / range;
                    push += d / rho * (w * w);
                }
                let tangential = push - n * n.dot(&push);
                surface.project(&(p + tangential * (RELAX_RATE * s)))
            })
            .collect();
        for (k, (p, n)) in moved.into_iter().enumerate() {
            points[k] = p;
            normals[k] = n;
        }
    }
}

/// Pushes apart, along the surface, the pairs of `points` closer than `least` (m) until none
/// is (to 1e-9 relative) or the passes run out; the first `pinned` stay.
fn separate<S: PodSurface + ?Sized>(
    surface: &CentreSurface<'_, S>,
    points: &mut [Vec3],
    pinned: usize,
    least: f64,
) {
    let target = least * (1.0 + 1e-6);
    for _ in 0..SEPARATION_PASSES {
        let near = neighbours(points, least * (1.0 - 1e-9));
        if near.iter().all(|n| n.is_empty()) {
            return;
        }
        let moved: Vec<Vec3> = points
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                if i < pinned || near[i].is_empty() {
                    return *p;
                }
                let mut push = Vec3::zeros();
                for &j in &near[i] {
                    let d = p - points[j];
                    let rho = d.norm();
                    let share = if j < pinned { 1.0 } else { 0.5 };
                    push += d / rho * (share * (target - rho));
                }
                surface.project(&(p + push)).0
            })
            .collect();
        points.copy_from_slice(&moved);
    }
}
