//! Particle–particle contacts, scattered straight into the particles' force and torque arrays
//! on the strip schedule (deterministic and race-free, see [`crate::neighbors::strips`]).

use super::contact_lanes::{runs_on_lanes, ContactBatch};
use crate::bonds::lanes::PairState;
use crate::boundary::BoundaryContacts;
use crate::model::hertz_mindlin::{hertz_mindlin, ContactState};
use crate::model::interaction::PairCoefficients;
use crate::model::rolling::{rolling_torque, RollingState};
use crate::model::InteractionTable;
use crate::neighbors::strips::{PairLoads, SharedMut};
use crate::particles::NO_CLUSTER;
use crate::simd::select;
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
        acc: PairTotals,
    ) -> PairTotals {
        if TRACK {
            self.group_one_by_one::<TRACK>(loads, group, acc)
        } else {
            self.group_on_lanes(loads, group, acc)
        }
    }

    /// [`Self::group`] with the touching pairs' law on SIMD lanes (no energy tracking).
    fn group_on_lanes(&self, loads: &PairLoads, group: &[u32], mut acc: PairTotals) -> PairTotals {
        // Made at the group's first touching pair: many groups have none, early in a run.
        let mut batch: Option<ContactBatch> = None;
        let kin = &self.kin;
        for &k in group {
            let k = k as usize;
            let (i, j) = (self.owner[k] as usize, self.partner[k] as usize);
            // SAFETY: as in `group_one_by_one`; a pair's history is its own.
            unsafe {
                let Some(t) = kin.touching(i, j) else {
                    *self.shear.get(k) = Vec3::zeros();
                    if let Some(roll) = &self.roll {
                        *roll.get(k) = Vec3::zeros();
                    }
                    continue;
                };
                let coeffs = self
                    .table
                    .pair(kin.material[i] as usize, kin.material[j] as usize);
                if !runs_on_lanes(coeffs) {
                    // Its loads go in after the batch's, in the pairs' order.
                    acc = self.scatter(&mut batch, loads, acc);
                    acc = self.group_one_by_one::<false>(loads, &[k as u32], acc);
                    continue;
                }
                let t = t.with_rolling(kin, i, j, coeffs);
                let lanes = batch.get_or_insert_with(ContactBatch::default);
                lanes.gather((k, i, j), &t, coeffs, self.shear.get(k));
                if lanes.is_full() {
                    acc = self.scatter(&mut batch, loads, acc);
                }
            }
        }
        self.scatter(&mut batch, loads, acc)
    }

    /// Runs the batch's law and adds its contacts' loads in order; empties it.
    #[inline(always)]
    fn scatter(
        &self,
        batch: &mut Option<ContactBatch>,
        loads: &PairLoads,
        mut acc: PairTotals,
    ) -> PairTotals {
        let Some(batch) = batch.as_mut().filter(|b| !b.is_empty()) else {
            return acc;
        };
        batch.advance(self.dt);
        for c in batch.drain() {
            let (k, i, j) = c.pair;
            // SAFETY: as in `group_one_by_one`.
            unsafe {
                *self.shear.get(k) = c.shear;
                loads.add((i, j), c.force, c.torque_i, c.torque_j);
            }
            acc = acc
                + PairTotals {
                    contacts: 1,
                    elastic: 0.0,
                    worst: c.worst,
                };
        }
        acc
    }

    /// [`Self::group`] one pair at a time.
    fn group_one_by_one<const TRACK: bool>(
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
pub(crate) struct Tracked {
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
    let Some(t) = p.touching(i, j) else {
        *shear = Vec3::zeros();
        *roll = Vec3::zeros();
        return None;
    };
    let coeffs = table.pair(p.material[i] as usize, p.material[j] as usize);
    let t = t.with_rolling(p, i, j, coeffs);
    Some(touching_load::<TRACK>(
        &t,
        coeffs,
        shear,
        dt,
        |s: &RollingState| rolling_torque(coeffs.rolling, coeffs.rolling_friction, s, roll, dt),
    ))
}

/// What the contact law reads of a pair that touches: from the particles' arrays, or from
/// one lane of a [`super::contact_lanes::ContactBatch`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct TouchingPair {
    /// Centre of j to centre of i, m.
    pub d: Vec3,
    /// |d|², m² (> 0, below (ri + rj)²).
    pub dist2: f64,
    /// Radii of i and j, m.
    pub radius: (f64, f64),
    /// Velocities of i and j, m/s.
    pub velocity: (Vec3, Vec3),
    /// Angular velocities of i and j, rad/s.
    pub omega: (Vec3, Vec3),
    /// Masses of i and j, kg.
    pub mass: (f64, f64),
    /// Moments of inertia of i and j, kg·m².
    pub inertia: (f64, f64),
    /// Rolling contacts sharing the busier particle's spin (1 where the pair has no rolling
    /// friction; see [`RollingState::sharing`]).
    pub sharing: f64,
    /// Whether i or j belongs to a pod.
    pub in_pod: bool,
}

