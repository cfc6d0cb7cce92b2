//! The synthetic worlds of `estimate`, `fig4` and `fig5`, and their sweeps.
//!
//! For: fixing which world each (true k, seed index) is, so every experiment
//! and every re-run sees the same ones, and sweeping many of them two at a
//! time. Not for: the worlds of a training set (`cinet::dataset` seeds those
//! through `derive_seed`, never with these seeds).

use cinet::context_model::ContextModelParams;
use cinet::net::IncrementNet;
use cinet_lda::synth::{sample_world, SceneSize, World, WorldParams};
use rayon::prelude::*;

use crate::sweep::{sweep, SweepPoint};
use crate::{Progress, Result};

/// The world of true k and seed index `s`, in one of the two corpus kinds.
/// Seeds are 9,000,000 + 1,000 k + s (+ 500 for presence-only): never those
/// of a training set, whose worlds are seeded through `derive_seed`.
pub(crate) fn world(k: usize, s: usize, scenes: usize, presence_only: bool) -> Result<World> {
    let mut p = WorldParams::new(k, scenes);
    p.seed = 9_000_000 + 1_000 * k as u64 + s as u64 + if presence_only { 500 } else { 0 };
    if presence_only {
        p.scene_size = SceneSize::Poisson(12.0);
        p.presence_only = true;
    }
    Ok(sample_world(&p)?)
}

/// Sweeps of the worlds `jobs` (true k, seed index), two at a time (one
/// thread each), each grown to `kmax(k)` contexts.
pub(crate) fn sweeps(
    jobs: &[(usize, usize)],
    scenes: usize,
    presence: bool,
    kmax: &(dyn Fn(usize) -> usize + Sync),
    nets: &[IncrementNet],
    progress: Progress,
) -> Result<Vec<Vec<SweepPoint>>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    pool.install(|| {
        jobs.par_iter()
            .map(|&(k, s)| {
                let w = world(k, s, scenes, presence)?;
                let pts = sweep(&w.corpus, ContextModelParams::default(), nets, kmax(k))?;
                progress(&format!("swept k = {k}, world {s}"));
                Ok(pts)
            })
            .collect()
    })
}
