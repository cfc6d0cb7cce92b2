//! The partitioned sweep for threads: the scheme of Yan, Xu and Qi 2009
//! ("Parallel inference for latent Dirichlet allocation on graphics
//! processing units", NIPS), which tomotopy runs as
//! `ParallelScheme.PARTITION`. This module owns the partition, the cells'
//! token lists and the merge of n_k; each token is sampled by the serial
//! sampler's kernel, unchanged.
//!
//! Scenes are dealt into P groups (scene d to group d mod P) and objects into
//! P groups of about equal tokens, so the tokens fall into P x P cells. A
//! sweep is P rounds; in round r the P cells (g, (g + r) mod P) sample at
//! once. No two of them share a scene or an object, so every cell reads and
//! writes n_dk and n_wk exactly as the serial sampler would; only n_k is the
//! round's start plus the cell's own changes, and the cells' changes to it
//! are summed after the round. Cell (g, v) of round r draws from a generator
//! seeded from (the sweep's seed, r P + g). P and the groups depend on the
//! corpus alone, never on the thread count, so the chain is the same at any
//! number of threads. It is not the serial chain: a scene's tokens are
//! visited object group by object group, and n_k is a round stale.
//!
//! Why this and not AD-LDA's blocks (each block samples against a copy of
//! n_wk, merged after): the copies and merges of n_wk cost a sixth of a
//! one-thread sweep and kept two threads at 1.4x one; here nothing but K
//! counts is copied.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

use super::{Counts, Layout, Priors, Tokens};
use crate::rng::{derive_seed, Rng};
use crate::Sampler;

/// The most groups: 2 x 2 cells, two at a time, so threads past two gain
/// nothing. Chosen for two cores by `cinet fit --threads 2` in a build that
/// fixed P: 5-17% slower at P = 4 than at P = 2 on the dense corpus and on
/// SUN RGB-D (P = 4 visits each scene four times a sweep, in pieces of two
/// objects on SUN RGB-D), and P = 8 slower still. The code takes any P.
pub(crate) const MAX_GROUPS: usize = 2;

/// The fewest tokens a cell is given on average: below it, one group (the
/// serial kernel over the whole corpus, on one thread), as a round's
/// barrier would cost more than the second thread saves.
pub(crate) const MIN_CELL_TOKENS: usize = 2048;

/// The groups P for a corpus of `tokens` tokens: the largest power of two up
/// to [`MAX_GROUPS`] whose cells keep [`MIN_CELL_TOKENS`] on average.
/// The corpus alone decides it, never the thread count.
pub(crate) fn group_count(tokens: usize) -> usize {
    let mut p = MAX_GROUPS;
    while p > 1 && tokens / (p * p) < MIN_CELL_TOKENS {
        p /= 2;
    }
    p
}

/// One cell: the tokens of one scene group whose objects are in one object
/// group, scene by scene in the group's order.
#[derive(Debug)]
struct Cell {
    /// Each token's row in its object group's n_wk.
    objects: Vec<u32>,
    /// Each token's index in the corpus.
    origin: Vec<u32>,
    /// The tokens' contexts, between [`Partition::load`] and [`Partition::store`].
    z: Vec<u32>,
    /// Scene boundaries: the tokens of the group's i-th scene are
    /// `starts[i]..starts[i + 1]`.
    starts: Vec<usize>,
}

/// A corpus cut into the partition's cells, with n_dk and n_wk split by
/// group in the kernel's layout; built once for any number of sweeps.
#[derive(Debug)]
pub(crate) struct Partition {
    k: usize,
    /// The kernel each cell runs.
    sampler: Sampler,
    layout: Layout,
    /// The row width of n_dk: K, or the interleaved kernel's whole blocks.
    nd_width: usize,
    p: usize,
    /// Per object: its group and its row there.
    rows: Vec<(u32, u32)>,
    /// Per object group: n_wk of its objects in `layout`'s rows.
    nw: Vec<Mutex<Vec<u32>>>,
    /// Per scene group: n_dk of its scenes (scene g + i P is row i), in
    /// rows of `nd_width`.
    nd: Vec<Mutex<Vec<u32>>>,
    /// Cell (g, v) is `cells[g * p + v]`.
    cells: Vec<Mutex<Cell>>,
}

