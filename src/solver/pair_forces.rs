//! Particle–particle contacts: each pair of the Verlet list is evaluated independently into
//! its own slot, then every particle sums its slots in a fixed order.

use crate::model::hertz_mindlin::{hertz_mindlin, ContactState};
use crate::model::rolling::{rolling_torque, RollingState};
use crate::model::InteractionTable;
use crate::neighbors::PairList;
use crate::particles::Particles;
use crate::Vec3;
use rayon::prelude::*;

/// The loads of one pair: force on i (−force on j), torque on i, torque on j.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairLoad {
    /// Force on i, N.
    pub force: Vec3,
    /// Torque on i, N·m.
    pub torque_i: Vec3,
    /// Torque on j, N·m.
    pub torque_j: Vec3,
}

/// Evaluates every pair into `out` (resized to the list); returns the number touching.
pub fn evaluate_pairs(
    pairs: &mut PairList,
    p: &Particles,
    table: &InteractionTable,
    dt: f64,
    out: &mut Vec<PairLoad>,
) -> usize {
    out.resize(pairs.len(), PairLoad::default());
    let owner = &pairs.owner;
    let partner = &pairs.partner;
    if pairs.roll.is_empty() {
        pairs
            .shear
            .par_iter_mut()
            .zip(out.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .map(|(k, (shear, o))| {
                let mut roll = Vec3::zeros();
                let (i, j) = (owner[k] as usize, partner[k] as usize);
                pair_load(p, table, i, j, shear, &mut roll, dt, o) as usize
            })
            .sum()
    } else {
        pairs
            .shear
            .par_iter_mut()
            .zip(pairs.roll.par_iter_mut())
            .zip(out.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .map(|(k, ((shear, roll), o))| {
                let (i, j) = (owner[k] as usize, partner[k] as usize);
                pair_load(p, table, i, j, shear, roll, dt, o) as usize
            })
            .sum()
    }
}

/// Contact of pair (i, j); resets the history when the spheres do not touch.
#[allow(clippy::too_many_arguments)] // one pair's full state; bundling it would only rename it
#[inline]
fn pair_load(
    p: &Particles,
    table: &InteractionTable,
    i: usize,
    j: usize,
    shear: &mut Vec3,
    roll: &mut Vec3,
    dt: f64,
    out: &mut PairLoad,
) -> bool {
    let d = p.position[i] - p.position[j];
    let (ri, rj) = (p.radius[i], p.radius[j]);
    let r_sum = ri + rj;
    let dist2 = d.norm_squared();
    if dist2 >= r_sum * r_sum || dist2 == 0.0 {
        *shear = Vec3::zeros();
        *roll = Vec3::zeros();
        *out = PairLoad::default();
        return false;
    }
    let coeffs = table.pair(p.material[i] as usize, p.material[j] as usize);
    let dist = dist2.sqrt();
    let n = d / dist;
    let overlap = r_sum - dist;
    let arm_i = ri - 0.5 * overlap;
    let arm_j = rj - 0.5 * overlap;
    let lever_i = n * (-arm_i);
    let lever_j = n * arm_j;
    let v_rel =
        (p.velocity[i] + p.omega[i].cross(&lever_i)) - (p.velocity[j] + p.omega[j].cross(&lever_j));
    let (mi, mj) = (p.mass[i], p.mass[j]);
    let state = ContactState {
        overlap,
        normal: n,
        r_eff: ri * rj / r_sum,
        m_eff: mi * mj / (mi + mj),
        v_rel,
    };
    let cf = hertz_mindlin(coeffs, &state, shear, dt);
    let roll_state = RollingState {
        normal: n,
        omega_rel: p.omega[i] - p.omega[j],
        normal_force: cf.normal_force.abs(),
        normal_stiffness: cf.normal_stiffness,
        lever_i: arm_i,
        lever_j: arm_j,
        r_eff: state.r_eff,
        inertia_i: p.inertia[i],
        inertia_j: p.inertia[j],
        mass_i: mi,
        mass_j: mj,
    };
    let (tri, trj) = rolling_torque(
        coeffs.rolling,
        coeffs.rolling_friction,
        &roll_state,
        roll,
        dt,
    );
    *out = PairLoad {
        force: cf.force,
        torque_i: lever_i.cross(&cf.force) + tri,
        torque_j: lever_j.cross(&(-cf.force)) + trj,
    };
    true
}

/// Adds the pair loads to each particle's force and torque, in row order then transposed
/// order, so the sums do not depend on the thread count.
pub fn gather_pairs(pairs: &PairList, out: &[PairLoad], force: &mut [Vec3], torque: &mut [Vec3]) {
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .enumerate()
        .with_min_len(512)
        .for_each(|(i, (f, t))| {
            for k in pairs.row(i) {
                *f += out[k].force;
                *t += out[k].torque_i;
            }
            for &k in &pairs.rev_pairs[pairs.rev_row(i)] {
                let o = &out[k as usize];
                *f -= o.force;
                *t += o.torque_j;
            }
        });
}
