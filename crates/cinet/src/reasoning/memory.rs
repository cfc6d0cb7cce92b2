//! Scene memory: the scenes a model learned from, recalled by likeness to a
//! query, as a second answer about objects beside the contexts'. Owns the
//! index, the recall and the answer it gives; mixing that answer with the
//! contexts' is [`super::Ensemble::with_memory`]'s. Not for theta or
//! `infer`: a scene's neighbours are no context.
//!
//! Why: contexts are a few averages, and a real scene of eight objects is
//! often better told by the handful of remembered scenes most like it. On
//! SUN RGB-D's training split (five folds, 5,217 held-out queries,
//! `bench/scene_memory_cv.sh`) the contexts of a K = 21 model alone put the
//! removed object in the top 5 in 0.412 of queries and name a uniformly
//! drawn intruder in 0.738; mixed with this answer at the defaults below,
//! 0.445 and 0.757.

use cinet_lda::LdaModel;

use super::distinct;

/// Remembered scenes that answer a query where a caller does not say.
pub const DEFAULT_NEIGHBOURS: usize = 200;
/// The power a neighbour's similarity is raised to before it votes: the
/// nearest scenes count far more than the 200th.
pub const DEFAULT_SHARPNESS: f64 = 4.0;
/// The memory's share of a mixed answer (the contexts' is the rest).
pub const DEFAULT_SHARE: f64 = 0.8;

/// The scenes a model holds, indexed for recall by cosine similarity of
/// their sets of objects, sim(q, n) = |q ∩ n| / sqrt(|q| |n|).
///
/// # Definition
/// With N(q) the `neighbours` scenes most similar to the distinct objects q
/// among those sharing an object with it (ties to the earlier scene) and
/// w_n = sim(q, n)^sharpness,
///
/// p_mem(o | q) = Σ_{n ∈ N(q)} w_n [o ∈ n] / Σ_{n ∈ N(q)} w_n |n|,
///
/// the chance that an object drawn from a neighbour, picked by weight, is
/// o: a distribution over the objects, as the contexts' p(o|s) is. A query
/// that shares no object with any scene has no answer (`None`).
#[derive(Debug, Clone, PartialEq)]
pub struct Memory {
    /// Each scene's distinct objects.
    scenes: Vec<Vec<u32>>,
    /// For each object, the scenes that hold it, ascending.
    postings: Vec<Vec<u32>>,
    neighbours: usize,
    sharpness: f64,
}

impl Memory {
    /// Indexes `scenes` (object ids below `objects`; repeats count once) for
    /// recall of `neighbours` scenes a query, at [`DEFAULT_SHARPNESS`].
    pub fn from_scenes(scenes: &[Vec<u32>], objects: usize, neighbours: usize) -> Self {
        let scenes: Vec<Vec<u32>> = scenes.iter().map(|s| distinct(s)).collect();
        let mut postings = vec![Vec::new(); objects];
        for (d, s) in scenes.iter().enumerate() {
            s.iter().for_each(|&o| postings[o as usize].push(d as u32));
        }
        Memory { scenes, postings, neighbours, sharpness: DEFAULT_SHARPNESS }
    }

    /// The scenes `model` holds, over its vocabulary.
    pub fn from_model(model: &LdaModel, neighbours: usize) -> Self {
        let scenes: Vec<Vec<u32>> =
            (0..model.scenes()).map(|d| model.scene_objects(d).to_vec()).collect();
        Memory::from_scenes(&scenes, model.vocabulary().len(), neighbours)
    }

    /// The same memory with similarities raised to `sharpness` (> 0; 1
    /// votes by similarity itself).
    pub fn with_sharpness(mut self, sharpness: f64) -> Self {
        self.sharpness = sharpness;
        self
    }

    /// The number of scenes remembered.
    pub fn scenes(&self) -> usize {
        self.scenes.len()
    }

    /// The distinct objects of remembered scene `d`.
    pub fn scene(&self, d: usize) -> &[u32] {
        &self.scenes[d]
    }

