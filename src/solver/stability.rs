//! The step check: the critical time step of the state as it is now, over every stiff mode
//! the model has (docs/physics.md, "The step check").
//!
//! Each element — a bond, a Hertz–Mindlin pair contact, a sphere–mesh contact — adds its
//! stiffness to the 6 × 6 block (translation, rotation) of each particle it touches, at the
//! lever of its contact point (along the normal), so that shear springs couple translation and rotation as they
//! do in the solver. The mass-normalised block M^-½ K M^-½ of particle i bounds its highest
//! frequency from above (its largest absolute row sum, Gershgorin); a partner that moves
//! doubles the stiffness it sees in the worst case (two equal spheres in antiphase), so pair
//! elements count twice and boundary elements once. Velocity Verlet is stable for
//! Δt < (2/ω)(√(1+ζ²) − ζ), ζ the largest contact damping ratio. For one element between two
//! equal spheres the bound is exact; for many it is the usual conservative estimate.

use super::Simulation;
use crate::neighbors::strips::SharedMut;
use crate::Vec3;
use nalgebra::{Matrix3, Matrix6};
use rayon::prelude::*;

/// The stiff modes of the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StiffMode {
    /// Bond normal spring kn·A.
    BondNormal,
    /// Bond shear spring kt·A at the contact point (couples translation and rotation).
    BondShear,
    /// Bond twist spring kt·J.
    BondTwist,
    /// Bond bending spring kn·I.
    BondBending,
    /// Hertz normal stiffness 2E*√(R*δ) of a pair contact at its overlap.
    ContactNormal,
    /// Mindlin tangential stiffness 8G*√(R*δ) of a pair contact at its overlap.
    ContactTangential,
    /// Hertz normal stiffness of a sphere–boundary (mesh or wall) contact.
    BoundaryNormal,
    /// Mindlin tangential stiffness of a sphere–boundary contact.
    BoundaryTangential,
}

impl StiffMode {
    /// Every mode.
    pub const ALL: [StiffMode; 8] = [
        StiffMode::BondNormal,
        StiffMode::BondShear,
        StiffMode::BondTwist,
        StiffMode::BondBending,
        StiffMode::ContactNormal,
        StiffMode::ContactTangential,
        StiffMode::BoundaryNormal,
        StiffMode::BoundaryTangential,
    ];

    /// Name in messages and reports.
    pub fn name(&self) -> &'static str {
        match self {
            StiffMode::BondNormal => "bond normal",
            StiffMode::BondShear => "bond shear",
            StiffMode::BondTwist => "bond twist",
            StiffMode::BondBending => "bond bending",
            StiffMode::ContactNormal => "contact normal (Hertz)",
            StiffMode::ContactTangential => "contact tangential (Mindlin)",
            StiffMode::BoundaryNormal => "boundary contact normal",
            StiffMode::BoundaryTangential => "boundary contact tangential",
        }
    }
}

/// The critical step of the current state and where it is set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalStep {
    /// Largest stable step, s.
    pub step: f64,
    /// The particle with the highest frequency.
    pub particle: usize,
}

/// Which modes a pass sums.
#[derive(Clone, Copy)]
struct Modes(Option<StiffMode>);

impl Modes {
    fn wants(&self, mode: StiffMode) -> bool {
        self.0.is_none_or(|m| m == mode)
    }
}

/// Adds a normal spring of stiffness `s` (N/m) along the unit normal `n` to the block `k`,
/// counted `weight` times. Its lever lies along `n`, so it does not turn the particle.
fn normal_spring(k: &mut Matrix6<f64>, nn: &Matrix3<f64>, s: f64, weight: f64) {
    add_block(k, 0, 0, &(nn * (s * weight)));
}

/// Adds a tangential spring of stiffness `s` (N/m) in the plane normal to `n`, acting at the
/// lever a = `arm` n (m, contact point − centre), to the block `k`, counted `weight` times.
/// With u = dx − [a]× dθ, K = BᵀSB for S = s(I − nnᵀ): translation s(I − nnᵀ), coupling
/// −s·arm·[n]×, rotation s·arm²(I − nnᵀ).
fn tangential_spring(k: &mut Matrix6<f64>, n: &Vec3, tp: &Matrix3<f64>, arm: f64, s: f64, w: f64) {
    let sw = s * w;
    let tr = n.cross_matrix() * (-sw * arm);
    add_block(k, 0, 0, &(tp * sw));
    add_block(k, 0, 3, &tr);
    add_block(k, 3, 0, &tr.transpose());
    add_block(k, 3, 3, &(tp * (sw * arm * arm)));
}

