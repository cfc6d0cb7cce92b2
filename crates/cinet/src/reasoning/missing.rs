//! "What is missing from this scene?": every object the model knows and the
//! scene lacks, ranked by p(o|s). Owns the ranking and its edge cases; the
//! fold-in is [`super::Reasoner`]'s. The model-free baselines it is measured
//! against are in `cinet-experiments` (they rank with [`top_n`] too).

use super::Reasoner;

/// The objects most likely missing from a scene, most likely first.
///
/// # Definition
/// With theta_s from fold-in of the scene's known labels (phi fixed; repeats
/// count twice), each known object o that is **not** in the scene gets
///
/// p(o|s) = Σ_c p(o|c) theta_sc,
///
/// and the `top` largest are returned, ties broken by the lower object id
/// (the model's column order). `p` is a probability of the next object drawn
/// from the scene's context mix; over all objects it sums to 1, so over the
/// candidates to at most 1.
///
/// Edge cases: an empty scene, or one with only unknown labels, gets the
/// prior theta (uniform), so the answer is the objects most probable overall
/// under a uniform mix of contexts. Unknown labels are left out of the
/// fold-in and listed in [`Missing::unknown`]; they are never candidates.
#[derive(Debug, Clone, PartialEq)]
pub struct Missing {
    /// (object label, p(o|s)), at most `top` of them, largest p first.
    pub missing: Vec<(String, f64)>,
    /// Labels of the scene the model never saw, in input order.
    pub unknown: Vec<String>,
}

impl Reasoner {
    /// The `top` objects most likely missing from the scene `labels`; see [`Missing`].
    pub fn missing<S: AsRef<str>>(&self, labels: &[S], top: usize, seed: u64) -> Missing {
        let r = self.resolve(labels);
        let ranked = self.missing_ids(&r.ids, top, seed);
        let v = self.vocabulary();
        Missing {
            missing: ranked.into_iter().map(|(o, p)| (v.label(o).to_owned(), p)).collect(),
            unknown: r.unknown,
        }
    }

    /// [`Reasoner::missing`] on known ids: (object id, p(o|s)), largest first.
    pub fn missing_ids(&self, ids: &[u32], top: usize, seed: u64) -> Vec<(u32, f64)> {
        let theta = self.theta_ids(ids, seed);
        let v = self.vocabulary().len();
        let mut present = vec![false; v];
        ids.iter().for_each(|&o| present[o as usize] = true);
        let scores: Vec<f64> = (0..v as u32).map(|o| self.p_object(o, &theta)).collect();
        top_n(&scores, top, |o| !present[o as usize])
    }
}

/// The `n` largest `scores` among ids that `keep`, as (id, score), largest
/// first, ties to the lower id. Partial selection: O(V + n log n).
pub fn top_n(scores: &[f64], n: usize, keep: impl Fn(u32) -> bool) -> Vec<(u32, f64)> {
    let mut cand: Vec<(u32, f64)> =
        (0..scores.len() as u32).filter(|&o| keep(o)).map(|o| (o, scores[o as usize])).collect();
    let order = |a: &(u32, f64), b: &(u32, f64)| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0));
    if n < cand.len() {
        cand.select_nth_unstable_by(n, order);
        cand.truncate(n);
    }
    cand.sort_by(order);
    cand
}

#[cfg(test)]
mod tests {
    use super::super::{test_world, FoldInMethod};
    use super::*;
    use cinet_lda::rng::Rng;

    #[test]
    fn a_removed_object_is_recovered_in_the_top_five_nearly_always() {
        let (world, model) = test_world::world_and_model(5, 11);
        for method in [FoldInMethod::FixedPoint, FoldInMethod::Gibbs] {
            let r = Reasoner::new(&model, method);
            let mut rng = Rng::new(5);
            let (mut hits, mut trials) = (0, 0);
            for (labels, _) in &world.scenes {
                let mut ids = r.resolve(labels).ids;
                let removed = ids.swap_remove(rng.below(ids.len()));
                let top = r.missing_ids(&ids, 5, trials as u64);
                hits += top.iter().any(|&(o, _)| o == removed) as usize;
                trials += 1;
            }
            let rate = hits as f64 / trials as f64;
            assert!(rate >= 0.9, "{}: top-5 recovery {rate}", method.name());
        }
    }

    #[test]
    fn ranking_excludes_the_scene_and_is_sorted() {
        let (world, model) = test_world::world_and_model(3, 12);
        let r = Reasoner::new(&model, FoldInMethod::FixedPoint);
        let ids = &r.resolve(&world.scenes[0].0).ids;
        let out = r.missing_ids(ids, 1000, 0);
        assert_eq!(out.len(), model.vocabulary().len() - ids.len());
        assert!(out.iter().all(|(o, _)| !ids.contains(o)));
        assert!(out.windows(2).all(|w| w[0].1 >= w[1].1));
        let total: f64 = out.iter().map(|x| x.1).sum();
        assert!(total <= 1.0 + 1e-9);
        // The partial selection agrees with a full sort.
        let top = r.missing_ids(ids, 7, 0);
        assert_eq!(top, out[..7].to_vec());
    }

    #[test]
    fn unknown_labels_and_empty_scenes_are_answered() {
        let (_, model) = test_world::world_and_model(3, 13);
        let r = Reasoner::new(&model, FoldInMethod::FixedPoint);
        let m = r.missing(&["c0o1", "zebra", "c0o1"], 3, 0);
        assert_eq!(m.unknown, ["zebra"]);
        assert_eq!(m.missing.len(), 3);
        assert!(m.missing.iter().all(|(l, _)| l != "c0o1" && l != "zebra"));
        let m = r.missing::<&str>(&[], 4, 0);
        assert_eq!((m.missing.len(), m.unknown.len()), (4, 0));
        assert!(r.missing(&["c0o1"], 0, 0).missing.is_empty());
    }
}
