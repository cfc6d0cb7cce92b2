//! How well growth by splitting recovers a world's contexts: a model grown
//! from one context to the true k, against the truth (mean and worst total
//! variation of matched contexts), beside a plain LDA fit with K = k.
//! `cargo run --release -p cinet --example growth_quality [K] [SCENES] [SIZE]`

use cinet::{ContextModel, ContextModelParams};
use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
use cinet_lda::{recover, LdaModel, LdaParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg =
        |i: usize, d: usize| std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (k, scenes, size) = (arg(1, 10), arg(2, 1000), arg(3, 100));
    for seed in 0..3 {
        let p =
            WorldParams { seed, scene_size: SceneSize::Fixed(size), ..WorldParams::new(k, scenes) };
        let w = sample_world(&p)?;
        let mut m = ContextModel::fit(&w.corpus, ContextModelParams::default())?;
        while m.contexts() < k {
            m.grow();
        }
        let truth = w.truth.phi_over(m.lda().vocabulary());
        let grown = recover(&m.lda().p_object_given_context(), &truth)?;
        let fit = LdaModel::fit(
            &w.corpus,
            &LdaParams { sweeps: 200, seed, ..LdaParams::new(k) }.check()?,
        );
        let fixed = recover(&fit.p_object_given_context(), &w.truth.phi_over(fit.vocabulary()))?;
        println!(
            "k = {k}, world {seed}: grown TV mean {:.3} worst {:.3}; fixed-K fit TV mean {:.3} worst {:.3}",
            grown.mean_tv, grown.worst_tv, fixed.mean_tv, fixed.worst_tv
        );
    }
    Ok(())
}
