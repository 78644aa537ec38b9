//! What the sheller did to each pod: shelled, partly shelled or unshelled (the shelling
//! criterion of [`crate::experiments::release`]), kernel damage, and where the pod's pieces
//! ended up.
//!
//! Kernel damage: a kernel's fragments are its spheres still joined by intact kernel–kernel
//! bonds. A kernel is **broken** when it has split into pieces: its second-largest fragment
//! holds at least [`BROKEN_FRAGMENT`] of its spheres — chipped-off single spheres do not
//! count. Shelling rate = shelled pods / pods fed (paper formula 5); kernel breakage rate =
//! broken kernels / kernels fed.

use crate::experiments::release::{kernel_release, pod_outcome, PodOutcome};
use crate::particles::Layer;
use crate::solver::Simulation;
use crate::union_find::UnionFind;
use serde::{Deserialize, Serialize};

/// Fraction of a kernel's spheres its second-largest fragment must hold for the kernel to
/// count as broken.
pub const BROKEN_FRAGMENT: f64 = 0.1;

/// Where a sphere is at the end of a run, by the region that holds its centre.
pub type Region = String;

/// The outcome of one pod.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PodResult {
    /// Pod id.
    pub pod: u32,
    /// Shelled, partly shelled, unshelled.
    pub outcome: PodOutcome,
    /// Kernels released from their shell.
    pub kernels_released: usize,
    /// Kernels of the pod.
    pub kernels: usize,
    /// Broken kernels.
    pub kernels_broken: usize,
    /// Broken kernel–kernel bonds.
    pub kernel_bonds_broken: usize,
    /// Broken shell–shell bonds.
    pub shell_bonds_broken: usize,
    /// Where the pod's kernel spheres are (region → count).
    pub kernel_regions: Vec<(Region, usize)>,
    /// Where the pod's shell spheres are (region → count).
    pub shell_regions: Vec<(Region, usize)>,
}

/// The pods with spheres in the simulation now, in id order.
pub fn pods_present(sim: &Simulation) -> std::collections::BTreeSet<u32> {
    sim.particles
        .cluster
        .iter()
        .copied()
        .filter(|&c| c != u32::MAX)
        .collect()
}

/// Fragment sizes (sphere counts, largest first) of kernel `kernel` of pod `pod`.
pub fn kernel_fragments(sim: &Simulation, pod: u32, kernel: u8) -> Vec<usize> {
    let p = &sim.particles;
    let members: Vec<usize> = (0..p.len())
        .filter(|&i| p.cluster[i] == pod && p.layer[i] == Layer::Kernel && p.part[i] == kernel)
        .collect();
    let slot: std::collections::HashMap<usize, usize> =
        members.iter().enumerate().map(|(k, &i)| (i, k)).collect();
    let mut sets = UnionFind::new(members.len());
    for b in sim.bonds.list.iter().filter(|b| b.is_intact()) {
        if let (Some(&a), Some(&c)) = (slot.get(&(b.i as usize)), slot.get(&(b.j as usize))) {
            sets.union(a, c);
        }
    }
    let mut v: Vec<usize> = sets.groups().iter().map(|g| g.len()).collect();
    v.sort_unstable_by(|a, b| b.cmp(a));
    v
}

/// The outcome of pod `pod`; `region(i)` names the region holding particle i.
pub fn pod_result(sim: &Simulation, pod: u32, region: impl Fn(usize) -> Region) -> PodResult {
    let p = &sim.particles;
    let kernels = kernel_release(sim, pod);
    let mut broken = 0;
    for k in &kernels {
        let f = kernel_fragments(sim, pod, k.kernel);
        let total: usize = f.iter().sum();
        if f.len() > 1 && f[1] as f64 >= BROKEN_FRAGMENT * total as f64 {
            broken += 1;
        }
    }
    let (mut kb, mut sb) = (0, 0);
    for r in sim.bonds.broken.iter().filter(|r| r.cluster == pod) {
        let shell = sim.materials[r.materials.0 as usize].name == "shell";
        if shell {
            sb += 1;
        } else {
            kb += 1;
        }
    }
    let tally = |layer: Layer| {
        let mut m: std::collections::BTreeMap<Region, usize> = Default::default();
        for i in (0..p.len()).filter(|&i| p.cluster[i] == pod && p.layer[i] == layer) {
            *m.entry(region(i)).or_default() += 1;
        }
        m.into_iter().collect::<Vec<_>>()
    };
    PodResult {
        pod,
        outcome: pod_outcome(&kernels),
        kernels_released: kernels.iter().filter(|k| k.released).count(),
        kernels: kernels.len(),
        kernels_broken: broken,
        kernel_bonds_broken: kb,
        shell_bonds_broken: sb,
        kernel_regions: tally(Layer::Kernel),
        shell_regions: tally(Layer::Shell),
    }
}

/// Shelling rate (shelled / fed) and kernel breakage rate (broken / kernels fed).
pub fn rates(results: &[PodResult]) -> (f64, f64) {
    let fed = results.len().max(1) as f64;
    let shelled = results
        .iter()
        .filter(|r| r.outcome == PodOutcome::Shelled)
        .count() as f64;
    let kernels: usize = results.iter().map(|r| r.kernels).sum();
    let broken: usize = results.iter().map(|r| r.kernels_broken).sum();
    (shelled / fed, broken as f64 / kernels.max(1) as f64)
}
