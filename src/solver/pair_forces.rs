//! Particle–particle contacts, scattered straight into the particles' force and torque arrays
//! on the strip schedule (deterministic and race-free, see [`crate::neighbors::strips`]).

use crate::bonds::lanes::PairState;
use crate::boundary::BoundaryContacts;
use crate::model::hertz_mindlin::{hertz_mindlin, ContactState};
use crate::model::rolling::{rolling_torque, RollingState};
use crate::model::InteractionTable;
use crate::neighbors::strips::{PairLoads, SharedMut};
use crate::particles::NO_CLUSTER;
use crate::Vec3;

/// Read-only particle state the contact law needs.
pub struct Kinematics<'a> {
    /// Centres, m.
    pub position: &'a [Vec3],
    /// Velocities, m/s.
    pub velocity: &'a [Vec3],
    /// Angular velocities, rad/s.
    pub omega: &'a [Vec3],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Masses, kg.
    pub mass: &'a [f64],
    /// Moments of inertia, kg·m².
    pub inertia: &'a [f64],
    /// Material indices.
    pub material: &'a [u16],
    /// Pod (cluster) indices.
    pub cluster: &'a [u32],
    /// Number of pairs each particle is in.
    pub pair_degree: &'a [u32],
    /// This step's boundary contacts.
    pub walls: &'a BoundaryContacts,
}

impl<'a> Kinematics<'a> {
    /// The part of the state a bond reads.
    pub fn bond_state(&self) -> PairState<'a> {
        PairState {
            position: self.position,
            velocity: self.velocity,
            omega: self.omega,
            radius: self.radius,
        }
    }

    /// Rolling contacts that may act on particle `i` this step: its pairs and its boundary
    /// contacts.
    #[inline]
    fn rolling_contacts(&self, i: usize) -> usize {
        self.pair_degree.get(i).copied().unwrap_or(0) as usize + self.walls.count_of(i)
    }
}

/// What the pair pass adds up, folded per strip and then in strip order (so the totals do
/// not depend on the number of threads).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairTotals {
    /// Pairs touching.
    pub contacts: usize,
    /// Elastic energy of the pairs' normal overlaps, J (energy tracking only).
    pub elastic: f64,
    /// The overlap that is the largest fraction of its pair's smaller radius.
    pub worst: DeepestOverlap,
}

/// An overlap and the smaller radius of its pair, m: compared as the ratio depth / radius
/// without dividing (a division per contact is dear in the hot loop).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DeepestOverlap {
    /// Overlap, m.
    pub depth: f64,
    /// Smaller radius of the pair, m (0: no contact seen).
    pub radius: f64,
}

impl DeepestOverlap {
    /// depth / radius (0 when no contact was seen).
    pub fn ratio(&self) -> f64 {
        if self.radius > 0.0 {
            self.depth / self.radius
        } else {
            0.0
        }
    }

    /// The deeper of two, relative to their radii.
    #[inline]
    fn deeper(self, o: DeepestOverlap) -> DeepestOverlap {
        if self.radius == 0.0 || o.depth * self.radius > self.depth * o.radius {
            o
        } else {
            self
        }
    }
}

impl std::ops::Add for PairTotals {
    type Output = PairTotals;
    fn add(self, o: PairTotals) -> PairTotals {
        PairTotals {
            contacts: self.contacts + o.contacts,
            elastic: self.elastic + o.elastic,
            worst: self.worst.deeper(o.worst),
        }
    }
}

/// Per-particle sums of the non-conservative contact loads (energy tracking): force, and
/// torque about the centre (levers and rolling), N and N·m.
pub struct NonConservative<'a> {
    /// Force on each particle.
    pub force: &'a mut [Vec3],
    /// Torque on each particle.
    pub torque: &'a mut [Vec3],
}

/// One step's pair contacts, run a strip group at a time (alone, or beside the bonds in one
/// pass of the strips, [`crate::solver::step_loads`]).
pub struct PairPass<'a> {
    kin: Kinematics<'a>,
    table: &'a InteractionTable,
    dt: f64,
    owner: &'a [u32],
    partner: &'a [u32],
    shear: SharedMut<'a, Vec3>,
    roll: Option<SharedMut<'a, Vec3>>,
    nc: PairLoads<'a>,
}

