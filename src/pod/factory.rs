//! The pod factory: pods of drawn sizes, built once as templates and inserted into a running
//! simulation over time at random places and orientations inside an insertion box, never
//! overlapping what is already there. Every experiment that needs many pods uses it.

use super::size::{PodDims, SizeDistribution};
use super::template::{PodTemplate, TemplateSphere};
use super::{PodError, PodParams, PodShape};
use crate::bonds::creation::new_bond;
use crate::particles::{Layer, Sphere};
use crate::rigid::RigidShape;
use crate::solver::Simulation;
use crate::Vec3;
use nalgebra::UnitQuaternion;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Placement attempts per pod per insertion time.
const ATTEMPTS: usize = 200;

/// Where, when and how many pods enter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedSpec {
    /// Number of pods.
    pub count: usize,
    /// Lower corner of the insertion box, m.
    pub min: Vec3,
    /// Upper corner of the insertion box, m.
    pub max: Vec3,
    /// Time of the first insertion, s.
    #[serde(default)]
    pub start: f64,
    /// Interval between insertions, s.
    pub interval: f64,
    /// Pods inserted at each insertion time (at most).
    #[serde(default = "one")]
    pub per_insertion: usize,
    /// Initial velocity of inserted pods, m/s.
    #[serde(default)]
    pub velocity: Vec3,
    /// Size distribution.
    #[serde(default)]
    pub sizes: SizeDistribution,
    /// Seed of sizes, places and orientations.
    #[serde(default)]
    pub seed: u64,
}

fn one() -> usize {
    1
}

/// A pod the factory placed: its index, drawn size and the range of its particles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FedPod {
    /// Pod (cluster) id.
    pub id: u32,
    /// Drawn size.
    pub dims: PodDims,
    /// Time of insertion, s.
    pub time: f64,
    /// First particle index.
    pub first: usize,
    /// Number of particles.
    pub count: usize,
    /// Number of kernels.
    pub kernels: u8,
}

/// The factory's state (checkpointable).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PodFactory {
    spec: FeedSpec,
    shell_material: u16,
    kernel_material: u16,
    templates: Vec<PodTemplate>,
    rng: ChaCha8Rng,
    next_time: f64,
    /// For rigid pods ([`PodFactory::rigid`]): each template's outer spheres.
    #[serde(default)]
    outer: Option<Vec<Vec<u32>>>,
    /// Pods placed so far.
    pub fed: Vec<FedPod>,
}

