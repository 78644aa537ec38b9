//! The simulation state and its time step.

use super::energy::EnergyMeter;
use super::kick::{faster, BodyForces, MassProperties};
use super::pair_forces::NonConservative;
use super::phase_clock::{Phase, PhaseClock};
use super::step_loads::add_step_loads;
use crate::bonds::{create_bonds, BondCreation, Bonds};
use crate::boundary::contacts::{BoundaryPass, Drift};
use crate::boundary::{Body, BodyLoad, BoundaryContacts, MeshClearance, Surface};
use crate::field_check::{at_least_one, within, Checked, Interval};
use crate::machine::Machine;
use crate::model::hertz_mindlin::hertz_normal_energy;
use crate::model::{InteractionTable, Material};
use crate::neighbors::PairList;
use crate::particles::{Particles, NO_CLUSTER};
use crate::rigid::RigidPods;
use crate::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Default Verlet skin as a fraction of the smallest radius.
pub const DEFAULT_SKIN_FRACTION: f64 = 0.4;

/// A constant external force and torque on one particle (test loads, probes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointLoad {
    /// Particle index.
    pub particle: usize,
    /// Force, N.
    pub force: Vec3,
    /// Torque, N·m.
    pub torque: Vec3,
}

/// How the step control keeps each step under the critical step of the state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepControl {
    /// Largest sub-step as a fraction of the critical step (0 < fraction ≤ 1).
    pub fraction: f64,
    /// Steps between checks (≥ 1): the state's stiffness is measured every `every` steps
    /// and holds its sub-step count until the next check.
    pub every: u32,
}

impl StepControl {
    /// Checks the values a user gave.
    pub fn validate(&self) -> Checked {
        within("fraction", self.fraction, Interval::OpenClosed(0.0, 1.0))?;
        at_least_one("every", self.every.into())
    }
}

/// Most sub-steps one step is split into; a state that needs more is left to the guards.
pub const MAX_SUBSTEPS: u32 = 256;

/// A tally of the steps the step control has split.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShortenedSteps {
    /// Steps split into sub-steps.
    pub steps: u64,
    /// Sub-steps taken by them.
    pub substeps: u64,
    /// Most sub-steps of one step.
    pub most: u32,
    /// Smallest critical step measured, s.
    pub smallest_critical: f64,
}

fn one() -> u32 {
    1
}

/// What the guards read after each step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Health {
    /// Largest squared particle speed, m²/s²; NaN when a velocity or angular velocity is not
    /// finite.
    pub max_speed2: f64,
    /// Largest pair overlap as a fraction of the smaller radius.
    pub max_overlap: f64,
}

