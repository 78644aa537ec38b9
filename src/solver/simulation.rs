//! The simulation state and its time step.

use super::pair_forces::{evaluate_pairs, gather_pairs, PairLoad};
use crate::boundary::contacts::BoundaryPass;
use crate::boundary::{Body, BodyLoad, BoundaryContacts};
use crate::model::{InteractionTable, Material};
use crate::neighbors::PairList;
use crate::particles::Particles;
use crate::Vec3;
use rayon::prelude::*;

/// Default Verlet skin as a fraction of the smallest radius.
pub const DEFAULT_SKIN_FRACTION: f64 = 0.4;

/// A constant external force and torque on one particle (test loads, probes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLoad {
    /// Particle index.
    pub particle: usize,
    /// Force, N.
    pub force: Vec3,
    /// Torque, N·m.
    pub torque: Vec3,
}

/// Everything that evolves in time, and the settings of the integration.
pub struct Simulation {
    /// Materials, by index.
    pub materials: Vec<Material>,
    /// Pair coefficients.
    pub table: InteractionTable,
    /// The particles.
    pub particles: Particles,
    /// Boundary bodies (walls, machine parts).
    pub bodies: Vec<Body>,
    /// Gravity, m/s².
    pub gravity: Vec3,
    /// Time step, s.
    pub dt: f64,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Background viscous damping, 1/s: adds −c·m·v and −c·I·ω. Not physical; zero by
    /// default, for driving quasi-static tests to equilibrium.
    pub damping: f64,
    /// External point loads.
    pub loads: Vec<PointLoad>,
    /// Verlet skin, m.
    pub skin: f64,
    pairs: PairList,
    pair_loads: Vec<PairLoad>,
    boundary: BoundaryContacts,
    body_loads: Vec<BodyLoad>,
    contacts: usize,
    forces_valid: bool,
    rebuilds: u64,
}

impl Simulation {
    /// A simulation of `particles` among `bodies`. The skin defaults to
    /// [`DEFAULT_SKIN_FRACTION`] of the smallest radius when `skin` is `None`.
    pub fn new(
        materials: Vec<Material>,
        table: InteractionTable,
        particles: Particles,
        bodies: Vec<Body>,
        gravity: Vec3,
        dt: f64,
        skin: Option<f64>,
    ) -> Self {
        let r_min = particles
            .radius
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let skin = skin.unwrap_or(if r_min.is_finite() {
            DEFAULT_SKIN_FRACTION * r_min
        } else {
            0.0
        });
        let nb = bodies.len();
        Simulation {
            materials,
            table,
            particles,
            bodies,
            gravity,
            dt,
            time: 0.0,
            steps: 0,
            damping: 0.0,
            loads: Vec::new(),
            skin,
            pairs: PairList::default(),
            pair_loads: Vec::new(),
            boundary: BoundaryContacts::default(),
            body_loads: vec![BodyLoad::default(); nb],
            contacts: 0,
            forces_valid: false,
            rebuilds: 0,
        }
    }

    /// Advances one step of `dt`.
    pub fn step(&mut self) {
        if !self.forces_valid {
            self.update_neighbors();
            self.compute_forces();
        }
        self.half_kick();
        self.drift();
        self.time += self.dt;
        self.steps += 1;
        self.update_neighbors();
        self.compute_forces();
        self.half_kick();
    }

