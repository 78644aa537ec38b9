//! The particle store: structure of arrays, f64, one entry per sphere.

use crate::Vec3;
use serde::{Deserialize, Serialize};

/// Which layer of a pod a sphere belongs to (docs/physics.md §1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum Layer {
    /// A loose particle, not part of a pod.
    #[default]
    Free = 0,
    /// A sphere of the pod's shell.
    Shell = 1,
    /// A sphere of one of the pod's kernels.
    Kernel = 2,
}

/// No cluster (pod) membership.
pub const NO_CLUSTER: u32 = u32::MAX;

/// Motion constraints of a particle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fixity {
    /// Velocity is prescribed (kept as set) instead of integrated.
    pub translation: bool,
    /// Angular velocity is prescribed instead of integrated.
    pub rotation: bool,
    /// A member sphere of a rigid pod ([`crate::rigid`]): its pod sets its position and
    /// velocities each step, so it is neither kicked nor drifted on its own (`translation`
    /// and `rotation` are set too), yet it moves freely, so the step check counts its modes.
    #[serde(default)]
    pub rigid: bool,
}

impl Fixity {
    /// The constraints of a rigid pod's member sphere.
    pub const RIGID_MEMBER: Fixity = Fixity {
        translation: true,
        rotation: true,
        rigid: true,
    };
}

/// A sphere as a user describes it, before it joins the store.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sphere {
    /// Centre, m.
    pub position: Vec3,
    /// Velocity, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    pub omega: Vec3,
    /// Radius, m.
    pub radius: f64,
    /// Material index.
    pub material: u16,
    /// Pod (cluster) index, or [`NO_CLUSTER`].
    pub cluster: u32,
    /// Layer within the pod.
    pub layer: Layer,
    /// Sub-body within the pod (kernel number, 0 for the shell).
    pub part: u8,
}

impl Sphere {
    /// A loose sphere at rest.
    pub fn new(position: Vec3, radius: f64, material: u16) -> Self {
        Sphere {
            position,
            velocity: Vec3::zeros(),
            omega: Vec3::zeros(),
            radius,
            material,
            cluster: NO_CLUSTER,
            layer: Layer::Free,
            part: 0,
        }
    }
}

/// All particles of a simulation.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Particles {
    /// Stable identifier (index at creation).
    pub id: Vec<u32>,
    /// Centre, m.
    pub position: Vec<Vec3>,
    /// Velocity, m/s.
    pub velocity: Vec<Vec3>,
    /// Angular velocity, rad/s.
    pub omega: Vec<Vec3>,
    /// Force from the last force evaluation, N.
    pub force: Vec<Vec3>,
    /// Torque from the last force evaluation, N·m.
    pub torque: Vec<Vec3>,
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Moment of inertia (2/5 m R²), kg·m².
    pub inertia: Vec<f64>,
    /// Material index.
    pub material: Vec<u16>,
    /// Pod (cluster) index, or [`NO_CLUSTER`].
    pub cluster: Vec<u32>,
    /// Layer within the pod.
    pub layer: Vec<Layer>,
    /// Sub-body within the pod (kernel number; 0 for the shell).
    pub part: Vec<u8>,
    /// Motion constraints.
    pub fixity: Vec<Fixity>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Appends a sphere of density `density` (kg/m³); returns its index.
    pub fn push(&mut self, s: &Sphere, density: f64) -> usize {
        let idx = self.len();
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * s.radius.powi(3);
        self.id.push(idx as u32);
        self.position.push(s.position);
        self.velocity.push(s.velocity);
        self.omega.push(s.omega);
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
        self.radius.push(s.radius);
        self.mass.push(mass);
        self.inertia.push(0.4 * mass * s.radius * s.radius);
        self.material.push(s.material);
        self.cluster.push(s.cluster);
        self.layer.push(s.layer);
        self.part.push(s.part);
        self.fixity.push(Fixity::default());
        idx
    }

    /// Translational kinetic energy Σ ½ m v², J, of the particles that move on their own
    /// (a rigid pod's members move with their pod: see [`crate::solver::Simulation::kinetic_energy`]).
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .filter(|&i| !self.fixity[i].rigid)
            .map(|i| 0.5 * self.mass[i] * self.velocity[i].norm_squared())
            .sum()
    }

    /// Rotational kinetic energy Σ ½ I ω², J, of the particles that move on their own.
    pub fn rotational_energy(&self) -> f64 {
        (0..self.len())
            .filter(|&i| !self.fixity[i].rigid)
            .map(|i| 0.5 * self.inertia[i] * self.omega[i].norm_squared())
            .sum()
    }

    /// Largest radius, m (0 when empty).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().cloned().fold(0.0, f64::max)
    }
}
