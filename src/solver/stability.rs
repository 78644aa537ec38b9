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
use crate::model::PairCoefficients;
use crate::neighbors::strips::SharedMut;
use crate::Vec3;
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

    /// Whether the pass wants each of a normal and a tangential mode.
    fn pair(&self, normal: StiffMode, tangential: StiffMode) -> (bool, bool) {
        (self.wants(normal), self.wants(tangential))
    }
}

/// The springs one element puts on one particle, counted `weight` times, in the form its
/// 6 × 6 block takes them (n the unit normal, P = I − n nᵀ): translation t_n n nᵀ + t_t P,
/// coupling −c [n]× (and its transpose), rotation r_n n nᵀ + r_t P.
///
/// A normal spring s adds t_n = s (its lever lies along n, so it does not turn the
/// particle). A tangential spring s at the lever a = `arm` n (contact point − centre) adds,
/// with u = dx − [a]× dθ and K = BᵀSB for S = sP: t_t = s, c = s·arm, r_t = s·arm². A twist
/// spring adds r_n, a bending spring r_t.
#[derive(Clone, Copy, Default)]
struct Springs {
    t_n: f64,
    t_t: f64,
    c: f64,
    r_n: f64,
    r_t: f64,
}

impl Springs {
    /// A tangential spring of stiffness `s` (N/m) at lever `arm` (m).
    fn tangential(s: f64, arm: f64) -> Self {
        Springs {
            t_t: s,
            c: s * arm,
            r_t: s * arm * arm,
            ..Springs::default()
        }
    }

    /// Adds the springs, times `weight`, to the block `k`: t_n n nᵀ + t_t P = t_t I +
    /// (t_n − t_t) n nᵀ, the same for rotation, and c n to the coupling's vector.
    fn add_to(&self, k: &mut Block, n: &Vec3, weight: f64) {
        let nn = [
            n.x * n.x,
            n.y * n.y,
            n.z * n.z,
            n.x * n.y,
            n.x * n.z,
            n.y * n.z,
        ];
        let (along_t, along_r) = (
            (self.t_n - self.t_t) * weight,
            (self.r_n - self.r_t) * weight,
        );
        for ((t, r), nn) in k.t.iter_mut().zip(&mut k.r).zip(nn) {
            *t += along_t * nn;
            *r += along_r * nn;
        }
        k.t_iso += self.t_t * weight;
        k.r_iso += self.r_t * weight;
        k.v += n * (self.c * weight);
    }
}

/// A particle's 6 × 6 stiffness block in the form its elements add up to: translation
/// t_iso I + S(t), rotation r_iso I + S(r), S(·) the symmetric 3 × 3 of entries xx, yy, zz,
/// xy, xz, yz, and the coupling −[v]× above the diagonal (its transpose below), a sum of
/// skew matrices being skew.
#[derive(Clone, Copy, Default)]
struct Block {
    t: [f64; 6],
    t_iso: f64,
    r: [f64; 6],
    r_iso: f64,
    v: Vec3,
}

impl Block {
    /// Σ_b |S_ab| over the row a of the symmetric matrix iso I + S(`s`).
    fn row_sum(s: &[f64; 6], iso: f64, a: usize) -> f64 {
        const ROW: [[usize; 3]; 3] = [[0, 3, 4], [3, 1, 5], [4, 5, 2]];
        let [x, y, z] = ROW[a].map(|e| s[e].abs());
        let diag = [x, y, z][a];
        x + y + z - diag + (s[ROW[a][a]] + iso).abs()
    }
}

