//! The block sweep: approximate distributed LDA (AD-LDA; Newman, Asuncion,
//! Smyth & Welling 2009, "Distributed algorithms for topic models", JMLR 10),
//! on threads. This module owns the partition, the frozen counts and the
//! merge; each token is sampled by the serial sampler's kernel, unchanged.
//!
//! The scenes are cut into contiguous pieces of about equal tokens, B blocks
//! of R pieces, both numbers fixed by the corpus size alone
//! ([`block_count`]), never by the thread count. A sweep is R rounds; in
//! round r the r-th piece of every block samples its tokens against the
//! counts as they were when the round began plus its own changes, with a
//! generator seeded from (the sweep's seed, the piece's index), and after the
//! round all the pieces' changes are added to the counts. Which thread runs a
//! piece, and when, changes nothing, so the chain is the same at any thread
//! count. It is not the serial chain: a piece sees the other pieces' draws of
//! its round only after it, AD-LDA's approximation.

use std::ops::Range;

use rayon::prelude::*;

use super::{Counts, Layout, Priors, Tokens};
use crate::rng::{derive_seed, Rng};

/// The most blocks a corpus is cut into: enough for 16 threads, few enough
/// that each piece's copy of its rows of n_wk stays a small share of a sweep.
pub(crate) const MAX_BLOCKS: usize = 16;

/// The rounds a sweep is cut into. Counts are stale by a round, not a
/// sweep, which matters for rare objects: two tokens of one object in two
/// pieces sampled at once, each against the other's old context, tend to
/// swap contexts rather than agree. On SUN RGB-D at K = 25 (4,705 labels,
/// most of them rare; 300 to 1,000 sweeps) one round a sweep cost 3% of
/// log p(w|z) against the serial sampler, eight rounds 1%, sixteen rounds
/// nothing beyond the spread between seeds.
pub(crate) const ROUNDS: usize = 16;

/// The fewest tokens a piece is given, unless the whole corpus has fewer. A
/// piece copies the row of each object it holds before its round, so small
/// pieces pay for rows they sample once: pieces of 1,024 tokens spend about
/// a sixth of a one-thread sweep outside the kernel, on SUN RGB-D and on the
/// dense corpus alike; of 512, a fifth.
pub(crate) const MIN_PIECE_TOKENS: usize = 1024;

/// Blocks B and rounds R for `tokens` tokens: as many rounds as [`ROUNDS`]
/// allows, then the largest power of two of blocks up to [`MAX_BLOCKS`],
/// each piece keeping [`MIN_PIECE_TOKENS`]. A power of two, so that 2, 4, 8
/// or 16 threads get equal shares of a round.
pub(crate) fn block_count(tokens: usize) -> (usize, usize) {
    let rounds = (tokens / MIN_PIECE_TOKENS).clamp(1, ROUNDS);
    let mut b = MAX_BLOCKS;
    while b > 1 && tokens / (b * rounds) < MIN_PIECE_TOKENS {
        b /= 2;
    }
    (b, rounds)
}

/// One piece: its scenes, its tokens' objects renumbered to the piece's own
/// rows of n_wk, and the scratch counts it samples against.
#[derive(Debug)]
struct Piece {
    /// Scene ids of the piece.
    scenes: Range<usize>,
    /// Token ids of the piece.
    tokens: Range<usize>,
    /// Each token's object as a row of `nw` (an index into `rows`).
    objects: Vec<u32>,
    /// Scene boundaries relative to the piece's first token.
    starts: Vec<usize>,
    /// The object of each row, ascending: the objects the piece holds.
    rows: Vec<u32>,
    /// n_wk of the piece's objects in the kernel's padded rows: the frozen
    /// counts plus the piece's changes.
    nw: Vec<u32>,
    /// n_k: the frozen counts plus the piece's changes while it samples,
    /// the changes alone (wrapping) after.
    nk: Vec<u32>,
    /// The assignments before the piece's last sweep.
    was: Vec<u32>,
    /// The tokens its last sweep moved (indices into the piece), in the
    /// first `n_moved` places: what the merge adds.
    moved: Vec<u32>,
    n_moved: usize,
}

/// A corpus cut into blocks and rounds, with each piece's scratch counts and
/// n_wk in the kernel's layout; built once for any number of sweeps.
#[derive(Debug)]
pub(crate) struct Blocks {
    k: usize,
    layout: Layout,
    rounds: usize,
    /// The pieces in corpus order: block b's piece of round r is `b * rounds + r`.
    pieces: Vec<Piece>,
    /// n_wk of the whole corpus in `layout`'s rows, between [`Blocks::load`]
    /// and [`Blocks::store`].
    nw: Vec<u32>,
}

