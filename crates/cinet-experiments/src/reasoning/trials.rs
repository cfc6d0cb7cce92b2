//! The trials of `reproduce reasoning` and how a method is scored on them:
//! a test scene with one known object removed (what is missing?) and the same
//! scene with an intruder added, drawn uniformly or by popularity (what is
//! out of context?).
//!
//! For: drawing the trials once, so every method sees the same ones, and the
//! accuracies over them. Not for: the methods' answers themselves (LDA's are
//! `cinet::reasoning`'s, the baselines' [`super::baselines`]').

use cinet::reasoning::distinct;
use cinet::reasoning::outlier::argmin;
use cinet_lda::rng::{derive_seed, Rng};

use super::baselines::Popularity;

/// One test trial: a scene's known objects with one removed, and intruders.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Trial {
    /// The scene of the pool drawn from: trials of one scene are not
    /// independent draws ([`Paired`]).
    pub(super) scene: usize,
    pub(super) rest: Vec<u32>,
    pub(super) removed: u32,
    /// rest with a uniform intruder inserted, and the intruder.
    pub(super) uniform: (Vec<u32>, u32),
    /// rest with a popularity-drawn intruder inserted, and the intruder.
    pub(super) popular: (Vec<u32>, u32),
}

/// Draws the trials: scenes with at least two distinct known objects, in
/// order, repeated (with fresh draws) until there are `min_trials`. A scene
/// that holds every object of the vocabulary has no intruder to draw, and is
/// left out.
pub(crate) fn make_trials(
    scenes: &[Vec<u32>],
    pop: &Popularity,
    v: usize,
    min: usize,
    seed: u64,
) -> Vec<Trial> {
    let pool: Vec<Vec<u32>> =
        scenes.iter().map(|s| distinct(s)).filter(|s| is_pool(s, v)).collect();
    if pool.is_empty() {
        return vec![];
    }
    let repeats = min.div_ceil(pool.len()).max(1);
    let weights: Vec<f64> = (0..v as u32).map(|o| pop.p(o)).collect();
    let mut trials = Vec::with_capacity(repeats * pool.len());
    for r in 0..repeats {
        for (i, s) in pool.iter().enumerate() {
            let mut rng = Rng::new(derive_seed(seed, (r * pool.len() + i) as u64));
            let mut rest = s.clone();
            let removed = rest.remove(rng.below(rest.len()));
            let absent = |o: u32| !s.contains(&o);
            let uniform = loop {
                let o = rng.below(v) as u32;
                if absent(o) {
                    break o;
                }
            };
            let popular = draw_weighted(&weights, &mut rng, absent);
            let with = |o: u32, rng: &mut Rng| {
                let mut x = rest.clone();
                x.insert(rng.below(x.len() + 1), o);
                (x, o)
            };
            let (uniform, popular) = (with(uniform, &mut rng), with(popular, &mut rng));
            trials.push(Trial { scene: i, rest, removed, uniform, popular });
        }
    }
    trials
}

/// Whether a scene's distinct objects (of a vocabulary of `v`) can make a
/// trial: two or more to remove one from, and one absent to intrude.
fn is_pool(distinct: &[u32], v: usize) -> bool {
    distinct.len() >= 2 && distinct.len() < v
}

/// The scenes [`make_trials`] draws from.
pub(crate) fn pool_size(scenes: &[Vec<u32>], v: usize) -> usize {
    scenes.iter().filter(|s| is_pool(&distinct(s), v)).count()
}

/// An index drawn with probability ∝ `w`, among those `keep` allows.
fn draw_weighted(w: &[f64], rng: &mut Rng, keep: impl Fn(u32) -> bool) -> u32 {
    let total: f64 = (0..w.len() as u32).filter(|&o| keep(o)).map(|o| w[o as usize]).sum();
    let mut u = rng.uniform() * total;
    let mut last = 0;
    for o in (0..w.len() as u32).filter(|&o| keep(o)) {
        last = o;
        u -= w[o as usize];
        if u < 0.0 {
            return o;
        }
    }
    last
}

/// The scene sizes the results are also given by: the distinct known objects
/// of the test scene before the removal, from..=to. Rich scenes are where
/// counting pairs has the most to count.
pub const SIZE_BUCKETS: [(usize, usize); 3] = [(2, 4), (5, 9), (10, usize::MAX)];

impl Trial {
    /// The index into [`SIZE_BUCKETS`] of this trial's scene.
    fn bucket(&self) -> usize {
        let n = self.rest.len() + 1;
        SIZE_BUCKETS
            .iter()
            .position(|&(a, b)| (a..=b).contains(&n))
            .expect("scenes hold two or more")
    }
}

/// The trials in each of [`SIZE_BUCKETS`].
pub(super) fn bucket_sizes(trials: &[Trial]) -> [usize; 3] {
    let mut n = [0; 3];
    trials.iter().for_each(|t| n[t.bucket()] += 1);
    n
}