impl Partition {
    /// The cells of the corpus whose tokens are `objects` (ids below `v`),
    /// scene `d` being `starts[d]..starts[d + 1]`, for `k` contexts, each
    /// cell sampled by `sampler`'s kernel.
    pub(crate) fn new(
        objects: &[u32],
        starts: &[usize],
        k: usize,
        v: usize,
        sampler: Sampler,
    ) -> Self {
        Self::with_groups(objects, starts, k, v, sampler, group_count(objects.len()))
    }

    /// [`Partition::new`] with `p` groups (>= 1).
    fn with_groups(
        objects: &[u32],
        starts: &[usize],
        k: usize,
        v: usize,
        sampler: Sampler,
        p: usize,
    ) -> Self {
        let n = objects.len();
        let d = starts.len() - 1;
        let layout = match sampler {
            Sampler::Exact => super::layout(k, n),
            Sampler::Interleaved => super::interleaved::layout(k, n),
        };
        // n_dk in the interleaved kernel's whole blocks: 2-4% faster cells
        // on SUN RGB-D at K = 25 (see `interleaved::simd::sweeps_padded`).
        let nd_width = match sampler {
            Sampler::Exact => k,
            Sampler::Interleaved => layout.width,
        };
        let rows = object_groups(objects, v, p);
        let mut per_group = vec![0u32; p];
        for &(g, _) in &rows {
            per_group[g as usize] += 1;
        }
        let nw: Vec<Vec<u32>> =
            per_group.iter().map(|&m| vec![0; m as usize * layout.width]).collect();
        let scenes_in = |g: usize| (d + p - 1 - g) / p;
        let nd: Vec<Vec<u32>> = (0..p).map(|g| vec![0; scenes_in(g) * nd_width]).collect();
        let mut cells: Vec<Cell> = (0..p * p)
            .map(|c| Cell {
                objects: vec![],
                origin: vec![],
                z: vec![],
                starts: Vec::with_capacity(scenes_in(c / p) + 1),
            })
            .collect();
        for c in &mut cells {
            c.starts.push(0);
        }
        for s in 0..d {
            let g = s % p;
            for j in starts[s]..starts[s + 1] {
                let (v, row) = rows[objects[j] as usize];
                let c = &mut cells[g * p + v as usize];
                c.objects.push(row);
                c.origin.push(j as u32);
            }
            for c in &mut cells[g * p..(g + 1) * p] {
                c.starts.push(c.objects.len());
            }
        }
        for c in &mut cells {
            c.z = vec![0; c.objects.len()];
        }
        let (nw, nd, cells) = (mutexes(nw), mutexes(nd), mutexes(cells));
        Partition { k, sampler, layout, nd_width, p, rows, nw, nd, cells }
    }

    /// Takes the model's n_wk (V x K), n_dk (D x K) and assignments in, for
    /// the sweeps to come.
    pub(crate) fn load(&mut self, nw: &[u32], nd: &[u32], z: &[u32]) {
        let (k, kp) = (self.k, self.layout.width);
        for (w, &(g, r)) in self.rows.iter().enumerate() {
            let dst = &mut part(&mut self.nw[g as usize])[r as usize * kp..][..kp];
            dst[..k].copy_from_slice(&nw[w * k..][..k]);
            dst[k..].fill(0);
        }
        for (s, row) in nd.chunks_exact(k).enumerate() {
            let at = s / self.p * self.nd_width;
            part(&mut self.nd[s % self.p])[at..at + k].copy_from_slice(row);
        }
        for c in &mut self.cells {
            let c = part(c);
            for (zc, &j) in c.z.iter_mut().zip(&c.origin) {
                *zc = z[j as usize];
            }
        }
    }

