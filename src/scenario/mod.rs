//! Scenario files (RON): materials, interactions, particle sets, walls, gravity, step,
//! duration and outputs; loading, validation with located errors, and building a simulation.

pub mod machine;
pub mod material_set;
pub mod particle_sets;
pub mod region;
pub mod size;

use crate::bonds::limits::{bond_limit, DEFAULT_BOND_FRACTION};
use crate::bonds::{create_bonds, BondCreation};
use crate::boundary::{Body, Surface};
use crate::checkpoint::CheckpointSpec;
use crate::error::InputError;
use crate::field_check::{
    finite_vector, positive, within, zero_or_positive, Checked, FieldError, Interval, Nested,
};
use crate::guards::GuardSpec;
use crate::io::document::{self, Document, Override};
use crate::model::{Interaction, InteractionTable, Material};
use crate::particles::{Particles, Sphere, NO_CLUSTER};
use crate::solver::simulation::StepControl;
use crate::solver::stability::check_step;
use crate::solver::timestep::{rayleigh_limit, tightest, StepLimit, DEFAULT_RAYLEIGH_FRACTION};
use crate::solver::Simulation;
use crate::walls::Wall;
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use material_set::MaterialSet;
pub use particle_sets::{ParticleSet, SphereSpec};
pub use region::Region;
pub use size::SizeDistribution;

/// What a run writes, and how often.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Interval of the CSV time series, s (default: duration / 1000).
    #[serde(default)]
    pub series_every: Option<f64>,
    /// Interval of VTK particle snapshots, s (default: duration / 20; 0 disables them).
    #[serde(default)]
    pub snapshot_every: Option<f64>,
}

impl OutputSpec {
    /// Checks the intervals (zero or positive where given).
    pub fn validate(&self) -> Checked {
        if let Some(v) = self.series_every {
            zero_or_positive("series_every", v)?;
        }
        if let Some(v) = self.snapshot_every {
            zero_or_positive("snapshot_every", v)?;
        }
        Ok(())
    }
}

/// A scenario as written in its RON file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Materials (particles and walls).
    pub materials: Vec<Material>,
    /// Interactions per unordered material pair.
    pub interactions: Vec<Interaction>,
    /// Particle sets.
    #[serde(default)]
    pub particles: Vec<ParticleSet>,
    /// Analytic walls.
    #[serde(default)]
    pub walls: Vec<Wall>,
    /// Gravity, m/s².
    #[serde(default = "default_gravity")]
    pub gravity: Vec3,
    /// Time step, s. When absent, `step_fraction` of the stability limit.
    #[serde(default)]
    pub step: Option<f64>,
    /// Fraction of the Rayleigh limit used when `step` is absent.
    #[serde(default = "default_fraction")]
    pub step_fraction: f64,
    /// Fraction of the bond limit used when `step` is absent.
    #[serde(default = "default_bond_fraction")]
    pub bond_step_fraction: f64,
    /// When and how the bonded sets are bonded.
    #[serde(default)]
    pub bonds: BondCreation,
    /// Splits a step into sub-steps while the state's critical step (every stiff mode at the
    /// overlaps reached) is below it; absent: every step is `step`.
    #[serde(default)]
    pub step_control: Option<StepControl>,
    /// Simulated time, s.
    pub duration: f64,
    /// Verlet skin, m (default 0.4 × smallest radius).
    #[serde(default)]
    pub skin: Option<f64>,
    /// Background viscous damping, 1/s (not physical; default 0).
    #[serde(default)]
    pub damping: f64,
    /// Seed of every random choice (fills, scatter).
    #[serde(default)]
    pub seed: u64,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSpec,
    /// Checkpoints.
    #[serde(default)]
    pub checkpoint: CheckpointSpec,
    /// Runaway guards.
    #[serde(default)]
    pub guards: GuardSpec,
    /// Machine file (RON, relative to this file) whose parts join the walls; `--set
    /// machine.…` overrides reach it.
    #[serde(default)]
    pub machine: Option<String>,
    /// Overrides under `machine.` given when loading, kept for the machine file.
    #[serde(skip)]
    pub machine_overrides: Vec<Override>,
}

fn default_gravity() -> Vec3 {
    Vec3::new(0.0, 0.0, -9.81)
}

fn default_fraction() -> f64 {
    DEFAULT_RAYLEIGH_FRACTION
}

fn default_bond_fraction() -> f64 {
    DEFAULT_BOND_FRACTION
}

/// A scenario ready to run: the simulation and how long and what to write.
pub struct Prepared {
    /// The simulation at t = 0.
    pub sim: Simulation,
    /// Simulated time, s.
    pub duration: f64,
    /// Output settings.
    pub output: OutputSpec,
    /// The limit the step was checked against.
    pub limit: Option<StepLimit>,
    /// Label of the run (the scenario file's stem).
    pub label: String,
    /// Checkpoint settings.
    pub checkpoint: CheckpointSpec,
    /// Guard settings.
    pub guards: GuardSpec,
}