impl<'a> PairPass<'a> {
    /// The pass over the pairs `owner[k]`–`partner[k]` with their histories `shear` and
    /// `roll` (empty when no interaction keeps one), the particles' state `kin`, steps of `dt`
    /// (s); with energy tracking, each contact's non-conservative force and torque also go to
    /// `nc` (empty slices otherwise).
    pub fn new(
        (owner, partner): (&'a [u32], &'a [u32]),
        (shear, roll): (&'a mut [Vec3], &'a mut [Vec3]),
        kin: Kinematics<'a>,
        table: &'a InteractionTable,
        dt: f64,
        nc: &'a mut NonConservative,
    ) -> Self {
        PairPass {
            kin,
            table,
            dt,
            owner,
            partner,
            shear: SharedMut::new(shear),
            roll: (!roll.is_empty()).then(|| SharedMut::new(roll)),
            nc: PairLoads::new(nc.force, nc.torque),
        }
    }

    /// Runs the pairs of one strip group in order, adding their loads to `loads`
    /// and their totals to `acc`.
    pub fn group<const TRACK: bool>(
        &self,
        loads: &PairLoads,
        group: &[u32],
        mut acc: PairTotals,
    ) -> PairTotals {
        for &k in group {
            let k = k as usize;
            let (i, j) = (self.owner[k] as usize, self.partner[k] as usize);
            // SAFETY: the strip schedule runs pair k once, and never concurrently with
            // another pair (or bond) that shares particle i or j.
            unsafe {
                let mut no_roll = Vec3::zeros();
                let r = match &self.roll {
                    Some(roll) => roll.get(k),
                    None => &mut no_roll,
                };
                let kin = &self.kin;
                let Some((f, ti, tj, worst, track)) =
                    pair_load::<TRACK>(kin, self.table, i, j, self.shear.get(k), r, self.dt)
                else {
                    continue;
                };
                loads.add((i, j), f, ti, tj);
                if TRACK {
                    let Tracked {
                        force,
                        torque_i,
                        torque_j,
                        ..
                    } = track;
                    self.nc.add((i, j), force, torque_i, torque_j);
                }
                acc = acc
                    + PairTotals {
                        contacts: 1,
                        elastic: track.elastic,
                        worst,
                    };
            }
        }
        acc
    }
}

/// The non-conservative loads and stored energy of one contact (energy tracking).
#[derive(Clone, Copy, Debug, Default)]
struct Tracked {
    force: Vec3,
    torque_i: Vec3,
    torque_j: Vec3,
    elastic: f64,
}

/// Contact of pair (i, j): force on i, torque on i, torque on j, overlap and min radius and
/// (with `TRACK`) its non-conservative loads. Resets the history and returns `None` when the
/// spheres do not touch.
#[inline]
fn pair_load<const TRACK: bool>(
    p: &Kinematics,
    table: &InteractionTable,
    i: usize,
    j: usize,
    shear: &mut Vec3,
    roll: &mut Vec3,
    dt: f64,
) -> Option<(Vec3, Vec3, Vec3, DeepestOverlap, Tracked)> {
    let d = p.position[i] - p.position[j];
    let (ri, rj) = (p.radius[i], p.radius[j]);
    let r_sum = ri + rj;
    let dist2 = d.norm_squared();
    if dist2 >= r_sum * r_sum || dist2 == 0.0 {
        *shear = Vec3::zeros();
        *roll = Vec3::zeros();
        return None;
    }
    let coeffs = table.pair(p.material[i] as usize, p.material[j] as usize);
    let dist = dist2.sqrt();
    let n = d * (1.0 / dist);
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
    let mut track = Tracked::default();
    if TRACK {
        let f = cf.non_conservative(&n);
        track = Tracked {
            force: f,
            torque_i: lever_i.cross(&f),
            torque_j: lever_j.cross(&(-f)),
            elastic: cf.normal_energy(overlap),
        };
    }
    let mut ti = lever_i.cross(&cf.force);
    let mut tj = lever_j.cross(&(-cf.force));
    if coeffs.rolling_friction != 0.0 {
        let roll_state = RollingState {
            normal: n,
            omega_rel: p.omega[i] - p.omega[j],
            normal_force: cf.compressive(),
            normal_stiffness: cf.normal_stiffness,
            lever_i: arm_i,
            lever_j: arm_j,
            r_eff: state.r_eff,
            inertia_i: p.inertia[i],
            inertia_j: p.inertia[j],
            mass_i: mi,
            mass_j: mj,
            sharing: p.rolling_contacts(i).max(p.rolling_contacts(j)).max(1) as f64,
            in_pod: p.cluster[i] != NO_CLUSTER || p.cluster[j] != NO_CLUSTER,
        };
        let (tri, trj) = rolling_torque(
            coeffs.rolling,
            coeffs.rolling_friction,
            &roll_state,
            roll,
            dt,
        );
        if TRACK {
            track.torque_i += tri;
            track.torque_j += trj;
        }
        ti += tri;
        tj += trj;
    }
    let worst = DeepestOverlap {
        depth: overlap,
        radius: ri.min(rj),
    };
    Some((cf.force, ti, tj, worst, track))
}
