//! Race-free, deterministic parallel scatter for pair loops (contacts and bonds).
//!
//! At each neighbour rebuild, particles are labelled by the slab (strip) of space that holds
//! them along the longest axis, with strips at least one interaction distance wide. A pair
//! belongs to the strip of its lower label; its two particles then lie in strips s and s + 1.
//! All even strips run in parallel (strip s writes only to particles of strips s and s + 1,
//! so two even strips never touch the same particle), then all odd strips, then, one by one,
//! the rare pairs whose labels are further apart. Within a strip, pairs run in index order
//! (or in an order of the caller's, [`Strips::sort_groups_by_key`]).
//! Every particle therefore receives its contributions in an order fixed by the geometry of
//! the last rebuild, whatever the number of threads: the sums are bitwise reproducible, and
//! loads are added straight into the particle arrays with no per-pair buffer.

use crate::Vec3;
use rayon::prelude::*;

/// The strip schedule of a set of pairs.
#[derive(Clone, Debug, Default)]
pub struct Strips {
    /// Item indices grouped by strip, then the far-apart pairs, then the idle items (never
    /// run).
    order: Vec<u32>,
    /// Group offsets into `order` (len = strips + 3).
    offsets: Vec<u32>,
    /// Number of strips.
    n_strips: usize,
}

/// Slab labels of `positions` along their longest axis, slabs at least `width` wide.
pub fn labels(positions: &[Vec3], width: f64) -> Vec<u32> {
    if positions.is_empty() {
        return Vec::new();
    }
    let (lo, hi) = positions.iter().fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let ext = hi - lo;
    let axis = ext.imax();
    let n = ((ext[axis] / width.max(1e-300)).floor() as usize).clamp(1, 1 << 20);
    let w = ext[axis] / n as f64;
    positions
        .iter()
        .map(|p| {
            if w > 0.0 {
                (((p[axis] - lo[axis]) / w) as usize).min(n - 1) as u32
            } else {
                0
            }
        })
        .collect()
}

impl Strips {
    /// Schedules `count` pairs; `pair(k)` gives the particles of pair k, `label` the strip of
    /// each particle.
    pub fn new(count: usize, label: &[u32], pair: impl Fn(usize) -> (usize, usize)) -> Self {
        Self::new_active(count, label, |k| Some(pair(k)))
    }

    /// [`Strips::new`] for items of which some are idle: `pair(k)` is `None` for an item that
    /// is laid out (after the far group) but never run.
    pub fn new_active(
        count: usize,
        label: &[u32],
        pair: impl Fn(usize) -> Option<(usize, usize)>,
    ) -> Self {
        let n_strips = label.iter().max().map_or(1, |m| *m as usize + 1);
        let (far, idle) = (n_strips, n_strips + 1);
        let group = |k: usize| match pair(k) {
            None => idle,
            Some((i, j)) => {
                let (a, b) = (label[i], label[j]);
                if a.abs_diff(b) <= 1 {
                    a.min(b) as usize
                } else {
                    far
                }
            }
        };
        let mut offsets = vec![0u32; n_strips + 3];
        for k in 0..count {
            offsets[group(k) + 1] += 1;
        }
        for s in 0..=idle {
            offsets[s + 1] += offsets[s];
        }
        let mut fill = offsets.clone();
        let mut order = vec![0u32; count];
        for k in 0..count {
            let slot = &mut fill[group(k)];
            order[*slot as usize] = k as u32;
            *slot += 1;
        }
        Strips {
            order,
            offsets,
            n_strips,
        }
    }

    /// Orders the items of each strip (and the far group) by `key(k)` instead of by index.
    pub fn sort_groups_by_key<K: Ord>(&mut self, key: impl Fn(usize) -> K) {
        for s in 0..self.offsets.len() - 1 {
            let (a, b) = (self.offsets[s] as usize, self.offsets[s + 1] as usize);
            self.order[a..b].sort_by_key(|&k| key(k as usize));
        }
    }

    /// Moves `items` (one per scheduled pair) into schedule order, so that each strip's items
    /// are contiguous and run from first to last; the schedule then refers to them in place.
    /// The move follows the permutation's cycles, so it needs no second copy of `items`.
    pub fn lay_out<T: Copy>(&mut self, items: &mut [T]) {
        assert_eq!(items.len(), self.order.len(), "one item per scheduled pair");
        let mut placed = vec![false; items.len()];
        for start in 0..items.len() {
            // An item already in its slot (most of them, between rebuilds) is not copied.
            if placed[start] || self.order[start] as usize == start {
                continue;
            }
            // Slot m receives the item at order[m]; follow the cycle back to `start`.
            let first = items[start];
            let mut m = start;
            loop {
                placed[m] = true;
                let k = self.order[m] as usize;
                if k == start {
                    items[m] = first;
                    break;
                }
                items[m] = items[k];
                m = k;
            }
        }
        for (m, k) in self.order.iter_mut().enumerate() {
            *k = m as u32;
        }
    }

    fn group(&self, s: usize) -> &[u32] {
        &self.order[self.offsets[s] as usize..self.offsets[s + 1] as usize]
    }

