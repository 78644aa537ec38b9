//! Machines: parts (triangle meshes on rapier bodies) with their drives, coupled to the
//! particle solver through one seam of two calls per step, in the manner of salva's coupling
//! manager — boundaries in, forces out, and rapier never learns about particles:
//!
//! 1. [`Machine::advance`] after a force evaluation at time t: the particles' reaction on each
//!    part (the boundary pass's [`BodyLoad`]s) is metered, applied to the dynamic parts as an
//!    external force and torque, each kinematic part is given its prescribed pose at t + Δt,
//!    and rapier steps by Δt;
//! 2. [`Machine::sync_bodies`] before the next force evaluation: each part's boundary body
//!    takes its pose (mesh placement, reference point) and velocity from rapier.
//!
//! A [`Simulation`](crate::solver::Simulation) holds a machine as `Option<Machine>`; its part
//! bodies sit in `Simulation::bodies` after the walls, so the boundary pass treats them like
//! any other boundary (history, reactions) through [`Surface::Mesh`].

pub mod drive;
pub mod meter;
pub mod report;
pub mod spec;
pub mod world;

use crate::boundary::{Body, BodyLoad, Surface};
use crate::geometry::{MeshSurface, Side, TriangleMesh};
use crate::Vec3;
use rapier3d_f64::prelude::{ImpulseJointHandle, RigidBodyHandle};
use serde::{Deserialize, Serialize};
use world::{BodyState, MotorSpec, World};

pub use drive::Drive;
pub use meter::{PartMeter, PartSample, WindowStats, COLUMNS};
pub use spec::{load_machine, LoadedMachine, MachineSpec, PartSpec};

/// A part as the machine is built from it (files already read, names resolved).
#[derive(Clone, Debug)]
pub struct PartInput {
    /// Name used in outputs.
    pub name: String,
    /// The mesh in world coordinates at t = 0, m.
    pub mesh: TriangleMesh,
    /// Material index.
    pub material: u16,
    /// Which side particles touch.
    pub side: Side,
    /// Reference point for drives that do not turn (default the origin), m.
    pub reference: Option<Vec3>,
    /// The drive.
    pub drive: Drive,
}

#[derive(Serialize, Deserialize)]
struct Part {
    name: String,
    drive: Drive,
    handle: RigidBodyHandle,
    joint: Option<ImpulseJointHandle>,
    /// Reference point at t = 0 (before any prescribed displacement), m.
    origin: Vec3,
    /// Unit axis of a turning drive.
    axis: Option<Vec3>,
    meter: PartMeter,
}

/// A machine: its parts, their rapier bodies and their meters.
#[derive(Serialize, Deserialize)]
pub struct Machine {
    world: World,
    parts: Vec<Part>,
    /// Index of the first part's body in the simulation's bodies.
    first_body: usize,
    window: Option<(f64, f64)>,
    warnings: Vec<String>,
    initial: Vec<Body>,
}

impl std::fmt::Debug for Machine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Machine")
            .field("parts", &self.part_names())
            .field("first_body", &self.first_body)
            .field("window", &self.window)
            .finish_non_exhaustive()
    }
}

impl Machine {
    /// Builds the rapier world and the part bodies (local frame: the mesh relative to the
    /// part's reference point). `window` is the averaging window (start, end) in s.
    pub fn new(parts: Vec<PartInput>, window: Option<(f64, f64)>) -> Self {
        let mut world = World::new();
        let mut built = Vec::new();
        let mut initial = Vec::new();
        for p in parts {
            let origin = p.drive.centre().or(p.reference).unwrap_or_else(Vec3::zeros);
            let local = TriangleMesh {
                vertices: p.mesh.vertices.iter().map(|v| v - origin).collect(),
                triangles: p.mesh.triangles.clone(),
            };
            let surface = MeshSurface::new(&local, p.side);
            let axis = p.drive.axis();
            let (rotation, shift) = p.drive.pose(0.0);
            let (velocity, omega) = p.drive.velocity(0.0);
            let state = BodyState {
                rotation,
                translation: origin + shift,
                velocity,
                omega,
            };
            let (handle, joint) = match &p.drive {
                Drive::Fixed => (world.add_fixed(&origin), None),
                Drive::Motor {
                    rpm,
                    inertia,
                    mass,
                    initial_rpm,
                    ..
                } => {
                    let w0 = drive::rpm_to_rad(*initial_rpm);
                    let (h, j) = world.add_motor(&MotorSpec {
                        centre: origin,
                        axis: axis.unwrap(),
                        inertia: *inertia,
                        mass: *mass,
                        target: drive::rpm_to_rad(*rpm),
                        initial: w0,
                        max_torque: p.drive.motor_torque_limit(w0),
                    });
                    (h, Some(j))
                }
                _ => (world.add_kinematic(&state), None),
            };
            initial.push(Body {
                name: p.name.clone(),
                material: p.material,
                surface: Surface::Mesh(Box::new(surface)),
                reference: origin,
                velocity: Vec3::zeros(),
                omega: Vec3::zeros(),
            });
            built.push(Part {
                name: p.name,
                drive: p.drive,
                handle,
                joint,
                origin,
                axis,
                meter: PartMeter::default(),
            });
        }
        let mut m = Machine {
            world,
            parts: built,
            first_body: 0,
            window,
            warnings: Vec::new(),
            initial,
        };
        let mut bodies = std::mem::take(&mut m.initial);
        m.sync_bodies(&mut bodies);
        m.initial = bodies;
        m
    }

