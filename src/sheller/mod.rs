//! The shelling machine: the AT60-type sheller's geometry and its generated meshes.

pub mod at60;
pub mod config;
pub mod mesh_builder;
pub mod outcome;
pub mod run;
pub mod slurm;
pub mod sweep;
pub mod timeline;
