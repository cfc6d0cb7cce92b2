//! Training end to end: a separable toy problem is learnt, early stopping keeps the best
//! weights, and the same seed gives the same weights bit for bit.

use cinet_nn::rng::SplitMix64;
use cinet_nn::{evaluate, train, CellKind, Dataset, Network, NetworkConfig, StopOn, TrainConfig};

const INPUT: usize = 4;

/// Label = whether the sum over steps of the first feature is positive; lengths 1 to 8.
fn toy(n: usize, seed: u64) -> Dataset {
    let mut rng = SplitMix64::new(seed);
    let mut d = Dataset::new(INPUT);
    for _ in 0..n {
        let len = 1 + rng.below(8);
        let seq: Vec<f32> = (0..len * INPUT).map(|_| rng.symmetric(1.0) as f32).collect();
        let sum: f32 = seq.iter().step_by(INPUT).sum();
        d.push(seq, sum > 0.0).unwrap();
    }
    d
}

fn net(cell: CellKind, layers: usize, seed: u64) -> Network {
    Network::new(NetworkConfig { cell, layers, hidden: 16, input: INPUT }, seed).unwrap()
}

fn config() -> TrainConfig {
    TrainConfig {
        lr: 1e-2,
        l2: 1e-5,
        batch: 50,
        max_epochs: 40,
        patience: 6,
        seed: 3,
        ..Default::default()
    }
}

#[test]
fn every_cell_learns_the_sign_of_a_sum() {
    let (train_set, valid, test) = (toy(1000, 1), toy(300, 2), toy(500, 3));
    for cell in CellKind::ALL {
        let mut n = net(cell, 1, 5);
        let report = train(&mut n, &config(), &train_set, Some(&valid)).unwrap();
        let score = evaluate(&n, &test, None, 0).unwrap();
        println!(
            "{cell}: test accuracy {:.3} after {} epochs",
            score.accuracy,
            report.epochs.len()
        );
        assert!(score.accuracy > 0.93, "{cell}: accuracy {}", score.accuracy);
    }
}

#[test]
fn a_stacked_network_learns_too() {
    let (train_set, valid, test) = (toy(1000, 4), toy(300, 5), toy(500, 6));
    let mut n = net(CellKind::Lstm, 3, 1);
    let cfg = TrainConfig { stop_on: StopOn::ValidAccuracy, ..config() };
    train(&mut n, &cfg, &train_set, Some(&valid)).unwrap();
    let score = evaluate(&n, &test, None, 0).unwrap();
    assert!(score.accuracy > 0.9, "lstm-3: accuracy {}", score.accuracy);
}

#[test]
fn same_seed_same_weights_bit_for_bit() {
    let data = toy(300, 7);
    let run = |seed| {
        let mut n = net(CellKind::Gru, 2, 9);
        let cfg = TrainConfig { max_epochs: 3, seed, ..config() };
        train(&mut n, &cfg, &data, None).unwrap();
        n.params().iter().map(|x| x.to_bits()).collect::<Vec<u32>>()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
    let init = |seed| net(CellKind::Lstm, 1, seed).params().to_vec();
    assert_eq!(init(4), init(4));
    assert_ne!(init(4), init(5));
}

#[test]
fn early_stopping_restores_the_best_epoch() {
    let (train_set, valid) = (toy(200, 8), toy(100, 9));
    let mut n = net(CellKind::Rnn, 1, 2);
    let cfg = TrainConfig { lr: 5e-2, max_epochs: 60, patience: 3, ..config() };
    let report = train(&mut n, &cfg, &train_set, Some(&valid)).unwrap();
    let best = report.epochs[report.best_epoch - 1].valid.unwrap();
    let min = report.epochs.iter().map(|e| e.valid.unwrap().loss).fold(f64::INFINITY, f64::min);
    assert_eq!(best.loss, min);
    assert_eq!(evaluate(&n, &valid, None, 0).unwrap(), best);
    if report.stopped_early {
        assert_eq!(report.epochs.len(), report.best_epoch + cfg.patience);
    }
}

#[test]
fn class_weights_shift_the_decision_towards_the_heavy_class() {
    let data = toy(400, 10);
    let positive_rate = |w: [f32; 2]| {
        let mut n = net(CellKind::Gru, 1, 3);
        let cfg = TrainConfig { max_epochs: 5, class_weights: Some(w), ..config() };
        train(&mut n, &cfg, &data, None).unwrap();
        let p = n.predict(data.sequences(), 0).unwrap();
        p.iter().filter(|&&p| p > 0.5).count()
    };
    assert!(positive_rate([1.0, 20.0]) > positive_rate([20.0, 1.0]));
}

#[test]
fn predict_one_agrees_with_the_batch() {
    let data = toy(20, 11);
    let n = net(CellKind::Lstm, 2, 4);
    let batch = n.predict(data.sequences(), 0).unwrap();
    // One sequence alone takes dot products for every product, whose sums run
    // in another order than the batched GEMM's: equal to rounding, not to the bit.
    for (s, p) in data.sequences().iter().zip(batch) {
        let one = n.predict_one(s).unwrap();
        assert!((one - p).abs() < 1e-6, "alone {one}, in the batch {p}");
    }
}

#[test]
fn predict_one_is_predict_to_the_bit_up_to_four_steps() {
    // Up to four steps `predict` of one sequence takes dot products too (the few-rows rule),
    // so `predict_one` must give its very bits: the same cell code and the same sums. Hidden
    // 13 leaves gate rows outside the kernel's blocks of four (52, 39 and 13 rows).
    let data = toy(80, 13);
    let short: Vec<&Vec<f32>> = data.sequences().iter().filter(|s| s.len() <= 4 * INPUT).collect();
    assert!(short.len() > 20);
    for cell in [CellKind::Rnn, CellKind::Gru, CellKind::Lstm] {
        let cfg = NetworkConfig { cell, layers: 3, hidden: 13, input: INPUT };
        let n: Network = Network::new(cfg, 5).unwrap();
        for s in &short {
            let (one, alone) = (n.predict_one(s).unwrap(), n.predict(&[s], 1).unwrap()[0]);
            assert_eq!(one.to_bits(), alone.to_bits(), "{cell:?}: alone {one}, predict {alone}");
        }
    }
}

/// Large enough (100 rows × 1000 inputs × 200 gate units) that the input products are split
/// into row blocks; one thread or two must give the same weights bit for bit.
#[test]
fn one_or_two_threads_give_the_same_weights() {
    let mut rng = SplitMix64::new(12);
    let mut data = Dataset::new(1000);
    for i in 0..40 {
        let seq: Vec<f32> = (0..5 * 1000).map(|_| rng.next_f64() as f32).collect();
        data.push(seq, i % 2 == 0).unwrap();
    }
    // Batches of 20 split their products; a batch of 40 is cut in two halves.
    for batch in [20, 40] {
        let run = |threads| {
            let cfg = NetworkConfig { cell: CellKind::Lstm, layers: 2, hidden: 50, input: 1000 };
            let mut n: Network = Network::new(cfg, 1).unwrap();
            let tc = TrainConfig { max_epochs: 2, batch, threads, ..TrainConfig::default() };
            train(&mut n, &tc, &data, None).unwrap();
            n.params().iter().map(|x| x.to_bits()).collect::<Vec<u32>>()
        };
        assert!(run(1) == run(2), "batch {batch}: thread count changed the weights");
    }
}