    /// Runs `f(k)` for every pair k: even strips in parallel, then odd strips, then the far
    /// pairs in order. Returns the sum of what `f` returns.
    ///
    /// `f` may write to both particles of its pair and to the pair's own state through
    /// [`SharedMut`]: no two concurrent calls touch the same particle or pair.
    pub fn run(&self, f: impl Fn(usize) -> usize + Sync) -> usize {
        self.run_fold(f)
    }

    /// Number of strips, and how many items fall in the far group (run one by one, after the
    /// strips).
    pub fn shape(&self) -> (usize, usize) {
        if self.offsets.is_empty() {
            return (0, 0);
        }
        (self.n_strips, self.group(self.n_strips).len())
    }

    /// Number of items scheduled.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether nothing is scheduled.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// [`Strips::run`] for any summable result: each strip folds its items in schedule order and
    /// the strip totals are added in strip order, so a floating-point total does not depend on
    /// the number of threads.
    pub fn run_fold<T>(&self, f: impl Fn(usize) -> T + Sync) -> T
    where
        T: Copy + Default + Send + std::ops::Add<Output = T>,
    {
        self.run_groups(|group, acc| group.iter().fold(acc, |a, &k| a + f(k as usize)))
    }

    /// [`Strips::run_fold`] a group at a time: `f(items, acc)` runs a group's items (in schedule
    /// order) and adds their result to `acc`. Each strip starts from `T::default()`; the far
    /// group starts from the strips' total and runs last.
    pub fn run_groups<T>(&self, f: impl Fn(&[u32], T) -> T + Sync) -> T
    where
        T: Copy + Default + Send + std::ops::Add<Output = T>,
    {
        self.fold_strips(|s, acc| f(self.group(s), acc))
    }

    /// Runs this schedule and `other`, built from the same strip labels, in one pass of the
    /// strips: in each strip, this schedule's group with `first`, then `other`'s with `second`
    /// (as [`Strips::run_groups`] does each). One parallel region per parity serves both.
    /// `None` when the two have different strips.
    pub fn run_groups_with<A, B>(
        &self,
        other: &Strips,
        first: impl Fn(&[u32], A) -> A + Sync,
        second: impl Fn(&[u32], B) -> B + Sync,
    ) -> Option<(A, B)>
    where
        A: Copy + Default + Send + std::ops::Add<Output = A>,
        B: Copy + Default + Send + std::ops::Add<Output = B>,
    {
        if self.n_strips != other.n_strips || self.offsets.is_empty() || other.offsets.is_empty() {
            return None;
        }
        let Both(a, b) = self
            .fold_strips(|s, Both(a, b)| Both(first(self.group(s), a), second(other.group(s), b)));
        Some((a, b))
    }

    /// Runs `run(s, acc)` for every strip s, even strips in parallel, then odd ones, each from
    /// `T::default()`, their results added in strip order; then the far group (s = number of
    /// strips) from that total.
    fn fold_strips<T>(&self, run: impl Fn(usize, T) -> T + Sync) -> T
    where
        T: Copy + Default + Send + std::ops::Add<Output = T>,
    {
        let n_strips = self.n_strips;
        let mut total = T::default();
        for parity in 0..2 {
            let strips: Vec<usize> = (parity..n_strips).step_by(2).collect();
            let parts: Vec<T> = strips.par_iter().map(|&s| run(s, T::default())).collect();
            for p in parts {
                total = total + p;
            }
        }
        run(n_strips, total)
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        (self.order.capacity() + self.offsets.capacity()) * 4
    }
}

/// Two results summed side by side.
#[derive(Clone, Copy, Default)]
struct Both<A, B>(A, B);

impl<A: std::ops::Add<Output = A>, B: std::ops::Add<Output = B>> std::ops::Add for Both<A, B> {
    type Output = Both<A, B>;
    fn add(self, o: Self) -> Self {
        Both(self.0 + o.0, self.1 + o.1)
    }
}

/// A slice written from several threads at disjoint indices, as [`Strips::run`] guarantees.
pub struct SharedMut<'a, T> {
    ptr: *mut T,
    len: usize,
    _life: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: access goes through `get`, whose callers guarantee disjoint indices across threads.
unsafe impl<T: Send> Sync for SharedMut<'_, T> {}
unsafe impl<T: Send> Send for SharedMut<'_, T> {}

impl<'a, T> SharedMut<'a, T> {
    /// Wraps a slice for the duration of one scheduled loop.
    pub fn new(s: &'a mut [T]) -> Self {
        SharedMut {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _life: std::marker::PhantomData,
        }
    }

    /// The element at `i`.
    ///
    /// # Safety
    /// No other thread may access index `i` while the returned reference lives
    /// (guaranteed for the particles and the pair of an item run by [`Strips::run`]).
    #[inline]
    #[allow(clippy::mut_from_ref)] // the point of the type; see the safety contract
    pub unsafe fn get(&self, i: usize) -> &mut T {
        assert!(i < self.len);
        unsafe { &mut *self.ptr.add(i) }
    }
}