    /// Advances `n` steps.
    pub fn run_steps(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Evaluates the forces at the current state without moving (so that the first records
    /// of a run show its initial contacts and loads).
    pub fn step_forces_only(&mut self) {
        self.update_neighbors();
        self.compute_forces();
    }

    /// Marks the forces stale (after positions or velocities were edited from outside).
    pub fn invalidate(&mut self) {
        self.forces_valid = false;
    }

    /// Reaction loads on each boundary body from the last force evaluation.
    pub fn body_loads(&self) -> &[BodyLoad] {
        &self.body_loads
    }

    /// Number of particle–particle contacts at the last force evaluation.
    pub fn pair_contacts(&self) -> usize {
        self.contacts
    }

    /// Number of particle–boundary contacts at the last force evaluation.
    pub fn boundary_contacts(&self) -> usize {
        self.boundary.len()
    }

    /// Number of neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Number of pairs in the Verlet list.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// Bytes held by the particle store, neighbour lists and contact buffers.
    pub fn memory_bytes(&self) -> usize {
        let p = &self.particles;
        let n = p.position.capacity();
        n * (5 * 24 + 3 * 8 + 2 + 4 + 1 + 1 + 2 + 4)
            + self.pairs.memory_bytes()
            + self.pair_loads.capacity() * std::mem::size_of::<PairLoad>()
            + self.boundary.offsets.capacity() * 4
            + self.boundary.list.capacity()
                * std::mem::size_of::<crate::boundary::BoundaryContact>()
    }

    fn half_kick(&mut self) {
        let h = 0.5 * self.dt;
        let p = &mut self.particles;
        p.velocity
            .par_iter_mut()
            .zip(p.omega.par_iter_mut())
            .zip(p.force.par_iter())
            .zip(p.torque.par_iter())
            .zip(p.mass.par_iter().zip(p.inertia.par_iter()))
            .zip(p.fixity.par_iter())
            .with_min_len(2048)
            .for_each(|(((((v, w), f), t), (m, i)), fix)| {
                if !fix.translation {
                    *v += f * (h / m);
                }
                if !fix.rotation {
                    *w += t * (h / i);
                }
            });
    }

    fn drift(&mut self) {
        let dt = self.dt;
        let p = &mut self.particles;
        p.position
            .par_iter_mut()
            .zip(p.velocity.par_iter())
            .with_min_len(4096)
            .for_each(|(x, v)| *x += v * dt);
        for b in &mut self.bodies {
            b.advance(dt);
        }
    }

    fn update_neighbors(&mut self) {
        if self.pairs.needs_rebuild(&self.particles.position) {
            let keep_roll = (0..self.table.len()).any(|a| {
                (0..self.table.len()).any(|b| self.table.pair(a, b).rolling.has_history())
            });
            self.pairs.rebuild(
                &self.particles.position,
                &self.particles.radius,
                self.skin,
                keep_roll,
                |_, _| true,
            );
            self.rebuilds += 1;
        }
    }

    fn compute_forces(&mut self) {
        let n = self.particles.len();
        self.boundary.grow_to(n);
        let mut force = std::mem::take(&mut self.particles.force);
        let mut torque = std::mem::take(&mut self.particles.torque);
        force.resize(n, Vec3::zeros());
        torque.resize(n, Vec3::zeros());
        let pass = BoundaryPass {
            particles: &self.particles,
            bodies: &self.bodies,
            table: &self.table,
            dt: self.dt,
        };
        self.body_loads = self.boundary.evaluate(&pass, &mut force, &mut torque);
        self.contacts = evaluate_pairs(
            &mut self.pairs,
            &self.particles,
            &self.table,
            self.dt,
            &mut self.pair_loads,
        );
        gather_pairs(&self.pairs, &self.pair_loads, &mut force, &mut torque);

        let (g, c) = (self.gravity, self.damping);
        let p = &self.particles;
        force
            .par_iter_mut()
            .zip(torque.par_iter_mut())
            .enumerate()
            .with_min_len(2048)
            .for_each(|(i, (f, t))| {
                *f += g * p.mass[i];
                if c != 0.0 {
                    *f -= p.velocity[i] * (c * p.mass[i]);
                    *t -= p.omega[i] * (c * p.inertia[i]);
                }
            });
        for l in &self.loads {
            force[l.particle] += l.force;
            torque[l.particle] += l.torque;
        }
        self.particles.force = force;
        self.particles.torque = torque;
        self.forces_valid = true;
    }
}
