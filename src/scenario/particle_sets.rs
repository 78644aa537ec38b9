//! Particle sets of a scenario: explicit lists, lattices, and seeded random fills.

use super::region::Region;
use super::size::SizeDistribution;
use crate::field_check::{
    at_least_one, direction, finite_vector, not_below, positive, Checked, Nested,
};
use crate::Vec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};

/// Attempts per sphere before a random fill gives up.
const MAX_ATTEMPTS: usize = 10_000;

/// One explicitly placed sphere.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    /// Centre, m.
    pub position: Vec3,
    /// Radius, m.
    pub radius: f64,
    /// Velocity, m/s.
    #[serde(default = "zero")]
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    #[serde(default = "zero")]
    pub omega: Vec3,
    /// Material name; defaults to the set's.
    #[serde(default)]
    pub material: Option<String>,
}

fn zero() -> Vec3 {
    Vec3::zeros()
}

/// A group of particles created at the start of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ParticleSet {
    /// Explicit spheres.
    List {
        /// Material name (spheres may override it).
        material: String,
        /// The spheres.
        spheres: Vec<SphereSpec>,
        /// Bond the set into one cluster at the bond creation time.
        #[serde(default)]
        bonded: bool,
    },
    /// `count` touching spheres of radius `radius` in a straight line from `start` along
    /// `direction` (a chain; bonded by default).
    Chain {
        /// Material name.
        material: String,
        /// Centre of the first sphere, m.
        start: Vec3,
        /// Direction of the chain (normalised on use).
        direction: Vec3,
        /// Number of spheres.
        count: usize,
        /// Sphere radius, m.
        radius: f64,
        /// Initial velocity, m/s.
        #[serde(default = "zero")]
        velocity: Vec3,
        /// Bond the set into one cluster.
        #[serde(default = "yes")]
        bonded: bool,
    },
    /// A simple-cubic block of touching spheres, `counts` along x, y, z from the centre
    /// `corner` of its first sphere (beams are blocks with one long side; bonded by default).
    Block {
        /// Material name.
        material: String,
        /// Centre of the corner sphere, m.
        corner: Vec3,
        /// Spheres along x, y and z.
        counts: (usize, usize, usize),
        /// Sphere radius, m.
        radius: f64,
        /// Initial velocity, m/s.
        #[serde(default = "zero")]
        velocity: Vec3,
        /// Bond the set into one cluster.
        #[serde(default = "yes")]
        bonded: bool,
    },
    /// Simple-cubic lattice points `origin + spacing·(i, j, k)` inside `region` (the points,
    /// as LIGGGHTS's `create_atoms` does), radii drawn from `radius`.
    Lattice {
        /// Material name.
        material: String,
        /// The region the lattice points fill.
        region: Region,
        /// Lattice pitch, m; at least twice the largest radius.
        spacing: f64,
        /// Lattice origin, m.
        #[serde(default = "zero")]
        origin: Vec3,
        /// Radius distribution.
        radius: SizeDistribution,
        /// Initial velocity, m/s.
        #[serde(default = "zero")]
        velocity: Vec3,
        /// Seed for the radii (defaults to the scenario seed).
        #[serde(default)]
        seed: Option<u64>,
        /// Bond the set into one cluster at the bond creation time.
        #[serde(default)]
        bonded: bool,
    },
    /// `count` non-overlapping spheres at uniformly random places where they fit in `region`.
    Random {
        /// Material name.
        material: String,
        /// The region the spheres lie in entirely.
        region: Region,
        /// Number of spheres.
        count: usize,
        /// Radius distribution.
        radius: SizeDistribution,
        /// Initial velocity, m/s.
        #[serde(default = "zero")]
        velocity: Vec3,
        /// Seed (defaults to the scenario seed).
        #[serde(default)]
        seed: Option<u64>,
        /// Bond the set into one cluster at the bond creation time.
        #[serde(default)]
        bonded: bool,
    },
}

fn yes() -> bool {
    true
}

/// A sphere a set produced: centre, radius, velocity, angular velocity, material name.
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    /// Centre, m.
    pub position: Vec3,
    /// Radius, m.
    pub radius: f64,
    /// Velocity, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    pub omega: Vec3,
    /// Material name.
    pub material: String,
}