    /// Writes n_wk, n_dk and the assignments back after the sweeps.
    pub(crate) fn store(&mut self, nw: &mut [u32], nd: &mut [u32], z: &mut [u32]) {
        let (k, kp) = (self.k, self.layout.width);
        for (w, &(g, r)) in self.rows.iter().enumerate() {
            nw[w * k..][..k]
                .copy_from_slice(&part(&mut self.nw[g as usize])[r as usize * kp..][..k]);
        }
        for (s, row) in nd.chunks_exact_mut(k).enumerate() {
            let at = s / self.p * self.nd_width;
            row.copy_from_slice(&part(&mut self.nd[s % self.p])[at..at + k]);
        }
        for c in &mut self.cells {
            let c = part(c);
            for (&zc, &j) in c.z.iter().zip(&c.origin) {
                z[j as usize] = zc;
            }
        }
    }

    /// One sweep a seed over every token, between [`Partition::load`] and
    /// [`Partition::store`], on `threads` threads, at most P (the calling
    /// one and scoped others, kept for all the sweeps and
    /// meeting at a barrier after each round; a pool's workers woken anew
    /// each round cost a third of a round's time). `nk` comes out with every
    /// cell's changes.
    pub(crate) fn sweeps(&mut self, seeds: &[u64], pr: Priors, nk: &mut [u32], threads: usize) {
        let team = threads.clamp(1, self.p);
        let barrier = SpinBarrier::new(team);
        // The cells' changes to n_k in a round, by scene group; two sets, so
        // that a thread on to the next round does not overwrite what a slower
        // one is still adding.
        let changes: [Vec<Mutex<Vec<u32>>>; 2] =
            std::array::from_fn(|_| (0..self.p).map(|_| Mutex::new(vec![0; self.k])).collect());
        let this = &*self;
        let start = &*nk;
        // A member that panics (a bug) breaks the barrier first, so that the
        // others stop waiting for it; the panic then goes on to the caller.
        let member = |me: usize| {
            let run = || this.member(me, team, seeds, pr, start, &barrier, &changes);
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)).inspect_err(|_| {
                barrier.break_up();
            })
        };
        let out = std::thread::scope(|s| {
            let others: Vec<_> = (1..team).map(|me| s.spawn(move || member(me))).collect();
            let mine = member(0);
            let theirs: Vec<_> = others.into_iter().map(|o| o.join()).collect();
            // The first panic is passed on, not a waiter's "another panicked".
            let mut out = mine;
            for r in theirs {
                if let (true, Err(e) | Ok(Err(e))) = (out.is_ok(), r) {
                    out = Err(e);
                }
            }
            out.unwrap_or_else(|e| std::panic::resume_unwind(e))
        });
        nk.copy_from_slice(&out);
    }

    /// One member's share of [`Partition::sweeps`]: the cells of scene groups
    /// me, me + team, ... of every round. Returns n_k after the last round,
    /// which every member computes alike.
    #[allow(clippy::too_many_arguments)]
    fn member(
        &self,
        me: usize,
        team: usize,
        seeds: &[u64],
        pr: Priors,
        start: &[u32],
        barrier: &SpinBarrier,
        changes: &[Vec<Mutex<Vec<u32>>>; 2],
    ) -> Vec<u32> {
        let (k, p) = (self.k, self.p);
        let mut nk = start.to_vec();
        let mut local = vec![0u32; k];
        let mut round = 0usize;
        for &seed in seeds {
            for r in 0..p {
                let set = &changes[round % 2];
                let busy = Instant::now();
                for g in (me..p).step_by(team) {
                    self.cell(g, r, seed, pr, &nk, &mut local, &set[g]);
                }
                barrier.wait(busy.elapsed() / SPIN_SHARE);
                for change in set {
                    for (n, &d) in nk.iter_mut().zip(lock(change).iter()) {
                        *n = n.wrapping_add(d);
                    }
                }
                round += 1;
            }
        }
        nk
    }

    /// Samples cell (g, (g + r) mod P) of round `r` against `nk`, the counts
    /// of the round's start, with `local` as scratch; its change to n_k goes
    /// to `change`.
    #[allow(clippy::too_many_arguments)]
    fn cell(
        &self,
        g: usize,
        r: usize,
        seed: u64,
        pr: Priors,
        nk: &[u32],
        local: &mut [u32],
        change: &Mutex<Vec<u32>>,
    ) {
        let (k, p) = (self.k, self.p);
        let v = (g + r) % p;
        local.copy_from_slice(nk);
        let mut cell = lock(&self.cells[g * p + v]);
        if !cell.z.is_empty() {
            let (mut nd, mut nw) = (lock(&self.nd[g]), lock(&self.nw[v]));
            let mut rng = Rng::new(derive_seed(seed, (r * p + g) as u64));
            let cell = &mut *cell;
            let c = Counts { k, nd: &mut nd, nw: &mut nw, nk: local };
            let t = Tokens { objects: &cell.objects, z: &mut cell.z, starts: &cell.starts };
            let layout = self.layout;
            match self.sampler {
                Sampler::Exact => super::sweeps_laid_out(layout, 1, &mut rng, pr, c, t, 0),
                Sampler::Interleaved => {
                    let w = self.nd_width;
                    super::interleaved::sweeps_laid_out(layout, w, 1, &mut rng, pr, c, t, 0)
                }
            }
        }
        let mut change = lock(change);
        for ((d, &l), &n) in change.iter_mut().zip(&*local).zip(nk) {
            *d = l.wrapping_sub(n);
        }
    }
}

