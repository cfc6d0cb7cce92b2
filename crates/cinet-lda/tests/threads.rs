//! The block sampler (`LdaParams::threads`, `LdaModel::run_block_sweeps`):
//! the same model for a seed at any thread count, and the contexts recovered
//! about as well as by the serial sampler (issue 11, item 2).

use cinet_lda::{recover, synth, LdaModel, LdaParams};

/// A world of `k` contexts over 300 objects: 700 scenes of 100 tokens,
/// 70,000 in all, which the sampler cuts into 4 blocks of 16 pieces.
fn world(k: usize, seed: u64) -> synth::World {
    let p = synth::WorldParams {
        seed,
        objects: 300,
        scene_size: synth::SceneSize::Fixed(100),
        ..synth::WorldParams::new(k, 700)
    };
    synth::sample_world(&p).unwrap()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
}

#[test]
fn the_block_sampler_gives_the_same_model_at_any_thread_count() {
    let w = world(5, 3);
    let params = LdaParams { sweeps: 0, seed: 9, ..LdaParams::new(5) }.check().unwrap();
    let run = |threads: usize| {
        let mut m = LdaModel::init(&w.corpus, &params);
        // Two calls, as `cinet fit` makes them (ten sweeps at a time).
        pool(threads).install(|| {
            m.run_block_sweeps(7);
            m.run_block_sweeps(13);
        });
        m
    };
    let one = run(1);
    let bytes = one.to_json();
    for threads in [2, 3] {
        assert_eq!(run(threads).to_json(), bytes, "{threads} threads");
    }
    // `LdaParams::threads` is the same sampler, at every n.
    for threads in [1, 2, 3] {
        let p = LdaParams { sweeps: 20, threads: Some(threads), ..(*params).clone() };
        assert_eq!(LdaModel::fit(&w.corpus, &p.check().unwrap()).to_json(), bytes);
    }
    // The counts still describe the assignments, and the sweeps moved them.
    let z: Vec<u32> = (0..one.scenes()).flat_map(|d| one.assignments(d).to_vec()).collect();
    let rebuilt = LdaModel::from_assignments(&w.corpus, &params, &z).unwrap();
    assert_eq!(rebuilt.context_counts(), one.context_counts());
    for o in 0..300 {
        assert_eq!(rebuilt.object_counts(o), one.object_counts(o), "object {o}");
    }
    for d in 0..one.scenes() {
        assert_eq!(rebuilt.scene_counts(d), one.scene_counts(d), "scene {d}");
    }
    let start = LdaModel::init(&w.corpus, &params);
    assert_ne!(start.to_json(), bytes);
    // Another chain than the serial sampler's, as documented.
    let serial =
        LdaModel::fit(&w.corpus, &LdaParams { sweeps: 20, ..(*params).clone() }.check().unwrap());
    assert_ne!(serial.to_json(), bytes);
}

#[test]
fn threads_zero_is_refused() {
    let e = LdaParams { threads: Some(0), ..LdaParams::new(3) }.check().unwrap_err();
    assert!(e.to_string().contains("threads"), "{e}");
}

#[test]
fn the_block_sampler_recovers_the_contexts_as_the_serial_one_does() {
    // Mean TV after 150 sweeps, three worlds; the block sampler on two threads.
    let (mut serial, mut blocks) = (0.0, 0.0);
    for seed in 1..=3 {
        let w = world(6, seed);
        let truth = |m: &LdaModel| w.truth.phi_over(m.vocabulary());
        let p = LdaParams { sweeps: 150, seed, ..LdaParams::new(6) };
        let s = LdaModel::fit(&w.corpus, &p.clone().check().unwrap());
        let b = LdaModel::fit(&w.corpus, &LdaParams { threads: Some(2), ..p }.check().unwrap());
        let rs = recover(&s.p_object_given_context(), &truth(&s)).unwrap();
        let rb = recover(&b.p_object_given_context(), &truth(&b)).unwrap();
        println!("seed {seed}: mean TV serial {:.4}, blocks {:.4}", rs.mean_tv, rb.mean_tv);
        assert!(rb.worst_tv < 0.25, "seed {seed}: a context lost, worst TV {:.4}", rb.worst_tv);
        serial += rs.mean_tv / 3.0;
        blocks += rb.mean_tv / 3.0;
    }
    println!("mean TV over three worlds: serial {serial:.4}, blocks {blocks:.4}");
    // Measured: serial 0.0160, blocks 0.0145.
    assert!(blocks <= serial + 0.005, "blocks {blocks:.4} against serial {serial:.4}");
    assert!(blocks < 0.03, "blocks {blocks:.4}");
}

#[test]
fn the_scalar_kernel_and_an_empty_corpus_are_block_swept_too() {
    // K = 40 is past the register kernels: the scalar one, unpadded rows.
    let w = world(3, 5);
    let p = LdaParams { sweeps: 5, seed: 2, ..LdaParams::new(40) };
    let fit =
        |t| LdaModel::fit(&w.corpus, &LdaParams { threads: Some(t), ..p.clone() }.check().unwrap());
    assert_eq!(fit(1).to_json(), fit(3).to_json());
    let empty = cinet_lda::Corpus::new();
    let m = LdaModel::fit(&empty, &LdaParams { threads: Some(2), ..p }.check().unwrap());
    assert_eq!((m.tokens(), m.sweeps_done()), (0, 5));
}
