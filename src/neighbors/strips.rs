//! Race-free, deterministic parallel scatter for pair loops (contacts and bonds).
//!
//! At each neighbour rebuild, particles are labelled by the slab (strip) of space that holds
//! them along the longest axis, with strips at least one interaction distance wide. A pair
//! belongs to the strip of its lower label; its two particles then lie in strips s and s + 1.
//! Strip s writes only to particles of strips s and s + 1. The strips are cut into a fixed
//! number of blocks of about equal work; the blocks run in parallel, each its strips in order
//! but for its last one, which also writes to the next block's first strip. Those last strips
//! then run (in parallel, but neighbouring ones in strip order), and after them the rare pairs
//! whose labels are further apart. Within a strip, pairs run in index order (or in an order
//! of the caller's, [`Strips::sort_groups_by_key`]).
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

    /// Runs `f(k)` for every pair k: the blocks of strips in parallel, then their last strips, then the far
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

    /// [`Strips::run`] for any summable result: each block folds its strips' items in schedule
    /// order and the totals are added in a fixed order, so a floating-point total does not
    /// depend on the number of threads.
    pub fn run_fold<T>(&self, f: impl Fn(usize) -> T + Sync) -> T
    where
        T: Copy + Default + Send + std::ops::Add<Output = T>,
    {
        self.run_groups(|group, acc| group.iter().fold(acc, |a, &k| a + f(k as usize)))
    }

    /// [`Strips::run_fold`] a group at a time: `f(items, acc)` runs a group's items (in schedule
    /// order) and adds their result to `acc`. Each block starts from `T::default()` and runs
    /// its strips in order, as does each block's last strip after them; the far group starts
    /// from the total and runs last.
    pub fn run_groups<T>(&self, f: impl Fn(&[u32], T) -> T + Sync) -> T
    where
        T: Copy + Default + Send + std::ops::Add<Output = T>,
    {
        self.fold_strips(|s| self.group(s).len(), |s, acc| f(self.group(s), acc))
    }

    /// Runs this schedule and `other`, built from the same strip labels, in one pass of the
    /// strips: in each strip, this schedule's group with `first`, then `other`'s with `second`
    /// (as [`Strips::run_groups`] does each). One parallel region serves both.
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
        let Both(a, b) = self.fold_strips(
            |s| self.group(s).len() + other.group(s).len(),
            |s, Both(a, b)| Both(first(self.group(s), a), second(other.group(s), b)),
        );
        Some((a, b))
    }

    /// Runs `run(s, acc)` for every strip s and adds up the results in a fixed order, in one
    /// parallel region. The strips are cut into [`BLOCKS`] blocks of about equal `weight`
    /// (the cut follows from the schedule alone, not from the number of threads). The blocks
    /// run in parallel, each its strips in order from `T::default()`, but for its last strip:
    /// that one also writes to the next block's first strip, so the last strips of the blocks
    /// (the seams) run after them, neighbouring seams in strip order and the others in
    /// parallel, their results added in strip order; then the far group (s = number of strips).
    fn fold_strips<T>(
        &self,
        weight: impl Fn(usize) -> usize,
        run: impl Fn(usize, T) -> T + Sync,
    ) -> T
    where
        T: Copy + Default + Send + std::ops::Add<Output = T>,
    {
        let n_strips = self.n_strips;
        let cuts = block_cuts(n_strips, weight);
        let blocks: Vec<(usize, usize)> = cuts.windows(2).map(|w| (w[0], w[1])).collect();
        // The strips a block runs itself: all but its last, unless it ends the strips.
        let own = |(from, to): (usize, usize)| {
            from..if to < n_strips {
                to.saturating_sub(1).max(from)
            } else {
                to
            }
        };
        let parts: Vec<T> = blocks
            .par_iter()
            .map(|&block| own(block).fold(T::default(), |acc, s| run(s, acc)))
            .collect();
        let mut total = T::default();
        for p in parts {
            total = total + p;
        }
        let seams: Vec<usize> = blocks
            .iter()
            .filter(|&&(from, to)| to < n_strips && to > from)
            .map(|&(_, to)| to - 1)
            .collect();
        // Seam s writes to strips s and s + 1 only. Neighbouring seams form a chain that runs
        // in strip order; chains at least two strips apart share no particle and run in
        // parallel, so each particle still gets its loads in the same order.
        let seam_parts: Vec<T> = seams
            .par_chunk_by(|a, b| *b == a + 1)
            .flat_map_iter(|chain| chain.iter().map(|&s| run(s, T::default())))
            .collect();
        for p in seam_parts {
            total = total + p;
        }
        run(n_strips, total)
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        (self.order.capacity() + self.offsets.capacity()) * 4
    }
}

/// Blocks of strips per parallel pass (fixed, so that the order of every sum does not
/// depend on the number of threads; a few per thread, so that they balance).
const BLOCKS: usize = 8;

