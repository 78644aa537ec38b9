//! The Verlet pair list: every pair (i, j), i < j, whose surfaces are closer than the skin,
//! with its contact history, in rows by i (CSR), and its parallel strip schedule.

use super::cell_grid::CellGrid;
use super::strips::{labels, Strips};
use crate::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Particles per parallel work unit when building rows.
const CHUNK: usize = 1024;

/// Rows built by one chunk: pair counts per particle, partners, shear and rolling history.
type ChunkRows = (Vec<u32>, Vec<u32>, Vec<Vec3>, Vec<Vec3>);

/// The pair list with contact history.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct PairList {
    /// Row offsets by first particle i (len = n + 1).
    pub offsets: Vec<u32>,
    /// First particle of each pair.
    pub owner: Vec<u32>,
    /// Second particle of each pair (j > i), ascending within a row.
    pub partner: Vec<u32>,
    /// Tangential spring of each pair, m (history; zero when not touching).
    pub shear: Vec<Vec3>,
    /// Rolling spring of each pair, N·m (type C history; empty when no interaction needs it).
    pub roll: Vec<Vec3>,
    /// Parallel schedule of the pairs.
    #[serde(skip)]
    pub strips: Strips,
    /// Strip label of each particle at the last rebuild.
    pub labels: Vec<u32>,
    /// Positions at the last rebuild, m.
    pub anchor: Vec<Vec3>,
    /// Skin distance, m.
    pub skin: f64,
    /// Particle indices in the cell order of the last rebuild (where the next one starts its
    /// sort).
    #[serde(skip)]
    pub cell_order: Vec<u32>,
    /// Number of pairs each particle is in (an upper bound on its particle contacts; shares
    /// the type A rolling cap, see [`crate::model::RollingModel`]). Follows from the pairs,
    /// so checkpoints do not store it.
    #[serde(skip)]
    pub degree: Vec<u32>,
}

impl PairList {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.partner.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.partner.is_empty()
    }

    /// Range of pairs owned by particle i.
    #[inline]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// Rebuilds the list for the current positions, carrying the history of pairs that stay.
    /// `accept(i, j)` filters pairs (e.g. particles that never interact).
    pub fn rebuild(
        &mut self,
        positions: &[Vec3],
        radii: &[f64],
        skin: f64,
        keep_roll: bool,
        accept: impl Fn(usize, usize) -> bool + Sync,
    ) {
        let n = positions.len();
        let r_max = radii.iter().cloned().fold(0.0, f64::max);
        let cell = (2.0 * r_max + skin).max(1e-12);
        let grid = CellGrid::build_from(&self.cell_order, positions, cell);
        let old = std::mem::take(self);

        // Rows, built in fixed chunks of particles and concatenated in order.
        let chunks: Vec<ChunkRows> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let rows = c * CHUNK..((c + 1) * CHUNK).min(n);
                let search = RowSearch {
                    grid: &grid,
                    positions,
                    radii,
                    skin,
                    accept: &accept,
                };
                search.rows(rows, &old, keep_roll)
            })
            .collect();
        let PairArrays {
            offsets,
            owner,
            partner,
            shear,
            roll,
        } = concatenate(chunks, n, keep_roll);

        let labels = labels(positions, cell);
        let strips = Strips::new(partner.len(), &labels, |k| {
            (owner[k] as usize, partner[k] as usize)
        });
        let degree = degrees(n, &owner, &partner);

        *self = PairList {
            offsets,
            owner,
            partner,
            shear,
            roll,
            strips,
            labels,
            anchor: positions.to_vec(),
            skin,
            cell_order: grid.order(),
            degree,
        };
    }

    /// Rebuilds the strip schedule and the degrees from the stored pairs and labels (after
    /// deserialising).
    pub fn restore_schedule(&mut self) {
        let (owner, partner) = (&self.owner, &self.partner);
        self.strips = Strips::new(self.partner.len(), &self.labels, |k| {
            (owner[k] as usize, partner[k] as usize)
        });
        self.degree = degrees(self.offsets.len().saturating_sub(1), owner, partner);
    }

    /// Number of pairs particle `i` is in (0 before the first build).
    #[inline]
    pub fn degree_of(&self, i: usize) -> u32 {
        self.degree.get(i).copied().unwrap_or(0)
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.offsets.capacity() * 4
            + self.owner.capacity() * 4
            + self.partner.capacity() * 4
            + self.shear.capacity() * 24
            + self.roll.capacity() * 24
            + self.strips.memory_bytes()
            + self.labels.capacity() * 4
            + self.anchor.capacity() * 24
            + self.degree.capacity() * 4
    }
}

/// Number of pairs each of `n` particles is in.
fn degrees(n: usize, owner: &[u32], partner: &[u32]) -> Vec<u32> {
    let mut d = vec![0u32; n];
    for (&i, &j) in owner.iter().zip(partner) {
        d[i as usize] += 1;
        d[j as usize] += 1;
    }
    d
}

/// What a chunk of rows searches: the cell grid over the positions, radii and skin (m), and
/// the filter of pairs.
struct RowSearch<'a, F> {
    grid: &'a CellGrid,
    positions: &'a [Vec3],
    radii: &'a [f64],
    skin: f64,
    accept: &'a F,
}

