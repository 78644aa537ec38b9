//! How far each particle was from every machine-part mesh at the last neighbour rebuild, so
//! that the boundary pass can skip the mesh queries of the particles that cannot have reached
//! a mesh since (most of a drum's or a machine's charge, every step).
//!
//! At a rebuild, particle i stands at its anchor aᵢ, and cᵢ is a lower bound on the gap
//! between its surface and the nearest mesh. Since then, the particle has moved |xᵢ − aᵢ| and
//! no point of mesh b has moved farther than its travel Tᵦ (see
//! [`MeshSurface::travel`](crate::geometry::MeshSurface::travel)). If
//! |xᵢ − aᵢ| + maxᵦ Tᵦ < cᵢ, the particle touches no mesh: its queries would find nothing, so
//! skipping them changes no bit of the run.

use super::{Body, Surface};
use crate::Vec3;
use rayon::prelude::*;

/// Relative safety on the particle radius, against rounding in the contact search.
const RADIUS_SAFETY: f64 = 1e-9;

/// Particle–mesh gaps at the last rebuild and the meshes' travel then.
#[derive(Clone, Debug, Default)]
pub struct MeshClearance {
    /// Lower bound on each particle's gap to the nearest mesh at its anchor, m (may be < 0).
    gap: Vec<f64>,
    /// Travel of each body's mesh at the rebuild, m (NaN for bodies that are not meshes).
    travel: Vec<f64>,
}

/// What the boundary pass reads: the gaps, less how far the meshes may have moved.
#[derive(Clone, Copy)]
pub struct ClearanceView<'a> {
    /// Each particle's gap at its anchor, m.
    pub gap: &'a [f64],
    /// The farthest any mesh point has moved since, m.
    pub travel: f64,
}

impl ClearanceView<'_> {
    /// Whether particle `i`, `moved2` (m²) from its anchor, is clear of every mesh.
    #[inline]
    pub fn clear(&self, i: usize, moved2: f64) -> bool {
        let slack = self.gap[i] - self.travel;
        slack > 0.0 && moved2 < slack * slack
    }
}

impl MeshClearance {
    /// Measures the gaps of particles at `positions` with `radii` (the new anchors) to the
    /// meshes of `bodies` at their current poses. Without meshes, keeps nothing.
    pub fn measure(&mut self, bodies: &[Body], positions: &[Vec3], radii: &[f64]) {
        let meshes: Vec<_> = bodies
            .iter()
            .filter_map(|b| match &b.surface {
                Surface::Mesh(m) => Some(m.as_ref()),
                Surface::Planes(_) => None,
            })
            .collect();
        self.gap.clear();
        self.travel.clear();
        if meshes.is_empty() {
            return;
        }
        self.travel.extend(bodies.iter().map(|b| match &b.surface {
            Surface::Mesh(m) => m.travel(),
            Surface::Planes(_) => f64::NAN,
        }));
        positions
            .par_iter()
            .zip(radii)
            .map(|(x, r)| {
                // A mesh whose bound cannot come below the nearest so far is not looked up.
                let d = meshes.iter().fold(f64::INFINITY, |nearest, m| {
                    nearest.min(m.distance_lower_bound_below(x, nearest))
                });
                d - r * (1.0 + RADIUS_SAFETY)
            })
            .collect_into_vec(&mut self.gap);
    }

    /// The gaps for a pass over `n` particles among `bodies`, if they were measured for these
    /// particles and bodies.
    pub fn view(&self, bodies: &[Body], n: usize) -> Option<ClearanceView<'_>> {
        if self.gap.len() != n || self.travel.len() != bodies.len() || n == 0 {
            return None;
        }
        let mut travel = 0.0f64;
        for (b, then) in bodies.iter().zip(&self.travel) {
            if let Surface::Mesh(m) = &b.surface {
                let moved = m.travel() - then;
                // A body that became a mesh (NaN) or was replaced (< 0) since voids the gaps.
                if !(moved >= 0.0) {
                    return None;
                }
                travel = travel.max(moved);
            }
        }
        Some(ClearanceView {
            gap: &self.gap,
            travel,
        })
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        (self.gap.capacity() + self.travel.capacity()) * 8
    }
}
