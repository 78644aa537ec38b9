//! Rigid pods: a pod whose shell never breaks, as one rigid body of many spheres (a clump, or
//! multi-sphere particle). Its outer shell spheres are its surface; every sphere of the bonded
//! template counts in its mass and inertia. It has no bonds, so the bond step limit does not
//! apply, and a fraction of the spheres: for bulk tests in which nothing breaks (the angle of
//! repose), where the bonded pod would spend its time resolving bonds that never break.
//!
//! - [`shape`]: which spheres a rigid pod keeps, its mass, centre and principal moments;
//! - [`bodies`]: the pods of a run and their velocity-Verlet step;
//! - [`step`]: the time step they need (their contacts', not their spheres' Rayleigh step).
//!
//! The member spheres are ordinary particles for the contact search and the contact laws,
//! except that two members of one pod never meet, and each carries the pod's effective mass at
//! its place ([`RigidShape::effective_mass`]) so the contact damping and the step check see
//! the inertia the contact actually moves.

pub mod bodies;
pub mod shape;
pub mod step;

pub use bodies::{RigidPod, RigidPods};
pub use shape::{outer_spheres, RigidShape};
pub use step::{hertz_overlap, hertz_time, rigid_overlap, rigid_step};