/// Hits over all trials and by size bucket, as shares.
fn shares(trials: &[Trial], hit: impl Fn(usize) -> bool) -> (f64, [f64; 3]) {
    let (mut all, mut by) = (0usize, [0usize; 3]);
    for (i, t) in trials.iter().enumerate() {
        if hit(i) {
            all += 1;
            by[t.bucket()] += 1;
        }
    }
    let n = bucket_sizes(trials);
    let share = |h: usize, n: usize| h as f64 / n.max(1) as f64;
    (share(all, trials.len()), std::array::from_fn(|b| share(by[b], n[b])))
}

/// A ranker's missing-object scores over the trials.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MissingScore {
    /// Top-1, top-5 and top-10 accuracy.
    pub top: [f64; 3],
    /// Top-5 by size bucket.
    pub top5_by_size: [f64; 3],
    /// Whether each trial's removed object was in the top 5.
    pub hits: Vec<bool>,
}

/// An outlier scorer's scores over the trials.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct OutlierScore {
    /// Share of trials whose uniform intruder is named.
    pub uniform: f64,
    /// The same for the popularity-drawn intruder.
    pub popular: f64,
    /// The uniform share by size bucket.
    pub uniform_by_size: [f64; 3],
    /// Whether each trial's uniform intruder was named.
    pub hits: Vec<bool>,
}

/// Top-1/5/10 accuracy of a ranker over the trials, and top-5 by size bucket.
pub(crate) fn missing_accuracy(
    trials: &[Trial],
    rank: impl Fn(usize, &[u32]) -> Vec<(u32, f64)>,
) -> MissingScore {
    let pos: Vec<Option<usize>> = trials
        .iter()
        .enumerate()
        .map(|(i, t)| rank(i, &t.rest).iter().position(|&(o, _)| o == t.removed))
        .collect();
    let at = |n: usize| shares(trials, |i| pos[i].is_some_and(|p| p < n));
    let five = at(5);
    MissingScore {
        top: [at(1).0, five.0, at(10).0],
        top5_by_size: five.1,
        hits: pos.iter().map(|p| p.is_some_and(|p| p < 5)).collect(),
    }
}

/// Share of trials whose intruder is named, for the uniform and popular
/// draws, and for the uniform draw by size bucket.
pub(crate) fn outlier_accuracy(
    trials: &[Trial],
    score: impl Fn(usize, &[u32]) -> Vec<(u32, f64)>,
) -> OutlierScore {
    let named = |i: usize, (s, o): &(Vec<u32>, u32)| argmin(&score(i, s)) == Some(*o);
    let (u, p): (Vec<bool>, Vec<bool>) = trials
        .iter()
        .enumerate()
        .map(|(i, t)| (named(i, &t.uniform), named(i, &t.popular)))
        .unzip();
    let (uniform, uniform_by_size) = shares(trials, |i| u[i]);
    OutlierScore { uniform, popular: shares(trials, |i| p[i]).0, uniform_by_size, hits: u }
}

/// One method's accuracy less another's on the same trials, with the 95%
/// half-width of that difference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paired {
    /// Mean of the per-trial differences (hit 1, miss 0).
    pub diff: f64,
    /// 1.96 standard errors of it. The errors are clustered by test scene:
    /// a scene reused with fresh draws gives trials that share its objects,
    /// so they count as one draw, not several.
    pub half: f64,
}

/// `a`'s hits against `b`'s over the same `trials`.
pub(crate) fn paired(trials: &[Trial], a: &[bool], b: &[bool]) -> Paired {
    let n = trials.len().max(1) as f64;
    let d: Vec<f64> = a.iter().zip(b).map(|(&x, &y)| x as u8 as f64 - y as u8 as f64).collect();
    let diff = d.iter().sum::<f64>() / n;
    let scenes = trials.iter().map(|t| t.scene + 1).max().unwrap_or(0);
    let (mut by_scene, mut drawn) = (vec![0.0; scenes], vec![false; scenes]);
    for (t, x) in trials.iter().zip(&d) {
        by_scene[t.scene] += x - diff;
        drawn[t.scene] = true;
    }
    let clusters = drawn.iter().filter(|&&x| x).count() as f64;
    // The small-sample factor of the usual cluster-robust error, so that one
    // trial a scene gives the familiar sd/sqrt(n).
    let scale = (clusters / (clusters - 1.0).max(1.0)).sqrt();
    let se = by_scene.iter().map(|x| x * x).sum::<f64>().sqrt() / n * scale;
    Paired { diff, half: 1.96 * se }
}

/// One method's hits on the two tasks, trial by trial: missing top-5 and
/// the uniform intruder.
pub(crate) type Hits = (Vec<bool>, Vec<bool>);

