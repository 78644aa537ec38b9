//! Arachis: a discrete element simulator for peanut processing machinery.
//!
//! Layers, bottom up:
//!
//! - input checks: [`field_check`] (the rules every `validate` applies and their typed field
//!   error);
//! - physics of one contact or bond: [`model`] (materials, the interaction table, Hertz–Mindlin,
//!   rolling resistance, the bond law);
//! - state: [`particles`] (the store), [`bonds`] (bond store, creation, step limits),
//!   [`union_find`] (the pieces a bond network falls into);
//! - what particles meet: [`neighbors`] (broad phase), [`walls`] (planes, boxes), [`geometry`]
//!   (mesh import, sphere–mesh contact), [`boundary`] (walls and meshes as contact bodies);
//! - the time step: [`solver`]; the machine's parts on rapier bodies: [`machine`];
//! - running: [`scenario`] (scenario files), [`sizing`] (size checks before allocation),
//!   [`guards`] (runaway guards), [`checkpoint`] (whole-state checkpoints), [`run`] (a run with
//!   its outputs), [`error`] (located errors);
//! - the product: [`pod`] (the layered pod and its factory), [`rigid`] (a whole pod as one
//!   rigid body, for bulk tests where nothing breaks), [`experiments`] (compression,
//!   release, repose, studies and their point runs, the calibration chain), [`sheller`] (the AT60 sheller, its outcome, sweeps, Slurm),
//!   [`doe`] (designed experiments);
//! - output: [`io`] (documents and overrides, the point store, CSV, VTK, progress, closed
//!   pipes), [`plot`] (PNG charts).

// Range checks write `!(x > 0.0)` on purpose: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bonds;
pub mod boundary;
pub mod checkpoint;
pub mod doe;
pub mod error;
pub mod experiments;
pub mod field_check;
pub mod geometry;
pub mod guards;
pub mod io;
pub mod machine;
pub mod model;
pub mod neighbors;
pub mod particles;
pub mod plot;
pub mod pod;
pub mod rigid;
pub mod run;
pub mod scenario;
pub mod sheller;
pub mod simd;
pub mod sizing;
pub mod solver;
pub mod union_find;
pub mod walls;

/// Three-vector of f64 used throughout (m, m/s, N, …).
pub type Vec3 = nalgebra::Vector3<f64>;
