//! The bond pass of one step: every intact bond advances its loads, checks its strength,
//! and scatters its force and moments into the particles (strip schedule: deterministic and
//! race-free). A bond that breaks applies no load from that step on and is recorded.

use super::lanes::{BondBatch, PairState, LANES};
use super::{Bond, BondState, Bonds, BrokenBond};
use crate::model::bond_law::{BondKinematics, BondLoad, BondSection};
use crate::neighbors::strips::{PairLoads, SharedMut};
use crate::particles::Particles;
use crate::Vec3;

/// One step's bond pass, run a strip group at a time (alone, or beside the pair contacts in
/// one pass of the strips, [`crate::solver::step_loads`]): every intact bond advances its
/// loads by `dt`, checks its strength, and scatters its force and moments into the particles.
///
/// A group runs its bonds [`LANES`] at a time ([`BondBatch`]) and scatters their loads in
/// schedule order; a bond whose lane result does not stand (a large spin, or near its
/// strength) is redone alone by [`bond_step`]. A bond that breaks applies no load from that
/// step on; [`record_breaks`] records it.
pub struct BondPass<'a> {
    state: PairState<'a>,
    sections: &'a [BondSection],
    list: SharedMut<'a, Bond>,
    dt: f64,
}

impl<'a> BondPass<'a> {
    /// The pass over the bonds `list` with their `sections`, the particles' state `state`,
    /// steps of `dt` (s).
    pub fn new(
        list: &'a mut [Bond],
        sections: &'a [BondSection],
        state: PairState<'a>,
        dt: f64,
    ) -> Self {
        BondPass {
            state,
            sections,
            list: SharedMut::new(list),
            dt,
        }
    }

    /// Runs the bonds of one strip group, adding their loads to `loads`;
    /// returns `broke` plus the number that broke.
    pub fn group(&self, loads: &PairLoads, group: &[u32], mut broke: usize) -> usize {
        let (list, sections, state) = (&self.list, self.sections, &self.state);
        let mut batch = BondBatch::default();
        for chunk in group.chunks(LANES) {
            for (l, &k) in chunk.iter().enumerate() {
                // SAFETY: the strip schedule runs a group's bonds on one thread, never
                // concurrently with another bond (or pair) that shares one of their particles.
                let b = unsafe { list.get(k as usize) };
                batch.gather(l, b, &sections[b.section as usize], state);
            }
            batch.pad(chunk.len());
            batch.advance(self.dt);
            for (l, &k) in chunk.iter().enumerate() {
                // SAFETY: as above.
                let b = unsafe { list.get(k as usize) };
                if b.state != BondState::Intact {
                    continue;
                }
                let pair = if batch.settled[l] {
                    let (next, f, ti, tj) = batch.result(l);
                    b.load = next;
                    (f, ti, tj)
                } else if let Some(pair) =
                    bond_step(b, &sections[b.section as usize], state, self.dt)
                {
                    pair
                } else {
                    broke += 1;
                    continue;
                };
                let (f, ti, tj) = pair;
                // SAFETY: as above.
                unsafe { loads.add((b.i as usize, b.j as usize), f, ti, tj) };
            }
        }
        broke
    }
}

/// Advances intact bond `b` (section `sec`) alone by `dt`: the force on i and the torques on
/// i and j, or `None` when it broke (its state then says how).
#[inline]
fn bond_step(
    b: &mut Bond,
    sec: &BondSection,
    p: &PairState,
    dt: f64,
) -> Option<(Vec3, Vec3, Vec3)> {
    let (i, j) = (b.i as usize, b.j as usize);
    let (kin, lever_i, lever_j) = pair_kinematics(
        p.position[i] - p.position[j],
        p.radius[i],
        p.radius[j],
        (p.velocity[i], p.velocity[j]),
        (p.omega[i], p.omega[j]),
    );
    b.load.advance(sec, &kin, dt);
    if let Some(mode) = b.load.failure(sec) {
        b.state = BondState::BrokeNow(mode);
        return None;
    }
    Some(pair_loads(&kin.normal, &b.load, &lever_i, &lever_j))
}

/// The bond's kinematics from `d` (centre of j to centre of i, m), the radii (m), and the
/// velocities and spins of i and j; with the levers from each centre to the bond centre.
#[inline(always)]
pub(super) fn pair_kinematics(
    d: Vec3,
    radius_i: f64,
    radius_j: f64,
    (vel_i, vel_j): (Vec3, Vec3),
    (omega_i, omega_j): (Vec3, Vec3),
) -> (BondKinematics, Vec3, Vec3) {
    let len = d.norm();
    let n = d * (1.0 / len);
    let arm_i = len * radius_i / (radius_i + radius_j);
    let lever_i = n * (-arm_i);
    let lever_j = n * (len - arm_i);
    let kin = BondKinematics {
        normal: n,
        v_rel: (vel_i + omega_i.cross(&lever_i)) - (vel_j + omega_j.cross(&lever_j)),
        omega_rel: omega_i - omega_j,
        omega_mean: (omega_i + omega_j) * 0.5,
    };
    (kin, lever_i, lever_j)
}

/// The bond's loads on its pair, from its normal `n`, its loads and the levers: the force on
/// i (j gets its opposite), N, and the torques on i and on j, N·m.
#[inline(always)]
pub(super) fn pair_loads(
    n: &Vec3,
    l: &BondLoad,
    lever_i: &Vec3,
    lever_j: &Vec3,
) -> (Vec3, Vec3, Vec3) {
    let f = n * l.normal_force + l.shear_force;
    let moment = n * l.twist + l.bending;
    (
        f,
        moment + lever_i.cross(&l.shear_force),
        lever_j.cross(&(-l.shear_force)) - moment,
    )
}

/// Moves the bonds that broke this step into the record, in id order.
pub fn record_breaks(bonds: &mut Bonds, p: &Particles, time: f64) {
    let mut now: Vec<(u32, BrokenBond)> = Vec::new();
    for b in bonds.list.iter_mut() {
        let BondState::BrokeNow(mode) = b.state else {
            continue;
        };
        b.state = BondState::Broken;
        let (i, j) = (b.i as usize, b.j as usize);
        let w = p.radius[i] / (p.radius[i] + p.radius[j]);
        let (mi, mj) = (p.material[i], p.material[j]);
        now.push((
            b.id,
            BrokenBond {
                time,
                id_i: p.id[i],
                id_j: p.id[j],
                position: p.position[i] + (p.position[j] - p.position[i]) * w,
                mode,
                materials: (mi.min(mj), mi.max(mj)),
                cluster: p.cluster[i],
            },
        ));
    }
    now.sort_unstable_by_key(|(id, _)| *id);
    bonds.broken.extend(now.into_iter().map(|(_, r)| r));
}
