//! Subcommands of the `arachis` binary; each is a thin layer over the library.

pub mod bench;
pub mod compress;
pub mod doe;
pub mod run;
pub mod sheller;
pub mod sweep;
