//! Broad phase: sparse cell lists and the Verlet pair list with contact history.

pub mod cell_grid;
pub mod pair_list;
pub mod strips;

pub use cell_grid::CellGrid;
pub use pair_list::PairList;
