//! The solver: one step = half kick → drift → neighbour update → boundary, pair and bond
//! loads → half kick (velocity Verlet, symplectic), deterministic whatever the thread count.

pub(crate) mod contact_lanes;
pub mod energy;
pub mod kick;
pub mod pair_forces;
pub mod phase_clock;
pub mod simulation;
pub mod stability;
pub mod step_loads;
pub mod timestep;

pub use simulation::{PointLoad, Simulation};
pub use timestep::StepLimit;