impl<F: Fn(usize, usize) -> bool> RowSearch<'_, F> {
    /// The rows of particles `rows`: each particle's partners j > i within the cut-off, in
    /// order, with the shear (and rolling, with `keep_roll`) history `old` holds for them.
    fn rows(&self, rows: std::ops::Range<usize>, old: &PairList, keep_roll: bool) -> ChunkRows {
        let old_has_roll = !old.roll.is_empty();
        let mut counts = Vec::with_capacity(rows.len());
        let mut partners = Vec::new();
        let mut shear = Vec::new();
        let mut roll = Vec::new();
        let mut row: Vec<u32> = Vec::with_capacity(32);
        for i in rows {
            self.partners_of(i, &mut row);
            counts.push(row.len() as u32);
            let old_row = if i + 1 < old.offsets.len() {
                old.row(i)
            } else {
                0..0
            };
            let old_partners = &old.partner[old_row.clone()];
            for &j in &row {
                let (s, r) = match old_partners.binary_search(&j) {
                    Ok(k) => {
                        let p = old_row.start + k;
                        (
                            old.shear[p],
                            if old_has_roll {
                                old.roll[p]
                            } else {
                                Vec3::zeros()
                            },
                        )
                    }
                    Err(_) => (Vec3::zeros(), Vec3::zeros()),
                };
                shear.push(s);
                if keep_roll {
                    roll.push(r);
                }
            }
            partners.extend_from_slice(&row);
        }
        (counts, partners, shear, roll)
    }

    /// Particle `i`'s partners j > i within the cut-off that `accept` lets through, sorted,
    /// into `row`.
    fn partners_of(&self, i: usize, row: &mut Vec<u32>) {
        let (pi, ri) = (self.positions[i], self.radii[i]);
        // Every candidate is written and kept only if it is a partner (no branch: whether a
        // candidate is, is close to a coin toss); `accept` then sees the few that are.
        row.clear();
        row.resize(self.grid.candidate_count(i), 0);
        let mut kept = 0;
        self.grid.for_each_candidate(i, |j| {
            let ju = j as usize;
            let cut = ri + self.radii[ju] + self.skin;
            let near = (self.positions[ju] - pi).norm_squared() < cut * cut;
            row[kept] = j;
            kept += usize::from((ju > i) & near);
        });
        row.truncate(kept);
        row.retain(|&j| (self.accept)(i, j as usize));
        row.sort_unstable();
    }
}

/// The pair arrays of a list, in particle order (the fields of [`PairList`] of the same names).
struct PairArrays {
    offsets: Vec<u32>,
    owner: Vec<u32>,
    partner: Vec<u32>,
    shear: Vec<Vec3>,
    roll: Vec<Vec3>,
}

/// The list's arrays from the chunks' rows, concatenated in particle order.
fn concatenate(chunks: Vec<ChunkRows>, n: usize, keep_roll: bool) -> PairArrays {
    let total: usize = chunks.iter().map(|c| c.1.len()).sum();
    let mut offsets = Vec::with_capacity(n + 1);
    let mut owner = Vec::with_capacity(total);
    let mut partner = Vec::with_capacity(total);
    let mut shear = Vec::with_capacity(total);
    let mut roll = Vec::with_capacity(if keep_roll { total } else { 0 });
    offsets.push(0u32);
    let mut i = 0u32;
    for (counts, p, s, r) in chunks {
        for c in counts {
            let last = *offsets.last().unwrap();
            offsets.push(last + c);
            owner.extend(std::iter::repeat_n(i, c as usize));
            i += 1;
        }
        partner.extend(p);
        shear.extend(s);
        roll.extend(r);
    }
    PairArrays {
        offsets,
        owner,
        partner,
        shear,
        roll,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every pair (i < j) closer than r_i + r_j + skin, by brute force.
    fn brute_force(x: &[Vec3], r: &[f64], skin: f64) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let cut = r[i] + r[j] + skin;
                if (x[j] - x[i]).norm_squared() < cut * cut {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    /// The list holds exactly the brute-force pairs, rows ascending, for spheres of radius
    /// ratio 1:5 in a dense cluster and a sparse cloud — at a first build, after the spheres
    /// moved (the sort starts from the last cell order), and after more spheres arrived.
    #[test]
    fn pair_list_matches_brute_force_for_polydisperse_spheres() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let sphere = |rng: &mut ChaCha8Rng, half: f64| {
            let x = Vec3::new(
                rng.random_range(-half..half),
                rng.random_range(-half..half),
                rng.random_range(-half..half),
            );
            let r = if rng.random_bool(0.2) { 1e-3 } else { 2e-4 };
            (x, r)
        };
        let (mut x, mut r): (Vec<Vec3>, Vec<f64>) = (0..1500)
            .map(|k| sphere(&mut rng, if k % 3 == 0 { 0.05 } else { 0.003 }))
            .unzip();
        let skin = 1e-4;
        let mut list = PairList::default();
        for round in 0..3 {
            if round == 1 {
                for p in &mut x {
                    *p += Vec3::new(
                        rng.random_range(-5e-4..5e-4),
                        rng.random_range(-5e-4..5e-4),
                        rng.random_range(-5e-4..5e-4),
                    );
                }
            }
            if round == 2 {
                let (more_x, more_r): (Vec<Vec3>, Vec<f64>) =
                    (0..300).map(|_| sphere(&mut rng, 0.003)).unzip();
                x.extend(more_x);
                r.extend(more_r);
            }
            list.rebuild(&x, &r, skin, false, |_, _| true);
            let got: Vec<(u32, u32)> = list
                .owner
                .iter()
                .copied()
                .zip(list.partner.iter().copied())
                .collect();
            let want = brute_force(&x, &r, skin);
            assert!(
                want.len() > 5000,
                "round {round}: only {} pairs",
                want.len()
            );
            assert_eq!(got, want, "round {round}");
        }
    }
}
