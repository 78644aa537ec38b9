//! The bond pass of one step: every intact bond advances its loads, checks its strength,
//! and scatters its force and moments into the particles (strip schedule: deterministic and
//! race-free). A bond that breaks applies no load from that step on and is recorded.

use super::{Bond, BondState, Bonds, BrokenBond};
use crate::model::bond_law::BondKinematics;
use crate::neighbors::strips::SharedMut;
use crate::particles::Particles;

/// Advances every bond by `dt`; adds bond loads to the particles' force and torque; records
/// the bonds that broke at `time`. Returns how many broke.
pub fn add_bond_loads(bonds: &mut Bonds, p: &mut Particles, dt: f64, time: f64) -> usize {
    if bonds.list.is_empty() {
        return 0;
    }
    let (pos, vel, omega, radius) = (&p.position, &p.velocity, &p.omega, &p.radius);
    let force = SharedMut::new(&mut p.force);
    let torque = SharedMut::new(&mut p.torque);
    let sections = &bonds.sections;
    let list = SharedMut::new(&mut bonds.list);
    let newly = bonds.strips.run(|k| {
        // SAFETY: the strip schedule runs bond k once, never concurrently with another bond
        // that shares one of its particles.
        unsafe {
            let b: &mut Bond = list.get(k);
            if b.state != BondState::Intact {
                return 0;
            }
            let (i, j) = (b.i as usize, b.j as usize);
            let d = pos[i] - pos[j];
            let len = d.norm();
            let n = d * (1.0 / len);
            let arm_i = len * radius[i] / (radius[i] + radius[j]);
            let lever_i = n * (-arm_i);
            let lever_j = n * (len - arm_i);
            let kin = BondKinematics {
                normal: n,
                v_rel: (vel[i] + omega[i].cross(&lever_i)) - (vel[j] + omega[j].cross(&lever_j)),
                omega_rel: omega[i] - omega[j],
                omega_mean: (omega[i] + omega[j]) * 0.5,
            };
            let section = &sections[b.section as usize];
            b.load.advance(section, &kin, dt);
            if let Some(mode) = b.load.failure(section) {
                b.state = BondState::BrokeNow(mode);
                return 1;
            }
            let l = &b.load;
            let f = n * l.normal_force + l.shear_force;
            let moment = n * l.twist + l.bending;
            *force.get(i) += f;
            *force.get(j) -= f;
            *torque.get(i) += moment + lever_i.cross(&l.shear_force);
            *torque.get(j) += lever_j.cross(&(-l.shear_force)) - moment;
            0
        }
    });
    if newly > 0 {
        record_breaks(bonds, p, time);
    }
    newly
}

/// Moves the bonds that broke this step into the record, in id order.
fn record_breaks(bonds: &mut Bonds, p: &Particles, time: f64) {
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