impl Scenario {
    /// Loads `path` and applies `overrides`.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<(Scenario, Document), InputError> {
        let (mut s, doc): (Scenario, Document) = document::load(path, overrides, &["machine"])?;
        s.machine_overrides = Override::under(overrides, "machine");
        Ok((s, doc))
    }

    /// Index of the material called `name`.
    fn material_index(&self, name: &str) -> Option<u16> {
        self.materials
            .iter()
            .position(|m| m.name == name)
            .map(|i| i as u16)
    }

    /// Checks every value; errors name the field and its line.
    pub fn validate(&self, doc: &Document) -> Result<(), InputError> {
        let set = MaterialSet {
            materials: self.materials.clone(),
            interactions: self.interactions.clone(),
        };
        let seen = set.validate(doc, "")?;
        let particle_materials = doc.check(self.check_particle_sets())?;
        // Before anything is placed: the count must fit the machine (or --max-particles).
        let counts: Vec<f64> = self.particles.iter().map(|s| s.count_estimate()).collect();
        if let Err(m) = crate::sizing::check(
            counts.iter().sum(),
            "make the region smaller or the lattice coarser",
        ) {
            let largest = (0..counts.len()).max_by(|&a, &b| counts[a].total_cmp(&counts[b]));
            let field = largest.map_or("particles".into(), |k| format!("particles.{k}"));
            return Err(doc.error(&field, m));
        }
        let wall_materials = doc.check(self.check_walls())?;
        doc.check(self.check_pairs(&seen, &particle_materials, &wall_materials))?;
        doc.check(self.check_settings())
    }

    /// Index of the material `name` that `field` gives.
    fn known_material(&self, field: &str, name: &str) -> Result<u16, FieldError> {
        self.material_index(name)
            .ok_or_else(|| FieldError::new(field, format!("unknown material '{name}'")))
    }

    /// Checks the particle sets; returns the materials they use, each with the field naming it.
    fn check_particle_sets(&self) -> Result<Vec<(u16, String)>, FieldError> {
        let mut used = Vec::new();
        for (k, set) in self.particles.iter().enumerate() {
            let field = format!("particles.{k}.material");
            used.push((self.known_material(&field, set.material())?, field));
            if let ParticleSet::List { spheres, .. } = set {
                for (s, sp) in spheres.iter().enumerate() {
                    if let Some(name) = &sp.material {
                        let field = format!("particles.{k}.spheres.{s}.material");
                        used.push((self.known_material(&field, name)?, field));
                    }
                }
            }
            set.validate().under(format_args!("particles.{k}"))?;
        }
        Ok(used)
    }

    /// Checks the walls; returns their materials.
    fn check_walls(&self) -> Result<Vec<u16>, FieldError> {
        let mut used = Vec::new();
        for (k, w) in self.walls.iter().enumerate() {
            used.push(self.known_material(&format!("walls.{k}.material"), w.material())?);
            w.validate().under(format_args!("walls.{k}"))?;
        }
        Ok(used)
    }

    /// Every pair of materials that can meet (particle–particle, particle–wall) needs an
    /// interaction; `seen` holds the pairs that have one.
    fn check_pairs(
        &self,
        seen: &[(u16, u16)],
        particle_materials: &[(u16, String)],
        wall_materials: &[u16],
    ) -> Checked {
        let others = particle_materials.iter().map(|(m, _)| *m);
        let others: Vec<u16> = others.chain(wall_materials.iter().copied()).collect();
        for (m, field) in particle_materials {
            for o in &others {
                if !seen.contains(&((*m).min(*o), (*m).max(*o))) {
                    return Err(FieldError::new(
                        field,
                        format!(
                            "no interaction defined between '{}' and '{}'",
                            self.materials[*m as usize].name, self.materials[*o as usize].name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks the run's settings: time, step, bonds, skin, damping, gravity, checkpoints,
    /// guards and outputs.
    fn check_settings(&self) -> Checked {
        positive("duration", self.duration)?;
        if let Some(c) = &self.step_control {
            c.validate().under("step_control")?;
        }
        if let Some(dt) = self.step {
            positive("step", dt)?;
        }
        let fraction = Interval::OpenClosed(0.0, 1.0);
        within("bond_step_fraction", self.bond_step_fraction, fraction)?;
        zero_or_positive("bonds.time", self.bonds.time)?;
        within(
            "bonds.contact_radius_factor",
            self.bonds.contact_radius_factor,
            Interval::AtLeast(1.0),
        )?;
        within("step_fraction", self.step_fraction, fraction)?;
        if let Some(s) = self.skin {
            positive("skin", s)?;
        }
        zero_or_positive("damping", self.damping)?;
        finite_vector("gravity", &self.gravity)?;
        self.checkpoint.validate().under("checkpoint")?;
        self.guards.validate().under("guards")?;
        self.output.validate().under("output")
    }
    /// The interaction table over this scenario's materials.
    pub fn table(&self) -> InteractionTable {
        MaterialSet {
            materials: self.materials.clone(),
            interactions: self.interactions.clone(),
        }
        .table()
    }

    /// The particles of every set; each bonded set is a cluster of its own.
    pub fn particles(&self, doc: &Document) -> Result<Particles, InputError> {
        let mut p = Particles::default();
        let mut clusters = 0u32;
        for (k, set) in self.particles.iter().enumerate() {
            let placed = set
                .place(self.seed.wrapping_add(k as u64))
                .map_err(|(f, msg)| doc.error(&format!("particles.{k}.{f}"), msg))?;
            let cluster = if set.bonded() {
                clusters += 1;
                clusters - 1
            } else {
                NO_CLUSTER
            };
            for s in placed {
                let m = self.material_index(&s.material).unwrap();
                let mut sphere = Sphere::new(s.position, s.radius, m);
                sphere.velocity = s.velocity;
                sphere.omega = s.omega;
                sphere.cluster = cluster;
                p.push(&sphere, self.materials[m as usize].density);
            }
        }
        Ok(p)
    }

    /// The walls as boundary bodies.
    pub fn bodies(&self) -> Vec<Body> {
        self.walls
            .iter()
            .map(|w| {
                let velocity = match w {
                    Wall::Plane { velocity, .. } => *velocity,
                    Wall::Box { .. } => Vec3::zeros(),
                };
                Body {
                    name: w.name().to_string(),
                    material: self.material_index(w.material()).unwrap(),
                    surface: Surface::Planes(w.planes()),
                    reference: Vec3::zeros(),
                    velocity,
                    omega: Vec3::zeros(),
                }
            })
            .collect()
    }

    /// Validates, places the particles, forms the bonds (or schedules them), checks the step
    /// against the Rayleigh and bond limits and builds the simulation (with its machine, when
    /// the scenario names one).
    pub fn prepare(&self, doc: &Document) -> Result<Prepared, InputError> {
        let mut prep = match &self.machine {
            Some(path) => machine::prepare_with_machine(self, doc, path)?,
            None => self.prepare_without_machine(doc)?,
        };
        // A step above the critical step of the initial state is refused.
        check_step(&mut prep.sim).map_err(|m| doc.error("step", m))?;
        prep.sim.step_control = self.step_control;
        Ok(prep)
    }

    fn prepare_without_machine(&self, doc: &Document) -> Result<Prepared, InputError> {
        self.validate(doc)?;
        let particles = self.particles(doc)?;
        let table = self.table();
        // Bonds formed at t = 0 are real; later ones are predicted from the initial positions
        // for the step check.
        let bonds = create_bonds(&particles, &table, &self.bonds, self.seed);
        let rayleigh = rayleigh_limit(&particles, &self.materials);
        let bond = bond_limit(&bonds, &particles, &self.materials);
        let limit = tightest(rayleigh.iter().chain(bond.iter()).cloned());
        let dt = match (self.step, &limit) {
            (Some(dt), Some(l)) if dt > l.step => {
                return Err(doc.error(
                    "step",
                    format!(
                        "time step {dt:.4e} s exceeds the stability limit {:.4e} s ({})",
                        l.step, l.source
                    ),
                ))
            }
            (Some(dt), _) => dt,
            (None, Some(_)) => {
                let r = rayleigh
                    .as_ref()
                    .map_or(f64::INFINITY, |l| self.step_fraction * l.step);
                let b = bond
                    .as_ref()
                    .map_or(f64::INFINITY, |l| self.bond_step_fraction * l.step);
                r.min(b)
            }
            (None, None) => {
                return Err(doc.error("step", "no particles to derive a step from: give `step`"))
            }
        };
        let mut sim = Simulation::new(
            self.materials.clone(),
            table,
            particles,
            self.bodies(),
            self.gravity,
            dt,
            self.skin,
        );
        sim.damping = self.damping;
        if self.bonds.time == 0.0 {
            sim.bonds.extend(bonds);
        } else {
            sim.pending_bonds = Some((self.bonds.clone(), self.seed));
        }
        Ok(Prepared {
            sim,
            duration: self.duration,
            output: self.output.clone(),
            limit,
            label: doc
                .path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            checkpoint: self.checkpoint.clone(),
            guards: self.guards.clone(),
        })
    }
}
