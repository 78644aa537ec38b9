//! Input and output: RON documents with overrides, CSV series, VTK snapshots, progress, closed pipes, the stop
//! signal, the resumable point store of studies and sweeps.

pub mod document;
pub mod pipe;
pub mod point_store;
pub mod progress;
pub mod ron_paths;
pub mod series;
pub mod stop_signal;
pub mod vtk;
