//! Bonded particles (EDEM Bonding V2 / parallel bond): the bond store, bond creation, the
//! per-step bond pass with breakage, and the record of every broken bond.

pub mod creation;
pub mod lanes;
pub mod limits;
pub mod pass;
pub mod record;

use crate::model::bond_law::{BondLoad, BondSection, SECTION_WORDS};
use crate::model::BreakMode;
use crate::neighbors::strips::Strips;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

pub use creation::{create_bonds, BondCreation};
pub use pass::{record_breaks, BondPass};
pub use record::{BondTally, BrokenBond};

/// One bond between particles `i` and `j` (indices into the particle store).
#[derive(Clone, Copy, Debug)]
pub struct Bond {
    /// First particle.
    pub i: u32,
    /// Second particle.
    pub j: u32,
    /// Creation index in the store (set by [`Bonds::extend`]): the order in which bonds
    /// sharing a strip are run and broken bonds are recorded, wherever the bond sits in memory.
    pub id: u32,
    /// Index of the bond's section in [`Bonds::sections`] (bonds of one material pair, radii
    /// and factors share one).
    pub section: u32,
    /// Stored loads.
    pub load: BondLoad,
    /// Intact or broken (a broken bond never re-forms).
    pub state: BondState,
}

/// A bond with its section written out: as bonds are created, and as checkpoints store them.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct NewBond {
    /// First particle.
    pub i: u32,
    /// Second particle.
    pub j: u32,
    /// Creation index (given by [`Bonds::extend`]).
    pub id: u32,
    /// Section and per-bond constants.
    pub section: BondSection,
    /// Stored loads.
    pub load: BondLoad,
    /// Intact or broken.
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
#[serde(from = "StoredBonds", into = "StoredBonds")]
pub struct Bonds {
    /// The bonds (broken ones stay, flagged).
    pub list: Vec<Bond>,
    /// The distinct sections the bonds refer to, in order of first use.
    pub sections: Vec<BondSection>,
    /// Every bond that has broken, in the order it broke.
    pub broken: Vec<BrokenBond>,
    /// Parallel schedule, rebuilt with the neighbour list.
    pub strips: Strips,
    /// Section bits → index into `sections`, to share equal sections.
    section_index: HashMap<[u64; SECTION_WORDS], u32>,
}

/// The form checkpoints store: every bond with its section written out (the layout of the
/// checkpoint format, which the shared section table leaves as it was).
#[derive(Serialize, Deserialize)]
struct StoredBonds {
    list: Vec<NewBond>,
    broken: Vec<BrokenBond>,
}

impl From<StoredBonds> for Bonds {
    fn from(s: StoredBonds) -> Self {
        let mut bonds = Bonds {
            broken: s.broken,
            ..Bonds::default()
        };
        bonds.list.reserve(s.list.len());
        for b in s.list {
            bonds.push(b, b.id);
        }
        bonds
    }
}

impl From<Bonds> for StoredBonds {
    fn from(b: Bonds) -> Self {
        StoredBonds {
            list: b
                .list
                .iter()
                .map(|x| NewBond {
                    i: x.i,
                    j: x.j,
                    id: x.id,
                    section: b.sections[x.section as usize],
                    load: x.load,
                    state: x.state,
                })
                .collect(),
            broken: b.broken,
        }
    }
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
    pub fn extend(&mut self, bonds: impl IntoIterator<Item = NewBond>) {
        for b in bonds {
            self.push(b, self.list.len() as u32);
        }
    }

    /// Stores `b` with id `id`, its section in the shared table.
    fn push(&mut self, b: NewBond, id: u32) {
        let section = self.section_id(b.section);
        self.list.push(Bond {
            i: b.i,
            j: b.j,
            id,
            section,
            load: b.load,
            state: b.state,
        });
    }

    /// The index of `section` in the table, added if no equal section is there yet.
    fn section_id(&mut self, section: BondSection) -> u32 {
        let next = self.sections.len() as u32;
        let id = *self.section_index.entry(section.bits()).or_insert(next);
        if id == next {
            self.sections.push(section);
        }
        id
    }

    /// The section of bond `b`.
    #[inline]
    pub fn section(&self, b: &Bond) -> &BondSection {
        &self.sections[b.section as usize]
    }

    /// Rebuilds the parallel schedule from the particles' strip labels, and lays the bonds
    /// out in schedule order (each strip's bonds by id, the broken bonds last and never run)
    /// so that the bond pass reads memory in sequence. The order of every sum is that of the
    /// ids, so the layout changes no bits.
    pub fn schedule(&mut self, labels: &[u32]) {
        let list = &self.list;
        let mut strips = Strips::new_active(list.len(), labels, |k| {
            let b = &list[k];
            b.is_intact().then_some((b.i as usize, b.j as usize))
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
            .map(|b| b.load.energy(self.section(b)))
            .sum()
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.list.capacity() * std::mem::size_of::<Bond>()
            + self.sections.capacity() * std::mem::size_of::<BondSection>()
            + self.broken.capacity() * std::mem::size_of::<BrokenBond>()
            + self.strips.memory_bytes()
    }
}
