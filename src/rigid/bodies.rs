//! The rigid pods of a simulation and their velocity-Verlet step.
//!
//! Each pod carries its centre of mass, orientation (principal frame → world), velocity and
//! angular momentum (world frame). A step opens with half a kick by the last loads, drifts the
//! centre and turns the orientation, and places the member spheres; the solver then finds the
//! members' contact loads, and the step closes with their sum (plus gravity on the whole pod)
//! as the second half kick.
//!
//! The orientation turns by the exponential map with a midpoint angular velocity: ω at the half
//! turn, from the angular momentum and the inertia turned that far (second order, and the
//! quaternion stays a unit one). With no torque the angular momentum is kept exactly.

use super::shape::RigidShape;
use crate::particles::{Fixity, Particles};
use crate::Vec3;
use nalgebra::UnitQuaternion;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// No rigid pod owns the particle.
const NO_POD: u32 = u32::MAX;

/// One rigid pod.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigidPod {
    /// Pod (cluster) id of its members.
    pub cluster: u32,
    /// First member particle; the members are contiguous.
    pub first: usize,
    /// Number of member particles.
    pub count: usize,
    /// Mass, kg.
    pub mass: f64,
    /// Principal moments of inertia, kg·m².
    pub inertia: Vec3,
    /// Centre of mass, m.
    pub position: Vec3,
    /// Rotation from the principal frame to the world.
    pub orientation: UnitQuaternion<f64>,
    /// Velocity of the centre of mass, m/s.
    pub velocity: Vec3,
    /// Angular momentum about the centre of mass, world frame, kg·m²/s.
    pub momentum: Vec3,
    /// Force of the last evaluation, gravity included, N.
    pub force: Vec3,
    /// Torque about the centre of mass of the last evaluation, N·m.
    pub torque: Vec3,
}

impl RigidPod {
    /// Angular velocity, rad/s, at orientation `q` with the pod's angular momentum.
    fn omega_at(&self, q: &UnitQuaternion<f64>) -> Vec3 {
        q * (q.inverse() * self.momentum).component_div(&self.inertia)
    }

    /// Angular velocity, rad/s.
    pub fn omega(&self) -> Vec3 {
        self.omega_at(&self.orientation)
    }

    /// Kinetic energy, translation and rotation, J.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.velocity.norm_squared() + 0.5 * self.momentum.dot(&self.omega())
    }

    /// Half a kick by the stored loads over `h` seconds.
    fn kick(&mut self, h: f64) {
        self.velocity += self.force * (h / self.mass);
        self.momentum += self.torque * h;
    }

    /// Moves the centre and turns the orientation over `dt` seconds.
    fn drift(&mut self, dt: f64) {
        self.position += self.velocity * dt;
        let q = self.orientation;
        let half = UnitQuaternion::from_scaled_axis(self.omega_at(&q) * (0.5 * dt)) * q;
        self.orientation = UnitQuaternion::from_scaled_axis(self.omega_at(&half) * dt) * q;
    }
}

/// Every rigid pod of a simulation, and which particles are their members.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct RigidPods {
    /// The pods.
    pub pods: Vec<RigidPod>,
    /// Per particle: the owning pod, or `NO_POD`.
    owner: Vec<u32>,
    /// Per particle: its centre in its pod's principal frame, m (zero for other particles).
    offset: Vec<Vec3>,
}

