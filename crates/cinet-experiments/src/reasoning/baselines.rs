//! The model-free baselines scene reasoning is measured against: object
//! popularity and pairwise co-occurrence, counted over training scenes of
//! object ids. Owns the counting and the two scores; the LDA answers are
//! `cinet::reasoning`'s (`missing`, `outlier`). Not for a robot's queries:
//! these exist to be measured against.

use cinet::reasoning::distinct;
use cinet::reasoning::missing::top_n;

/// Object popularity: df(o), the number of training scenes that hold o.
///
/// - missing: the objects not in the scene, by df(o), largest first (ties to
///   the lower id); the reported score is df(o) / D;
/// - outlier: score(o) = df(o) / D, the least popular object is named.
#[derive(Debug, Clone, PartialEq)]
pub struct Popularity {
    df: Vec<u32>,
    scenes: usize,
}

impl Popularity {
    /// Counts over `scenes` (object ids below `objects`; repeats in a scene count once).
    pub fn from_scenes(scenes: &[Vec<u32>], objects: usize) -> Self {
        let mut df = vec![0u32; objects];
        for s in scenes {
            distinct(s).iter().for_each(|&o| df[o as usize] += 1);
        }
        Popularity { df, scenes: scenes.len() }
    }

    /// p(o) = df(o) / D, the share of training scenes holding `o`.
    pub fn p(&self, o: u32) -> f64 {
        self.df[o as usize] as f64 / self.scenes.max(1) as f64
    }

    /// The `top` most popular objects not in `ids`, as (id, p(o)).
    pub fn missing(&self, ids: &[u32], top: usize) -> Vec<(u32, f64)> {
        let scores: Vec<f64> = (0..self.df.len() as u32).map(|o| self.p(o)).collect();
        top_n(&scores, top, |o| !ids.contains(&o))
    }

    /// (id, p(o)) per distinct id of `ids`; empty with fewer than two.
    pub fn outlier_scores(&self, ids: &[u32]) -> Vec<(u32, f64)> {
        let objects = distinct(ids);
        if objects.len() < 2 {
            return vec![];
        }
        objects.into_iter().map(|o| (o, self.p(o))).collect()
    }
}

/// Pairwise co-occurrence, n(a, b) = training scenes holding both a and b,
/// stored sparsely (each object's partners, sorted by id).
///
/// The conditional is smoothed towards popularity by one pseudo-scene:
///
/// P(o | o') = (n(o, o') + p(o)) / (df(o') + 1),  p(o) = df(o) / D,
///
/// - missing: score(o) = mean over distinct o' in s of P(o | o'), for o not
///   in s, largest first (an empty scene gets p(o)/1: popularity);
/// - outlier: score(o) = mean over distinct o' in s∖o of P(o | o'), lowest
///   named (the object the others predict least).
#[derive(Debug, Clone, PartialEq)]
pub struct Cooccurrence {
    popularity: Popularity,
    partners: Vec<Vec<(u32, u32)>>,
}

impl Cooccurrence {
    /// Counts over `scenes` (object ids below `objects`; repeats count once).
    pub fn from_scenes(scenes: &[Vec<u32>], objects: usize) -> Self {
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        for s in scenes {
            let d = distinct(s);
            for &a in &d {
                pairs.extend(d.iter().filter(|&&b| b != a).map(|&b| (a, b)));
            }
        }
        pairs.sort_unstable();
        let mut partners = vec![Vec::new(); objects];
        for run in pairs.chunk_by(|x, y| x == y) {
            let (a, b) = run[0];
            partners[a as usize].push((b, run.len() as u32));
        }
        Cooccurrence { popularity: Popularity::from_scenes(scenes, objects), partners }
    }

    /// n(a, b): training scenes holding both (0 for a = b is not special-cased:
    /// pairs are only counted between distinct objects).
    pub fn count(&self, a: u32, b: u32) -> u32 {
        let row = &self.partners[a as usize];
        row.binary_search_by_key(&b, |x| x.0).map_or(0, |i| row[i].1)
    }

