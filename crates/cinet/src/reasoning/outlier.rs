//! "What does not belong in this scene?": each object scored by how well the
//! rest of the scene explains it. Owns the leave-one-out scoring and its edge
//! cases; the fold-in is [`super::Reasoner`]'s.

use cinet_lda::rng::derive_seed;

use super::{distinct, fixed_point_to, FoldInMethod, Reasoner};

/// The tolerance of each leave-one-out fixed-point fit (the whole scene's
/// fit uses [`super::FIXED_POINT_TOLERANCE`]): looser, because a scene of n
/// objects needs n of them, and a score moves by at most about tolerance
/// times max_c p(o|c), far below the gaps that decide the outlier.
pub const LEAVE_ONE_OUT_TOLERANCE: f64 = 1e-4;

/// The object of a scene least explained by the rest of it.
///
/// # Definition
/// For each distinct known object o of scene s, with s∖o the scene without
/// **every** copy of o (a repeated object must not explain itself),
///
/// score(o) = p(o | s∖o) = Σ_c p(o|c) theta_{s∖o,c},
///
/// with theta_{s∖o} from fold-in of s∖o, phi fixed. The score is a
/// probability (not a log): **lower means more out of place**. The outlier is
/// the object of least score, ties to the one listed first in the scene.
///
/// Edge cases, chosen so that every scene gets an answer and none a guess:
/// - fewer than two distinct known objects (empty, one object, or only
///   repeats of one): nothing to compare against, so `outlier` is `None`
///   and `scores` is empty;
/// - labels the model never saw are listed in [`Outlier::unknown`], are not
///   scored and are never named the outlier. The model has no p(o|c) for them,
///   so "never seen" is reported as what it is rather than as a score; a
///   caller who treats an unseen object as out of place can read `unknown`.
///
/// With [`FoldInMethod::FixedPoint`] each leave-one-out fit starts from the
/// whole scene's theta (the same optimum, reached in fewer iterations) and
/// stops at [`LEAVE_ONE_OUT_TOLERANCE`]; with
/// [`FoldInMethod::Gibbs`] the fit leaving out the j-th distinct object uses
/// seed `derive_seed(seed, j)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Outlier {
    /// The least explained known object, if there are two or more.
    pub outlier: Option<String>,
    /// (label, p(o | s∖o)) for each distinct known object, in scene order.
    pub scores: Vec<(String, f64)>,
    /// Labels of the scene the model never saw, in input order.
    pub unknown: Vec<String>,
}

impl Reasoner {
    /// The outlier of the scene `labels`; see [`Outlier`].
    pub fn outlier<S: AsRef<str>>(&self, labels: &[S], seed: u64) -> Outlier {
        let r = self.resolve(labels);
        let scores = self.outlier_scores_ids(&r.ids, seed);
        let v = self.vocabulary();
        Outlier {
            outlier: argmin(&scores).map(|o| v.label(o).to_owned()),
            scores: scores.into_iter().map(|(o, s)| (v.label(o).to_owned(), s)).collect(),
            unknown: r.unknown,
        }
    }

    /// [`Outlier`]'s scores on known ids: (id, p(o | s∖o)) per distinct id in
    /// scene order; empty with fewer than two distinct ids.
    pub fn outlier_scores_ids(&self, ids: &[u32], seed: u64) -> Vec<(u32, f64)> {
        let objects = distinct(ids);
        if objects.len() < 2 {
            return vec![];
        }
        let full = match self.method() {
            FoldInMethod::FixedPoint => self.theta_ids(ids, seed),
            FoldInMethod::Gibbs => vec![],
        };
        let mut rest = Vec::with_capacity(ids.len());
        let mut rows = Vec::with_capacity(ids.len() * self.contexts());
        objects
            .iter()
            .enumerate()
            .map(|(j, &o)| {
                rest.clear();
                rest.extend(ids.iter().copied().filter(|&x| x != o));
                let theta = match self.method() {
                    FoldInMethod::Gibbs => self.theta_ids(&rest, derive_seed(seed, j as u64)),
                    FoldInMethod::FixedPoint => {
                        rows.clear();
                        rest.iter().for_each(|&x| rows.extend_from_slice(self.phi_row(x)));
                        let mut theta = full.clone();
                        fixed_point_to(
                            &rows,
                            self.contexts(),
                            self.alpha,
                            &mut theta,
                            LEAVE_ONE_OUT_TOLERANCE,
                        );
                        theta
                    }
                };
                (o, self.p_object(o, &theta))
            })
            .collect()
    }
}