    /// The part bodies at t = 0, to be appended to the simulation's bodies at index `first`.
    /// (Called once, by [`Simulation::attach_machine`](crate::solver::Simulation::attach_machine),
    /// which builds the meshes' cell indices for its particles at each neighbour rebuild.)
    pub fn take_bodies(&mut self, first: usize) -> Vec<Body> {
        self.first_body = first;
        std::mem::take(&mut self.initial)
    }

    /// Names of the parts, in order.
    pub fn part_names(&self) -> Vec<&str> {
        self.parts.iter().map(|p| p.name.as_str()).collect()
    }

    /// Index of the first part's body in the simulation's bodies.
    pub fn first_body(&self) -> usize {
        self.first_body
    }

    /// Number of parts.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// Whether the machine has no part.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// Warnings gathered while building (e.g. degenerate triangles dropped from a mesh).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Adds warnings (from mesh import).
    pub fn add_warnings(&mut self, w: impl IntoIterator<Item = String>) {
        self.warnings.extend(w);
    }

    /// The averaging window (start, end), s.
    pub fn window(&self) -> Option<(f64, f64)> {
        self.window
    }

    /// Sets the averaging window (start, end), s.
    pub fn set_window(&mut self, window: Option<(f64, f64)>) {
        self.window = window;
    }

    /// Meters of each part (last sample, work, window statistics).
    pub fn meters(&self) -> Vec<(&str, &PartMeter)> {
        self.parts
            .iter()
            .map(|p| (p.name.as_str(), &p.meter))
            .collect()
    }

    /// The drive of part `k`.
    pub fn drive(&self, k: usize) -> &Drive {
        &self.parts[k].drive
    }

    /// Pose and velocity of part `k` in rapier.
    pub fn state(&self, k: usize) -> BodyState {
        self.world.state(self.parts[k].handle)
    }

    /// Seam, call 2: places every part's body (mesh pose, reference point, velocity, angular
    /// velocity) as rapier has it.
    pub fn sync_bodies(&self, bodies: &mut [Body]) {
        for (k, p) in self.parts.iter().enumerate() {
            let s = self.world.state(p.handle);
            let b = &mut bodies[self.first_body + k];
            if let Surface::Mesh(m) = &mut b.surface {
                m.set_pose(&s.rotation, &s.translation);
            }
            b.reference = s.translation;
            b.velocity = s.velocity;
            b.omega = s.omega;
        }
    }

    /// Reading of part `k` from its body (as synced) and the load on it.
    fn sample(&self, k: usize, body: &Body, load: &BodyLoad) -> PartSample {
        let p = &self.parts[k];
        let (axis_torque, axis_speed) = match p.axis {
            Some(a) => (load.torque.dot(&a), body.omega.dot(&a)),
            None => (0.0, 0.0),
        };
        PartSample {
            force: load.force,
            torque: load.torque,
            axis_torque,
            axis_speed,
            power: load.torque.dot(&body.omega) + load.force.dot(&body.velocity),
            motor_torque: p.meter.last.motor_torque,
        }
    }

    /// Readings of every part from the bodies (as synced) and the loads of the last force
    /// evaluation (outputs between steps).
    pub fn samples(&self, bodies: &[Body], loads: &[BodyLoad]) -> Vec<PartSample> {
        (0..self.parts.len())
            .map(|k| {
                let i = self.first_body + k;
                self.sample(k, &bodies[i], &loads[i])
            })
            .collect()
    }

    /// Seam, call 1: after the force evaluation at time `t` (bodies synced at t, `loads` the
    /// reactions), meters every part, hands the reactions to the dynamic parts, sets the
    /// kinematic parts' poses at t + `dt`, and steps rapier by `dt`.
    pub fn advance(&mut self, bodies: &[Body], loads: &[BodyLoad], t: f64, dt: f64) {
        self.world.set_dt(dt);
        let mut samples = Vec::with_capacity(self.parts.len());
        for k in 0..self.parts.len() {
            let i = self.first_body + k;
            let s = self.sample(k, &bodies[i], &loads[i]);
            let p = &self.parts[k];
            match &p.drive {
                Drive::Fixed => {}
                Drive::Motor { .. } => {
                    self.world
                        .set_load(p.handle, &loads[i].force, &loads[i].torque);
                    let limit = p.drive.motor_torque_limit(s.axis_speed);
                    self.world.set_motor_limit(p.joint.unwrap(), limit);
                }
                drive => {
                    let (rotation, shift) = drive.pose(t + dt);
                    self.world
                        .set_next_pose(p.handle, &rotation, &(p.origin + shift));
                }
            }
            samples.push(s);
        }
        self.world.step();
        // Sample times are sums of steps: compare them with half a step of slack, so that
        // the window [a, b) holds round((b − a) / Δt) samples.
        let half = 0.5 * dt;
        let in_window = self
            .window
            .is_none_or(|(a, b)| t >= a - half && t < b - half);
        for (k, mut s) in samples.into_iter().enumerate() {
            let p = &mut self.parts[k];
            if let (Some(j), Some(a)) = (p.joint, p.axis) {
                let impulse = self.world.motor_impulse(j);
                let w1 = self.world.state(p.handle).omega.dot(&a);
                p.meter.motor_work += impulse * 0.5 * (s.axis_speed + w1);
                s.motor_torque = impulse / dt;
            }
            p.meter.work += s.power * dt;
            if in_window {
                p.meter.window.add(&s, dt);
            }
            p.meter.last = s;
        }
    }
}
