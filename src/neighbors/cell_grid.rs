//! A sparse cell list: particles sorted by the key of the cubic cell that holds their centre.
//!
//! Memory follows the particles, not the volume: there is no dense grid, only one
//! (key, index) entry per particle. Keys order cells with x fastest, so the three cells
//! x−1, x, x+1 of a row are one contiguous key range and a 27-cell neighbourhood is nine
//! ranges of the sorted entries. The nine ranges are found once per occupied cell, not once
//! per particle: with spheres much smaller than the cell (a pod's kernel spheres in cells
//! sized by its shell spheres) a cell holds several particles.

use crate::Vec3;
use rayon::prelude::*;

const BITS: u32 = 21;
const OFFSET: i64 = 1 << (BITS - 1);

/// The cell list of one rebuild.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    /// (cell key, particle index), sorted.
    entries: Vec<(u64, u32)>,
    /// For each occupied cell, in key order: the entry ranges of its nine neighbour rows.
    rows: Vec<[(u32, u32); 9]>,
    /// Index into `rows` of each particle's cell.
    cell_of: Vec<u32>,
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

/// Occupied cells per parallel work unit when finding the neighbour rows.
const ROW_CELLS: usize = 512;

/// Key offsets (first, last) of the nine rows x − 1 ..= x + 1 around a cell, (dz, dy) in
/// key order.
fn row_offsets() -> [(i64, i64); 9] {
    let mut out = [(0, 0); 9];
    for (k, o) in out.iter_mut().enumerate() {
        let (dz, dy) = (k as i64 / 3 - 1, k as i64 % 3 - 1);
        let base = (dz << (2 * BITS)) + (dy << BITS);
        *o = (base - 1, base + 1);
    }
    out
}

/// The entry ranges of the nine neighbour rows of each cell starting at `cells` (indices of
/// the first entry of consecutive occupied cells). A row's bounds grow with the cell's key,
/// so after a binary search for the first cell, each bound walks forward.
fn neighbour_rows(entries: &[(u64, u32)], cells: &[usize]) -> Vec<[(u32, u32); 9]> {
    let offsets = row_offsets();
    let mut bounds: Option<[(usize, usize); 9]> = None;
    cells
        .iter()
        .map(|&first| {
            let k = entries[first].0 as i64;
            let b = bounds.get_or_insert_with(|| {
                offsets.map(|(lo, _)| {
                    let start = entries.partition_point(|e| (e.0 as i64) < k + lo);
                    (start, start)
                })
            });
            let mut rows = [(0u32, 0u32); 9];
            for ((row, (lo, hi)), (start, end)) in rows.iter_mut().zip(offsets).zip(b.iter_mut()) {
                while *start < entries.len() && (entries[*start].0 as i64) < k + lo {
                    *start += 1;
                }
                *end = (*end).max(*start);
                while *end < entries.len() && (entries[*end].0 as i64) <= k + hi {
                    *end += 1;
                }
                *row = (*start as u32, *end as u32);
            }
            rows
        })
        .collect()
}

impl CellGrid {
    /// Sorts `positions` into cells of edge `cell` (m). The cell must be at least the largest
    /// interaction distance (2 R_max + skin) for [`CellGrid::for_each_candidate`] to be complete.
    pub fn build(positions: &[Vec3], cell: f64) -> Self {
        Self::build_from(&[], positions, cell)
    }

    /// [`CellGrid::build`], starting the sort from `previous`, the particle order of an earlier
    /// grid ([`CellGrid::order`]; particles past its end follow in index order). Particles that
    /// moved little since then are nearly in order already, and the adaptive sort then costs
    /// about one pass. The result does not depend on `previous`: the entries are unique.
    pub fn build_from(previous: &[u32], positions: &[Vec3], cell: f64) -> Self {
        let inv_cell = 1.0 / cell;
        let n = positions.len();
        let keyed = |i: u32| {
            let p = &positions[i as usize];
            (
                key(
                    coord(p.x, inv_cell),
                    coord(p.y, inv_cell),
                    coord(p.z, inv_cell),
                ),
                i,
            )
        };
        let mut entries: Vec<(u64, u32)> =
            if previous.len() <= n && previous.iter().all(|&i| (i as usize) < n) {
                previous
                    .par_iter()
                    .copied()
                    .chain((previous.len() as u32..n as u32).into_par_iter())
                    .map(keyed)
                    .collect()
            } else {
                (0..n as u32).into_par_iter().map(keyed).collect()
            };
        // (key, index) pairs are unique, so the order is total and thread-independent.
        entries.sort();
        let firsts: Vec<usize> = (0..entries.len())
            .filter(|&k| k == 0 || entries[k].0 != entries[k - 1].0)
            .collect();
        let rows: Vec<[(u32, u32); 9]> = firsts
            .par_chunks(ROW_CELLS)
            .map(|cells| neighbour_rows(&entries, cells))
            .collect::<Vec<_>>()
            .concat();
        let mut cell_of = vec![0u32; positions.len()];
        for (c, &first) in firsts.iter().enumerate() {
            let last = firsts.get(c + 1).copied().unwrap_or(entries.len());
            for e in &entries[first..last] {
                cell_of[e.1 as usize] = c as u32;
            }
        }
        CellGrid {
            entries,
            rows,
            cell_of,
        }
    }

    /// Calls `f(j)` for every particle in the 27 cells around particle `i`'s cell (`i`
    /// included), row by row in key order.
    #[inline]
    pub fn for_each_candidate(&self, i: usize, mut f: impl FnMut(u32)) {
        for &(start, end) in &self.rows[self.cell_of[i] as usize] {
            for e in &self.entries[start as usize..end as usize] {
                f(e.1);
            }
        }
    }

    /// Number of particles in the 27 cells around particle `i`'s cell (`i` included): the
    /// calls [`CellGrid::for_each_candidate`] makes.
    #[inline]
    pub fn candidate_count(&self, i: usize) -> usize {
        self.rows[self.cell_of[i] as usize]
            .iter()
            .map(|&(start, end)| (end - start) as usize)
            .sum()
    }

    /// Particle indices in cell order (neighbouring particles close together).
    pub fn order(&self) -> Vec<u32> {
        self.entries.iter().map(|e| e.1).collect()
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.entries.capacity() * std::mem::size_of::<(u64, u32)>()
            + self.rows.capacity() * std::mem::size_of::<[(u32, u32); 9]>()
            + self.cell_of.capacity() * 4
    }
}