/// Everything that evolves in time, and the settings of the integration. Serialisable whole
/// (checkpoints); call [`Simulation::restore_schedules`] after deserialising.
#[derive(Serialize, Deserialize)]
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
    /// Bonds between particles.
    pub bonds: Bonds,
    /// Bonds still to be created (at their time, with the scatter seed).
    pub pending_bonds: Option<(BondCreation, u64)>,
    /// Pods moving as rigid bodies (their members are particles).
    #[serde(default)]
    pub rigid: RigidPods,
    /// The machine whose parts are bodies from `machine.first_body()` on (see
    /// [`Simulation::attach_machine`]).
    #[serde(default)]
    pub machine: Option<Machine>,
    /// Shortens steps whose critical step (see [`super::stability`]) has fallen below the
    /// step (deep overlaps, many contacts); `None`: every step is `dt`.
    #[serde(default)]
    pub step_control: Option<StepControl>,
    /// What the step control has done so far.
    #[serde(default)]
    pub shortened: ShortenedSteps,
    /// Sub-steps of each step until the next check.
    #[serde(default = "one")]
    substeps: u32,
    /// Measure the contacts' dissipation and stored elastic energy at every force evaluation
    /// (off by default; see [`super::energy`]). Bonds are not counted.
    #[serde(default)]
    pub track_energy: bool,
    #[serde(default)]
    energy: EnergyMeter,
    /// The last step's closing half kick is still to be applied (see
    /// [`Simulation::step_deferred`]): velocities are at the half step and the forces hold
    /// the contact loads only.
    #[serde(default)]
    kick_pending: bool,
    pairs: PairList,
    /// Not stored: a restored run measures it at its next rebuild (it only saves work).
    #[serde(skip)]
    clearance: MeshClearance,
    boundary: BoundaryContacts,
    body_loads: Vec<BodyLoad>,
    contacts: usize,
    health: Health,
    forces_valid: bool,
    rebuilds: u64,
    /// Wall time per phase, when a benchmark asked for it (see [`Simulation::time_phases`]).
    #[serde(skip)]
    clock: Option<PhaseClock>,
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
            bonds: Bonds::default(),
            pending_bonds: None,
            rigid: RigidPods::default(),
            machine: None,
            track_energy: false,
            step_control: None,
            shortened: ShortenedSteps::default(),
            substeps: 1,
            energy: EnergyMeter::default(),
            kick_pending: false,
            pairs: PairList::default(),
            clearance: MeshClearance::default(),
            boundary: BoundaryContacts::default(),
            body_loads: vec![BodyLoad::default(); nb],
            contacts: 0,
            health: Health::default(),
            forces_valid: false,
            rebuilds: 0,
            clock: None,
        }
    }

    /// The neighbour pairs (the step check reads their overlaps).
    pub(crate) fn pair_list(&self) -> &PairList {
        &self.pairs
    }

    /// The particle–boundary contacts of the last evaluation, with their particles.
    pub(crate) fn boundary_contact_list(
        &self,
    ) -> impl Iterator<Item = (usize, &crate::boundary::contacts::BoundaryContact)> {
        self.boundary.iter()
    }

    /// Advances one step of `dt`.
    pub fn step(&mut self) {
        self.advance(false);
    }

    /// Advances one step of `dt` but leaves its closing half kick to the next step (or to
    /// [`Simulation::complete_kick`]), which then applies it in the same walk over the particles
    /// as its own opening kick: one pass over the particle store fewer per step, bit for bit
    /// the same trajectory. Until then the velocities are at the half step, and
    /// [`Simulation::health`] reports the speeds at the end of the step before. Call
    /// [`Simulation::complete_kick`] before reading velocities or editing particles.
    pub fn step_deferred(&mut self) {
        // Rigid pods close their step from the members' loads before the particles' kick.
        self.advance(!self.track_energy && self.rigid.is_empty());
    }

    /// Applies a closing half kick left by [`Simulation::step_deferred`] (nothing otherwise).
    pub fn complete_kick(&mut self) {
        if self.kick_pending {
            self.kick_pending = false;
            let body = self.body_forces(true);
            self.health.max_speed2 = finish_forces_and_kick(&mut self.particles, &body);
        }
    }

    /// Whether a closing half kick is pending (velocities at the half step).
    pub fn kick_pending(&self) -> bool {
        self.kick_pending
    }

    fn body_forces(&self, kick: bool) -> BodyForces {
        BodyForces {
            gravity: self.gravity,
            damping: self.damping,
            half_step: if kick { 0.5 * self.dt } else { 0.0 },
        }
    }

    fn advance(&mut self, defer: bool) {
        if let Some(c) = &mut self.clock {
            c.start();
        }
        if let Some(c) = self.step_control {
            if self.steps.is_multiple_of(u64::from(c.every.max(1))) {
                self.substeps = self.substeps_needed(&c);
            }
        }
        self.lap(Phase::StepCheck);
        if self.substeps <= 1 {
            self.advance_by_dt(defer);
        } else {
            // A deferred kick belongs to the full step: close it before the step shrinks.
            self.complete_kick();
            let (full, start) = (self.dt, self.time);
            self.dt = full / f64::from(self.substeps);
            for _ in 0..self.substeps {
                self.advance_by_dt(false);
            }
            self.dt = full;
            self.time = start + full;
            let s = &mut self.shortened;
            s.steps += 1;
            s.substeps += u64::from(self.substeps);
            s.most = s.most.max(self.substeps);
        }
        self.steps += 1;
    }

    /// Sub-steps that keep each under `c.fraction` of the critical step now.
    fn substeps_needed(&mut self, c: &StepControl) -> u32 {
        if !self.forces_valid {
            self.step_forces_only();
        }
        let Some(critical) = super::stability::critical_step(self, None) else {
            return 1;
        };
        let s = &mut self.shortened;
        if s.smallest_critical == 0.0 || critical.step < s.smallest_critical {
            s.smallest_critical = critical.step;
        }
        let n = (self.dt / (c.fraction * critical.step)).ceil();
        if n.is_finite() {
            (n as u32).clamp(1, MAX_SUBSTEPS)
        } else {
            MAX_SUBSTEPS
        }
    }

    /// One step of `dt` (a whole step, or a sub-step of one); `steps` is counted by the
    /// caller.
    fn advance_by_dt(&mut self, defer: bool) {
        if self
            .pending_bonds
            .as_ref()
            .is_some_and(|(how, _)| self.time >= how.time)
        {
            let (how, seed) = self.pending_bonds.take().unwrap();
            self.create_bonds(&how, seed);
        }
        if !self.forces_valid {
            self.step_forces_only();
        }
        for b in &mut self.bodies {
            b.advance(self.dt);
        }
        if let Some(m) = &mut self.machine {
            // The coupling seam: reactions at t in, rapier to t + dt, poses and velocities out.
            m.advance(&self.bodies, &self.body_loads, self.time, self.dt);
            m.sync_bodies(&mut self.bodies);
        }
        self.lap(Phase::Machine);
        if !self.rigid.is_empty() {
            self.rigid.open(&mut self.particles, self.dt);
        }
        self.time += self.dt;
        // The particles' first half kick and drift happen in the boundary pass.
        self.compute_forces(true, defer);
    }

    /// Bonds the clustered particles now (see [`crate::bonds::create_bonds`]); returns how
    /// many bonds formed.
    pub fn create_bonds(&mut self, how: &BondCreation, seed: u64) -> usize {
        let new = create_bonds(&self.particles, &self.table, how, seed);
        let n = new.len();
        self.bonds.extend(new);
        self.forces_valid = false;
        n
    }

    /// Advances `n` steps (each closing kick joined to the next step's opening one, the last
    /// one completed).
    pub fn run_steps(&mut self, n: u64) {
        for _ in 0..n {
            self.step_deferred();
        }
        self.complete_kick();
    }

    /// Evaluates the forces at the current state without moving (so that the first records
    /// of a run show its initial contacts and loads).
    pub fn step_forces_only(&mut self) {
        self.complete_kick();
        self.update_neighbors(true);
        self.compute_forces(false, false);
    }

    /// Rebuilds the parallel schedules, which checkpoints do not store (they follow from the
    /// stored pair list and strip labels, so a restored run takes the same steps bit for bit).
    pub fn restore_schedules(&mut self) {
        self.pairs.restore_schedule();
        self.bonds.schedule(&self.pairs.labels);
    }

    /// Marks the forces stale (after positions or velocities were edited from outside; a
    /// deferred kick must have been completed before the edit).
    pub fn invalidate(&mut self) {
        debug_assert!(!self.kick_pending, "particles edited with a kick pending");
        self.forces_valid = false;
    }

    /// Attaches a machine: its part bodies join `bodies` after the existing ones.
    pub fn attach_machine(&mut self, mut machine: Machine) {
        let first = self.bodies.len();
        self.bodies.extend(machine.take_bodies(first));
        machine.sync_bodies(&mut self.bodies);
        self.body_loads
            .resize(self.bodies.len(), BodyLoad::default());
        self.machine = Some(machine);
        self.forces_valid = false;
    }

    /// Translational kinetic energy, J: the free particles' and the rigid pods'.
    pub fn kinetic_energy(&self) -> f64 {
        let pods: f64 = self
            .rigid
            .pods
            .iter()
            .map(|b| 0.5 * b.mass * b.velocity.norm_squared())
            .sum();
        self.particles.kinetic_energy() + pods
    }

    /// Rotational kinetic energy, J: the free particles' and the rigid pods'.
    pub fn rotational_energy(&self) -> f64 {
        let pods: f64 = self
            .rigid
            .pods
            .iter()
            .map(|b| 0.5 * b.momentum.dot(&b.omega()))
            .sum();
        self.particles.rotational_energy() + pods
    }

    /// Energy dissipated in the contacts (damping, sliding friction, rolling resistance)
    /// since energy tracking was switched on, J (see [`Simulation::track_energy`] and
    /// [`super::energy`]).
    pub fn dissipated_energy(&self) -> f64 {
        self.energy.dissipated
    }

    /// Elastic energy of the contacts' normal overlaps at the last force evaluation, J
    /// (energy tracking).
    pub fn elastic_energy(&self) -> f64 {
        self.energy.elastic
    }

    /// Gravitational potential energy −Σ m g·x, J.
    pub fn potential_energy(&self) -> f64 {
        let p = &self.particles;
        -p.mass
            .iter()
            .zip(&p.position)
            .map(|(m, x)| m * self.gravity.dot(x))
            .sum::<f64>()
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

    /// Elastic energy stored in the Hertz normal overlaps of all contacts (pairs and
    /// boundaries), J. A diagnostic for energy balances; tangential springs are not included.
    pub fn contact_energy(&self) -> f64 {
        let p = &self.particles;
        let pairs: f64 = (0..self.pairs.len())
            .map(|k| {
                let (i, j) = (self.pairs.owner[k] as usize, self.pairs.partner[k] as usize);
                let d = (p.position[i] - p.position[j]).norm();
                let overlap = p.radius[i] + p.radius[j] - d;
                if overlap <= 0.0 {
                    return 0.0;
                }
                let c = self
                    .table
                    .pair(p.material[i] as usize, p.material[j] as usize);
                let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
                hertz_normal_energy(c.e_star, r_eff, overlap)
            })
            .sum();
        let mut walls = 0.0;
        for i in 0..p.len() {
            for b in &self.bodies {
                let c = self.table.pair(p.material[i] as usize, b.material as usize);
                b.surface
                    .for_each_contact(&p.position[i], p.radius[i], |sc| {
                        walls += hertz_normal_energy(c.e_star, p.radius[i], sc.overlap);
                    });
            }
        }
        pairs + walls
    }

    /// Speeds and overlaps of the last step, for the runaway guards.
    pub fn health(&self) -> Health {
        self.health
    }

    /// Pairs in contact involving particle `i`: (partner index, overlap in m).
    pub fn contacts_of(&self, i: usize) -> Vec<(usize, f64)> {
        let p = &self.particles;
        (0..self.pairs.len())
            .filter_map(|k| {
                let (a, b) = (self.pairs.owner[k] as usize, self.pairs.partner[k] as usize);
                let other = if a == i {
                    b
                } else if b == i {
                    a
                } else {
                    return None;
                };
                let overlap = p.radius[a] + p.radius[b] - (p.position[a] - p.position[b]).norm();
                (overlap > 0.0).then_some((other, overlap))
            })
            .collect()
    }

    /// The parallel schedule of the neighbour pairs.
    pub fn pair_strips(&self) -> &crate::neighbors::strips::Strips {
        &self.pairs.strips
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
            + self.boundary.memory_bytes()
            + self.clearance.memory_bytes()
            + self.bonds.memory_bytes()
    }

    fn update_neighbors(&mut self, moved: bool) {
        if moved || self.pairs.anchor.len() != self.particles.len() {
            let keep_roll = (0..self.table.len()).any(|a| {
                (0..self.table.len()).any(|b| self.table.pair(a, b).rolling.has_history())
            });
            // Two members of one rigid pod never meet.
            let (cluster, fixity) = (&self.particles.cluster, &self.particles.fixity);
            self.pairs.rebuild(
                &self.particles.position,
                &self.particles.radius,
                self.skin,
                keep_roll,
                |i, j| !(fixity[i].rigid && cluster[i] == cluster[j] && cluster[i] != NO_CLUSTER),
            );
            self.bonds.schedule(&self.pairs.labels);
            // Particles fed in later (a pod feed) may be the first or the largest ones.
            let r_max = self.particles.max_radius();
            for b in &mut self.bodies {
                if let Surface::Mesh(m) = &mut b.surface {
                    m.ensure_index(r_max);
                }
            }
            self.clearance.measure(
                &self.bodies,
                &self.particles.position,
                &self.particles.radius,
                0.5 * self.skin,
            );
            self.rebuilds += 1;
        }
    }

    /// Evaluates every load. With `step`, this is a whole velocity-Verlet step: each
    /// particle is first kicked by half a step and drifted (in the boundary pass, which first
    /// applies a pending closing kick), the neighbours are updated, and the step closes with
    /// the second half kick, unless `defer` leaves it to the next step.
    fn compute_forces(&mut self, step: bool, defer: bool) {
        let n = self.particles.len();
        self.particles.force.resize(n, Vec3::zeros());
        self.particles.torque.resize(n, Vec3::zeros());
        if self.track_energy {
            self.energy.start(n);
        }
        let moved2 = self.boundary_loads(step);
        self.lap(Phase::Boundary);
        if step {
            // `update_neighbors` also rebuilds when there was no anchor to measure from.
            let half = 0.5 * self.skin;
            self.update_neighbors(moved2 > half * half);
        }
        self.lap(Phase::Neighbours);
        let (force, torque) = (&mut self.particles.force, &mut self.particles.torque);
        for l in &self.loads {
            force[l.particle] += l.force;
            torque[l.particle] += l.torque;
        }
        if self.bonds.strips.len() != self.bonds.len() {
            self.bonds.schedule(&self.pairs.labels);
        }
        let pair_elastic = self.pair_and_bond_loads();
        self.lap(Phase::Contacts);
        if !self.rigid.is_empty() {
            let half = step.then_some(0.5 * self.dt);
            let (g, c) = (self.gravity, self.damping);
            self.rigid.close(&mut self.particles, g, c, half);
        }
        if defer {
            self.kick_pending = true;
        } else {
            let body = self.body_forces(step);
            self.health.max_speed2 = finish_forces_and_kick(&mut self.particles, &body);
        }
        if self.track_energy {
            let loads = &self.body_loads;
            self.energy
                .finish(&self.particles, loads, pair_elastic, self.dt, step);
        }
        self.forces_valid = true;
        self.lap(Phase::Kick);
    }

    /// The wall and part contacts (with the drift of a step, and a pending closing kick,
    /// folded into the same pass when `step`); returns the largest squared displacement since
    /// the neighbour list was built, m².
    fn boundary_loads(&mut self, step: bool) -> f64 {
        let n = self.particles.len();
        let anchor = &self.pairs.anchor;
        let anchored = anchor.len() == n;
        let pass = BoundaryPass {
            bodies: &self.bodies,
            table: &self.table,
            dt: self.dt,
            track_energy: self.track_energy,
            drift: step.then_some(Drift {
                close: self.kick_pending.then(|| self.body_forces(true)),
                half_step: 0.5 * self.dt,
                anchor: anchored.then_some(anchor.as_slice()),
                clearance: self.clearance.view(&self.bodies, n),
            }),
            pair_degree: &self.pairs.degree,
        };
        let (loads, moved2, speed2) = self.boundary.evaluate(
            &pass,
            &mut self.particles,
            &mut self.energy.nc_force,
            &mut self.energy.nc_torque,
        );
        self.body_loads = loads;
        if self.kick_pending {
            self.kick_pending = false;
            self.health.max_speed2 = speed2;
        }
        moved2
    }

    /// The particle–particle contacts and the bonds; returns the contacts' elastic energy
    /// when energy is tracked (J, else 0).
    fn pair_and_bond_loads(&mut self) -> f64 {
        let mut nc = NonConservative {
            force: &mut self.energy.nc_force,
            torque: &mut self.energy.nc_torque,
        };
        let loads = add_step_loads(
            &mut self.pairs,
            &mut self.bonds,
            &mut self.particles,
            &self.boundary,
            &self.table,
            (self.dt, self.time),
            self.track_energy.then_some(&mut nc),
        );
        self.contacts = loads.pairs.contacts;
        self.health.max_overlap = loads.pairs.worst.ratio();
        loads.pairs.elastic
    }

    /// Charges the time since the last lap to `phase`, when phases are being timed.
    fn lap(&mut self, phase: Phase) {
        if let Some(c) = &mut self.clock {
            c.lap(phase);
        }
    }

    /// Starts timing every phase of every step from now on (for benchmarks).
    pub fn time_phases(&mut self) {
        self.clock = Some(PhaseClock::default());
    }

    /// Wall time per phase since [`Simulation::time_phases`], if it was called.
    pub fn phase_times(&self) -> Option<&PhaseClock> {
        self.clock.as_ref()
    }
}

/// Adds gravity and damping to each particle's force and torque, then kicks the velocities
/// by `body.half_step`. Returns the largest squared speed, or NaN when some velocity or
/// angular velocity is not finite.
fn finish_forces_and_kick(p: &mut Particles, body: &BodyForces) -> f64 {
    let (mass, inertia, fixity) = (&p.mass, &p.inertia, &p.fixity);
    p.force
        .par_iter_mut()
        .zip(p.torque.par_iter_mut())
        .zip(p.velocity.par_iter_mut())
        .zip(p.omega.par_iter_mut())
        .enumerate()
        .with_min_len(2048)
        .map(|(i, (((f, t), v), w))| {
            let b = MassProperties {
                mass: mass[i],
                inertia: inertia[i],
                fixity: fixity[i],
            };
            body.close(&b, f, t, v, w)
        })
        .reduce(|| 0.0, faster)
}
