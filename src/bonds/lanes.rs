//! The bond law on [`LANES`] bonds at a time: their kinematics, loads and sections gathered
//! into arrays by component, one SIMD lane per bond, so that each instruction advances
//! several bonds. Every lane does the arithmetic of [`super::pass::bond_step`] in the same
//! order, so a bond gets the same bits on a lane as alone.

use super::pass::{pair_kinematics, pair_loads};
use super::Bond;
use crate::model::bond_law::{series_sin_cos, BondLoad, BondSection, SERIES_LIMIT};
pub use crate::simd::LANES;
use crate::simd::{Lane, Lanes3, PairLanes};
use crate::Vec3;

/// The particles' state a bond reads.
pub struct PairState<'a> {
    /// Positions, m.
    pub position: &'a [Vec3],
    /// Velocities, m/s.
    pub velocity: &'a [Vec3],
    /// Angular velocities, rad/s.
    pub omega: &'a [Vec3],
    /// Radii, m.
    pub radius: &'a [f64],
}

/// A bond's stored loads per lane, by component.
#[derive(Default)]
struct LoadLanes {
    normal_force: Lane,
    shear_force: Lanes3,
    twist: Lane,
    bending: Lanes3,
    normal: Lanes3,
}

impl LoadLanes {
    #[inline(always)]
    fn get(&self, l: usize) -> BondLoad {
        BondLoad {
            normal_force: self.normal_force[l],
            shear_force: self.shear_force.get(l),
            twist: self.twist[l],
            bending: self.bending.get(l),
            normal: self.normal.get(l),
        }
    }

    #[inline(always)]
    fn set(&mut self, l: usize, load: &BondLoad) {
        self.normal_force[l] = load.normal_force;
        self.shear_force.set(l, &load.shear_force);
        self.twist[l] = load.twist;
        self.bending.set(l, &load.bending);
        self.normal.set(l, &load.normal);
    }
}

/// The section values the law reads, per lane.
#[derive(Default)]
struct SectionLanes {
    kn_a: Lane,
    kt_a: Lane,
    kt_j: Lane,
    kn_i: Lane,
    sigma_c: Lane,
    tau_c: Lane,
    inv_area: Lane,
    radius_over_i: Lane,
}

impl SectionLanes {
    /// Lane `l`'s section (its radius, which the law does not read, as 0).
    #[inline(always)]
    fn get(&self, l: usize) -> BondSection {
        BondSection {
            radius: 0.0,
            kn_a: self.kn_a[l],
            kt_a: self.kt_a[l],
            kt_j: self.kt_j[l],
            kn_i: self.kn_i[l],
            sigma_c: self.sigma_c[l],
            tau_c: self.tau_c[l],
            inv_area: self.inv_area[l],
            radius_over_i: self.radius_over_i[l],
        }
    }

    #[inline(always)]
    fn set(&mut self, l: usize, sec: &BondSection) {
        self.kn_a[l] = sec.kn_a;
        self.kt_a[l] = sec.kt_a;
        self.kt_j[l] = sec.kt_j;
        self.kn_i[l] = sec.kn_i;
        self.sigma_c[l] = sec.sigma_c;
        self.tau_c[l] = sec.tau_c;
        self.inv_area[l] = sec.inv_area;
        self.radius_over_i[l] = sec.radius_over_i;
    }
}

/// What one batch of bonds reads and what it gives back.
#[derive(Default)]
pub struct BondBatch {
    /// The two spheres' offset, radii and motions.
    pair: PairLanes,
    load: LoadLanes,
    section: SectionLanes,
    /// The advanced loads.
    next: LoadLanes,
    /// Force on i (j gets its opposite), N.
    force: Lanes3,
    /// Torques on i and on j, N·m.
    torque_i: Lanes3,
    torque_j: Lanes3,
    /// Lanes whose result stands: spin within the series and surely below the strengths.
    /// The others are redone one by one, with the library's sine and the exact failure test.
    pub settled: [bool; LANES],
}

impl BondBatch {
    /// Loads bond `b` (with section `sec`) into lane `l`.
    #[inline(always)]
    pub fn gather(&mut self, l: usize, b: &Bond, sec: &BondSection, p: &PairState) {
        let (i, j) = (b.i as usize, b.j as usize);
        self.pair.set(
            l,
            &(p.position[i] - p.position[j]),
            (p.radius[i], p.radius[j]),
            (&p.velocity[i], &p.velocity[j]),
            (&p.omega[i], &p.omega[j]),
        );
        self.load.set(l, &b.load);
        self.section.set(l, sec);
    }

    /// Fills lanes `from..` with copies of lane 0 (a short last batch; their results are
    /// not used).
    pub fn pad(&mut self, from: usize) {
        for l in from..LANES {
            self.pair.copy_lane(0, l);
            self.load.set(l, &self.load.get(0));
            self.section.set(l, &self.section.get(0));
        }
    }

    /// Advances every lane by `dt` (s).
    #[inline(always)]
    pub fn advance(&mut self, dt: f64) {
        for l in 0..LANES {
            let (kin, lever_i, lever_j) = pair_kinematics(
                self.pair.d.get(l),
                self.pair.radius(l).0,
                self.pair.radius(l).1,
                self.pair.velocity(l),
                self.pair.omega(l),
            );
            let (sec, load) = (self.section.get(l), self.load.get(l));
            let (next, spin) = load.advanced(&sec, &kin, dt, series_sin_cos);
            self.settled[l] = (spin.abs() < SERIES_LIMIT) & next.surely_intact(&sec);
            let (f, ti, tj) = pair_loads(&kin.normal, &next, &lever_i, &lever_j);
            self.force.set(l, &f);
            self.torque_i.set(l, &ti);
            self.torque_j.set(l, &tj);
            self.next.set(l, &next);
        }
    }

    /// Lane `l`'s advanced loads, and the force on i and the torques on i and j.
    #[inline(always)]
    pub fn result(&self, l: usize) -> (BondLoad, Vec3, Vec3, Vec3) {
        let torques = (self.torque_i.get(l), self.torque_j.get(l));
        (self.next.get(l), self.force.get(l), torques.0, torques.1)
    }
}