impl RigidPods {
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.pods.is_empty()
    }

    /// Total mass of the pods, kg.
    pub fn mass(&self) -> f64 {
        self.pods.iter().map(|b| b.mass).sum()
    }

    /// Adds pod `cluster` of shape `shape` with its centre of mass at `position` (m), turned by
    /// `orientation` (principal frame → world) and moving at `velocity` (m/s), appending its
    /// members to `particles` with material `shell` (or `kernel` for kernel spheres).
    /// Returns the index of the first member.
    pub fn add(
        &mut self,
        particles: &mut Particles,
        shape: &RigidShape,
        cluster: u32,
        (position, orientation, velocity): (Vec3, UnitQuaternion<f64>, Vec3),
        (shell, kernel): (u16, u16),
    ) -> usize {
        let first = particles.len();
        self.owner.resize(first, NO_POD);
        self.offset.resize(first, Vec3::zeros());
        let pod = self.pods.len() as u32;
        for s in &shape.members {
            let material = if s.layer == crate::particles::Layer::Kernel {
                kernel
            } else {
                shell
            };
            let mut sp = crate::particles::Sphere::new(
                position + orientation * s.position,
                s.radius,
                material,
            );
            sp.velocity = velocity;
            sp.cluster = cluster;
            sp.layer = s.layer;
            sp.part = s.part;
            let i = particles.push(&sp, 1.0);
            particles.mass[i] = shape.effective_mass(&s.position);
            particles.inertia[i] = shape.smallest_moment();
            particles.fixity[i] = Fixity::RIGID_MEMBER;
            self.owner.push(pod);
            self.offset.push(s.position);
        }
        self.pods.push(RigidPod {
            cluster,
            first,
            count: shape.members.len(),
            mass: shape.mass,
            inertia: shape.inertia,
            position,
            orientation,
            velocity,
            momentum: Vec3::zeros(),
            force: Vec3::zeros(),
            torque: Vec3::zeros(),
        });
        first
    }

    /// Opens a step of `dt` seconds: half a kick by the last loads, the drift, and the members
    /// placed at their new positions and velocities.
    pub fn open(&mut self, particles: &mut Particles, dt: f64) {
        self.pods.par_iter_mut().for_each(|b| {
            b.kick(0.5 * dt);
            b.drift(dt);
        });
        self.place(particles, true);
    }

    /// Closes a force evaluation: each pod's force and torque from its members' loads in
    /// `particles` (contacts and point loads, before gravity) plus gravity `g` (m/s²) and the
    /// background damping `c` (1/s) on the whole pod; then, when `half_step` is given (s), the
    /// second half kick and the members' new velocities.
    pub fn close(&mut self, particles: &mut Particles, g: Vec3, c: f64, half_step: Option<f64>) {
        let (x, f, t) = (&particles.position, &particles.force, &particles.torque);
        self.pods.par_iter_mut().for_each(|b| {
            let (mut force, mut torque) = (b.mass * g, Vec3::zeros());
            for i in b.first..b.first + b.count {
                force += f[i];
                torque += (x[i] - b.position).cross(&f[i]) + t[i];
            }
            if c != 0.0 {
                force -= b.velocity * (c * b.mass);
                torque -= b.momentum * c;
            }
            b.force = force;
            b.torque = torque;
            if let Some(h) = half_step {
                b.kick(h);
            }
        });
        if half_step.is_some() {
            self.place(particles, false);
        }
    }

    /// Writes the members' velocities, angular velocities and (with `positions`) positions from
    /// their pods.
    fn place(&self, p: &mut Particles, positions: bool) {
        let pods = &self.pods;
        let n = self.owner.len().min(p.len());
        let frames: Vec<(Vec3, UnitQuaternion<f64>, Vec3, Vec3)> = pods
            .iter()
            .map(|b| (b.position, b.orientation, b.velocity, b.omega()))
            .collect();
        p.position[..n]
            .par_iter_mut()
            .zip(p.velocity[..n].par_iter_mut())
            .zip(p.omega[..n].par_iter_mut())
            .zip(self.owner[..n].par_iter().zip(&self.offset[..n]))
            .with_min_len(2048)
            .for_each(|(((x, v), w), (&k, d))| {
                if k == NO_POD {
                    return;
                }
                let (centre, q, vel, omega) = &frames[k as usize];
                let r = q * d;
                if positions {
                    *x = centre + r;
                }
                *v = vel + omega.cross(&r);
                *w = *omega;
            });
    }
}
