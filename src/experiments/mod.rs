//! The paper's virtual tests: plate compression, and the shelling criterion they share with
//! the sheller.

pub mod calibration;
pub mod compression;
pub mod compression_config;
pub mod release;
pub mod repose;
pub mod repose_resume;
pub mod resolution;
pub mod response;
pub mod study;
