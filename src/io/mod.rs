//! Input and output: RON documents with overrides, CSV series, VTK snapshots, progress.

pub mod document;
pub mod progress;
pub mod ron_paths;
pub mod series;
pub mod vtk;
