//! The rapier side of a machine: one rigid body per part (fixed, kinematic position-based for
//! prescribed drives, dynamic on a revolute joint with a motor for the motor drive). Rapier
//! never sees a particle: it receives the particles' reaction on each dynamic part as an
//! external force and torque, and hands back every part's pose and velocity.
//!
//! Rapier 0.36 speaks glam (`DVec3`, `DQuat`, `DPose3`); the rest of Arachis speaks nalgebra.
//! The conversions live here and nowhere else.

use crate::Vec3;
use nalgebra::{Quaternion, UnitQuaternion};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::{
    ImpulseJointHandle, JointAxis, MassProperties, MotorModel, PhysicsWorld, RevoluteJointBuilder,
    RigidBodyBuilder, RigidBodyHandle,
};
use serde::{Deserialize, Serialize};

/// Pose and velocity of a part's body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Orientation (local → world).
    pub rotation: UnitQuaternion<f64>,
    /// Position of the body origin (the part's reference point), m.
    pub translation: Vec3,
    /// Velocity of the body origin, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    pub omega: Vec3,
}

/// Motor settings of a dynamic part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorSpec {
    /// Axis centre, m.
    pub centre: Vec3,
    /// Unit axis.
    pub axis: Vec3,
    /// Moment of inertia about the axis, kg·m².
    pub inertia: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Target speed, rad/s.
    pub target: f64,
    /// Initial speed, rad/s.
    pub initial: f64,
    /// Torque limit at the initial speed, N·m.
    pub max_torque: f64,
}

/// Velocity gain of the motor (acceleration-based model), in units of 1/Δt: large, so that
/// the motor holds its target speed whenever the torque limit allows.
const MOTOR_GAIN_PER_STEP: f64 = 1.0e3;

#[inline]
fn g(v: &Vec3) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

#[inline]
fn n(v: Vector) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

#[inline]
fn g_rot(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

#[inline]
fn n_rot(q: &Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// The rapier world of a machine (serialisable with the simulation's checkpoints).
#[derive(Serialize, Deserialize)]
pub struct World {
    physics: PhysicsWorld,
    ground: RigidBodyHandle,
}

impl Default for World {
    fn default() -> Self {
        Self::new()
    }
}

impl World {
    /// An empty world without gravity (parts carry no weight; their supports are ideal), one
    /// solver substep per step so that a joint's motor impulse is that of the whole step.
    pub fn new() -> Self {
        let mut physics = PhysicsWorld {
            gravity: Vector::ZERO,
            ..Default::default()
        };
        physics.integration_parameters.num_solver_iterations = 1;
        let ground = physics.bodies.insert(RigidBodyBuilder::fixed());
        World { physics, ground }
    }

    /// A part that never moves.
    pub fn add_fixed(&mut self, translation: &Vec3) -> RigidBodyHandle {
        self.physics
            .bodies
            .insert(RigidBodyBuilder::fixed().translation(g(translation)))
    }

    /// A part moved along a prescribed pose (its next pose set before every step).
    pub fn add_kinematic(&mut self, state: &BodyState) -> RigidBodyHandle {
        let rb = RigidBodyBuilder::kinematic_position_based()
            .pose(Pose::from_parts(
                g(&state.translation),
                g_rot(&state.rotation),
            ))
            .linvel(g(&state.velocity))
            .angvel(g(&state.omega))
            .can_sleep(false)
            .build();
        self.physics.bodies.insert(rb)
    }

    /// A dynamic part on a revolute joint to the ground, turned by a velocity motor.
    pub fn add_motor(&mut self, m: &MotorSpec) -> (RigidBodyHandle, ImpulseJointHandle) {
        let rb = RigidBodyBuilder::dynamic()
            .translation(g(&m.centre))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                m.mass,
                Vector::splat(m.inertia),
            ))
            .angvel(g(&(m.axis * m.initial)))
            .gyroscopic_forces_enabled(false)
            .can_sleep(false)
            .build();
        let h = self.physics.bodies.insert(rb);
        let dt = self.physics.integration_parameters.dt;
        let joint = RevoluteJointBuilder::new(g(&m.axis))
            .local_anchor1(g(&m.centre))
            .local_anchor2(Vector::ZERO)
            .motor_model(MotorModel::AccelerationBased)
            .motor_velocity(m.target, MOTOR_GAIN_PER_STEP / dt)
            .motor_max_force(m.max_torque)
            .build();
        let j = self
            .physics
            .impulse_joints
            .insert(self.ground, h, joint, true);
        (h, j)
    }

    /// Sets the step (before the first step and whenever it changes).
    pub fn set_dt(&mut self, dt: f64) {
        if self.physics.integration_parameters.dt != dt {
            self.physics.integration_parameters.dt = dt;
            let handles: Vec<_> = self.physics.impulse_joints.iter().map(|(h, _)| h).collect();
            for h in handles {
                if let Some(j) = self.physics.impulse_joints.get_mut(h, false) {
                    let m = j.data.motors[JointAxis::AngX as usize];
                    j.data.set_motor_velocity(
                        JointAxis::AngX,
                        m.target_vel,
                        MOTOR_GAIN_PER_STEP / dt,
                    );
                }
            }
        }
    }

    /// Pose and velocity of a body.
    pub fn state(&self, h: RigidBodyHandle) -> BodyState {
        let rb = &self.physics.bodies[h];
        let pose = rb.position();
        BodyState {
            rotation: n_rot(&pose.rotation),
            translation: n(pose.translation),
            velocity: n(rb.linvel()),
            omega: n(rb.angvel()),
        }
    }

    /// The pose a kinematic body reaches at the end of the next step.
    pub fn set_next_pose(
        &mut self,
        h: RigidBodyHandle,
        rotation: &UnitQuaternion<f64>,
        translation: &Vec3,
    ) {
        self.physics.bodies[h]
            .set_next_kinematic_position(Pose::from_parts(g(translation), g_rot(rotation)));
    }

    /// Replaces the external force and torque (about the body origin) on a dynamic body.
    pub fn set_load(&mut self, h: RigidBodyHandle, force: &Vec3, torque: &Vec3) {
        let rb = &mut self.physics.bodies[h];
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(g(force), true);
        rb.add_torque(g(torque), true);
    }

    /// Sets a motor's torque limit, N·m.
    pub fn set_motor_limit(&mut self, j: ImpulseJointHandle, max_torque: f64) {
        let current = self
            .physics
            .impulse_joints
            .get(j)
            .map(|j| j.data.motors[JointAxis::AngX as usize].max_force);
        if current != Some(max_torque) {
            if let Some(joint) = self.physics.impulse_joints.get_mut(j, true) {
                joint.data.set_motor_max_force(JointAxis::AngX, max_torque);
            }
        }
    }

    /// Angular impulse the motor applied to its body during the last step, about the joint
    /// axis (positive along the axis), N·m·s.
    pub fn motor_impulse(&self, j: ImpulseJointHandle) -> f64 {
        self.physics
            .impulse_joints
            .get(j)
            .map_or(0.0, |j| -j.data.motors[JointAxis::AngX as usize].impulse)
    }

    /// Advances rapier by its step.
    pub fn step(&mut self) {
        self.physics.step();
    }
}