/// Adds a rotational spring `r` (N·m/rad) to the block `k`, counted `weight` times.
fn rotational(k: &mut Matrix6<f64>, r: &Matrix3<f64>, weight: f64) {
    add_block(k, 3, 3, &(r * weight));
}

fn add_block(k: &mut Matrix6<f64>, row: usize, col: usize, b: &Matrix3<f64>) {
    let mut view = k.fixed_view_mut::<3, 3>(row, col);
    view += b;
}

/// n nᵀ and I − n nᵀ for a unit normal.
fn projectors(n: &Vec3) -> (Matrix3<f64>, Matrix3<f64>) {
    let nn = n * n.transpose();
    (nn, Matrix3::identity() - nn)
}

/// The critical step of `sim` as it is now over every mode (`only: None`) or one mode, or
/// `None` when nothing is stiff (no bonds, no contacts).
pub fn critical_step(sim: &Simulation, only: Option<StiffMode>) -> Option<CriticalStep> {
    let p = &sim.particles;
    let n = p.len();
    let modes = Modes(only);
    let mut blocks = vec![Matrix6::zeros(); n];
    add_bonds(sim, &mut blocks, modes);
    let zeta_pairs = add_pairs(sim, &mut blocks, modes);
    let zeta_walls = add_boundary(sim, &mut blocks, modes);
    let zeta = zeta_pairs.max(zeta_walls);
    let worst = blocks
        .par_iter()
        .enumerate()
        .with_min_len(1024)
        .map(|(i, k)| (row_sum_bound(k, p.mass[i], p.inertia[i], p.fixity[i]), i))
        .filter(|&(lambda, _)| lambda > 0.0)
        .reduce_with(|a, b| {
            if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
                b
            } else {
                a
            }
        });
    let damping = (1.0 + zeta * zeta).sqrt() - zeta;
    worst.map(|(lambda, i)| CriticalStep {
        step: 2.0 / lambda.sqrt() * damping,
        particle: i,
    })
}

/// The tightest mode now: the critical step of each mode alone, tightest first.
pub fn modes_by_tightness(sim: &Simulation) -> Vec<(StiffMode, CriticalStep)> {
    let mut all: Vec<(StiffMode, CriticalStep)> = StiffMode::ALL
        .iter()
        .filter_map(|&m| critical_step(sim, Some(m)).map(|c| (m, c)))
        .collect();
    all.sort_by(|a, b| a.1.step.total_cmp(&b.1.step));
    all
}

/// Refuses the step `sim.dt` when it is above the critical step of the state as it is (its
/// forces evaluated first, so that its contacts count): the message names the particle and
/// each mode's own limit, tightest first.
pub fn check_step(sim: &mut Simulation) -> Result<(), String> {
    sim.step_forces_only();
    let Some(critical) = critical_step(sim, None) else {
        return Ok(());
    };
    if sim.dt <= critical.step {
        return Ok(());
    }
    let named = modes_by_tightness(sim)
        .iter()
        .map(|(m, c)| format!("{} {:.4e} s", m.name(), c.step))
        .collect::<Vec<_>>()
        .join(", ");
    Err(format!(
        "time step {:.4e} s exceeds the critical step {:.4e} s of the state (at particle {}; \
         each mode alone: {named})",
        sim.dt, critical.step, critical.particle
    ))
}

