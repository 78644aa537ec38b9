//! How far each particle was from each machine-part mesh at the last neighbour rebuild, so
//! that the boundary pass can skip the mesh queries of the particles that cannot have reached
//! a mesh since (most of a drum's or a machine's charge, every step), and, for a particle near
//! one mesh, the queries of the meshes it is far from.
//!
//! At a rebuild, particle i stands at its anchor aᵢ, and cᵢᵦ is a lower bound on the gap
//! between its surface and mesh b. Since then, the particle has moved |xᵢ − aᵢ| and no point
//! of mesh b has moved farther than its travel Tᵦ (see
//! [`MeshSurface::travel`](crate::geometry::MeshSurface::travel)). If
//! |xᵢ − aᵢ| + Tᵦ < cᵢᵦ, the particle touches no point of mesh b: its query would find nothing,
//! so skipping it changes no bit of the run. The bound is the exact distance where it is
//! within reach of the next interval (half the skin, which a particle may move before the
//! next rebuild, plus twice the mesh's travel over the last interval); farther, the bounding
//! box's and the cell index's coarser bounds do.

use super::{Body, Surface};
use crate::Vec3;
use rayon::prelude::*;

/// Relative safety on the particle radius, against rounding in the contact search.
const RADIUS_SAFETY: f64 = 1e-9;
/// The most bodies whose meshes a particle can skip one by one (bits of a `u64`); with more
/// bodies, the gaps are not used.
const MAX_BODIES: usize = 64;
/// Particles whose gaps are measured together, mesh by mesh.
const BLOCK: usize = 256;

/// Particle–mesh gaps at the last rebuild and the meshes' travel then.
#[derive(Clone, Debug, Default)]
pub struct MeshClearance {
    /// Lower bound on each particle's gap to the nearest mesh at its anchor, m (may be < 0).
    gap: Vec<f64>,
    /// Lower bound on each particle's gap to each mesh: particle i's gap to mesh k of
    /// `meshes` is `mesh_gap[i * meshes.len() + k]`, m.
    mesh_gap: Vec<f64>,
    /// Body index of each mesh.
    meshes: Vec<usize>,
    /// Travel of each body's mesh at the rebuild, m (NaN for bodies that are not meshes).
    travel: Vec<f64>,
    /// How far each mesh has moved since the rebuild (scratch of [`Self::view`]), m.
    moved: Vec<f64>,
}

/// What the boundary pass reads: the gaps, less how far the meshes may have moved.
#[derive(Clone, Copy)]
pub struct ClearanceView<'a> {
    /// Each particle's gap to the nearest mesh at its anchor, m.
    gap: &'a [f64],
    /// The farthest any mesh point has moved since, m.
    travel: f64,
    /// Each particle's gap to each mesh, m (see [`MeshClearance`]).
    mesh_gap: &'a [f64],
    /// Body index of each mesh.
    meshes: &'a [usize],
    /// How far each mesh has moved since, m.
    moved: &'a [f64],
}

impl ClearanceView<'_> {
    /// Whether a particle whose [`Self::meshes_in_reach`] is `reach` skips the mesh of body
    /// `body` (bodies past [`MAX_BODIES`] are never skipped).
    #[inline]
    pub fn skips(reach: u64, body: usize) -> bool {
        body < MAX_BODIES && reach & (1 << body) == 0
    }

    /// The bodies whose meshes particle `i`, `moved2` (m²) from its anchor, may touch: bit b
    /// set for body b (0: clear of every mesh).
    #[inline]
    pub fn meshes_in_reach(&self, i: usize, moved2: f64) -> u64 {
        let clear = |gap: f64, travel: f64| {
            let slack = gap - travel;
            slack > 0.0 && moved2 < slack * slack
        };
        if clear(self.gap[i], self.travel) {
            return 0;
        }
        let k = self.meshes.len();
        let gaps = &self.mesh_gap[i * k..(i + 1) * k];
        let mut reach = 0u64;
        for ((&gap, &moved), &body) in gaps.iter().zip(self.moved).zip(self.meshes) {
            if !clear(gap, moved) {
                reach |= 1 << body;
            }
        }
        reach
    }
}