    /// The scenes recalled a query.
    pub fn neighbours(&self) -> usize {
        self.neighbours
    }

    /// The most similar scenes to the distinct objects `query`, as (scene,
    /// similarity), most similar first, ties to the earlier scene; only
    /// scenes sharing an object with the query.
    pub fn nearest(&self, query: &[u32]) -> Vec<(usize, f64)> {
        // A dense count over the scenes, and the scenes it touched: cheaper
        // than a map where common objects (wall, floor) reach most scenes.
        let mut overlap = vec![0u32; self.scenes.len()];
        let mut touched = Vec::new();
        for &o in query {
            for &d in &self.postings[o as usize] {
                if overlap[d as usize] == 0 {
                    touched.push(d);
                }
                overlap[d as usize] += 1;
            }
        }
        let q = query.len() as f64;
        let mut near: Vec<(usize, f64)> = touched
            .into_iter()
            .map(|d| {
                let (d, n) = (d as usize, overlap[d as usize] as f64);
                (d, n / (q * self.scenes[d].len() as f64).sqrt())
            })
            .collect();
        let order = |a: &(usize, f64), b: &(usize, f64)| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0));
        if self.neighbours < near.len() {
            near.select_nth_unstable_by(self.neighbours, order);
            near.truncate(self.neighbours);
        }
        near.sort_by(order);
        near
    }

    /// p_mem(o | query) for every object o, as the type defines it; `None`
    /// where no remembered scene shares an object with `query` (ids; repeats
    /// count once).
    pub fn p_objects(&self, query: &[u32]) -> Option<Vec<f64>> {
        let query = distinct(query);
        let mut p = vec![0.0; self.postings.len()];
        let mut total = 0.0;
        for (d, sim) in self.nearest(&query) {
            let w = sim.powf(self.sharpness);
            self.scenes[d].iter().for_each(|&o| p[o as usize] += w);
            total += w * self.scenes[d].len() as f64;
        }
        if total <= 0.0 {
            return None;
        }
        p.iter_mut().for_each(|x| *x /= total);
        Some(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recall_weighs_the_nearest_scenes_and_answers_a_distribution() {
        // 0, 1, 2 form a kitchen; 3, 4 an office; 5 is in one office scene.
        let scenes = vec![vec![0, 1, 2], vec![0, 1], vec![3, 4, 5], vec![3, 4], vec![0, 2, 2]];
        let m = Memory::from_scenes(&scenes, 7, 2);
        let near = m.nearest(&[0, 1]);
        // [0, 1] itself (cosine 1), then [0, 1, 2] (2 / sqrt(6)).
        assert_eq!(near.iter().map(|x| x.0).collect::<Vec<_>>(), vec![1, 0]);
        assert!((near[1].1 - 2.0 / 6f64.sqrt()).abs() < 1e-12);
        let p = m.p_objects(&[0, 1, 1]).unwrap();
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // By hand: w = 1 and (2/sqrt 6)^4 = 4/9, over 1·2 + (4/9)·3 objects.
        let w = 4.0 / 9.0;
        assert!((p[2] - w / (2.0 + 3.0 * w)).abs() < 1e-12, "{}", p[2]);
        assert_eq!((p[3], p[4], p[5]), (0.0, 0.0, 0.0));
        // Sharpness 1 votes by similarity itself: the second scene counts more.
        let flat = Memory::from_scenes(&scenes, 7, 2).with_sharpness(1.0).p_objects(&[0, 1]);
        assert!(flat.unwrap()[2] > p[2]);
        // An office query recalls the office; an object no scene holds, nothing.
        assert!(m.p_objects(&[3]).unwrap()[4] > 0.3);
        assert_eq!(m.p_objects(&[6]), None);
        assert_eq!(m.p_objects(&[]), None);
        assert_eq!((m.scenes(), m.scene(4), m.neighbours()), (5, &[0, 2][..], 2));
    }
}