/// The first strip of each of [`BLOCKS`] blocks of `n` strips, then `n`: cut where the
/// running total of `weight` passes each multiple of its sum / [`BLOCKS`].
fn block_cuts(n: usize, weight: impl Fn(usize) -> usize) -> Vec<usize> {
    let weights: Vec<usize> = (0..n).map(&weight).collect();
    let total: usize = weights.iter().sum();
    let mut cuts = vec![0];
    let mut running = 0;
    for (s, w) in weights.iter().enumerate() {
        running += w;
        while cuts.len() < BLOCKS && running * BLOCKS >= total * cuts.len() && s + 1 < n {
            cuts.push(s + 1);
        }
    }
    while cuts.len() < BLOCKS {
        cuts.push(n);
    }
    cuts.push(n);
    cuts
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

/// The force and torque arrays a scheduled pass adds its pairs' loads to.
pub struct PairLoads<'a> {
    force: SharedMut<'a, Vec3>,
    torque: SharedMut<'a, Vec3>,
}

impl<'a> PairLoads<'a> {
    /// Wraps the arrays (N and N·m, one entry per particle) for one scheduled pass.
    pub fn new(force: &'a mut [Vec3], torque: &'a mut [Vec3]) -> Self {
        PairLoads {
            force: SharedMut::new(force),
            torque: SharedMut::new(torque),
        }
    }

    /// Adds force `f` to i and −`f` to j, torque `ti` to i and `tj` to j.
    ///
    /// # Safety
    /// As [`SharedMut::get`], for particles i and j.
    #[inline(always)]
    pub unsafe fn add(&self, (i, j): (usize, usize), f: Vec3, ti: Vec3, tj: Vec3) {
        unsafe {
            *self.force.get(i) += f;
            *self.force.get(j) -= f;
            *self.torque.get(i) += ti;
            *self.torque.get(j) += tj;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_cover_the_strips_in_order_and_balance_the_weight() {
        for n in [1, 2, 3, 7, 8, 9, 40, 253] {
            let cuts = block_cuts(n, |s| 1 + s % 5);
            assert_eq!(cuts.len(), BLOCKS + 1);
            assert_eq!((cuts[0], cuts[BLOCKS]), (0, n));
            assert!(cuts.windows(2).all(|w| w[0] <= w[1]), "{n}: {cuts:?}");
            if n >= 4 * BLOCKS {
                // Each block within one strip's weight (at most 5) of an equal share.
                let total: usize = (0..n).map(|s| 1 + s % 5).sum();
                for w in cuts.windows(2) {
                    let block: usize = (w[0]..w[1]).map(|s| 1 + s % 5).sum();
                    assert!(block.abs_diff(total / BLOCKS) <= 5, "{n}: {cuts:?}");
                }
            }
        }
    }

    #[test]
    fn each_particle_gets_its_loads_in_one_order_whatever_the_threads() {
        // Particles along a line, sparse in the middle strips and dense at the ends, so that
        // some blocks hold one strip and their seams chain; each pairs with the next two.
        let mut chained = false;
        for particles in [9usize, 40, 120, 301] {
            let labels: Vec<u32> = (0..particles)
                .map(|p| {
                    let x = p as f64 / particles as f64 - 0.5;
                    (20.0 * (0.5 + 0.5 * (3.0 * x).tanh())) as u32
                })
                .collect();
            let pairs: Vec<(usize, usize)> = (1..particles)
                .map(|p| (p - 1, p))
                .chain((2..particles).map(|p| (p - 2, p)))
                .collect();
            let strips = Strips::new(pairs.len(), &labels, |k| pairs[k]);
            let cuts = block_cuts(strips.n_strips, |s| strips.group(s).len());
            // A one-strip block after a non-empty one: its seam follows that block's seam.
            let n = strips.n_strips;
            chained |= cuts
                .windows(3)
                .any(|w| w[1] > w[0] && w[2] == w[1] + 1 && w[2] < n);
            let order_with = |threads: usize| {
                let mut seen: Vec<Vec<u32>> = vec![Vec::new(); particles];
                let shared = SharedMut::new(&mut seen);
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                pool.install(|| {
                    strips.run(|k| {
                        let (i, j) = pairs[k];
                        // SAFETY: the schedule never runs two items sharing a particle at once.
                        unsafe {
                            shared.get(i).push(k as u32);
                            shared.get(j).push(k as u32);
                        }
                        1
                    })
                });
                seen
            };
            let one = order_with(1);
            assert_eq!(one.iter().map(Vec::len).sum::<usize>(), 2 * pairs.len());
            for threads in [2, 3, 8] {
                assert_eq!(
                    order_with(threads),
                    one,
                    "{particles} particles, {threads} threads"
                );
            }
        }
        assert!(chained, "no layout chained two seams");
    }

    #[test]
    fn every_item_runs_once_whatever_the_blocks() {
        // Pairs of neighbouring particles along a line, strips two particles wide.
        for particles in [2, 5, 17, 64, 301] {
            let labels: Vec<u32> = (0..particles).map(|p| (p / 2) as u32).collect();
            let pairs: Vec<(usize, usize)> = (1..particles).map(|p| (p - 1, p)).collect();
            let strips = Strips::new(pairs.len(), &labels, |k| pairs[k]);
            let runs: Vec<std::sync::atomic::AtomicUsize> =
                (0..pairs.len()).map(|_| Default::default()).collect();
            let total = strips.run(|k| {
                runs[k].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                1
            });
            assert_eq!(total, pairs.len());
            assert!(runs
                .iter()
                .all(|r| r.load(std::sync::atomic::Ordering::Relaxed) == 1));
        }
    }
}
