//! The partitioned sampler (`LdaParams::threads`, `LdaModel::run_block_sweeps`,
//! `LdaModel::block_sweeps_with`): the same model for a seed at any thread
//! count, with either kernel, and the contexts recovered about as well as by
//! the serial sampler (issue 11, item 2).

use cinet_lda::{recover, synth, LdaModel, LdaParams, Sampler};

/// A world of `k` contexts over 300 objects: 700 scenes of 100 tokens,
/// 70,000 in all, which the sampler cuts into 2 x 2 cells.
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
fn the_partitioned_sampler_gives_the_same_model_at_any_thread_count() {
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
fn the_interleaved_kernel_in_the_cells_gives_the_same_model_at_any_thread_count() {
    let w = world(5, 4);
    let params = LdaParams { sweeps: 0, seed: 3, ..LdaParams::new(5) }.check().unwrap();
    let run = |threads: usize| {
        let mut m = LdaModel::init(&w.corpus, &params);
        let mut cut = m.block_sweeps_with(Sampler::Interleaved);
        pool(threads).install(|| {
            cut.run(&mut m, 7);
            cut.run(&mut m, 13);
        });
        m
    };
    let one = run(1).to_json();
    assert_eq!(run(2).to_json(), one);
    assert_eq!(run(3).to_json(), one);
    // Neither the exact kernel's partitioned chain nor the one-thread interleaved one.
    let mut exact = LdaModel::init(&w.corpus, &params);
    pool(2).install(|| exact.run_block_sweeps(20));
    assert_ne!(exact.to_json(), one);
    let mut serial = LdaModel::init(&w.corpus, &params);
    serial.run_sweeps_with(Sampler::Interleaved, 20);
    assert_ne!(serial.to_json(), one);
    // The counts still describe the assignments.
    let m = run(2);
    let z: Vec<u32> = (0..m.scenes()).flat_map(|d| m.assignments(d).to_vec()).collect();
    let rebuilt = LdaModel::from_assignments(&w.corpus, &params, &z).unwrap();
    assert_eq!(rebuilt.context_counts(), m.context_counts());
    for o in 0..300 {
        assert_eq!(rebuilt.object_counts(o), m.object_counts(o), "object {o}");
    }
}

#[test]
fn threads_zero_is_refused() {
    let e = LdaParams { threads: Some(0), ..LdaParams::new(3) }.check().unwrap_err();
    assert!(e.to_string().contains("threads"), "{e}");
}

#[test]
fn the_partitioned_sampler_recovers_the_contexts_as_the_serial_one_does() {
    // Mean TV after 150 sweeps, three worlds; the partitioned sampler on two
    // threads, with the exact kernel and with the interleaved one.
    let (mut serial, mut blocks, mut interleaved) = (0.0, 0.0, 0.0);
    for seed in 1..=3 {
        let w = world(6, seed);
        let truth = |m: &LdaModel| w.truth.phi_over(m.vocabulary());
        let p = LdaParams { sweeps: 150, seed, ..LdaParams::new(6) };
        let s = LdaModel::fit(&w.corpus, &p.clone().check().unwrap());
        let b =
            LdaModel::fit(&w.corpus, &LdaParams { threads: Some(2), ..p.clone() }.check().unwrap());
        let mut i = LdaModel::init(&w.corpus, &p.check().unwrap());
        let mut cut = i.block_sweeps_with(Sampler::Interleaved);
        pool(2).install(|| cut.run(&mut i, 150));
        let rs = recover(&s.p_object_given_context(), &truth(&s)).unwrap();
        let rb = recover(&b.p_object_given_context(), &truth(&b)).unwrap();
        let ri = recover(&i.p_object_given_context(), &truth(&i)).unwrap();
        println!(
            "seed {seed}: mean TV serial {:.4}, partitioned {:.4}, partitioned interleaved {:.4}",
            rs.mean_tv, rb.mean_tv, ri.mean_tv
        );
        for (name, r) in [("exact", &rb), ("interleaved", &ri)] {
            assert!(
                r.worst_tv < 0.25,
                "seed {seed}, {name}: a context lost, worst TV {:.4}",
                r.worst_tv
            );
        }
        serial += rs.mean_tv / 3.0;
        blocks += rb.mean_tv / 3.0;
        interleaved += ri.mean_tv / 3.0;
    }
    println!(
        "mean TV over three worlds: serial {serial:.4}, partitioned {blocks:.4}, \
         partitioned interleaved {interleaved:.4}"
    );
    // Measured: serial 0.0160, partitioned 0.0140, partitioned interleaved 0.0146.
    for (name, tv) in [("exact", blocks), ("interleaved", interleaved)] {
        assert!(tv <= serial + 0.005, "{name} {tv:.4} against serial {serial:.4}");
        assert!(tv < 0.03, "{name} {tv:.4}");
    }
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
