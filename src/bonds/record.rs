//! The record of broken bonds, and tallies by material pair and by cluster (pod).

use crate::model::BreakMode;
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A bond that broke.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BrokenBond {
    /// Time of breakage, s.
    pub time: f64,
    /// Stable id of the first particle.
    pub id_i: u32,
    /// Stable id of the second particle.
    pub id_j: u32,
    /// Bond centre at breakage, m.
    pub position: Vec3,
    /// Failure mode.
    pub mode: BreakMode,
    /// Materials of the two particles (lower index first).
    pub materials: (u16, u16),
    /// Cluster (pod) of the bond, or `NO_CLUSTER`.
    pub cluster: u32,
}

/// Counts of formed and broken bonds, keyed by something (material pair or cluster).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BondTally<K: Ord> {
    /// Key → (formed, broken in tension, broken in shear).
    pub counts: BTreeMap<K, (usize, usize, usize)>,
}

impl<K: Ord + Copy> BondTally<K> {
    /// Counts bonds formed (`formed` keys) and broken (`broken` records with their keys).
    pub fn new(
        formed: impl Iterator<Item = K>,
        broken: impl Iterator<Item = (K, BreakMode)>,
    ) -> Self {
        let mut counts: BTreeMap<K, (usize, usize, usize)> = BTreeMap::new();
        for k in formed {
            counts.entry(k).or_default().0 += 1;
        }
        for (k, mode) in broken {
            let c = counts.entry(k).or_default();
            match mode {
                BreakMode::Tension => c.1 += 1,
                BreakMode::Shear => c.2 += 1,
            }
        }
        BondTally { counts }
    }

    /// Broken fraction of the bonds under `k`.
    pub fn broken_fraction(&self, k: &K) -> f64 {
        self.counts
            .get(k)
            .map_or(0.0, |(f, t, s)| (t + s) as f64 / (*f).max(1) as f64)
    }
}