/// `hits`' lead over `base`'s on both tasks ([`paired`]); none unless both
/// cover every one of the `trials` and there are some.
pub(crate) fn lead(trials: &[Trial], hits: &Hits, base: &Hits) -> Option<(Paired, Paired)> {
    let n = trials.len();
    let whole = |h: &Hits| h.0.len() == n && h.1.len() == n;
    (n > 0 && whole(hits) && whole(base))
        .then(|| (paired(trials, &hits.0, &base.0), paired(trials, &hits.1, &base.1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_of_every_object_is_no_trial() {
        // Over three objects, the first two scenes leave no intruder to draw.
        let scenes = vec![vec![0, 1, 2], vec![2, 1, 0, 1], vec![0, 1]];
        let pop = Popularity::from_scenes(&scenes, 3);
        let trials = make_trials(&scenes, &pop, 3, 4, 7);
        assert_eq!(trials.len(), 4, "the third scene, drawn four times");
        assert!(trials.iter().all(|t| t.uniform.1 == 2 && t.popular.1 == 2));
        assert!(make_trials(&scenes[..2], &pop, 3, 4, 7).is_empty());
        assert_eq!(pool_size(&scenes, 3), 1);
    }

    #[test]
    fn accuracies_are_also_given_by_scene_size() {
        // One scene in each bucket: 3, 6 and 12 distinct objects of 20.
        let scenes: Vec<Vec<u32>> = [3u32, 6, 12].iter().map(|&n| (0..n).collect()).collect();
        let pop = Popularity::from_scenes(&scenes, 20);
        let trials = make_trials(&scenes, &pop, 20, 6, 7);
        assert_eq!(bucket_sizes(&trials), [2, 2, 2]);
        // A ranker that finds the removed object only in scenes of 5 or more.
        let removed: Vec<u32> = trials.iter().map(|t| t.removed).collect();
        let rank = |i: usize, rest: &[u32]| {
            if rest.len() + 1 >= 5 {
                vec![(removed[i], 1.0)]
            } else {
                vec![]
            }
        };
        let m = missing_accuracy(&trials, rank);
        assert_eq!(m.top, [4.0 / 6.0; 3]);
        assert_eq!(m.top5_by_size, [0.0, 1.0, 1.0]);
        // An outlier scorer that names the intruder only in the smallest scenes.
        let intruders: Vec<u32> = trials.iter().map(|t| t.uniform.1).collect();
        let score = |i: usize, s: &[u32]| {
            let small = s.len() <= 4;
            s.iter().map(|&o| (o, if small && o == intruders[i] { 0.0 } else { 1.0 })).collect()
        };
        let o = outlier_accuracy(&trials, score);
        assert_eq!((o.uniform, o.uniform_by_size), (2.0 / 6.0, [1.0, 0.0, 0.0]));
        assert_eq!(o.hits.iter().filter(|&&h| h).count(), 2);
    }

    #[test]
    fn a_paired_difference_counts_a_reused_scene_as_one_draw() {
        // Four scenes of three objects among ten.
        let scenes: Vec<Vec<u32>> = (0..4).map(|s| vec![s, s + 1, s + 2]).collect();
        let pop = Popularity::from_scenes(&scenes, 10);
        let close = |x: f64, y: f64| (x - y).abs() < 1e-12;
        // One trial a scene: the familiar 1.96 sd / sqrt(n) of d = 1, 0, 0, -1.
        let once = make_trials(&scenes, &pop, 10, 4, 3);
        let p = paired(&once, &[true, true, false, false], &[false, true, false, true]);
        assert!(close(p.diff, 0.0) && close(p.half, 1.96 * (2.0f64 / 3.0).sqrt() / 2.0), "{p:?}");
        // Each scene twice, its two trials agreeing: d = 1, 0, 0, -1 a scene.
        let twice = make_trials(&scenes, &pop, 10, 8, 3);
        assert_eq!(twice.len(), 8);
        let a: Vec<bool> = twice.iter().map(|t| t.scene == 0).collect();
        let b: Vec<bool> = twice.iter().map(|t| t.scene == 3).collect();
        let p = paired(&twice, &a, &b);
        // Clustered: sums 2, 0, 0, -2 over 8 trials; the trial-by-trial error
        // (sd of the eight d over sqrt(8)) would be smaller, as if the
        // repeats were new scenes.
        let naive = 1.96 * (4.0f64 / 7.0).sqrt() / 8f64.sqrt();
        assert!(close(p.half, 1.96 * 8f64.sqrt() / 8.0 * (4.0f64 / 3.0).sqrt()), "{p:?}");
        assert!(p.half > 1.5 * naive);
        // A method against itself: no difference, no width.
        assert_eq!(paired(&twice, &a, &a), Paired { diff: 0.0, half: 0.0 });
    }
}
