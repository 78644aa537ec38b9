//! Arachis: a discrete element simulator for peanut processing machinery.
//!
//! Layers, bottom up: [`model`] (materials and contact/bond laws), [`particles`] (the store),
//! [`neighbors`] (broad phase), [`boundary`] and [`walls`] (what particles touch besides each
//! other), [`solver`] (the time step), [`scenario`] (scenario files), [`run`] (running one with
//! its outputs), [`io`] (documents, CSV, VTK, progress), [`doe`] (designed experiments).

// Validation writes `!(x > 0.0)` on purpose: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bonds;
pub mod boundary;
pub mod checkpoint;
pub mod doe;
pub mod error;
pub mod experiments;
pub mod geometry;
pub mod guards;
pub mod io;
pub mod machine;
pub mod model;
pub mod neighbors;
pub mod particles;
pub mod plot;
pub mod pod;
pub mod run;
pub mod scenario;
pub mod sheller;
pub mod sizing;
pub mod solver;
pub mod union_find;
pub mod walls;

/// Three-vector of f64 used throughout (m, m/s, N, …).
pub type Vec3 = nalgebra::Vector3<f64>;