/// Largest absolute row sum of M^-½ K M^-½, 1/s²; prescribed motions have no rows.
fn row_sum_bound(k: &Matrix6<f64>, m: f64, inertia: f64, fix: crate::particles::Fixity) -> f64 {
    let scale = |r: usize| {
        if r < 3 {
            if fix.translation {
                0.0
            } else {
                1.0 / m.sqrt()
            }
        } else if fix.rotation {
            0.0
        } else {
            1.0 / inertia.sqrt()
        }
    };
    let s: [f64; 6] = std::array::from_fn(scale);
    (0..6)
        .map(|r| (0..6).map(|c| (k[(r, c)] * s[r] * s[c]).abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Adds every intact bond's springs, on the bonds' strip schedule (no two concurrent bonds
/// share a particle, and each particle sums its bonds in a fixed order).
fn add_bonds(sim: &Simulation, blocks: &mut [Matrix6<f64>], modes: Modes) {
    let p = &sim.particles;
    let list = &sim.bonds.list;
    let shared = SharedMut::new(blocks);
    let one = |k: usize| {
        let bond = &list[k];
        if !bond.is_intact() {
            return 0;
        }
        let (i, j) = (bond.i as usize, bond.j as usize);
        let d = p.position[i] - p.position[j];
        let len = d.norm();
        if len <= 0.0 {
            return 0;
        }
        let n = d / len;
        let (nn, tp) = projectors(&n);
        let arm_i = len * p.radius[i] / (p.radius[i] + p.radius[j]);
        let sec = sim.bonds.section(bond);
        for (q, arm) in [(i, -arm_i), (j, len - arm_i)] {
            // SAFETY: the schedule never runs two bonds of one particle at once.
            let k = unsafe { shared.get(q) };
            if modes.wants(StiffMode::BondNormal) {
                normal_spring(k, &nn, sec.kn_a, 2.0);
            }
            if modes.wants(StiffMode::BondShear) {
                tangential_spring(k, &n, &tp, arm, sec.kt_a, 2.0);
            }
            if modes.wants(StiffMode::BondTwist) {
                rotational(k, &(nn * sec.kt_j), 2.0);
            }
            if modes.wants(StiffMode::BondBending) {
                rotational(k, &(tp * sec.kn_i), 2.0);
            }
        }
        0
    };
    if sim.bonds.strips.len() == list.len() {
        sim.bonds.strips.run(one);
    } else {
        (0..list.len()).for_each(|k| {
            one(k);
        });
    }
}

/// Adds every touching pair's Hertz and Mindlin springs at its overlap, on the pairs' strip
/// schedule; returns the largest damping ratio met.
fn add_pairs(sim: &Simulation, blocks: &mut [Matrix6<f64>], modes: Modes) -> f64 {
    let p = &sim.particles;
    let pairs = sim.pair_list();
    let shared = SharedMut::new(blocks);
    let one = |k: usize| -> Zeta {
        let (i, j) = (pairs.owner[k] as usize, pairs.partner[k] as usize);
        let d = p.position[i] - p.position[j];
        let dist = d.norm();
        let (ri, rj) = (p.radius[i], p.radius[j]);
        let overlap = ri + rj - dist;
        if overlap <= 0.0 || dist <= 0.0 {
            return Zeta(0.0);
        }
        let c = sim
            .table
            .pair(p.material[i] as usize, p.material[j] as usize);
        let sqrt_rd = (ri * rj / (ri + rj) * overlap).sqrt();
        let n = d / dist;
        let (nn, tp) = projectors(&n);
        for (q, arm) in [(i, -(ri - 0.5 * overlap)), (j, rj - 0.5 * overlap)] {
            // SAFETY: the schedule never runs two pairs of one particle at once.
            let k = unsafe { shared.get(q) };
            if modes.wants(StiffMode::ContactNormal) {
                normal_spring(k, &nn, 2.0 * c.e_star * sqrt_rd, 2.0);
            }
            if modes.wants(StiffMode::ContactTangential) {
                tangential_spring(k, &n, &tp, arm, 8.0 * c.g_star * sqrt_rd, 2.0);
            }
        }
        Zeta(damping_ratio(c.beta))
    };
    if pairs.strips.len() == pairs.owner.len() {
        pairs.strips.run_fold(one).0
    } else {
        (0..pairs.owner.len())
            .map(one)
            .fold(Zeta(0.0), |a, b| a + b)
            .0
    }
}

/// The largest of damping ratios, summed as a fold.
#[derive(Clone, Copy, Default)]
struct Zeta(f64);

impl std::ops::Add for Zeta {
    type Output = Zeta;
    fn add(self, o: Zeta) -> Zeta {
        Zeta(self.0.max(o.0))
    }
}

/// Adds every sphere–boundary contact's springs at its overlap (one particle at a time);
/// returns the largest damping ratio met.
fn add_boundary(sim: &Simulation, blocks: &mut [Matrix6<f64>], modes: Modes) -> f64 {
    let p = &sim.particles;
    let mut zeta: f64 = 0.0;
    for (i, contact) in sim.boundary_contact_list().filter(|(_, c)| !c.passing) {
        let body = &sim.bodies[contact.body as usize];
        let c = sim
            .table
            .pair(p.material[i] as usize, body.material as usize);
        zeta = zeta.max(damping_ratio(c.beta));
        let r = p.radius[i];
        let sqrt_rd = (r * contact.overlap).sqrt();
        let n = &contact.normal;
        let (nn, tp) = projectors(n);
        let arm = -(r - contact.overlap);
        if modes.wants(StiffMode::BoundaryNormal) {
            normal_spring(&mut blocks[i], &nn, 2.0 * c.e_star * sqrt_rd, 1.0);
        }
        if modes.wants(StiffMode::BoundaryTangential) {
            tangential_spring(&mut blocks[i], n, &tp, arm, 8.0 * c.g_star * sqrt_rd, 1.0);
        }
    }
    zeta
}

/// Damping ratio of the Hertz–Mindlin normal dashpot, √(5/6)|β| (β = ln e / √(ln²e + π²)).
fn damping_ratio(beta: f64) -> f64 {
    (5.0f64 / 6.0).sqrt() * beta.abs()
}
