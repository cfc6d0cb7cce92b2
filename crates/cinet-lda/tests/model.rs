//! Behaviour of the LDA model: count invariants, determinism, the online
//! update, adding a context, fold-in, and the model file.

use cinet_lda::{synth, Corpus, LdaModel, LdaParams, OnlineParams};
use proptest::prelude::*;

/// Recounts n_dk, n_wk and n_k from the assignments and compares.
fn assert_counts_consistent(m: &LdaModel) {
    let k = m.contexts();
    let mut nk = vec![0u32; k];
    let mut nw = vec![vec![0u32; k]; m.vocabulary().len()];
    for d in 0..m.scenes() {
        let mut nd = vec![0u32; k];
        assert_eq!(m.scene_objects(d).len(), m.assignments(d).len());
        for (&w, &c) in m.scene_objects(d).iter().zip(m.assignments(d)) {
            assert!((c as usize) < k, "context {c} out of range");
            nd[c as usize] += 1;
            nw[w as usize][c as usize] += 1;
            nk[c as usize] += 1;
        }
        assert_eq!(m.scene_counts(d), &nd[..], "scene {d}");
    }
    for (w, row) in nw.iter().enumerate() {
        assert_eq!(m.object_counts(w as u32), &row[..], "object {w}");
    }
    assert_eq!(m.context_counts(), &nk[..]);
    assert_eq!(nk.iter().map(|&x| x as usize).sum::<usize>(), m.tokens());
}

fn small_world(k: usize, scenes: usize, seed: u64) -> synth::World {
    let mut p = synth::WorldParams::new(k, scenes);
    p.objects = 60;
    p.scene_size = synth::SceneSize::Fixed(20);
    p.seed = seed;
    synth::sample_world(&p).unwrap()
}

fn params(k: usize, sweeps: usize, seed: u64) -> cinet_lda::LdaValidParams {
    LdaParams { sweeps, seed, ..LdaParams::new(k) }.check().unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn counts_match_assignments_after_every_operation(
        k in 1usize..7, scenes in 0usize..25, seed in 0u64..1000, sweeps in 1usize..4,
    ) {
        let w = small_world(3, scenes, seed);
        let mut m = LdaModel::init(&w.corpus, &params(k, 0, seed));
        assert_counts_consistent(&m);
        for _ in 0..sweeps {
            m.sweep();
            assert_counts_consistent(&m);
        }
        m.add_scene(&["o001", "a new label", "o001", ""], &OnlineParams::default());
        assert_counts_consistent(&m);
        m.add_scene::<&str>(&[], &OnlineParams::default());
        assert_counts_consistent(&m);
        for c in [0, k / 2] {
            let test = m.split_test_within(c, seed, usize::MAX);
            m.apply_split(&test).unwrap();
            assert_counts_consistent(&m);
            m.sweep();
            assert_counts_consistent(&m);
        }
        prop_assert_eq!(m.contexts(), k + 2);
    }
}

#[test]
fn same_seed_same_counts_bit_for_bit() {
    let w = small_world(4, 50, 3);
    let a = LdaModel::fit(&w.corpus, &params(4, 30, 9));
    let b = LdaModel::fit(&w.corpus, &params(4, 30, 9));
    assert_eq!(a, b);
    let c = LdaModel::fit(&w.corpus, &params(4, 30, 10));
    assert_ne!(a, c);
}

#[test]
fn an_empty_corpus_and_empty_scenes_fit_without_panic() {
    let m = LdaModel::fit(&Corpus::new(), &params(3, 5, 0));
    assert_eq!(m.scenes(), 0);
    assert_eq!(m.p_object_given_context().len(), 3);
    assert!(m.log_likelihood().is_finite());
    let mut c = Corpus::new();
    c.push_labels(Vec::<String>::new(), None);
    c.push_labels(["cup"], None);
    let m = LdaModel::fit(&c, &params(2, 5, 0));
    assert_eq!(m.theta(0), vec![0.5, 0.5]);
}