    /// P(o | given), smoothed as the type says.
    pub fn p_given(&self, o: u32, given: u32) -> f64 {
        let df = self.popularity.df[given as usize] as f64;
        (self.count(given, o) as f64 + self.popularity.p(o)) / (df + 1.0)
    }

    /// The `top` objects not in `ids` that the scene's objects predict best.
    pub fn missing(&self, ids: &[u32], top: usize) -> Vec<(u32, f64)> {
        let given = distinct(ids);
        let v = self.partners.len();
        let mut scores = vec![0.0; v];
        for &g in &given {
            let inv = 1.0 / (self.popularity.df[g as usize] as f64 + 1.0);
            for &(o, n) in &self.partners[g as usize] {
                scores[o as usize] += n as f64 * inv;
            }
        }
        // The smoothing term p(o)/(df(g)+1), summed over g, then the mean.
        // An empty scene gets p(o) itself: popularity.
        let smooth: f64 = if given.is_empty() {
            1.0
        } else {
            given.iter().map(|&g| 1.0 / (self.popularity.df[g as usize] as f64 + 1.0)).sum()
        };
        let m = given.len().max(1) as f64;
        for (o, s) in scores.iter_mut().enumerate() {
            *s = (*s + self.popularity.p(o as u32) * smooth) / m;
        }
        top_n(&scores, top, |o| !given.contains(&o))
    }

    /// (id, score) per distinct id of `ids`; empty with fewer than two.
    pub fn outlier_scores(&self, ids: &[u32]) -> Vec<(u32, f64)> {
        let objects = distinct(ids);
        if objects.len() < 2 {
            return vec![];
        }
        let m = (objects.len() - 1) as f64;
        objects
            .iter()
            .map(|&o| {
                let s: f64 = objects.iter().filter(|&&g| g != o).map(|&g| self.p_given(o, g)).sum();
                (o, s / m)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenes() -> Vec<Vec<u32>> {
        // 0 and 1 always together; 2 with 3; 0 is the most popular.
        vec![vec![0, 1], vec![0, 1, 0], vec![2, 3], vec![0, 1, 2, 3], vec![0]]
    }

    #[test]
    fn popularity_counts_scenes_not_tokens() {
        let p = Popularity::from_scenes(&scenes(), 5);
        assert_eq!(p.p(0), 4.0 / 5.0);
        assert_eq!(p.p(4), 0.0);
        let m = p.missing(&[0], 2);
        assert_eq!(m, vec![(1, 3.0 / 5.0), (2, 2.0 / 5.0)]);
        assert!(p.outlier_scores(&[1, 1]).is_empty());
    }

    #[test]
    fn cooccurrence_matches_a_brute_force_count_and_ranks_partners_first() {
        let sc = scenes();
        let c = Cooccurrence::from_scenes(&sc, 5);
        for a in 0..5u32 {
            for b in 0..5u32 {
                let want = sc.iter().filter(|s| a != b && s.contains(&a) && s.contains(&b)).count();
                assert_eq!(c.count(a, b) as usize, want, "n({a}, {b})");
            }
        }
        assert_eq!(c.missing(&[2], 1)[0].0, 3);
        assert_eq!(c.missing(&[1], 1)[0].0, 0);
        // The slow definition agrees with the sparse sum.
        for (o, s) in c.missing(&[0, 2], 5) {
            let want = (c.p_given(o, 0) + c.p_given(o, 2)) / 2.0;
            assert!((s - want).abs() < 1e-12, "{o}: {s} vs {want}");
        }
        // Empty scene: popularity.
        assert_eq!(c.missing(&[], 1)[0].0, 0);
        // 4 never co-occurs with 0 or 1: it is the outlier.
        let scores = c.outlier_scores(&[0, 1, 4]);
        assert_eq!(cinet::reasoning::outlier::argmin(&scores), Some(4));
    }
}
