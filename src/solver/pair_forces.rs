//! Particle–particle contacts, scattered straight into the particles' force and torque arrays
//! on the strip schedule (deterministic and race-free, see [`crate::neighbors::strips`]).

use crate::boundary::BoundaryContacts;
use crate::model::hertz_mindlin::{hertz_mindlin, ContactState};
use crate::model::rolling::{rolling_torque, RollingState};
use crate::model::InteractionTable;
use crate::neighbors::strips::SharedMut;
use crate::neighbors::PairList;
use crate::particles::{Particles, NO_CLUSTER};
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

impl Kinematics<'_> {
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

/// Adds every pair's contact loads to `force` and `torque`; returns the number of pairs
/// touching and the largest overlap as a fraction of the smaller radius.
pub fn add_pair_loads(
    pairs: &mut PairList,
    p: &mut Particles,
    walls: &BoundaryContacts,
    table: &InteractionTable,
    dt: f64,
) -> (usize, f64) {
    let mut none = NonConservative {
        force: &mut [],
        torque: &mut [],
    };
    let t = scatter::<false>(pairs, p, walls, table, dt, &mut none);
    (t.contacts, t.worst.ratio())
}

/// [`add_pair_loads`], also adding each contact's non-conservative force and torque to `nc`
/// and summing the elastic energy of the overlaps (in the fixed strip order, so the sums are
/// thread-count independent).
pub fn add_pair_loads_tracked(
    pairs: &mut PairList,
    p: &mut Particles,
    walls: &BoundaryContacts,
    table: &InteractionTable,
    dt: f64,
    nc: &mut NonConservative,
) -> (PairTotals, f64) {
    let t = scatter::<true>(pairs, p, walls, table, dt, nc);
    (t, t.worst.ratio())
}

fn scatter<const TRACK: bool>(
    pairs: &mut PairList,
    p: &mut Particles,
    walls: &BoundaryContacts,
    table: &InteractionTable,
    dt: f64,
    nc: &mut NonConservative,
) -> PairTotals {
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
    let force = SharedMut::new(&mut p.force);
    let torque = SharedMut::new(&mut p.torque);
    let owner = &pairs.owner;
    let partner = &pairs.partner;
    let shear = SharedMut::new(&mut pairs.shear);
    let has_roll = !pairs.roll.is_empty();
    let roll = SharedMut::new(&mut pairs.roll);
    let nc_force = SharedMut::new(nc.force);
    let nc_torque = SharedMut::new(nc.torque);
    let one = |k: usize| {
        let (i, j) = (owner[k] as usize, partner[k] as usize);
        // SAFETY: the strip schedule runs pair k once, and never concurrently with another
        // pair that shares particle i or j.
        unsafe {
            let mut no_roll = Vec3::zeros();
            let r = if has_roll { roll.get(k) } else { &mut no_roll };
            match pair_load::<TRACK>(&kin, table, i, j, shear.get(k), r, dt) {
                Some((f, ti, tj, worst, track)) => {
                    *force.get(i) += f;
                    *force.get(j) -= f;
                    *torque.get(i) += ti;
                    *torque.get(j) += tj;
                    if TRACK {
                        *nc_force.get(i) += track.force;
                        *nc_force.get(j) -= track.force;
                        *nc_torque.get(i) += track.torque_i;
                        *nc_torque.get(j) += track.torque_j;
                    }
                    PairTotals {
                        contacts: 1,
                        elastic: track.elastic,
                        worst,
                    }
                }
                None => PairTotals::default(),
            }
        }
    };
    pairs.strips.run_fold(one)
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
