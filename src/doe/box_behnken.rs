//! Box–Behnken response-surface designs (Box & Behnken 1960) for 3 to 7 factors.
//!
//! Each block lists the factors that move together over a 2^m factorial at ±1 while the others
//! stay at 0. For 3, 4 and 5 factors the blocks are all pairs of factors (12, 24 and 40 edge
//! points). For 6 and 7 factors the published designs use triples instead (Box & Behnken 1960,
//! Technometrics 2(4), Table of designs 6 and 7):
//! - 6 factors: {1,2,4} {2,3,5} {3,4,6} {1,4,5} {2,5,6} {1,3,6} — 6 triples × 8 = 48 points;
//! - 7 factors: {4,5,6} {1,6,7} {2,5,7} {1,2,4} {3,4,7} {1,3,5} {2,3,6} — the 7 lines of the
//!   Fano plane, each pair of factors in exactly one block — 7 triples × 8 = 56 points.
//!
//! Centre points are appended after the edge points.

use super::{Design, DoeError};

/// 1-based factor triples of the 6-factor design.
const BLOCKS_6: [[usize; 3]; 6] = [
    [1, 2, 4],
    [2, 3, 5],
    [3, 4, 6],
    [1, 4, 5],
    [2, 5, 6],
    [1, 3, 6],
];

/// 1-based factor triples of the 7-factor design.
const BLOCKS_7: [[usize; 3]; 7] = [
    [4, 5, 6],
    [1, 6, 7],
    [2, 5, 7],
    [1, 2, 4],
    [3, 4, 7],
    [1, 3, 5],
    [2, 3, 6],
];

/// The blocks (0-based factor indices that move together) of the `k`-factor design.
pub fn blocks(k: usize) -> Result<Vec<Vec<usize>>, DoeError> {
    let triples = |t: &[[usize; 3]]| {
        t.iter()
            .map(|b| b.iter().map(|i| i - 1).collect())
            .collect()
    };
    match k {
        3..=5 => Ok((0..k)
            .flat_map(|i| (i + 1..k).map(move |j| vec![i, j]))
            .collect()),
        6 => Ok(triples(&BLOCKS_6)),
        7 => Ok(triples(&BLOCKS_7)),
        _ => Err(DoeError::Design(format!(
            "Box–Behnken designs are available for 3 to 7 factors, not {k}"
        ))),
    }
}

/// The `k`-factor Box–Behnken design with `centre_points` centre runs at the end.
///
/// Within a block the moving factors run through their 2^m sign combinations in standard order
/// (the block's first factor alternates fastest).
pub fn box_behnken(k: usize, centre_points: usize) -> Result<Design, DoeError> {
    let mut runs = Vec::new();
    for block in blocks(k)? {
        for s in 0..1usize << block.len() {
            let mut run = vec![0.0; k];
            for (bit, &f) in block.iter().enumerate() {
                run[f] = if (s >> bit) & 1 == 1 { 1.0 } else { -1.0 };
            }
            runs.push(run);
        }
    }
    Ok(Design { runs }.with_centre_points(centre_points))
}
