//! Bond creation: at a chosen time, between every pair of particles of the same cluster whose
//! contact spheres overlap and whose material pair has bond parameters (docs/physics.md §3).

use super::{BondState, NewBond};
use crate::model::bond_law::{BondLoad, BondSection};
use crate::model::InteractionTable;
use crate::neighbors::CellGrid;
use crate::particles::{Particles, NO_CLUSTER};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Relative round-off allowance on "touching" (lattice spheres exactly one diameter apart).
const TOUCH_TOLERANCE: f64 = 1e-9;

/// When and how bonds form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondCreation {
    /// Time at which bonds form, s.
    #[serde(default)]
    pub time: f64,
    /// Contact radius as a multiple of the physical radius (EDEM's contact radius, ≥ 1):
    /// particles bond when their contact spheres overlap.
    #[serde(default = "one")]
    pub contact_radius_factor: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for BondCreation {
    fn default() -> Self {
        BondCreation {
            time: 0.0,
            contact_radius_factor: 1.0,
        }
    }
}

/// A bond between particles `i` and `j` as they are now, with stiffness and strength factors
/// (its id is given when it joins a [`Bonds`](super::Bonds) store).
pub fn new_bond(
    p: &Particles,
    table: &InteractionTable,
    i: usize,
    j: usize,
    stiffness_factor: f64,
    strength_factor: f64,
) -> Option<NewBond> {
    let params = table.bond(p.material[i] as usize, p.material[j] as usize)?;
    let d = p.position[i] - p.position[j];
    let n = d.try_normalize(0.0)?;
    Some(NewBond {
        i: i as u32,
        j: j as u32,
        id: 0,
        section: BondSection::new(
            params,
            p.radius[i],
            p.radius[j],
            stiffness_factor,
            strength_factor,
        ),
        load: BondLoad {
            normal: n,
            ..BondLoad::default()
        },
        state: BondState::Intact,
    })
}

/// Bonds every pair of clustered particles (same cluster) whose contact spheres overlap and
/// whose materials have bond parameters. The seeded scatter of each material pair's
/// parameters (uniform ± fractions) is drawn per bond in creation order.
pub fn create_bonds(
    p: &Particles,
    table: &InteractionTable,
    how: &BondCreation,
    seed: u64,
) -> Vec<NewBond> {
    let r_max = p.max_radius() * how.contact_radius_factor;
    if p.is_empty() || r_max <= 0.0 {
        return Vec::new();
    }
    let grid = CellGrid::build(&p.position, 2.0 * r_max);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bonds = Vec::new();
    let mut row = Vec::new();
    for i in 0..p.len() {
        if p.cluster[i] == NO_CLUSTER {
            continue;
        }
        row.clear();
        grid.for_each_candidate(i, |j| {
            let j = j as usize;
            if j > i && p.cluster[j] == p.cluster[i] {
                let reach = (p.radius[i] + p.radius[j])
                    * how.contact_radius_factor
                    * (1.0 + TOUCH_TOLERANCE);
                if (p.position[i] - p.position[j]).norm() <= reach {
                    row.push(j);
                }
            }
        });
        row.sort_unstable();
        for &j in &row {
            let Some(params) = table.bond(p.material[i] as usize, p.material[j] as usize) else {
                continue;
            };
            let (ks, ss) = match &params.scatter {
                Some(s) => (
                    1.0 + s.stiffness * rng.random_range(-1.0..=1.0),
                    1.0 + s.strength * rng.random_range(-1.0..=1.0),
                ),
                None => (1.0, 1.0),
            };
            if let Some(b) = new_bond(p, table, i, j, ks, ss) {
                bonds.push(b);
            }
        }
    }
    bonds
}
