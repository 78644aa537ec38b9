//! The face-centred cubic lattice both packings start from.

use crate::Vec3;

/// FCC lattice sites whose nearest-neighbour distance is `spacing` (m), shifted by `offset`
/// (m), inside the box [`lo`, `hi`] (m), in a fixed order (z slowest, then y, then x).
///
/// Sites are `offset + (i, j, k)·s/2` for integers with i + j + k even, where
/// s = √2·spacing is the cube edge; twelve neighbours at `spacing`, six at `s`.
pub fn fcc_sites(spacing: f64, offset: Vec3, lo: Vec3, hi: Vec3) -> Vec<Vec3> {
    let half = 0.5 * std::f64::consts::SQRT_2 * spacing;
    let range = |axis: usize| {
        let a = ((lo[axis] - offset[axis]) / half).floor() as i64;
        let b = ((hi[axis] - offset[axis]) / half).ceil() as i64;
        a..=b
    };
    let mut out = Vec::new();
    for k in range(2) {
        for j in range(1) {
            for i in range(0) {
                if (i + j + k).rem_euclid(2) != 0 {
                    continue;
                }
                let p = offset + Vec3::new(i as f64, j as f64, k as f64) * half;
                if p.x >= lo.x
                    && p.x <= hi.x
                    && p.y >= lo.y
                    && p.y <= hi.y
                    && p.z >= lo.z
                    && p.z <= hi.z
                {
                    out.push(p);
                }
            }
        }
    }
    out
}

/// Distance between neighbouring lattice planes normal to a cube axis, for nearest-neighbour
/// distance `spacing`: s/2 = spacing/√2.
pub fn axis_plane_spacing(spacing: f64) -> f64 {
    spacing / std::f64::consts::SQRT_2
}

/// The twelve nearest-neighbour offsets of the lattice of [`fcc_sites`], m: every
/// permutation of (±h, ±h, 0) with h = spacing/√2.
pub fn fcc_neighbour_offsets(spacing: f64) -> [Vec3; 12] {
    let h = axis_plane_spacing(spacing);
    let mut out = [Vec3::zeros(); 12];
    let mut n = 0;
    for zero_axis in 0..3 {
        for (a, b) in [(h, h), (h, -h), (-h, h), (-h, -h)] {
            let mut v = Vec3::zeros();
            v[(zero_axis + 1) % 3] = a;
            v[(zero_axis + 2) % 3] = b;
            out[n] = v;
            n += 1;
        }
    }
    out
}

/// An FCC lattice placed in space: its sites are `offset + R·q` for the sites q of
/// [`fcc_sites`] (unshifted), R the lattice's orientation. The shell rotates its lattice
/// against the pod to sample how the lattice's planes fall against the surface.
#[derive(Clone, Copy, Debug)]
pub struct PlacedLattice {
    /// Nearest-neighbour distance, m.
    pub spacing: f64,
    /// A site of the lattice, m.
    pub offset: Vec3,
    /// Orientation of the cube axes.
    pub rotation: nalgebra::Rotation3<f64>,
}

impl PlacedLattice {
    /// Sites inside the box [`lo`, `hi`] (m), in a fixed order (that of [`fcc_sites`] in the
    /// lattice's own frame).
    pub fn sites(&self, lo: Vec3, hi: Vec3) -> Vec<Vec3> {
        if self.rotation == nalgebra::Rotation3::identity() {
            // Unturned: the sites of the offset lattice directly, bit for bit as they were
            // before lattices could turn (the general path rounds through the rotation).
            return fcc_sites(self.spacing, self.offset, lo, hi);
        }
        let (mut llo, mut lhi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
        for corner in 0..8 {
            let c = Vec3::new(
                if corner & 1 == 0 { lo.x } else { hi.x },
                if corner & 2 == 0 { lo.y } else { hi.y },
                if corner & 4 == 0 { lo.z } else { hi.z },
            );
            let q = self.rotation.inverse_transform_vector(&(c - self.offset));
            llo = llo.inf(&q);
            lhi = lhi.sup(&q);
        }
        fcc_sites(self.spacing, Vec3::zeros(), llo, lhi)
            .into_iter()
            .map(|q| self.offset + self.rotation * q)
            .filter(|p| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]))
            .collect()
    }

    /// The twelve nearest-neighbour offsets, m, in the order of [`fcc_neighbour_offsets`].
    pub fn neighbour_offsets(&self) -> [Vec3; 12] {
        fcc_neighbour_offsets(self.spacing).map(|d| self.rotation * d)
    }

    /// Integer lattice coordinates of a site `p` (m), in units of half the cube edge.
    pub fn key(&self, p: &Vec3) -> (i64, i64, i64) {
        let c = self.rotation.inverse_transform_vector(&(p - self.offset))
            / axis_plane_spacing(self.spacing);
        (c.x.round() as i64, c.y.round() as i64, c.z.round() as i64)
    }
}
