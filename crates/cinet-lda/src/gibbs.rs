//! The collapsed Gibbs step (Griffiths & Steyvers 2004) on raw count arrays:
//! a plain reference version and the fast one the models use. Both do the
//! same f32 arithmetic in the same order, so they agree bit for bit; the
//! equivalence test at the foot holds them to it. The model state lives in
//! [`crate::LdaModel`].
//!
//! For a token of object w in scene d, with the token's own count removed:
//! p(z = k) ∝ (n_dk + alpha) (n_wk + beta) / (n_k + V beta).

use crate::rng::Rng;

/// Sampling constants, in the kernels' precision.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Priors {
    pub alpha: f32,
    pub beta: f32,
    /// V * beta.
    pub vbeta: f32,
}

/// Count arrays: scene-major `nd` (D x K), object-major `nw` (V x K), `nk`.
pub(crate) struct Counts<'a> {
    pub k: usize,
    pub nd: &'a mut [u32],
    pub nw: &'a mut [u32],
    pub nk: &'a mut [u32],
}

/// Tokens of some scenes: object ids, their contexts, and scene boundaries
/// (`starts[i]..starts[i + 1]` are the tokens of scene `first + i`).
pub(crate) struct Tokens<'a> {
    pub objects: &'a [u32],
    pub z: &'a mut [u32],
    pub starts: &'a [usize],
}

/// The reference step, written for clarity: resamples the context of one
/// token of object `w` in the scene whose counts are `nd`.
pub(crate) fn resample_plain(
    rng: &mut Rng,
    pr: Priors,
    nd: &mut [u32],
    nw: &mut [u32],
    nk: &mut [u32],
    old: usize,
    cdf: &mut [f32],
) -> usize {
    nd[old] -= 1;
    nw[old] -= 1;
    nk[old] -= 1;
    let mut total = 0.0f32;
    for k in 0..nd.len() {
        let inv = 1.0 / (nk[k] as f32 + pr.vbeta);
        total += (nd[k] as f32 + pr.alpha) * (nw[k] as f32 + pr.beta) * inv;
        cdf[k] = total;
    }
    let u = rng.uniform_f32() * total;
    let mut new = 0;
    while new + 1 < cdf.len() && cdf[new] <= u {
        new += 1;
    }
    nd[new] += 1;
    nw[new] += 1;
    nk[new] += 1;
    new
}

/// One sweep of the reference step over `tokens`, scene `first` first.
#[cfg(test)]
pub(crate) fn sweep_plain(rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    let k = c.k;
    let mut cdf = vec![0.0f32; k];
    for (i, bounds) in t.starts.windows(2).enumerate() {
        let d = first + i;
        let nd = &mut c.nd[d * k..(d + 1) * k];
        for j in bounds[0]..bounds[1] {
            let w = t.objects[j] as usize;
            let nw = &mut c.nw[w * k..(w + 1) * k];
            t.z[j] = resample_plain(rng, pr, nd, nw, c.nk, t.z[j] as usize, &mut cdf) as u32;
        }
    }
}