impl ParticleSet {
    /// The set's material name.
    pub fn material(&self) -> &str {
        match self {
            ParticleSet::List { material, .. }
            | ParticleSet::Chain { material, .. }
            | ParticleSet::Block { material, .. }
            | ParticleSet::Lattice { material, .. }
            | ParticleSet::Random { material, .. } => material,
        }
    }

    /// Whether the set is bonded into one cluster.
    pub fn bonded(&self) -> bool {
        match self {
            ParticleSet::List { bonded, .. }
            | ParticleSet::Chain { bonded, .. }
            | ParticleSet::Block { bonded, .. }
            | ParticleSet::Lattice { bonded, .. }
            | ParticleSet::Random { bonded, .. } => *bonded,
        }
    }

    /// Checks the values a user gave; paths are relative to the set.
    pub fn validate(&self) -> Checked {
        match self {
            ParticleSet::List { spheres, .. } => {
                for (k, s) in spheres.iter().enumerate() {
                    let at = format!("spheres.{k}");
                    positive("radius", s.radius).under(&at)?;
                    finite_vector("position", &s.position).under(&at)?;
                }
                Ok(())
            }
            ParticleSet::Chain {
                direction: d,
                count,
                radius,
                ..
            } => {
                direction("direction", d)?;
                at_least_one("count", *count as u64)?;
                positive("radius", *radius)
            }
            ParticleSet::Block { counts, radius, .. } => {
                at_least_one("counts", counts.0.min(counts.1).min(counts.2) as u64)?;
                positive("radius", *radius)
            }
            ParticleSet::Lattice {
                region,
                spacing,
                radius,
                ..
            } => {
                region.validate().under("region")?;
                radius.validate().under("radius")?;
                not_below(
                    "spacing",
                    *spacing,
                    "twice the largest radius",
                    2.0 * radius.max(),
                )
            }
            ParticleSet::Random {
                region,
                count,
                radius,
                ..
            } => {
                region.validate().under("region")?;
                radius.validate().under("radius")?;
                at_least_one("count", *count as u64)
            }
        }
    }

    /// How many spheres the set will hold, from its fields alone (nothing is placed): exact
    /// for lists, chains, blocks and random fills, the lattice points of the region's bounding
    /// box for lattices (an upper bound). A float, so that no input overflows it.
    pub fn count_estimate(&self) -> f64 {
        match self {
            ParticleSet::List { spheres, .. } => spheres.len() as f64,
            ParticleSet::Chain { count, .. } | ParticleSet::Random { count, .. } => *count as f64,
            ParticleSet::Block { counts, .. } => {
                counts.0 as f64 * counts.1 as f64 * counts.2 as f64
            }
            ParticleSet::Lattice {
                region, spacing, ..
            } => {
                let (lo, hi) = region.bounds();
                (0..3)
                    .map(|a| ((hi[a] - lo[a]) / spacing).floor() + 1.0)
                    .product()
            }
        }
    }

    /// Places the set's spheres. `seed` is the scenario seed, used where the set has none.
    pub fn place(&self, seed: u64) -> Result<Vec<Placed>, (String, String)> {
        match self {
            ParticleSet::Chain {
                material,
                start,
                direction,
                count,
                radius,
                velocity,
                ..
            } => {
                let d = direction.normalize();
                let at = |k: usize| start + d * (2.0 * radius * k as f64);
                Ok(same_spheres(
                    (0..*count).map(at),
                    *radius,
                    *velocity,
                    material,
                ))
            }
            ParticleSet::Block {
                material,
                corner,
                counts,
                radius,
                velocity,
                ..
            } => {
                let (nx, ny, nz) = *counts;
                let sites = (0..nz).flat_map(|k| {
                    (0..ny).flat_map(move |j| {
                        (0..nx).map(move |i| {
                            corner + Vec3::new(i as f64, j as f64, k as f64) * (2.0 * radius)
                        })
                    })
                });
                Ok(same_spheres(sites, *radius, *velocity, material))
            }
            ParticleSet::List {
                material, spheres, ..
            } => Ok(spheres
                .iter()
                .map(|s| Placed {
                    position: s.position,
                    radius: s.radius,
                    velocity: s.velocity,
                    omega: s.omega,
                    material: s.material.clone().unwrap_or_else(|| material.clone()),
                })
                .collect()),
            ParticleSet::Lattice {
                material,
                region,
                spacing,
                origin,
                radius,
                velocity,
                seed: own,
                ..
            } => Ok(lattice_sites(
                region,
                *spacing,
                origin,
                radius,
                *velocity,
                material,
                own.unwrap_or(seed),
            )),
            ParticleSet::Random {
                material,
                region,
                count,
                radius,
                velocity,
                seed: own,
                ..
            } => random_spheres(
                region,
                *count,
                radius,
                *velocity,
                material,
                own.unwrap_or(seed),
            ),
        }
    }
}

