//! Topic-number metrics: a score of the model at every K up to a limit,
//! the best K winning ([`super::best_k`]). Not policies: they need the
//! whole walk before they can answer. Formulas in
//! `../shared/docs/baselines.md` (from the R package ldatuning).

use crate::context_model::ContextModel;

/// A topic-number metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Mean pairwise cosine similarity of the contexts; the smallest wins.
    CaoJuan2009,
    /// Mean pairwise symmetric KL divergence of the contexts; the largest wins.
    Deveaud2014,
    /// The harmonic mean of p(w | z) over samples of the chain; the largest wins.
    Griffiths2004,
    /// The divergence of phi's singular values from the contexts' sizes; the smallest wins.
    Arun2010,
}

/// Samples of the chain [`Metric::Griffiths2004`] averages, one sweep apart,
/// taken on a copy of the model as grown (its growth sweeps are the burn-in).
pub const GRIFFITHS_SAMPLES: usize = 20;

impl Metric {
    /// The metric's name, as `metric:NAME` on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Metric::CaoJuan2009 => "metric:caojuan2009",
            Metric::Deveaud2014 => "metric:deveaud2014",
            Metric::Griffiths2004 => "metric:griffiths2004",
            Metric::Arun2010 => "metric:arun2010",
        }
    }

    /// The metric's value for `model`, oriented so that larger is better.
    pub fn score(self, model: &ContextModel) -> f64 {
        let lda = model.lda();
        let phi = lda.p_object_given_context();
        match self {
            Metric::CaoJuan2009 => -cinet_lda::cao_juan_2009(&phi).unwrap_or(1.0),
            Metric::Deveaud2014 => cinet_lda::deveaud_2014(&phi).unwrap_or(0.0),
            Metric::Griffiths2004 => {
                let mut chain = lda.clone();
                let lls: Vec<f64> = (0..GRIFFITHS_SAMPLES)
                    .map(|_| {
                        chain.sweep();
                        chain.log_likelihood()
                    })
                    .collect();
                cinet_lda::griffiths_2004(&lls)
            }
            Metric::Arun2010 => {
                let theta = lda.p_context_given_scene();
                let lengths: Vec<usize> =
                    (0..lda.scenes()).map(|d| lda.scene_objects(d).len()).collect();
                -cinet_lda::arun_2010(&phi, &theta, &lengths).unwrap_or(f64::INFINITY)
            }
        }
    }
}
