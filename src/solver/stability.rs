//! The step check: the critical time step of the state as it is now, over every stiff mode
//! the model has (docs/physics.md, "The step check").
//!
//! Each element — a bond, a Hertz–Mindlin pair contact, a sphere–mesh contact — adds its
//! stiffness to the 6 × 6 block (translation, rotation) of each particle it touches, at the
//! lever of its contact point, so that shear springs couple translation and rotation as they
//! do in the solver. The mass-normalised block M^-½ K M^-½ of particle i bounds its highest
//! frequency from above (its largest absolute row sum, Gershgorin); a partner that moves
//! doubles the stiffness it sees in the worst case (two equal spheres in antiphase), so pair
//! elements count twice and boundary elements once. Velocity Verlet is stable for
//! Δt < (2/ω)(√(1+ζ²) − ζ), ζ the largest contact damping ratio. For one element between two
//! equal spheres the bound is exact; for many it is the usual conservative estimate.

use super::Simulation;
use crate::Vec3;
use nalgebra::{Matrix3, Matrix6};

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

/// Per-particle stiffness blocks being summed.
struct Blocks {
    k: Vec<Matrix6<f64>>,
    only: Option<StiffMode>,
}

impl Blocks {
    fn wants(&self, mode: StiffMode) -> bool {
        self.only.is_none_or(|m| m == mode)
    }

    /// Adds a spring of stiffness tensor `s` (N/m) acting at lever `a` (m, contact point −
    /// centre) of particle `i`, counted `weight` times: u = dx − [a]× dθ, K += Bᵀ S B.
    fn spring(&mut self, i: usize, a: &Vec3, s: &Matrix3<f64>, weight: f64) {
        let ax = a.cross_matrix();
        let k = &mut self.k[i];
        let tt = s * weight;
        let tr = -(tt * ax);
        let rr = -(ax * tt * ax);
        add_block(k, 0, 0, &tt);
        add_block(k, 0, 3, &tr);
        add_block(k, 3, 0, &tr.transpose());
        add_block(k, 3, 3, &rr);
    }

    /// Adds a rotational spring `r` (N·m/rad) on particle `i`, counted `weight` times.
    fn rotational(&mut self, i: usize, r: &Matrix3<f64>, weight: f64) {
        add_block(&mut self.k[i], 3, 3, &(r * weight));
    }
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
    let mut b = Blocks {
        k: vec![Matrix6::zeros(); n],
        only,
    };
    let mut zeta: f64 = 0.0;
    add_bonds(sim, &mut b);
    add_pairs(sim, &mut b, &mut zeta);
    add_boundary(sim, &mut b, &mut zeta);
    let mut worst: Option<(f64, usize)> = None;
    for (i, k) in b.k.iter().enumerate() {
        let lambda = row_sum_bound(k, p.mass[i], p.inertia[i], p.fixity[i]);
        if lambda > 0.0 && worst.is_none_or(|(l, _)| lambda > l) {
            worst = Some((lambda, i));
        }
    }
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

fn add_bonds(sim: &Simulation, b: &mut Blocks) {
    let p = &sim.particles;
    for bond in sim.bonds.list.iter().filter(|x| x.is_intact()) {
        let (i, j) = (bond.i as usize, bond.j as usize);
        let d = p.position[i] - p.position[j];
        let len = d.norm();
        if len <= 0.0 {
            continue;
        }
        let n = d / len;
        let (nn, tp) = projectors(&n);
        let arm_i = len * p.radius[i] / (p.radius[i] + p.radius[j]);
        let levers = [(i, n * (-arm_i)), (j, n * (len - arm_i))];
        let sec = &bond.section;
        for (k, a) in levers {
            if b.wants(StiffMode::BondNormal) {
                b.spring(k, &a, &(nn * sec.kn_a), 2.0);
            }
            if b.wants(StiffMode::BondShear) {
                b.spring(k, &a, &(tp * sec.kt_a), 2.0);
            }
            if b.wants(StiffMode::BondTwist) {
                b.rotational(k, &(nn * sec.kt_j), 2.0);
            }
            if b.wants(StiffMode::BondBending) {
                b.rotational(k, &(tp * sec.kn_i), 2.0);
            }
        }
    }
}

fn add_pairs(sim: &Simulation, b: &mut Blocks, zeta: &mut f64) {
    let p = &sim.particles;
    let pairs = sim.pair_list();
    for (&i, &j) in pairs.owner.iter().zip(&pairs.partner) {
        let (i, j) = (i as usize, j as usize);
        let d = p.position[i] - p.position[j];
        let dist = d.norm();
        let (ri, rj) = (p.radius[i], p.radius[j]);
        let overlap = ri + rj - dist;
        if overlap <= 0.0 || dist <= 0.0 {
            continue;
        }
        let c = sim
            .table
            .pair(p.material[i] as usize, p.material[j] as usize);
        *zeta = zeta.max(damping_ratio(c.beta));
        let sqrt_rd = (ri * rj / (ri + rj) * overlap).sqrt();
        let n = d / dist;
        let (nn, tp) = projectors(&n);
        let levers = [
            (i, n * -(ri - 0.5 * overlap)),
            (j, n * (rj - 0.5 * overlap)),
        ];
        for (k, a) in levers {
            if b.wants(StiffMode::ContactNormal) {
                b.spring(k, &a, &(nn * (2.0 * c.e_star * sqrt_rd)), 2.0);
            }
            if b.wants(StiffMode::ContactTangential) {
                b.spring(k, &a, &(tp * (8.0 * c.g_star * sqrt_rd)), 2.0);
            }
        }
    }
}

fn add_boundary(sim: &Simulation, b: &mut Blocks, zeta: &mut f64) {
    let p = &sim.particles;
    for (i, contact) in sim.boundary_contact_list() {
        let body = &sim.bodies[contact.body as usize];
        let c = sim
            .table
            .pair(p.material[i] as usize, body.material as usize);
        *zeta = zeta.max(damping_ratio(c.beta));
        let r = p.radius[i];
        let sqrt_rd = (r * contact.overlap).sqrt();
        let (nn, tp) = projectors(&contact.normal);
        let a = contact.normal * -(r - contact.overlap);
        if b.wants(StiffMode::BoundaryNormal) {
            b.spring(i, &a, &(nn * (2.0 * c.e_star * sqrt_rd)), 1.0);
        }
        if b.wants(StiffMode::BoundaryTangential) {
            b.spring(i, &a, &(tp * (8.0 * c.g_star * sqrt_rd)), 1.0);
        }
    }
}

/// Damping ratio of the Hertz–Mindlin normal dashpot, √(5/6)|β| (β = ln e / √(ln²e + π²)).
fn damping_ratio(beta: f64) -> f64 {
    (5.0f64 / 6.0).sqrt() * beta.abs()
}