#[test]
fn model_file_round_trips_and_resumes_identically() {
    let w = small_world(3, 40, 4);
    let mut a = LdaModel::fit(&w.corpus, &params(3, 10, 1));
    let dir = std::env::temp_dir().join(format!("cinet-lda-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("m.json");
    a.save(&path).unwrap();
    let mut b = LdaModel::load(&path).unwrap();
    assert_eq!(a, b);
    // A resumed model draws exactly what the uninterrupted one draws.
    a.run_sweeps(3);
    b.run_sweeps(3);
    assert_eq!(a, b);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn damaged_foreign_and_future_model_files_are_refused() {
    let w = small_world(2, 5, 4);
    let good = LdaModel::fit(&w.corpus, &params(2, 2, 1)).to_json();
    let cases = [
        ("{", "not JSON"),
        ("{\"format\": \"something-else\"}", "not a cinet model"),
        (&good.replace("\"format_version\":2", "\"format_version\":99")[..], "version"),
        (&good.replace("\"contexts\":2", "\"contexts\":1")[..], "digest mismatch"),
        (&good[..good.len() / 2], "not JSON"),
    ];
    for (text, want) in cases {
        let err = LdaModel::from_json(text).unwrap_err().to_string();
        assert!(err.contains(want), "{err:?} should mention {want:?}");
    }
}

/// Issue 14, case 7: a one-bit flip that changed an object id, an all-zero
/// generator state and a negative alpha were all accepted.
#[test]
fn issue_14_a_flipped_bit_or_a_bad_field_is_refused() {
    let w = small_world(2, 20, 4);
    let good = LdaModel::fit(&w.corpus, &params(2, 2, 1)).to_json();
    assert!(LdaModel::from_json(&good).is_ok());
    // Flip one bit inside the scenes' object ids.
    let at = good.find("\"scenes\":[[").unwrap() + 11;
    let mut bytes = good.clone().into_bytes();
    bytes[at] ^= 1;
    let err = LdaModel::from_json_bytes(&bytes).unwrap_err().to_string();
    assert!(err.contains("digest mismatch"), "{err}");
    // A version 1 file (no digest) still loads, and its fields are still checked.
    let tail = good.rfind(",\"digest\"").unwrap();
    let v1 = format!("{}}}", &good[..tail]).replace("\"format_version\":2", "\"format_version\":1");
    assert!(LdaModel::from_json(&v1).is_ok());
    let rng = v1.find("\"rng\":").unwrap();
    let zero = format!("{}\"rng\":{{\"s\":[0,0,0,0]}}}}", &v1[..rng]);
    let err = LdaModel::from_json(&zero).unwrap_err().to_string();
    assert!(err.contains("all zeros"), "{err}");
    let alpha = v1.replace("\"alpha\":0.9", "\"alpha\":-1.0");
    assert!(alpha != v1, "the fixture's alpha is 0.9");
    assert!(LdaModel::from_json(&alpha).unwrap_err().to_string().contains("positive"));
    // A version 2 file without its digest is damaged.
    let cut = format!("{}}}", &good[..tail]);
    let err = LdaModel::from_json(&cut).unwrap_err().to_string();
    assert!(err.contains("no digest"), "{err}");
}

/// Issue 14, case 8: with beta = 1e20 the lnΓ difference lost every digit
/// (-16,777,216). With phi uniform, log p(w|z) is -N ln V.
#[test]
fn issue_14_log_likelihood_keeps_its_digits_at_a_huge_beta() {
    let w = small_world(2, 50, 4);
    let p = LdaParams { beta: 1e20, sweeps: 5, seed: 1, ..LdaParams::new(2) }.check().unwrap();
    let m = LdaModel::fit(&w.corpus, &p);
    let want = -(m.tokens() as f64) * (m.vocabulary().len() as f64).ln();
    let got = m.log_likelihood();
    assert!((got - want).abs() < 1e-6 * want.abs(), "{got} against {want}");
}

#[test]
fn a_split_keeps_existing_ids_and_fills_the_new_one() {
    let w = small_world(4, 200, 5);
    let mut m = LdaModel::fit(&w.corpus, &params(3, 50, 2));
    let before: Vec<u32> = m.context_counts().to_vec();
    let test = m.split_test_within(1, 4, usize::MAX);
    assert_eq!(m.apply_split(&test).unwrap(), 3);
    assert_eq!(m.context_counts()[3] as usize, test.moved_tokens());
    assert_eq!(before[1] - m.context_counts()[1], test.moved_tokens() as u32);
    assert_eq!((m.context_counts()[0], m.context_counts()[2]), (before[0], before[2]));
    m.run_sweeps(30);
    // The new context survives sampling on a world that has a fourth context.
    assert!(m.context_counts()[3] as usize > m.tokens() / 20, "{:?}", m.context_counts());
}

#[test]
fn fold_in_of_a_one_context_scene_finds_that_context() {
    let mut p = synth::WorldParams::new(5, 600);
    p.seed = 8;
    p.alpha = 0.3;
    let w = synth::sample_world(&p).unwrap();
    let m = LdaModel::fit(&w.corpus, &params(5, 100, 3));
    let phi = m.p_object_given_context();
    // Match each fitted context to its true context by the object it favours most.
    let labels = m.vocabulary().labels();
    for true_c in 0..5 {
        // Draw a scene from true context `true_c` alone.
        let truth = &w.truth.phi[true_c];
        let mut rng = cinet_lda::rng::Rng::new(true_c as u64);
        let scene: Vec<String> = (0..30)
            .map(|_| {
                let mut u = rng.uniform();
                let mut o = 0;
                while o + 1 < truth.len() && u >= truth[o] {
                    u -= truth[o];
                    o += 1;
                }
                w.truth.objects[o].clone()
            })
            .collect();
        let f = m.fold_in(&scene, 1);
        let best = f.theta.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap().0;
        assert!(f.theta[best] > 0.8, "context {true_c}: theta {:?}", f.theta);
        // The winning fitted context is the one closest to the true context.
        let tv = |row: &[f64]| -> f64 {
            labels
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    let t = w.truth.objects.iter().position(|o| o == l).map_or(0.0, |j| truth[j]);
                    (row[i] - t).abs()
                })
                .sum::<f64>()
                / 2.0
        };
        let closest = (0..5).min_by(|&a, &b| tv(&phi[a]).total_cmp(&tv(&phi[b]))).unwrap();
        assert_eq!(best, closest, "context {true_c}");
        assert!(f.unknown.is_empty());
    }
    let f = m.fold_in(&["never seen", "o001"], 2);
    assert_eq!(f.unknown, vec![0]);
    assert!((f.theta.iter().sum::<f64>() - 1.0).abs() < 1e-9);
}

#[test]
fn online_updates_grow_the_vocabulary_and_place_scenes() {
    let w = small_world(3, 100, 6);
    let mut m = LdaModel::fit(&w.corpus, &params(3, 50, 4));
    let v = m.vocabulary().len();
    let d = m.add_scene(&["brand new", "o002"], &OnlineParams::default());
    assert_eq!(d, 100);
    assert_eq!(m.vocabulary().len(), v + 1);
    assert_eq!(m.vocabulary().id("brand new"), Some(v as u32));
    assert_eq!(m.scene_objects(d), &[v as u32, m.vocabulary().id("o002").unwrap()]);
}

#[test]
fn splitting_the_merged_context_recovers_both_halves() {
    let w = synth::sample_world(&synth::WorldParams { seed: 7, ..synth::WorldParams::new(2, 500) })
        .unwrap();
    let mut m = LdaModel::fit(&w.corpus, &params(1, 50, 1));
    let test = m.split_test_within(0, 3, usize::MAX);
    m.apply_split(&test).unwrap();
    m.run_sweeps(20);
    let r =
        cinet_lda::recover(&m.p_object_given_context(), &w.truth.phi_over(m.vocabulary())).unwrap();
    assert!(r.mean_tv < 0.06, "mean TV {} after a split", r.mean_tv);
}