impl MeshClearance {
    /// Measures the gaps of particles at `positions` with `radii` (the new anchors) to the
    /// meshes of `bodies` at their current poses, for a neighbour list rebuilt when a particle
    /// has moved `half_skin` (m). Without meshes, or with more than [`MAX_BODIES`] bodies,
    /// keeps nothing.
    pub fn measure(&mut self, bodies: &[Body], positions: &[Vec3], radii: &[f64], half_skin: f64) {
        let same_bodies = self.travel.len() == bodies.len();
        let meshes: Vec<(usize, &crate::geometry::MeshSurface, f64)> = bodies
            .iter()
            .enumerate()
            .filter_map(|(b, body)| match &body.surface {
                Surface::Mesh(m) => {
                    // The mesh's travel over the last interval, if it was measured then (a
                    // body that was no mesh then, NaN, or a replaced mesh, < 0, counts 0).
                    let last = if same_bodies {
                        (m.travel() - self.travel[b]).max(0.0)
                    } else {
                        0.0
                    };
                    Some((b, m.as_ref(), half_skin + 2.0 * last))
                }
                Surface::Planes(_) => None,
            })
            .collect();
        self.gap.clear();
        self.mesh_gap.clear();
        self.meshes.clear();
        self.travel.clear();
        if meshes.is_empty() || bodies.len() > MAX_BODIES {
            return;
        }
        self.meshes.extend(meshes.iter().map(|(b, _, _)| *b));
        self.travel.extend(bodies.iter().map(|b| match &b.surface {
            Surface::Mesh(m) => m.travel(),
            Surface::Planes(_) => f64::NAN,
        }));
        let k = meshes.len();
        let n = positions.len();
        self.mesh_gap.resize(n * k, 0.0);
        self.gap.resize(n, 0.0);
        // A block of particles at a time, mesh by mesh (each mesh reads its cells for the
        // whole block at once), then each particle's nearest gap in mesh order.
        self.mesh_gap
            .par_chunks_mut(BLOCK * k)
            .zip(self.gap.par_chunks_mut(BLOCK))
            .zip(positions.par_chunks(BLOCK).zip(radii.par_chunks(BLOCK)))
            .for_each(|((gaps, nearest), (xs, radii))| {
                let n = xs.len();
                let (mut r, mut beat, mut bound) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
                let (r, beat, bound) = (&mut r[..n], &mut beat[..n], &mut bound[..n]);
                for (r, radius) in r.iter_mut().zip(radii) {
                    *r = radius * (1.0 + RADIUS_SAFETY);
                }
                for (m, (_, mesh, exact_below)) in meshes.iter().enumerate() {
                    for (b, r) in beat.iter_mut().zip(r.iter()) {
                        *b = r + exact_below;
                    }
                    mesh.distance_lower_bounds_within(xs, beat, bound);
                    for (q, (bound, r)) in bound.iter().zip(r.iter()).enumerate() {
                        gaps[q * k + m] = bound - r;
                    }
                }
                for (near, gaps) in nearest.iter_mut().zip(gaps.chunks(k)) {
                    *near = gaps.iter().fold(f64::INFINITY, |a, &g| a.min(g));
                }
            });
    }

    /// The gaps for a pass over `n` particles among `bodies`, if they were measured for these
    /// particles and bodies.
    pub fn view(&mut self, bodies: &[Body], n: usize) -> Option<ClearanceView<'_>> {
        if self.gap.len() != n || self.travel.len() != bodies.len() || n == 0 {
            return None;
        }
        self.moved.clear();
        for (b, then) in bodies.iter().zip(&self.travel) {
            if let Surface::Mesh(m) = &b.surface {
                let moved = m.travel() - then;
                // A body that became a mesh (NaN) or was replaced (< 0) since voids the gaps.
                if !(moved >= 0.0) {
                    return None;
                }
                self.moved.push(moved);
            }
        }
        // So does a mesh that is a mesh no more.
        if self.moved.len() != self.meshes.len() {
            return None;
        }
        Some(ClearanceView {
            gap: &self.gap,
            travel: self.moved.iter().copied().fold(0.0, f64::max),
            mesh_gap: &self.mesh_gap,
            meshes: &self.meshes,
            moved: &self.moved,
        })
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        (self.gap.capacity() + self.mesh_gap.capacity() + self.travel.capacity()) * 8
            + self.meshes.capacity() * std::mem::size_of::<usize>()
            + self.moved.capacity() * 8
    }
}