impl Blocks {
    /// The pieces of the corpus whose tokens are `objects` (ids below `v`),
    /// scene `d` being `starts[d]..starts[d + 1]`, for `k` contexts.
    pub(crate) fn new(objects: &[u32], starts: &[usize], k: usize, v: usize) -> Self {
        let n = objects.len();
        let d = starts.len() - 1;
        let (b, rounds) = block_count(n);
        let p = b * rounds;
        let layout = super::layout(k, n);
        // Piece i starts at the first scene starting at or after i n / p tokens.
        let first: Vec<usize> = (0..=p)
            .map(|i| if i == p { d } else { starts[..d].partition_point(|&s| s < i * n / p) })
            .collect();
        let mut row_of = vec![u32::MAX; v];
        let pieces = first
            .windows(2)
            .map(|w| Piece::new(objects, starts, w[0]..w[1], k, layout.width, &mut row_of))
            .collect();
        Blocks { k, layout, rounds, pieces, nw: vec![] }
    }

    /// Takes n_wk (V x K) into the kernel's layout, for the sweeps to come.
    pub(crate) fn load(&mut self, nw: &[u32]) {
        let (k, kp) = (self.k, self.layout.width);
        self.nw.clear();
        self.nw.resize(nw.len() / k * kp, 0);
        for (dst, src) in self.nw.chunks_exact_mut(kp).zip(nw.chunks_exact(k)) {
            dst[..k].copy_from_slice(src);
        }
    }

    /// Writes n_wk back (V x K) after the sweeps.
    pub(crate) fn store(&self, nw: &mut [u32]) {
        let (k, kp) = (self.k, self.layout.width);
        for (src, dst) in self.nw.chunks_exact(kp).zip(nw.chunks_exact_mut(k)) {
            dst.copy_from_slice(&src[..k]);
        }
    }

    /// One sweep over every token, on the current rayon pool, between
    /// [`Blocks::load`] and [`Blocks::store`]: piece i draws from
    /// `Rng::new(derive_seed(seed, i))`; `z`, `nd` (D x K) and `nk` are the
    /// whole corpus's, and come out with every piece's changes.
    pub(crate) fn sweep(
        &mut self,
        seed: u64,
        pr: Priors,
        z: &mut [u32],
        nd: &mut [u32],
        nk: &mut [u32],
    ) {
        let (k, layout) = (self.k, self.layout);
        // Each piece's own assignments and scene rows, as disjoint slices.
        let mut parts = Vec::with_capacity(self.pieces.len());
        let (mut z_rest, mut nd_rest) = (z, nd);
        for p in &self.pieces {
            let (zp, zr) = std::mem::take(&mut z_rest).split_at_mut(p.tokens.len());
            let (dp, dr) = std::mem::take(&mut nd_rest).split_at_mut(p.scenes.len() * k);
            parts.push((zp, dp));
            (z_rest, nd_rest) = (zr, dr);
        }
        for r in 0..self.rounds {
            let round: Vec<_> = (self.pieces.iter_mut().zip(parts.iter_mut()).enumerate())
                .filter(|(i, _)| i % self.rounds == r)
                .collect();
            let (frozen_nw, frozen_nk) = (&self.nw[..], &*nk);
            round.into_par_iter().for_each(|(i, (p, (zp, dp)))| {
                let mut rng = Rng::new(derive_seed(seed, i as u64));
                p.sweep(layout, &mut rng, pr, frozen_nw, frozen_nk, zp, dp);
            });
            self.merge(r, &parts, nk);
        }
    }

    /// Adds the changes of round `r`'s pieces to n_wk and `nk`, piece by
    /// piece. On one thread: a move is two increments, a few per cent of a
    /// sweep's time, less than cutting the moves by object for threads to
    /// share would cost.
    fn merge(&mut self, r: usize, parts: &[(&mut [u32], &mut [u32])], nk: &mut [u32]) {
        let kp = self.layout.width;
        for (p, (z, _)) in self.pieces.iter().zip(parts).skip(r).step_by(self.rounds) {
            for (n, &d) in nk.iter_mut().zip(&p.nk) {
                *n = n.wrapping_add(d);
            }
            for &j in &p.moved[..p.n_moved] {
                let j = j as usize;
                let w = p.rows[p.objects[j] as usize] as usize;
                self.nw[w * kp + p.was[j] as usize] -= 1;
                self.nw[w * kp + z[j] as usize] += 1;
            }
        }
    }
}

