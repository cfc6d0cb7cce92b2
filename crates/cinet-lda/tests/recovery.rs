//! The fit recovers the true contexts of a synthetic world: the bar
//! is a mean total variation of at most 0.05 on the benchmark-sized k = 10
//! corpus after 200 sweeps (`../shared/docs/performance.md`: collapsed Gibbs plateaus near 0.034).

use cinet_lda::{recover, synth, LdaModel, LdaParams};

#[test]
fn a_k10_fit_recovers_the_true_contexts() {
    let world =
        synth::sample_world(&synth::WorldParams { seed: 42, ..synth::WorldParams::new(10, 1440) })
            .unwrap();
    let params = LdaParams { sweeps: 200, seed: 7, ..LdaParams::new(10) }.check().unwrap();
    let model = LdaModel::fit(&world.corpus, &params);
    let phi = model.p_object_given_context();
    let r = recover(&phi, &world.truth.phi_over(model.vocabulary())).unwrap();
    println!("mean TV {:.4}, worst {:.4}", r.mean_tv, r.worst_tv);
    assert!(r.is_complete());
    assert!(r.mean_tv <= 0.05, "mean total variation {:.4} > 0.05", r.mean_tv);
    assert!(r.worst_tv <= 0.10, "worst total variation {:.4} > 0.10", r.worst_tv);
    // A fit that has not converged is far worse: the test can fail.
    let early = LdaModel::fit(
        &world.corpus,
        &LdaParams { sweeps: 2, ..(*params).clone() }.check().unwrap(),
    );
    let r0 = recover(&early.p_object_given_context(), &world.truth.phi_over(early.vocabulary()))
        .unwrap();
    assert!(r0.mean_tv > 0.2, "two sweeps already give {:.4}", r0.mean_tv);
}

#[test]
fn fitting_fewer_contexts_than_the_truth_merges_them() {
    let world =
        synth::sample_world(&synth::WorldParams { seed: 3, ..synth::WorldParams::new(4, 400) })
            .unwrap();
    let params = LdaParams { sweeps: 100, seed: 1, ..LdaParams::new(2) }.check().unwrap();
    let m = LdaModel::fit(&world.corpus, &params);
    let r = recover(&m.p_object_given_context(), &world.truth.phi_over(m.vocabulary())).unwrap();
    assert_eq!(r.matching.len(), 2);
    assert_eq!(r.unmatched_truth.len(), 2);
    // Each fitted context holds about two true ones: far from any single one.
    assert!(r.mean_tv > 0.3, "{}", r.mean_tv);
}
