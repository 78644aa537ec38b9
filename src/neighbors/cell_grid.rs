//! A sparse cell list: particles sorted by the key of the cubic cell that holds their centre.
//!
//! Memory follows the particles, not the volume: there is no dense grid, only one
//! (key, index) entry per particle. Keys order cells with x fastest, so the three cells
//! x−1, x, x+1 of a row are one contiguous key range and a 27-cell neighbourhood costs nine
//! binary searches.

use crate::Vec3;
use rayon::prelude::*;

const BITS: u32 = 21;
const OFFSET: i64 = 1 << (BITS - 1);

/// The cell list of one rebuild.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    inv_cell: f64,
    /// (cell key, particle index), sorted.
    entries: Vec<(u64, u32)>,
}

#[inline]
fn coord(x: f64, inv_cell: f64) -> i64 {
    // Clamping is monotonic, so particles within one cell of each other stay within one
    // cell; coordinates stay in [2, 2^BITS − 2] so that ±1 never leaves the key's bits.
    let limit = (OFFSET - 2) as f64;
    let c = (x * inv_cell).floor();
    let c = if c.is_nan() {
        0.0
    } else {
        c.clamp(-limit, limit)
    };
    c as i64 + OFFSET
}

#[inline]
fn key(ix: i64, iy: i64, iz: i64) -> u64 {
    ((iz as u64) << (2 * BITS)) | ((iy as u64) << BITS) | ix as u64
}

impl CellGrid {
    /// Sorts `positions` into cells of edge `cell` (m). The cell must be at least the largest
    /// interaction distance (2 R_max + skin) for [`CellGrid::for_each_candidate`] to be complete.
    pub fn build(positions: &[Vec3], cell: f64) -> Self {
        let inv_cell = 1.0 / cell;
        let mut entries: Vec<(u64, u32)> = positions
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                (
                    key(
                        coord(p.x, inv_cell),
                        coord(p.y, inv_cell),
                        coord(p.z, inv_cell),
                    ),
                    i as u32,
                )
            })
            .collect();
        // (key, index) pairs are unique, so the order is total and thread-independent.
        entries.par_sort_unstable();
        CellGrid { inv_cell, entries }
    }

    /// Calls `f(j)` for every particle in the 27 cells around point `p`.
    #[inline]
    pub fn for_each_candidate(&self, p: &Vec3, mut f: impl FnMut(u32)) {
        let ix = coord(p.x, self.inv_cell);
        let iy = coord(p.y, self.inv_cell);
        let iz = coord(p.z, self.inv_cell);
        for dz in -1..=1 {
            for dy in -1..=1 {
                let lo = key(ix - 1, iy + dy, iz + dz);
                let hi = key(ix + 1, iy + dy, iz + dz);
                let start = self.entries.partition_point(|e| e.0 < lo);
                for e in &self.entries[start..] {
                    if e.0 > hi {
                        break;
                    }
                    f(e.1);
                }
            }
        }
    }

    /// Particle indices in cell order (neighbouring particles close together).
    pub fn order(&self) -> impl Iterator<Item = u32> + '_ {
        self.entries.iter().map(|e| e.1)
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.entries.capacity() * std::mem::size_of::<(u64, u32)>()
    }
}