impl Piece {
    /// The piece of scenes `scenes`, its n_wk rows `width` wide; `row_of`
    /// is scratch, all `u32::MAX` on entry and on return.
    fn new(
        objects: &[u32],
        starts: &[usize],
        scenes: Range<usize>,
        k: usize,
        width: usize,
        row_of: &mut [u32],
    ) -> Self {
        let tokens = starts[scenes.start]..starts[scenes.end];
        let mut rows: Vec<u32> = objects[tokens.clone()].to_vec();
        rows.sort_unstable();
        rows.dedup();
        for (r, &w) in rows.iter().enumerate() {
            row_of[w as usize] = r as u32;
        }
        let local = objects[tokens.clone()].iter().map(|&w| row_of[w as usize]).collect();
        for &w in &rows {
            row_of[w as usize] = u32::MAX;
        }
        let rel = starts[scenes.start..=scenes.end].iter().map(|s| s - tokens.start).collect();
        let (nw, nk) = (vec![0; rows.len() * width], vec![0; k]);
        let (was, moved) = (vec![0; tokens.len()], vec![0; tokens.len()]);
        Piece { scenes, tokens, objects: local, starts: rel, rows, nw, nk, was, moved, n_moved: 0 }
    }

    /// One sweep of the piece's tokens against the frozen counts (`nw` in
    /// `layout`'s rows), leaving the tokens
    /// it moved in `self.moved` and its change to n_k in `self.nk`.
    #[allow(clippy::too_many_arguments)]
    fn sweep(
        &mut self,
        layout: Layout,
        rng: &mut Rng,
        pr: Priors,
        nw: &[u32],
        nk: &[u32],
        z: &mut [u32],
        nd: &mut [u32],
    ) {
        let kp = layout.width;
        for (dst, &w) in self.nw.chunks_exact_mut(kp).zip(&self.rows) {
            copy_row(dst, &nw[w as usize * kp..][..kp]);
        }
        self.nk.copy_from_slice(nk);
        self.was.copy_from_slice(z);
        let c = Counts { k: nk.len(), nd, nw: &mut self.nw, nk: &mut self.nk };
        let t = Tokens { objects: &self.objects, z, starts: &self.starts };
        super::sweeps_laid_out(layout, 1, rng, pr, c, t, 0);
        // The moves, not the rows: fewer numbers than the rows hold. Every
        // token is written and only a move kept, as whether a token moved
        // is a coin flip no branch predicts.
        let mut m = 0;
        let moved = &mut self.moved[..z.len()];
        for (j, (&old, &new)) in self.was.iter().zip(&*z).enumerate() {
            moved[m] = j as u32;
            m += (old != new) as usize;
        }
        self.n_moved = m;
        for (n, &f) in self.nk.iter_mut().zip(nk) {
            *n = n.wrapping_sub(f);
        }
    }
}

/// `dst = src` for rows of a few blocks of four: whole-block moves, where
/// a `copy_from_slice` of a short row is a call to `memmove`.
#[inline]
fn copy_row(dst: &mut [u32], src: &[u32]) {
    if dst.len().is_multiple_of(4) {
        for (d, s) in dst.chunks_exact_mut(4).zip(src.chunks_exact(4)) {
            let s: [u32; 4] = s.try_into().expect("a block of four");
            d.copy_from_slice(&s);
        }
    } else {
        dst.copy_from_slice(src);
    }
}

/// Runs `f` on a rayon pool of `threads` threads, which the block sweep then
/// shares its pieces out on. Should the pool fail to start, `f` runs on the
/// calling thread's pool instead: the same result, as the block sweep's
/// output does not depend on the thread count.
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    match rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_counts_are_powers_of_two_by_size_alone() {
        assert_eq!(block_count(0), (1, 1));
        assert_eq!(block_count(5000), (1, 4));
        assert_eq!(block_count(16_384), (1, 16));
        assert_eq!(block_count(32_767), (1, 16));
        assert_eq!(block_count(32_768), (2, 16));
        assert_eq!(block_count(70_000), (4, 16));
        assert_eq!(block_count(86_577), (4, 16));
        assert_eq!(block_count(144_000), (8, 16));
        assert_eq!(block_count(10_000_000), (16, 16));
    }

    #[test]
    fn pieces_cover_every_scene_once_in_order() {
        // Scenes of 0..40 tokens, some empty, 2,600 tokens in all: 1 block, 2 rounds.
        let lens: Vec<usize> = (0..130).map(|i| (i * 7) % 41).collect();
        let mut starts = vec![0];
        for l in &lens {
            starts.push(starts.last().unwrap() + l);
        }
        let n = *starts.last().unwrap();
        let objects: Vec<u32> = (0..n as u32).map(|i| (i * 13) % 50).collect();
        let b = Blocks::new(&objects, &starts, 3, 50);
        let (blocks, rounds) = block_count(n);
        assert_eq!((b.pieces.len(), b.rounds), (blocks * rounds, rounds));
        let mut next = 0..0;
        for p in &b.pieces {
            assert_eq!(p.scenes.start, next.end);
            assert_eq!(p.tokens.start, starts[p.scenes.start]);
            next = p.scenes.clone();
            for (j, &r) in p.objects.iter().enumerate() {
                assert_eq!(p.rows[r as usize], objects[p.tokens.start + j]);
            }
        }
        assert_eq!(next.end, lens.len());
    }
}