/// The critical step of `sim` as it is now over every mode (`only: None`) or one mode, or
/// `None` when nothing is stiff (no bonds, no contacts).
pub fn critical_step(sim: &Simulation, only: Option<StiffMode>) -> Option<CriticalStep> {
    let p = &sim.particles;
    let n = p.len();
    let modes = Modes(only);
    let mut blocks = vec![Block::default(); n];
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

/// Largest absolute row sum of M^-½ K M^-½, 1/s²; prescribed motions have no rows. Row a
/// of either half of −[v]× (or its transpose) sums to |v|₁ − |v_a|.
fn row_sum_bound(k: &Block, m: f64, inertia: f64, fix: crate::particles::Fixity) -> f64 {
    // A rigid pod's member moves with its pod: its modes count, with the pod's effective mass.
    let s_t = if fix.translation && !fix.rigid {
        0.0
    } else {
        1.0 / m.sqrt()
    };
    let s_r = if fix.rotation && !fix.rigid {
        0.0
    } else {
        1.0 / inertia.sqrt()
    };
    let v = k.v.abs();
    let v1 = v.x + v.y + v.z;
    (0..3)
        .map(|a| {
            let coupling = (v1 - v[a]) * s_t * s_r;
            let translation = Block::row_sum(&k.t, k.t_iso, a) * s_t * s_t + coupling;
            let rotation = Block::row_sum(&k.r, k.r_iso, a) * s_r * s_r + coupling;
            translation.max(rotation)
        })
        .fold(0.0, f64::max)
}

/// Adds every intact bond's springs, on the bonds' strip schedule (no two concurrent bonds
/// share a particle, and each particle sums its bonds in a fixed order).
fn add_bonds(sim: &Simulation, blocks: &mut [Block], modes: Modes) {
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
        let arm_i = len * p.radius[i] / (p.radius[i] + p.radius[j]);
        let sec = sim.bonds.section(bond);
        for (q, arm) in [(i, -arm_i), (j, len - arm_i)] {
            let mut springs = Springs::default();
            if modes.wants(StiffMode::BondShear) {
                springs = Springs::tangential(sec.kt_a, arm);
            }
            if modes.wants(StiffMode::BondNormal) {
                springs.t_n = sec.kn_a;
            }
            if modes.wants(StiffMode::BondTwist) {
                springs.r_n = sec.kt_j;
            }
            if modes.wants(StiffMode::BondBending) {
                springs.r_t += sec.kn_i;
            }
            // SAFETY: the schedule never runs two bonds of one particle at once.
            springs.add_to(unsafe { shared.get(q) }, &n, 2.0);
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
fn add_pairs(sim: &Simulation, blocks: &mut [Block], modes: Modes) -> f64 {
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
        for (q, arm) in [(i, -(ri - 0.5 * overlap)), (j, rj - 0.5 * overlap)] {
            let springs = contact_springs(
                modes.pair(StiffMode::ContactNormal, StiffMode::ContactTangential),
                c,
                sqrt_rd,
                arm,
            );
            // SAFETY: the schedule never runs two pairs of one particle at once.
            springs.add_to(unsafe { shared.get(q) }, &n, 2.0);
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
fn add_boundary(sim: &Simulation, blocks: &mut [Block], modes: Modes) -> f64 {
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
        let arm = -(r - contact.overlap);
        let springs = contact_springs(
            modes.pair(StiffMode::BoundaryNormal, StiffMode::BoundaryTangential),
            c,
            sqrt_rd,
            arm,
        );
        springs.add_to(&mut blocks[i], &contact.normal, 1.0);
    }
    zeta
}

/// The Hertz normal spring 2E*√(R*δ) and the Mindlin tangential spring 8G*√(R*δ) at lever
/// `arm` (m) of a contact, each where wanted.
fn contact_springs(
    (normal, tangential): (bool, bool),
    c: &PairCoefficients,
    sqrt_rd: f64,
    arm: f64,
) -> Springs {
    let mut springs = Springs::default();
    if tangential {
        springs = Springs::tangential(8.0 * c.g_star * sqrt_rd, arm);
    }
    if normal {
        springs.t_n = 2.0 * c.e_star * sqrt_rd;
    }
    springs
}

/// Damping ratio of the Hertz–Mindlin normal dashpot, √(5/6)|β| (β = ln e / √(ln²e + π²)).
fn damping_ratio(beta: f64) -> f64 {
    (5.0f64 / 6.0).sqrt() * beta.abs()
}