/// Mutexes of `parts`.
fn mutexes<T>(parts: Vec<T>) -> Vec<Mutex<T>> {
    parts.into_iter().map(Mutex::new).collect()
}

/// A part's data, without locking (no member is running).
fn part<T>(m: &mut Mutex<T>) -> &mut T {
    m.get_mut().unwrap_or_else(|e| e.into_inner())
}

/// The lock of a part no two members hold at once (the rounds see to it),
/// so it is never contended; a poisoned one (a member panicked) is still
/// the data.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// How long a member spins at the barrier before it sleeps, as a share of
/// its own cells' time that round. A partner later by more is most often
/// not running (another process has its core, or it waits for this
/// member's), and spinning then only keeps it waiting: with one core busy
/// elsewhere, two threads that spun 65,536 pauses, then yielded, ran at
/// 0.43-0.48x one thread (as with a 1 ms spin), and at 0.87x with a quarter
/// (`examples/threads_ab.rs`, dense corpus, interleaved sampler).
const SPIN_SHARE: u32 = 4;

/// A barrier that spins for a while, then sleeps: waking a sleeping thread
/// takes a good part of a round.
struct SpinBarrier {
    n: usize,
    arrived: AtomicUsize,
    generation: AtomicUsize,
    /// Members asleep on `wake`, or about to be.
    sleepers: AtomicUsize,
    sleep: Mutex<()>,
    wake: Condvar,
    /// Set when a member panicked: waiting members panic too.
    broken: AtomicBool,
}

impl SpinBarrier {
    fn new(n: usize) -> Self {
        let (arrived, generation, sleepers) =
            (AtomicUsize::new(0), AtomicUsize::new(0), AtomicUsize::new(0));
        let (sleep, wake, broken) = (Mutex::new(()), Condvar::new(), AtomicBool::new(false));
        SpinBarrier { n, arrived, generation, sleepers, sleep, wake, broken }
    }

    /// Returns once all `n` members have called it (for this generation),
    /// spinning for `spin` at first.
    fn wait(&self, spin: Duration) {
        let generation = self.generation.load(Ordering::Acquire);
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.arrived.store(0, Ordering::Relaxed);
            // SeqCst with the sleepers' count: a member either sees the new
            // generation before it sleeps or is counted, and woken.
            self.generation.fetch_add(1, Ordering::SeqCst);
            if self.sleepers.load(Ordering::SeqCst) > 0 {
                self.wake_all();
            }
            return;
        }
        let start = Instant::now();
        let mut spins = 0u32;
        while self.generation.load(Ordering::Acquire) == generation {
            assert!(!self.broken.load(Ordering::Acquire), "another member of the team panicked");
            spins = spins.wrapping_add(1);
            if !spins.is_multiple_of(64) || start.elapsed() < spin {
                std::hint::spin_loop();
                continue;
            }
            self.sleepers.fetch_add(1, Ordering::SeqCst);
            let mut asleep = lock(&self.sleep);
            while self.generation.load(Ordering::SeqCst) == generation
                && !self.broken.load(Ordering::Acquire)
            {
                asleep = self.wake.wait(asleep).unwrap_or_else(|e| e.into_inner());
            }
            drop(asleep);
            self.sleepers.fetch_sub(1, Ordering::SeqCst);
        }
    }

    /// Makes every waiting member panic, asleep or not.
    fn break_up(&self) {
        self.broken.store(true, Ordering::Release);
        self.wake_all();
    }

    fn wake_all(&self) {
        let _asleep = lock(&self.sleep);
        self.wake.notify_all();
    }
}

