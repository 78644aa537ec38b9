//! The physics of one contact or bond: materials, the interaction table, and the laws.

pub mod bond_law;
pub mod hertz_mindlin;
pub mod interaction;
pub mod material;
pub mod rolling;

pub use bond_law::{BondParams, BondScatter, BreakMode};
pub use interaction::{Interaction, InteractionTable, PairCoefficients};
pub use material::Material;
pub use rolling::RollingModel;
