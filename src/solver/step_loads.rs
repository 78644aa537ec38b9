//! The pair contacts and the bonds of one step in one pass of the strip schedule. Both are
//! scheduled on the same strip labels, so each strip runs its pairs, then its bonds, and one
//! parallel region of the thread pool serves both.

use super::pair_forces::{Kinematics, NonConservative, PairPass, PairTotals};
use crate::bonds::{record_breaks, BondPass, Bonds};
use crate::boundary::BoundaryContacts;
use crate::model::InteractionTable;
use crate::neighbors::strips::PairLoads;
use crate::neighbors::PairList;
use crate::particles::Particles;

/// What the step's contacts and bonds add up: the pairs' totals and the bonds that broke.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepLoads {
    /// Pairs touching, their elastic energy (energy tracking) and the deepest overlap.
    pub pairs: PairTotals,
    /// Bonds that broke this step.
    pub broke: usize,
}

/// Adds every pair's contact loads and every intact bond's loads to the particles' force and
/// torque, for the step of `dt` (s) ending at `time` (s); the bonds that broke are recorded.
/// With `nc` (energy tracking), each contact's non-conservative loads are also summed there.
pub fn add_step_loads(
    pairs: &mut PairList,
    bonds: &mut Bonds,
    p: &mut Particles,
    walls: &BoundaryContacts,
    table: &InteractionTable,
    (dt, time): (f64, f64),
    nc: Option<&mut NonConservative>,
) -> StepLoads {
    let track = nc.is_some();
    let has_bonds = !bonds.list.is_empty();
    let mut none = NonConservative {
        force: &mut [],
        torque: &mut [],
    };
    let nc = nc.unwrap_or(&mut none);
    let kin = Kinematics {
        position: &p.position,
        velocity: &p.velocity,
        omega: &p.omega,
        radius: &p.radius,
        mass: &p.mass,
        inertia: &p.inertia,
        material: &p.material,
        cluster: &p.cluster,
        pair_degree: &pairs.degree,
        walls,
    };
    let state = kin.bond_state();
    let pair_pass = PairPass::new(
        (&pairs.owner, &pairs.partner),
        (&mut pairs.shear, &mut pairs.roll),
        kin,
        table,
        dt,
        nc,
    );
    let bond_pass = BondPass::new(&mut bonds.list, &bonds.sections, state, dt);
    let loads = PairLoads::new(&mut p.force, &mut p.torque);
    let loads = &loads;
    let run_pairs = |group: &[u32], acc| {
        if track {
            pair_pass.group::<true>(loads, group, acc)
        } else {
            pair_pass.group::<false>(loads, group, acc)
        }
    };
    let run_bonds = |group: &[u32], acc| bond_pass.group(loads, group, acc);
    let (pair_totals, broke) = if !has_bonds {
        (pairs.strips.run_groups(run_pairs), 0)
    } else {
        pairs
            .strips
            .run_groups_with(&bonds.strips, run_pairs, run_bonds)
            .unwrap_or_else(|| {
                (
                    pairs.strips.run_groups(run_pairs),
                    bonds.strips.run_groups(run_bonds),
                )
            })
    };
    if broke > 0 {
        record_breaks(bonds, p, time);
    }
    StepLoads {
        pairs: pair_totals,
        broke,
    }
}