/// One sweep, fast: the same draws as [`sweep_plain`].
///
/// Why it is faster: 1 / (n_k + V beta) is kept per context and refreshed
/// only for the two contexts a step changes, taking the division out of the
/// dependency chain; the sampled context is found by counting the cumulative
/// weights at or below u (branchless, and equal to the linear search because
/// the weights are positive, so the cumulative sums never decrease).
pub(crate) fn sweep_fast(rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    let k = c.k;
    let mut inv: Vec<f32> = c.nk.iter().map(|&n| 1.0 / (n as f32 + pr.vbeta)).collect();
    let mut cdf = vec![0.0f32; k];
    for (i, bounds) in t.starts.windows(2).enumerate() {
        let d = first + i;
        let nd = &mut c.nd[d * k..(d + 1) * k];
        for j in bounds[0]..bounds[1] {
            let w = t.objects[j] as usize;
            let nw = &mut c.nw[w * k..(w + 1) * k];
            let old = t.z[j] as usize;
            nd[old] -= 1;
            nw[old] -= 1;
            c.nk[old] -= 1;
            inv[old] = 1.0 / (c.nk[old] as f32 + pr.vbeta);
            let mut total = 0.0f32;
            for (((cd, &a), &b), &v) in cdf.iter_mut().zip(&*nd).zip(&*nw).zip(&inv) {
                total += (a as f32 + pr.alpha) * (b as f32 + pr.beta) * v;
                *cd = total;
            }
            let u = rng.uniform_f32() * total;
            let below: usize = cdf.iter().map(|&x| (x <= u) as usize).sum();
            let new = below.min(k - 1);
            nd[new] += 1;
            nw[new] += 1;
            c.nk[new] += 1;
            inv[new] = 1.0 / (c.nk[new] as f32 + pr.vbeta);
            t.z[j] = new as u32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small random state: counts consistent with random assignments.
    fn state(
        k: usize,
        v: usize,
        d: usize,
        len: usize,
        seed: u64,
    ) -> (Vec<u32>, Vec<u32>, Vec<usize>) {
        let mut rng = Rng::new(seed);
        let mut objects = vec![];
        let mut z = vec![];
        let mut starts = vec![0];
        for _ in 0..d {
            for _ in 0..len {
                objects.push(rng.below(v) as u32);
                z.push(rng.below(k) as u32);
            }
            starts.push(objects.len());
        }
        (objects, z, starts)
    }

    fn counts(k: usize, v: usize, objects: &[u32], z: &[u32], starts: &[usize]) -> [Vec<u32>; 3] {
        let d = starts.len() - 1;
        let (mut nd, mut nw, mut nk) = (vec![0; d * k], vec![0; v * k], vec![0; k]);
        for s in 0..d {
            for j in starts[s]..starts[s + 1] {
                let (w, c) = (objects[j] as usize, z[j] as usize);
                nd[s * k + c] += 1;
                nw[w * k + c] += 1;
                nk[c] += 1;
            }
        }
        [nd, nw, nk]
    }

    #[test]
    fn fast_and_plain_sweeps_agree_bit_for_bit() {
        for (k, seed) in [(1, 1), (2, 2), (3, 3), (10, 4), (17, 5)] {
            let (objects, z0, starts) = state(k, 40, 30, 25, seed);
            let pr = Priors { alpha: 0.9, beta: 0.01, vbeta: 0.4 };
            let run = |fast: bool| {
                let mut z = z0.clone();
                let [mut nd, mut nw, mut nk] = counts(k, 40, &objects, &z, &starts);
                let mut rng = Rng::new(99);
                for _ in 0..5 {
                    let c = Counts { k, nd: &mut nd, nw: &mut nw, nk: &mut nk };
                    let t = Tokens { objects: &objects, z: &mut z, starts: &starts };
                    if fast {
                        sweep_fast(&mut rng, pr, c, t, 0)
                    } else {
                        sweep_plain(&mut rng, pr, c, t, 0)
                    }
                }
                (z, nd, nw, nk)
            };
            let (a, b) = (run(false), run(true));
            assert_eq!(a, b, "k = {k}");
            // And the counts still describe the assignments.
            assert_eq!(counts(k, 40, &objects, &a.0, &starts), [a.1, a.2, a.3]);
        }
    }

    #[test]
    fn the_step_follows_the_conditional() {
        // One token alone in its scene, k = 3: the draws follow
        // (0 + alpha)(n_wk + beta)/(n_k + V beta) exactly.
        let pr = Priors { alpha: 1.0, beta: 1.0, vbeta: 2.0 };
        let mut rng = Rng::new(5);
        let mut hits = [0usize; 3];
        let mut cdf = [0.0; 3];
        let n = 200_000;
        let (mut nd, mut nw, mut nk) = ([1, 0, 0], [1, 3, 0], [5, 6, 2]);
        for _ in 0..n {
            let z = resample_plain(&mut rng, pr, &mut nd, &mut nw, &mut nk, 0, &mut cdf);
            hits[z] += 1;
            // Put the token back on context 0 for the next draw.
            nd[z] -= 1;
            nw[z] -= 1;
            nk[z] -= 1;
            nd[0] += 1;
            nw[0] += 1;
            nk[0] += 1;
        }
        // With the token removed: nw = [0, 3, 0], nk = [4, 6, 2].
        let w = [1.0 * 1.0 / 6.0, 1.0 * 4.0 / 8.0, 1.0 * 1.0 / 4.0];
        let s: f64 = w.iter().sum();
        for c in 0..3 {
            let got = hits[c] as f64 / n as f64;
            assert!((got - w[c] / s).abs() < 0.005, "context {c}: {got} vs {}", w[c] / s);
        }
    }
}
