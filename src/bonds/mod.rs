//! Bonded particles (EDEM Bonding V2 / parallel bond): the bond store, bond creation, the
//! per-step bond pass with breakage, and the record of every broken bond.

pub mod creation;
pub mod limits;
pub mod pass;
pub mod record;

use crate::model::bond_law::{BondLoad, BondSection};
use crate::model::BreakMode;
use crate::neighbors::strips::Strips;
use serde::{Deserialize, Serialize};

pub use creation::{create_bonds, BondCreation};
pub use pass::add_bond_loads;
pub use record::{BondTally, BrokenBond};

/// One bond between particles `i` and `j` (indices into the particle store).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Bond {
    /// First particle.
    pub i: u32,
    /// Second particle.
    pub j: u32,
    /// Creation index in the store (set by [`Bonds::extend`]): the order in which bonds
    /// sharing a strip are run and broken bonds are recorded, wherever the bond sits in memory.
    pub id: u32,
    /// Section and per-bond constants.
    pub section: BondSection,
    /// Stored loads.
    pub load: BondLoad,
    /// Intact or broken (a broken bond never re-forms).
    pub state: BondState,
}

/// The life of a bond.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BondState {
    /// Carrying load.
    Intact,
    /// Broke during the current step (not yet recorded).
    BrokeNow(BreakMode),
    /// Broken and recorded.
    Broken,
}

impl Bond {
    /// Whether the bond still carries load.
    pub fn is_intact(&self) -> bool {
        self.state == BondState::Intact
    }
}

/// All bonds of a simulation.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Bonds {
    /// The bonds (broken ones stay, flagged).
    pub list: Vec<Bond>,
    /// Every bond that has broken, in the order it broke.
    pub broken: Vec<BrokenBond>,
    /// Parallel schedule, rebuilt with the neighbour list.
    #[serde(skip)]
    pub strips: Strips,
}

impl Bonds {
    /// Number of bonds ever formed.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Whether there are no bonds.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Number of intact bonds.
    pub fn intact(&self) -> usize {
        self.list.len() - self.broken.len()
    }

    /// Adds bonds (e.g. those of a pod being inserted), numbering them on from the bonds
    /// already held; the schedule is rebuilt at the next neighbour rebuild.
    pub fn extend(&mut self, bonds: impl IntoIterator<Item = Bond>) {
        let first = self.list.len();
        self.list.extend(bonds);
        for (n, b) in self.list[first..].iter_mut().enumerate() {
            b.id = (first + n) as u32;
        }
    }

    /// Rebuilds the parallel schedule from the particles' strip labels, and lays the bonds
    /// out in schedule order (each strip's bonds by id) so that the bond pass reads memory
    /// in sequence. The order of every sum is that of the ids, so the layout changes no bits.
    pub fn schedule(&mut self, labels: &[u32]) {
        let list = &self.list;
        let mut strips = Strips::new(list.len(), labels, |k| {
            (list[k].i as usize, list[k].j as usize)
        });
        strips.sort_groups_by_key(|k| list[k].id);
        strips.lay_out(&mut self.list);
        self.strips = strips;
    }

    /// The bonds in creation (id) order, for outputs that must not depend on where the
    /// schedule has laid them out.
    pub fn by_id(&self) -> Vec<&Bond> {
        let mut all: Vec<&Bond> = self.list.iter().collect();
        all.sort_unstable_by_key(|b| b.id);
        all
    }

    /// Elastic energy stored in the intact bonds (summed in id order), J.
    pub fn energy(&self) -> f64 {
        self.by_id()
            .into_iter()
            .filter(|b| b.is_intact())
            .map(|b| b.load.energy(&b.section))
            .sum()
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.list.capacity() * std::mem::size_of::<Bond>()
            + self.broken.capacity() * std::mem::size_of::<BrokenBond>()
            + self.strips.memory_bytes()
    }
}
