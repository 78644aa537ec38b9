//! The pair contact law on [`LANES`] touching pairs at a time: each pair's state gathered
//! into arrays by component, one SIMD lane per pair, so that each instruction advances
//! several contacts (the law's square roots and divisions, which dominate it, then go eight
//! at a time). Every lane runs [`touching_load`], the law the pairs run one by one, so a
//! contact gets the same bits on a lane as alone; the loads are then added in the pairs'
//! order, so every particle's sums are the same bits too.
//!
//! Type A rolling friction (or none) runs on the lanes; a pair with the type C spring, whose
//! law branches, runs alone in its place in the order.

use super::pair_forces::{touching_load, DeepestOverlap, TouchingPair};
use crate::model::interaction::PairCoefficients;
use crate::model::rolling::{constant_torque, RollingModel};
use crate::simd::{Lane, Lanes3, PairLanes, LANES};
use crate::Vec3;

/// Whether pairs with coefficients `c` run on the lanes (all but type C rolling).
#[inline]
pub fn runs_on_lanes(c: &PairCoefficients) -> bool {
    c.rolling_friction == 0.0 || !c.rolling.has_history()
}

/// The contact coefficients the law reads, per lane.
#[derive(Default)]
struct CoefficientLanes {
    e_star: Lane,
    g_star: Lane,
    beta: Lane,
    friction: Lane,
    rolling_friction: Lane,
}

/// What one batch of touching pairs reads and what it gives back.
#[derive(Default)]
pub struct ContactBatch {
    /// Lanes in use.
    len: usize,
    /// Each lane's pair index and particles.
    pair: [(usize, usize, usize); LANES],
    /// The two spheres' offset, radii and motions.
    motion: PairLanes,
    dist2: Lane,
    mass_i: Lane,
    mass_j: Lane,
    inertia_i: Lane,
    inertia_j: Lane,
    sharing: Lane,
    in_pod: [bool; LANES],
    capped: [bool; LANES],
    coeffs: CoefficientLanes,
    /// Tangential springs: stored on gathering, advanced by [`Self::advance`].
    shear: Lanes3,
    /// Force on i (j gets its opposite), N; torques on i and on j, N·m.
    force: Lanes3,
    torque_i: Lanes3,
    torque_j: Lanes3,
    /// Overlap and smaller radius, m.
    overlap: Lane,
    min_radius: Lane,
}

impl ContactBatch {
    /// Whether every lane is in use.
    #[inline(always)]
    pub fn is_full(&self) -> bool {
        self.len == LANES
    }

    /// Whether no lane is in use.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Loads pair `k` of particles (i, j), touching as `t`, with coefficients `c` and
    /// tangential spring `shear`, into the next lane.
    #[inline(always)]
    pub fn gather(
        &mut self,
        (k, i, j): (usize, usize, usize),
        t: &TouchingPair,
        c: &PairCoefficients,
        shear: &Vec3,
    ) {
        let l = self.len;
        self.pair[l] = (k, i, j);
        let (v, w) = (&t.velocity, &t.omega);
        self.motion
            .set(l, &t.d, t.radius, (&v.0, &v.1), (&w.0, &w.1));
        self.dist2[l] = t.dist2;
        (self.mass_i[l], self.mass_j[l]) = t.mass;
        (self.inertia_i[l], self.inertia_j[l]) = t.inertia;
        self.sharing[l] = t.sharing;
        self.in_pod[l] = t.in_pod;
        self.capped[l] = c.rolling.caps(t.in_pod);
        let cl = &mut self.coeffs;
        (cl.e_star[l], cl.g_star[l], cl.beta[l]) = (c.e_star, c.g_star, c.beta);
        (cl.friction[l], cl.rolling_friction[l]) = (c.friction, c.rolling_friction);
        self.shear.set(l, shear);
        self.len += 1;
    }

    /// Runs the law on every lane over a step of `dt` (s); lanes past the batch's pairs get
    /// a copy of lane 0 first, whose results are not used.
    #[inline(always)]
    pub fn advance(&mut self, dt: f64) {
        for l in self.len..LANES {
            self.copy_lane(0, l);
        }
        for l in 0..LANES {
            let t = TouchingPair {
                d: self.motion.d.get(l),
                dist2: self.dist2[l],
                radius: self.motion.radius(l),
                velocity: self.motion.velocity(l),
                omega: self.motion.omega(l),
                mass: (self.mass_i[l], self.mass_j[l]),
                inertia: (self.inertia_i[l], self.inertia_j[l]),
                sharing: self.sharing[l],
                in_pod: self.in_pod[l],
            };
            let cl = &self.coeffs;
            let c = PairCoefficients {
                e_star: cl.e_star[l],
                g_star: cl.g_star[l],
                beta: cl.beta[l],
                friction: cl.friction[l],
                rolling_friction: cl.rolling_friction[l],
                rolling: RollingModel::ConstantTorque,
                defined: true,
            };
            let (mu_r, capped) = (c.rolling_friction, self.capped[l]);
            let mut shear = self.shear.get(l);
            let (f, ti, tj, worst, _) = touching_load::<false>(&t, &c, &mut shear, dt, |s| {
                constant_torque(mu_r, capped, s, dt)
            });
            self.shear.set(l, &shear);
            self.force.set(l, &f);
            self.torque_i.set(l, &ti);
            self.torque_j.set(l, &tj);
            (self.overlap[l], self.min_radius[l]) = (worst.depth, worst.radius);
        }
    }

    /// Lane `from`'s inputs copied into lane `to`.
    fn copy_lane(&mut self, from: usize, to: usize) {
        self.motion.copy_lane(from, to);
        self.shear.set(to, &self.shear.get(from));
        let cl = &mut self.coeffs;
        for a in [
            &mut self.dist2,
            &mut self.mass_i,
            &mut self.mass_j,
            &mut self.inertia_i,
            &mut self.inertia_j,
            &mut self.sharing,
            &mut cl.e_star,
            &mut cl.g_star,
            &mut cl.beta,
            &mut cl.friction,
            &mut cl.rolling_friction,
        ] {
            a[to] = a[from];
        }
        self.in_pod[to] = self.in_pod[from];
        self.capped[to] = self.capped[from];
    }

    /// The batch's contacts in order; the batch is emptied.
    #[inline(always)]
    pub fn drain(&mut self) -> impl Iterator<Item = LaneContact> + '_ {
        let len = std::mem::take(&mut self.len);
        (0..len).map(move |l| LaneContact {
            pair: self.pair[l],
            shear: self.shear.get(l),
            force: self.force.get(l),
            torque_i: self.torque_i.get(l),
            torque_j: self.torque_j.get(l),
            worst: DeepestOverlap {
                depth: self.overlap[l],
                radius: self.min_radius[l],
            },
        })
    }
}

/// One lane's contact after [`ContactBatch::advance`].
pub struct LaneContact {
    /// Pair index and its particles i and j.
    pub pair: (usize, usize, usize),
    /// The advanced tangential spring, m.
    pub shear: Vec3,
    /// Force on i, N.
    pub force: Vec3,
    /// Torque on i, N·m.
    pub torque_i: Vec3,
    /// Torque on j, N·m.
    pub torque_j: Vec3,
    /// Overlap and the pair's smaller radius.
    pub worst: DeepestOverlap,
}
