//! Plackett–Burman screening designs (Plackett & Burman 1946) with 8, 12, 16 and 20 runs.

use super::{Design, DoeError};

/// The standard generator (first row) for each supported run count.
const GENERATORS: [(usize, &str); 4] = [
    (8, "+++-+--"),
    (12, "++-+++---+-"),
    (16, "++++-+-++--+---"),
    (20, "++--++++-+-+----++-"),
];

/// The generator row of the `runs`-run design as ±1, or `None` if the size is not supported.
pub fn generator(runs: usize) -> Option<Vec<f64>> {
    GENERATORS.iter().find(|(n, _)| *n == runs).map(|(_, g)| {
        g.chars()
            .map(|c| if c == '+' { 1.0 } else { -1.0 })
            .collect()
    })
}

/// A Plackett–Burman design with `runs` ∈ {8, 12, 16, 20} runs and `factors` ≤ `runs` − 1 columns.
///
/// Row 1 is the standard generator; each following row is the previous one shifted cyclically
/// one place to the right; the last row is all −1. The first `factors` columns are kept.
/// Every column is balanced (half +1) and the columns are mutually orthogonal (XᵀX = nI).
pub fn plackett_burman(runs: usize, factors: usize) -> Result<Design, DoeError> {
    let g = generator(runs).ok_or_else(|| {
        DoeError::Design(format!(
            "Plackett–Burman designs are available with 8, 12, 16 or 20 runs, not {runs}"
        ))
    })?;
    let m = runs - 1;
    if factors == 0 || factors > m {
        return Err(DoeError::Design(format!(
            "a {runs}-run Plackett–Burman design holds 1 to {m} factors, not {factors}"
        )));
    }
    let mut rows: Vec<Vec<f64>> = (0..m)
        .map(|i| (0..factors).map(|j| g[(j + m - i) % m]).collect())
        .collect();
    rows.push(vec![-1.0; factors]);
    Ok(Design { runs: rows })
}
