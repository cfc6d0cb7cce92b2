//! The nearest training scenes, the third model-free baseline of scene
//! reasoning: a scene is answered from the training scenes most like it, by
//! cosine similarity of their sets of objects, each neighbour weighted by its
//! similarity. Owns the inverted index and the two scores; like
//! [`super::baselines`], it exists to be measured against.

use cinet::reasoning::missing::top_n;
use cinet::reasoning::{distinct, Memory};

use super::baselines::Popularity;

/// The training scenes most like a query, by cosine on distinct objects:
/// sim(q, n) = |q ∩ n| / sqrt(|q| |n|).
///
/// With N(q) the `k` most similar training scenes sharing an object with q
/// (ties to the earlier scene) and h(o, q) = Σ_{n ∈ N(q)} sim(q, n) [o ∈ n]:
///
/// - missing: score(o) = h(o, s) + p(o)·1e-9 for o not in s, largest first
///   (popularity only breaks ties, so objects no neighbour holds come in
///   the order of popularity);
/// - outlier: score(o) = (h(o, s∖o) + p(o)) / (Σ_{n ∈ N(s∖o)} sim + 1), the
///   similarity-weighted share of the rest's neighbours that hold o,
///   smoothed towards popularity by one pseudo-scene as co-occurrence is;
///   lowest named.
#[derive(Debug, Clone, PartialEq)]
pub struct Neighbours {
    popularity: Popularity,
    /// The training scenes, recalled by [`Memory::nearest`].
    memory: Memory,
    objects: usize,
}

impl Neighbours {
    /// Indexes `scenes` (object ids below `objects`) for `k` neighbours a query.
    pub fn from_scenes(scenes: &[Vec<u32>], objects: usize, k: usize) -> Self {
        let popularity = Popularity::from_scenes(scenes, objects);
        Neighbours { popularity, memory: Memory::from_scenes(scenes, objects, k), objects }
    }

    /// The `top` objects not in `ids` that the scene's neighbours hold most.
    pub fn missing(&self, ids: &[u32], top: usize) -> Vec<(u32, f64)> {
        let given = distinct(ids);
        let mut scores: Vec<f64> =
            (0..self.objects as u32).map(|o| self.popularity.p(o) * 1e-9).collect();
        for (d, sim) in self.memory.nearest(&given) {
            self.memory.scene(d).iter().for_each(|&o| scores[o as usize] += sim);
        }
        top_n(&scores, top, |o| !given.contains(&o))
    }

    /// (id, score) per distinct id of `ids`; empty with fewer than two.
    pub fn outlier_scores(&self, ids: &[u32]) -> Vec<(u32, f64)> {
        let objects = distinct(ids);
        if objects.len() < 2 {
            return vec![];
        }
        objects
            .iter()
            .map(|&o| {
                let rest: Vec<u32> = objects.iter().copied().filter(|&x| x != o).collect();
                let (mut held, mut total) = (0.0, 0.0);
                for (d, sim) in self.memory.nearest(&rest) {
                    total += sim;
                    if self.memory.scene(d).contains(&o) {
                        held += sim;
                    }
                }
                (o, (held + self.popularity.p(o)) / (total + 1.0))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_are_the_most_similar_scenes_and_vote_by_similarity() {
        // 0, 1, 2 form a kitchen; 3, 4 an office; 5 is in one office scene.
        let train = vec![vec![0, 1, 2], vec![0, 1], vec![3, 4, 5], vec![3, 4], vec![0, 2, 2]];
        // The recall itself is `Memory::nearest`'s, tested there.
        let n = Neighbours::from_scenes(&train, 6, 2);
        // The kitchen's neighbours hold 2, not the office's objects.
        assert_eq!(n.missing(&[0, 1], 1)[0].0, 2);
        assert_eq!(n.missing(&[3], 1)[0].0, 4);
        // 4 among kitchen objects is the outlier; one object gives no answer.
        let scores = n.outlier_scores(&[0, 1, 4]);
        assert_eq!(cinet::reasoning::outlier::argmin(&scores), Some(4));
        assert!(n.outlier_scores(&[2, 2]).is_empty());
    }
}
