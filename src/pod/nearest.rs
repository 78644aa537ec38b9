//! The nearest of a fixed set of points, exactly as a linear scan finds it: a small k-d tree
//! over the pod shape's coarse surface samples, which start the foot-point iteration of deep
//! points (a kernel fit asks for thousands of them per pod).
//!
//! The answer is the point of least squared distance `(p − a).norm_squared()` and, of equal
//! ones, the first in the input order, bit for bit what `min_by` over the input gives. A
//! subtree is skipped only when its box's squared gap to `p`, summed in the same order, is
//! strictly greater than the best so far: rounding is monotone, so no point inside can then
//! be nearer or equally near.

use crate::Vec3;

/// Points in a leaf at most.
const LEAF: usize = 8;

/// A k-d tree over points, answering nearest-point queries as a linear scan does.
#[derive(Clone, Debug, PartialEq)]
pub struct NearestPoint {
    /// The points with their input index, in tree order.
    points: Vec<(Vec3, usize)>,
    /// The nodes; node 0 is the root.
    nodes: Vec<Node>,
}

/// A box of points `points[start..end]`, split into two children unless a leaf.
#[derive(Clone, Debug, PartialEq)]
struct Node {
    min: Vec3,
    max: Vec3,
    start: usize,
    end: usize,
    /// The children's node indices (`None` for a leaf).
    children: Option<(usize, usize)>,
}

impl NearestPoint {
    /// The tree over `points` (input order kept for ties).
    pub fn new(points: &[Vec3]) -> Self {
        let mut tree = NearestPoint {
            points: points.iter().copied().zip(0..).collect(),
            nodes: Vec::new(),
        };
        if !points.is_empty() {
            tree.build(0, points.len());
        }
        tree
    }

    /// Builds the node of `points[start..end]` and its subtree; returns its index.
    fn build(&mut self, start: usize, end: usize) -> usize {
        let slice = &mut self.points[start..end];
        let (mut min, mut max) = (slice[0].0, slice[0].0);
        for (q, _) in slice.iter() {
            min = min.inf(q);
            max = max.sup(q);
        }
        let id = self.nodes.len();
        self.nodes.push(Node {
            min,
            max,
            start,
            end,
            children: None,
        });
        if end - start > LEAF {
            let axis = (max - min).imax();
            slice.sort_by(|a, b| a.0[axis].total_cmp(&b.0[axis]).then(a.1.cmp(&b.1)));
            let mid = start + (end - start) / 2;
            let left = self.build(start, mid);
            let right = self.build(mid, end);
            self.nodes[id].children = Some((left, right));
        }
        id
    }

    /// The nearest point to `p` (the first of equally near ones in input order); `None` when
    /// the set is empty.
    pub fn nearest(&self, p: &Vec3) -> Option<Vec3> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = (f64::INFINITY, usize::MAX, Vec3::zeros());
        self.search(0, p, &mut best);
        (best.1 != usize::MAX).then_some(best.2)
    }

    /// Squared gap from `p` to node `id`'s box, never above any of its points' squared
    /// distance as computed by the scan.
    fn gap2(&self, id: usize, p: &Vec3) -> f64 {
        let n = &self.nodes[id];
        let gap = |k: usize| {
            if p[k] < n.min[k] {
                p[k] - n.min[k]
            } else if p[k] > n.max[k] {
                p[k] - n.max[k]
            } else {
                0.0
            }
        };
        Vec3::new(gap(0), gap(1), gap(2)).norm_squared()
    }

    fn search(&self, id: usize, p: &Vec3, best: &mut (f64, usize, Vec3)) {
        let n = &self.nodes[id];
        match n.children {
            None => {
                for &(q, k) in &self.points[n.start..n.end] {
                    let d2 = (p - q).norm_squared();
                    if d2 < best.0 || (d2 == best.0 && k < best.1) {
                        *best = (d2, k, q);
                    }
                }
            }
            Some((a, b)) => {
                let (ga, gb) = (self.gap2(a, p), self.gap2(b, p));
                let order = if gb < ga {
                    [(b, gb), (a, ga)]
                } else {
                    [(a, ga), (b, gb)]
                };
                for (child, gap) in order {
                    if gap <= best.0 {
                        self.search(child, p, best);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (no dependency needed for a unit test).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    fn scan(points: &[Vec3], p: &Vec3) -> Option<Vec3> {
        points
            .iter()
            .min_by(|a, b| (p - *a).norm_squared().total_cmp(&(p - *b).norm_squared()))
            .copied()
    }

    #[test]
    fn the_tree_finds_what_the_scan_finds_bit_for_bit() {
        let mut s = 7;
        let points: Vec<Vec3> = (0..600)
            .map(|_| Vec3::new(lcg(&mut s) * 0.02, lcg(&mut s) * 0.012, lcg(&mut s) * 0.014))
            .collect();
        let tree = NearestPoint::new(&points);
        for _ in 0..5000 {
            let p = Vec3::new(lcg(&mut s) * 0.03, lcg(&mut s) * 0.02, lcg(&mut s) * 0.02);
            assert_eq!(tree.nearest(&p), scan(&points, &p));
        }
    }

    #[test]
    fn of_equally_near_points_the_first_is_kept() {
        // A lattice with repeated points: many exact ties.
        let mut points = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                for k in 0..3 {
                    points.push(Vec3::new(i as f64, j as f64, k as f64) * 1e-3);
                }
            }
        }
        points.extend(points.clone());
        let tree = NearestPoint::new(&points);
        for i in 0..13 {
            for j in 0..13 {
                let p = Vec3::new(i as f64 * 0.5e-3, j as f64 * 0.5e-3, 1e-3);
                let found = tree.nearest(&p).unwrap();
                let first = scan(&points, &p).unwrap();
                assert_eq!(found, first);
            }
        }
        assert_eq!(NearestPoint::new(&[]).nearest(&Vec3::zeros()), None);
    }
}