/// Spheres of one radius (m), velocity (m/s) and material at `positions`, in their order.
fn same_spheres(
    positions: impl Iterator<Item = Vec3>,
    radius: f64,
    velocity: Vec3,
    material: &str,
) -> Vec<Placed> {
    positions
        .map(|position| Placed {
            position,
            radius,
            velocity,
            omega: Vec3::zeros(),
            material: material.to_string(),
        })
        .collect()
}

/// The sites of a cubic lattice of pitch `spacing` (m) through `origin` that lie in `region`,
/// radii drawn from `radius` with `seed`, in z, y, x order.
fn lattice_sites(
    region: &Region,
    spacing: f64,
    origin: &Vec3,
    radius: &SizeDistribution,
    velocity: Vec3,
    material: &str,
    seed: u64,
) -> Vec<Placed> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = region.bounds();
    let first = |k: usize| ((lo[k] - origin[k]) / spacing).ceil() as i64 - 1;
    let last = |k: usize| ((hi[k] - origin[k]) / spacing).floor() as i64 + 1;
    let mut out = Vec::new();
    for iz in first(2)..=last(2) {
        for iy in first(1)..=last(1) {
            for ix in first(0)..=last(0) {
                let p = origin + Vec3::new(ix as f64, iy as f64, iz as f64) * spacing;
                if region.contains(&p, 0.0) {
                    out.push(Placed {
                        position: p,
                        radius: radius.sample(&mut rng),
                        velocity,
                        omega: Vec3::zeros(),
                        material: material.to_string(),
                    });
                }
            }
        }
    }
    out
}

/// `count` non-overlapping spheres at random places in `region` (each tried up to
/// [`MAX_ATTEMPTS`] times), radii from `radius`, drawn with `seed`.
fn random_spheres(
    region: &Region,
    count: usize,
    radius: &SizeDistribution,
    velocity: Vec3,
    material: &str,
    seed: u64,
) -> Result<Vec<Placed>, (String, String)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cell = 2.0 * radius.max();
    let key = |p: &Vec3| {
        (
            (p.x / cell).floor() as i64,
            (p.y / cell).floor() as i64,
            (p.z / cell).floor() as i64,
        )
    };
    let mut grid: FxHashMap<(i64, i64, i64), Vec<usize>> = FxHashMap::default();
    let mut out: Vec<Placed> = Vec::with_capacity(count);
    for k in 0..count {
        let r = radius.sample(&mut rng);
        let mut placed = false;
        for _ in 0..MAX_ATTEMPTS {
            let p = region.sample(r, &mut rng);
            let (cx, cy, cz) = key(&p);
            let mut free = true;
            'search: for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(list) = grid.get(&(cx + dx, cy + dy, cz + dz)) {
                            for &q in list {
                                let o = &out[q];
                                if (o.position - p).norm() < o.radius + r {
                                    free = false;
                                    break 'search;
                                }
                            }
                        }
                    }
                }
            }
            if free {
                grid.entry((cx, cy, cz)).or_default().push(out.len());
                out.push(Placed {
                    position: p,
                    radius: r,
                    velocity,
                    omega: Vec3::zeros(),
                    material: material.to_string(),
                });
                placed = true;
                break;
            }
        }
        if !placed {
            return Err((
                "count".into(),
                format!(
                    "could place only {k} of {count} non-overlapping spheres in the region \
                     (solid fraction {:.2}); enlarge the region or lower the count",
                    out.iter()
                        .map(|p| 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3))
                        .sum::<f64>()
                        / region.volume()
                ),
            ));
        }
    }
    Ok(out)
}
