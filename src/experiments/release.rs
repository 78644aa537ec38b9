//! The shelling criterion, defined once and used by every experiment: is a kernel free of its
//! own pod's shell?
//!
//! The shell of a pod breaks into fragments: connected pieces of shell spheres still joined by
//! intact shell–shell bonds. A fragment *holds* a kernel when it surrounds it: seen from the
//! kernel's centre, the fragment's spheres cover at least [`HOLD_COVERAGE`] of all directions
//! (rays cast along a Fibonacci sphere of [`DIRECTIONS`] directions; a ray meets the fragment
//! where it passes within ρ = max(r, d̄/√3) of one of its sphere centres, d̄ the mean length of
//! the fragment's intact bonds: discs of radius d̄/√3 about the sites of a hexagonal sheet of
//! spacing d̄ close it, as its bonds do, where the spheres alone leave gaps — a sheet shell's
//! spheres stand 10 % of a diameter apart, and its spheres alone cover only about 75 % of the
//! directions). A kernel is **released**
//! when no fragment of its pod holds it. An intact pod covers its kernels almost completely; a
//! pod split along its suture leaves each kernel in a half-shell covering about half the
//! directions, and a kernel thrown clear of its shell sees none of it.

use crate::particles::{Layer, Particles};
use crate::solver::Simulation;
use crate::union_find::UnionFind;
use crate::Vec3;

/// Fraction of directions a fragment must cover to hold a kernel.
pub const HOLD_COVERAGE: f64 = 0.75;
/// Rays cast from a kernel's centre.
pub const DIRECTIONS: usize = 128;

/// What the criterion says of one kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KernelRelease {
    /// Kernel number within its pod (1, 2, …).
    pub kernel: u8,
    /// Largest coverage by one shell fragment, in [0, 1].
    pub coverage: f64,
    /// Whether the kernel is free of its pod's shell.
    pub released: bool,
}

/// Unit directions spread evenly over the sphere (Fibonacci lattice).
fn directions() -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..DIRECTIONS)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / DIRECTIONS as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * k as f64;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// Shell fragments of pod `pod`: lists of particle indices joined by intact shell–shell bonds.
pub fn shell_fragments(sim: &Simulation, pod: u32) -> Vec<Vec<usize>> {
    let p = &sim.particles;
    let shell: Vec<usize> = (0..p.len())
        .filter(|&i| p.cluster[i] == pod && p.layer[i] == Layer::Shell)
        .collect();
    let mut slot = std::collections::HashMap::with_capacity(shell.len());
    for (k, &i) in shell.iter().enumerate() {
        slot.insert(i, k);
    }
    let mut sets = UnionFind::new(shell.len());
    for b in sim.bonds.list.iter().filter(|b| b.is_intact()) {
        if let (Some(&a), Some(&c)) = (slot.get(&(b.i as usize)), slot.get(&(b.j as usize))) {
            sets.union(a, c);
        }
    }
    sets.groups()
        .into_iter()
        .map(|g| g.into_iter().map(|k| shell[k]).collect())
        .collect()
}

/// The reach ρ (m) of each fragment's spheres for the rays (module doc): max(r, d̄/√3) per
/// sphere, d̄ the mean length of the fragment's intact bonds (r alone without bonds).
fn fragment_reach(sim: &Simulation, fragments: &[Vec<usize>]) -> Vec<f64> {
    let p = &sim.particles;
    let mut of = std::collections::HashMap::new();
    for (f, members) in fragments.iter().enumerate() {
        for &i in members {
            of.insert(i, f);
        }
    }
    let mut sums = vec![(0.0, 0usize); fragments.len()];
    for b in sim.bonds.list.iter().filter(|b| b.is_intact()) {
        if let (Some(&f), Some(&g)) = (of.get(&(b.i as usize)), of.get(&(b.j as usize))) {
            if f == g {
                sums[f].0 += (p.position[b.i as usize] - p.position[b.j as usize]).norm();
                sums[f].1 += 1;
            }
        }
    }
    sums.iter()
        .map(|&(d, n)| {
            if n > 0 {
                d / n as f64 / 3f64.sqrt()
            } else {
                0.0
            }
        })
        .collect()
}

/// Fraction of `dirs` along which a ray from `c` passes within max(rᵢ, `reach`) of one of
/// `spheres`.
fn coverage(p: &Particles, c: &Vec3, spheres: &[usize], reach: f64, dirs: &[Vec3]) -> f64 {
    let hit = dirs
        .iter()
        .filter(|d| {
            spheres.iter().any(|&i| {
                let s = p.position[i] - c;
                let t = s.dot(d);
                let rho = p.radius[i].max(reach);
                t > 0.0 && (s - *d * t).norm_squared() <= rho * rho
            })
        })
        .count();
    hit as f64 / dirs.len() as f64
}

/// The criterion for every kernel of pod `pod`.
pub fn kernel_release(sim: &Simulation, pod: u32) -> Vec<KernelRelease> {
    let p = &sim.particles;
    let fragments = shell_fragments(sim, pod);
    let reach = fragment_reach(sim, &fragments);
    let dirs = directions();
    let mut kernels: std::collections::BTreeMap<u8, (Vec3, usize)> = Default::default();
    for i in 0..p.len() {
        if p.cluster[i] == pod && p.layer[i] == Layer::Kernel {
            let e = kernels.entry(p.part[i]).or_insert((Vec3::zeros(), 0));
            e.0 += p.position[i];
            e.1 += 1;
        }
    }
    kernels
        .into_iter()
        .map(|(kernel, (sum, n))| {
            let c = sum / n as f64;
            let cov = fragments
                .iter()
                .zip(&reach)
                .map(|(f, &rho)| coverage(p, &c, f, rho, &dirs))
                .fold(0.0, f64::max);
            KernelRelease {
                kernel,
                coverage: cov,
                released: cov < HOLD_COVERAGE,
            }
        })
        .collect()
}

/// How far a pod is shelled.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum PodOutcome {
    /// No kernel released.
    Unshelled,
    /// Some but not all kernels released.
    PartlyShelled,
    /// Every kernel released (the paper's "completely shelled", formula 5).
    Shelled,
}

/// The outcome of a pod from its kernels' release.
pub fn pod_outcome(kernels: &[KernelRelease]) -> PodOutcome {
    let freed = kernels.iter().filter(|k| k.released).count();
    if kernels.is_empty() || freed == 0 {
        PodOutcome::Unshelled
    } else if freed == kernels.len() {
        PodOutcome::Shelled
    } else {
        PodOutcome::PartlyShelled
    }
}