impl Kinematics<'_> {
    /// Pair (i, j) if its spheres overlap, with its rolling terms not yet read.
    #[inline(always)]
    pub(crate) fn touching(&self, i: usize, j: usize) -> Option<TouchingPair> {
        let d = self.position[i] - self.position[j];
        let (ri, rj) = (self.radius[i], self.radius[j]);
        let dist2 = d.norm_squared();
        if !overlaps(dist2, ri + rj) {
            return None;
        }
        Some(TouchingPair {
            d,
            dist2,
            radius: (ri, rj),
            velocity: (self.velocity[i], self.velocity[j]),
            omega: (self.omega[i], self.omega[j]),
            mass: (self.mass[i], self.mass[j]),
            inertia: (self.inertia[i], self.inertia[j]),
            sharing: 1.0,
            in_pod: false,
        })
    }
}

/// Whether spheres whose centres are √`dist2` apart, with radii summing to `r_sum` (m),
/// overlap (coincident centres do not count: their normal is undefined; a NaN distance does,
/// so that it reaches the forces and the step's guards).
#[inline(always)]
fn overlaps(dist2: f64, r_sum: f64) -> bool {
    !(dist2 >= r_sum * r_sum || dist2 == 0.0)
}

impl TouchingPair {
    /// The pair with the terms its rolling law reads, where its coefficients have rolling
    /// friction.
    #[inline(always)]
    pub(crate) fn with_rolling(
        self,
        p: &Kinematics,
        i: usize,
        j: usize,
        coeffs: &PairCoefficients,
    ) -> Self {
        if coeffs.rolling_friction == 0.0 {
            return self;
        }
        TouchingPair {
            sharing: p.rolling_contacts(i).max(p.rolling_contacts(j)).max(1) as f64,
            in_pod: p.cluster[i] != NO_CLUSTER || p.cluster[j] != NO_CLUSTER,
            ..self
        }
    }
}

/// The contact of a touching pair `t`: force on i, torques on i and j, its overlap and
/// (with `TRACK`) its non-conservative loads; `rolling` is its rolling law. Branch-free
/// apart from `rolling`, so that it runs on SIMD lanes.
#[inline(always)]
pub(crate) fn touching_load<const TRACK: bool>(
    t: &TouchingPair,
    coeffs: &PairCoefficients,
    shear: &mut Vec3,
    dt: f64,
    rolling: impl FnOnce(&RollingState) -> (Vec3, Vec3),
) -> (Vec3, Vec3, Vec3, DeepestOverlap, Tracked) {
    let ((ri, rj), (mi, mj)) = (t.radius, t.mass);
    let r_sum = ri + rj;
    let dist = t.dist2.sqrt();
    let n = t.d * (1.0 / dist);
    let overlap = r_sum - dist;
    let arm_i = ri - 0.5 * overlap;
    let arm_j = rj - 0.5 * overlap;
    let lever_i = n * (-arm_i);
    let lever_j = n * arm_j;
    let v_rel =
        (t.velocity.0 + t.omega.0.cross(&lever_i)) - (t.velocity.1 + t.omega.1.cross(&lever_j));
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
    // A law without rolling friction gives no torque (and leaves its spring alone).
    let with_rolling = coeffs.rolling_friction != 0.0;
    let (tri, trj) = rolling(&RollingState {
        normal: n,
        omega_rel: t.omega.0 - t.omega.1,
        normal_force: cf.compressive(),
        normal_stiffness: cf.normal_stiffness,
        lever_i: arm_i,
        lever_j: arm_j,
        r_eff: state.r_eff,
        inertia_i: t.inertia.0,
        inertia_j: t.inertia.1,
        mass_i: mi,
        mass_j: mj,
        sharing: t.sharing,
        in_pod: t.in_pod,
    });
    if TRACK {
        track.torque_i = select(with_rolling, track.torque_i + tri, track.torque_i);
        track.torque_j = select(with_rolling, track.torque_j + trj, track.torque_j);
    }
    ti = select(with_rolling, ti + tri, ti);
    tj = select(with_rolling, tj + trj, tj);
    let worst = DeepestOverlap {
        depth: overlap,
        radius: ri.min(rj),
    };
    (cf.force, ti, tj, worst, track)
}