/// The id of least score, ties to the first; `None` for no scores.
pub fn argmin(scores: &[(u32, f64)]) -> Option<u32> {
    let mut best: Option<(u32, f64)> = None;
    for &(o, s) in scores {
        if best.is_none_or(|(_, b)| s < b) {
            best = Some((o, s));
        }
    }
    best.map(|b| b.0)
}

#[cfg(test)]
mod tests {
    use super::super::test_world;
    use super::*;
    use cinet_lda::rng::Rng;

    #[test]
    fn an_object_from_another_context_is_named_the_outlier() {
        let (world, model) = test_world::world_and_model(5, 21);
        for method in [FoldInMethod::FixedPoint, FoldInMethod::Gibbs] {
            let r = Reasoner::new(&model, method);
            let mut rng = Rng::new(8);
            let (mut hits, mut trials) = (0, 0);
            for (d, (labels, c)) in world.scenes.iter().enumerate() {
                let mut ids = r.resolve(&labels[..5]).ids;
                ids.swap_remove(rng.below(ids.len()));
                let other = (c + 1 + rng.below(4)) % 5;
                let intruder = r.resolve(&[test_world::label(other, rng.below(8))]).ids[0];
                ids.insert(rng.below(ids.len() + 1), intruder);
                let scores = r.outlier_scores_ids(&ids, d as u64);
                hits += (argmin(&scores) == Some(intruder)) as usize;
                trials += 1;
            }
            let rate = hits as f64 / trials as f64;
            assert!(rate >= 0.95, "{}: {rate} over {trials}", method.name());
        }
    }

    #[test]
    fn small_scenes_repeats_and_unknown_labels() {
        let (_, model) = test_world::world_and_model(3, 22);
        let r = Reasoner::new(&model, FoldInMethod::FixedPoint);
        let none = Outlier { outlier: None, scores: vec![], unknown: vec![] };
        assert_eq!(r.outlier::<&str>(&[], 0), none);
        assert_eq!(r.outlier(&["c0o1"], 0), none);
        assert_eq!(r.outlier(&["c0o1", "c0o1"], 0), none);
        let o = r.outlier(&["c0o1", "zebra"], 0);
        assert_eq!((o.outlier, o.scores.len(), o.unknown), (None, 0, vec!["zebra".to_owned()]));
        let o = r.outlier(&["c0o1", "c0o2", "zebra", "c0o1"], 0);
        assert_eq!(o.unknown, ["zebra"]);
        let labels: Vec<&str> = o.scores.iter().map(|s| s.0.as_str()).collect();
        assert_eq!(labels, ["c0o1", "c0o2"]);
        assert!(o.outlier.is_some());
        assert!(o.scores.iter().all(|s| s.1 > 0.0 && s.1 <= 1.0));
    }

    #[test]
    fn warm_start_gives_the_cold_start_answer() {
        let (world, model) = test_world::world_and_model(4, 23);
        let r = Reasoner::new(&model, FoldInMethod::FixedPoint);
        for (labels, _) in world.scenes.iter().take(20) {
            let ids = r.resolve(labels).ids;
            let warm = r.outlier_scores_ids(&ids, 0);
            for &(o, score) in &warm {
                let rest: Vec<u32> = ids.iter().copied().filter(|&x| x != o).collect();
                let cold = r.p_object(o, &r.theta_ids(&rest, 0));
                assert!((cold - score).abs() < 1e-4 * cold.max(1e-3), "{cold} vs {score}");
            }
        }
    }

    #[test]
    fn argmin_takes_the_first_of_ties() {
        assert_eq!(argmin(&[]), None);
        assert_eq!(argmin(&[(4, 0.2), (2, 0.1), (9, 0.1)]), Some(2));
    }
}