/// Each object's group and row: objects by falling token count (ties by id)
/// each go to the group with the fewest tokens so far (ties to the first),
/// then rows are numbered by id within each group.
fn object_groups(objects: &[u32], v: usize, p: usize) -> Vec<(u32, u32)> {
    let mut count = vec![0usize; v];
    for &w in objects {
        count[w as usize] += 1;
    }
    let mut order: Vec<usize> = (0..v).collect();
    order.sort_by(|&a, &b| count[b].cmp(&count[a]).then(a.cmp(&b)));
    let mut load = vec![0usize; p];
    let mut group = vec![0u32; v];
    for w in order {
        let g = (0..p).min_by_key(|&g| (load[g], g)).unwrap_or(0);
        load[g] += count[w];
        group[w] = g as u32;
    }
    let mut next = vec![0u32; p];
    group
        .iter()
        .map(|&g| {
            let r = next[g as usize];
            next[g as usize] += 1;
            (g, r)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_member_that_panics_breaks_the_barrier_and_the_panic_reaches_the_caller() {
        let barrier = SpinBarrier::new(2);
        let got = std::panic::catch_unwind(|| {
            std::thread::scope(|s| {
                let waiting = s.spawn(|| barrier.wait(Duration::ZERO));
                // Most likely past the spin, so that the member is woken from its sleep.
                std::thread::sleep(Duration::from_millis(2));
                barrier.break_up();
                waiting.join()
            })
        });
        // The waiting member gave up with a panic instead of waiting forever.
        assert!(matches!(got, Ok(Err(_))), "{got:?}");
    }

    #[test]
    fn group_counts_are_powers_of_two_by_size_alone() {
        assert_eq!(group_count(0), 1);
        assert_eq!(group_count(8191), 1);
        assert_eq!(group_count(8192), 2);
        assert_eq!(group_count(86_577), 2);
        assert_eq!(group_count(10_000_000), 2);
    }

    #[test]
    fn cells_hold_every_token_once_and_groups_share_tokens_evenly() {
        // 130 scenes of 0..40 tokens over 50 objects, some frequent, in 3 x 3 cells.
        let lens: Vec<usize> = (0..130).map(|i| (i * 7) % 41).collect();
        let mut starts = vec![0];
        for l in &lens {
            starts.push(starts.last().unwrap() + l);
        }
        let n = *starts.last().unwrap();
        let objects: Vec<u32> = (0..n as u32).map(|i| (i * i * 13) % 50).collect();
        let p = 3;
        let partition = Partition::with_groups(&objects, &starts, 3, 50, Sampler::Exact, p);
        let mut seen = vec![0; n];
        for (c, cell) in partition.cells.iter().enumerate() {
            let cell = lock(cell);
            let (g, v) = (c / p, c % p);
            assert_eq!(cell.starts.len(), (lens.len() + p - 1 - g) / p + 1);
            for (i, w) in cell.starts.windows(2).enumerate() {
                for j in w[0]..w[1] {
                    let t = cell.origin[j] as usize;
                    let s = g + i * p;
                    assert!((starts[s]..starts[s + 1]).contains(&t), "token {t} not of scene {s}");
                    assert_eq!(partition.rows[objects[t] as usize], (v as u32, cell.objects[j]));
                    seen[t] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        // The object groups' tokens differ by less than the most frequent object's.
        let mut count = [0; 50];
        objects.iter().for_each(|&w| count[w as usize] += 1);
        let mut load = vec![0; p];
        for (w, &(g, _)) in partition.rows.iter().enumerate() {
            load[g as usize] += count[w];
        }
        let spread = load.iter().max().unwrap() - load.iter().min().unwrap();
        assert!(spread <= *count.iter().max().unwrap(), "{load:?}");
    }
}
