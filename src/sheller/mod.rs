//! The shelling machine: the AT60-type sheller's geometry, its runs, outcome, sweeps and Slurm jobs.

pub mod at60;
pub mod config;
pub mod end_rule;
pub mod outcome;
pub mod run;
pub mod slurm;
pub mod speed_trend;
pub mod sweep;
pub mod timeline;
