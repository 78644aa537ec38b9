//! Disjoint sets (union–find with path halving): the pieces a bond network falls into, for
//! pod templates, shell fragments and broken kernels.

/// Disjoint sets over `0..n`. Each set's root is its smallest member, so the order of sets
/// and the result of [`UnionFind::groups`] do not depend on the order of the unions.
#[derive(Clone, Debug)]
pub struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
        }
    }

    /// The root (smallest member) of `i`'s set.
    pub fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    /// Joins the sets of `a` and `b`; returns whether they were apart.
    pub fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
        ra != rb
    }

    /// The sets, each in ascending order, ordered by their smallest member.
    pub fn groups(&mut self) -> Vec<Vec<usize>> {
        let mut slot = vec![usize::MAX; self.parent.len()];
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for i in 0..self.parent.len() {
            let r = self.find(i);
            if slot[r] == usize::MAX {
                slot[r] = groups.len();
                groups.push(Vec::new());
            }
            groups[slot[r]].push(i);
        }
        groups
    }
}

#[cfg(test)]
mod tests {
    use super::UnionFind;

    #[test]
    fn sets_join_and_list_by_smallest_member() {
        let mut u = UnionFind::new(7);
        assert!(u.union(5, 2));
        assert!(u.union(6, 5));
        assert!(!u.union(2, 6));
        assert!(u.union(4, 0));
        assert_eq!(u.find(6), 2);
        assert_eq!(
            u.groups(),
            vec![vec![0, 4], vec![1], vec![2, 5, 6], vec![3]]
        );
    }
}