impl PodFactory {
    /// Draws the sizes and builds one template per pod (in parallel).
    pub fn new(
        spec: FeedSpec,
        params: &PodParams,
        shell_material: u16,
        kernel_material: u16,
    ) -> Result<Self, PodError> {
        let dims = spec.sizes.sample_n(spec.seed, spec.count)?;
        let templates = dims
            .par_iter()
            .enumerate()
            .map(|(k, d)| PodTemplate::build(&params.sized(d), spec.seed.wrapping_add(k as u64)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(PodFactory {
            rng: ChaCha8Rng::seed_from_u64(spec.seed ^ 0x9e37_79b9_7f4a_7c15),
            next_time: spec.start,
            spec,
            shell_material,
            kernel_material,
            templates,
            outer: None,
            fed: Vec::new(),
        })
    }

    /// The same pods placed as rigid pods ([`crate::rigid`]): each one's outer shell spheres
    /// as one rigid body with the whole template's mass and inertia, and no bonds. `params`
    /// are the ones the factory was made with (they give each pod's outer surface).
    pub fn rigid(mut self, params: &PodParams) -> Result<Self, PodError> {
        let outer = self
            .templates
            .par_iter()
            .map(|t| {
                let shape = PodShape::new(&params.sized(&t.dims).shape)?;
                Ok(crate::rigid::outer_spheres(t, &shape))
            })
            .collect::<Result<Vec<_>, PodError>>()?;
        self.outer = Some(outer);
        Ok(self)
    }

    /// The rigid bodies the pods become at these densities (kg/m³), one per template, when
    /// they are placed as rigid pods.
    pub fn rigid_shapes(&self, shell_density: f64, kernel_density: f64) -> Option<Vec<RigidShape>> {
        let outer = self.outer.as_ref()?;
        Some(
            self.templates
                .iter()
                .zip(outer)
                .map(|(t, o)| RigidShape::new(t, o, shell_density, kernel_density))
                .collect(),
        )
    }

    /// Whether the pods are placed as rigid pods.
    pub fn is_rigid(&self) -> bool {
        self.outer.is_some()
    }

    /// The templates, one per pod in feeding order.
    pub fn templates(&self) -> &[PodTemplate] {
        &self.templates
    }

    /// Keeps only the first `n` pods (none placed yet).
    pub fn truncate(&mut self, n: usize) {
        self.spec.count = self.spec.count.min(n);
        self.templates.truncate(n);
        if let Some(outer) = &mut self.outer {
            outer.truncate(n);
        }
    }

    /// Whether every pod has been placed.
    pub fn done(&self) -> bool {
        self.fed.len() >= self.spec.count
    }

    /// Inserts the pods due at the simulation's current time. Returns how many were placed.
    pub fn feed(&mut self, sim: &mut Simulation) -> usize {
        if self.done() || sim.time + 0.5 * sim.dt < self.next_time {
            return 0;
        }
        self.next_time += self.spec.interval;
        // New pods join a state whose velocities are at the end of the step.
        sim.complete_kick();
        let mut placed = 0;
        while placed < self.spec.per_insertion && !self.done() {
            if !self.place_one(sim) {
                break;
            }
            placed += 1;
        }
        placed
    }

    /// Places the next pod if a free spot is found.
    fn place_one(&mut self, sim: &mut Simulation) -> bool {
        let k = self.fed.len();
        let t = &self.templates[k];
        for _ in 0..ATTEMPTS {
            let q = random_rotation(&mut self.rng);
            let local = t.instance(q, Vec3::zeros(), Vec3::repeat(1.0));
            let (lo, hi) = envelope(&local);
            let Some(shift) = random_shift(&mut self.rng, &self.spec, lo, hi) else {
                return false;
            };
            if !is_free(sim, &local, (lo + shift, hi + shift), shift) {
                continue;
            }
            let first = sim.particles.len();
            let id = k as u32;
            match &self.outer {
                Some(outer) => self.insert_rigid(sim, id, &outer[k], (q, shift)),
                None => self.insert(sim, id, &local, shift),
            }
            self.fed.push(FedPod {
                id,
                dims: t.dims,
                time: sim.time,
                first,
                count: sim.particles.len() - first,
                kernels: (t.parts() - 1) as u8,
            });
            return true;
        }
        false
    }

    /// Adds the spheres `local` (pod frame, rotated) moved by `shift` (m) as pod `id`, with
    /// the template's bonds.
    fn insert(&self, sim: &mut Simulation, id: u32, local: &[TemplateSphere], shift: Vec3) {
        let first = sim.particles.len();
        for s in local {
            let material = if s.layer == Layer::Shell {
                self.shell_material
            } else {
                self.kernel_material
            };
            let mut sp = Sphere::new(s.position + shift, s.radius, material);
            sp.velocity = self.spec.velocity;
            sp.cluster = id;
            sp.layer = s.layer;
            sp.part = s.part;
            let density = sim.materials[material as usize].density;
            sim.particles.push(&sp, density);
        }
        let bonds: Vec<_> = self.templates[id as usize]
            .bonds
            .iter()
            .filter_map(|b| {
                new_bond(
                    &sim.particles,
                    &sim.table,
                    first + b.i as usize,
                    first + b.j as usize,
                    1.0,
                    b.strength_factor,
                )
            })
            .collect();
        sim.bonds.extend(bonds);
        sim.invalidate();
    }
}

impl PodFactory {
    /// Adds pod `id` as a rigid pod of the template spheres `outer`, turned by `rotation` and
    /// moved by `shift` (m), as [`PodFactory::insert`] would place its spheres.
    fn insert_rigid(
        &self,
        sim: &mut Simulation,
        id: u32,
        outer: &[u32],
        (rotation, shift): (UnitQuaternion<f64>, Vec3),
    ) {
        let (shell, kernel) = (self.shell_material, self.kernel_material);
        let density = |m: u16| sim.materials[m as usize].density;
        let t = &self.templates[id as usize];
        let shape = RigidShape::new(t, outer, density(shell), density(kernel));
        let pose = (
            rotation * shape.centre + shift,
            rotation * shape.frame,
            self.spec.velocity,
        );
        sim.rigid
            .add(&mut sim.particles, &shape, id, pose, (shell, kernel));
        sim.invalidate();
    }
}

/// The box holding `spheres` (radii included): lower and upper corner, m.
fn envelope(spheres: &[TemplateSphere]) -> (Vec3, Vec3) {
    spheres.iter().fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), s| {
            (
                lo.inf(&(s.position - Vec3::repeat(s.radius))),
                hi.sup(&(s.position + Vec3::repeat(s.radius))),
            )
        },
    )
}

/// A uniformly random shift, m, that moves the box `lo`–`hi` (m) inside the insertion box of
/// `spec`; `None` when it does not fit.
fn random_shift(rng: &mut ChaCha8Rng, spec: &FeedSpec, lo: Vec3, hi: Vec3) -> Option<Vec3> {
    let (bmin, bmax) = (spec.min - lo, spec.max - hi);
    if (0..3).any(|a| bmax[a] < bmin[a]) {
        return None;
    }
    Some(Vec3::from_fn(|a, _| {
        if bmax[a] > bmin[a] {
            rng.random_range(bmin[a]..bmax[a])
        } else {
            bmin[a]
        }
    }))
}

/// `true` when none of the spheres `local` moved by `shift` (m) overlaps a particle of `sim`;
/// `(lo, hi)` is their moved box, m. Only particles within that box grown by the largest
/// radius can touch them.
fn is_free(
    sim: &Simulation,
    local: &[TemplateSphere],
    (lo, hi): (Vec3, Vec3),
    shift: Vec3,
) -> bool {
    let reach = sim.particles.max_radius();
    let (blo, bhi) = (lo - Vec3::repeat(reach), hi + Vec3::repeat(reach));
    let near: Vec<usize> = (0..sim.particles.len())
        .filter(|&i| {
            let y = sim.particles.position[i];
            (0..3).all(|a| y[a] >= blo[a] && y[a] <= bhi[a])
        })
        .collect();
    local.iter().all(|s| {
        let x = s.position + shift;
        near.iter()
            .all(|&i| (x - sim.particles.position[i]).norm() >= s.radius + sim.particles.radius[i])
    })
}

/// A uniformly random rotation (Shoemake's method).
fn random_rotation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let (u1, u2, u3): (f64, f64, f64) = (
        rng.random_range(0.0..1.0),
        rng.random_range(0.0..std::f64::consts::TAU),
        rng.random_range(0.0..std::f64::consts::TAU),
    );
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        b * u3.cos(),
        a * u2.sin(),
        a * u2.cos(),
        b * u3.sin(),
    ))
}
