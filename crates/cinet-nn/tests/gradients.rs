//! The fast path (packed batches, GEMM, hand-written BPTT) against the slow twin (`reference/`,
//! in this directory): forward values, finite-difference gradients in f64, and the f32 fast path
//! against the f64 one.

mod common;
mod reference;

use cinet_nn::{CellKind, Network, NetworkConfig, Objective};

const LENS: [usize; 6] = [3, 1, 4, 2, 4, 1];

fn config(cell: CellKind, layers: usize) -> NetworkConfig {
    NetworkConfig { cell, layers, hidden: 4, input: 3 }
}

fn objective() -> Objective {
    Objective { l2: 0.01, class_weights: Some([0.7, 1.6]) }
}

#[test]
fn fast_forward_matches_the_reference_with_mixed_lengths() {
    for cell in CellKind::ALL {
        for layers in 1..=3 {
            let net: Network<f64> = Network::new(config(cell, layers), 11).unwrap();
            let seqs = common::sequences(3, &LENS, 5);
            let fast = net.logits(&seqs, 0).unwrap();
            for (s, z) in seqs.iter().zip(&fast) {
                let gap = (z - reference::logit(&net, s)).abs();
                assert!(gap < 1e-12, "{cell} x{layers}: gap {gap:e}");
            }
        }
    }
}

/// Central differences of the reference loss (step 1e-5) against the fast f64 gradient.
/// Tolerance: 1e-7 · max(1, |g|); the truncation error is about h² ≈ 1e-10.
#[test]
fn gradients_match_finite_differences_of_the_reference() {
    for cell in CellKind::ALL {
        for layers in 1..=3 {
            let mut net: Network<f64> =
                Network::new(config(cell, layers), 3 + layers as u64).unwrap();
            let seqs = common::sequences(3, &LENS, 9);
            let refs: Vec<&[f32]> = seqs.iter().map(|s| &s[..]).collect();
            let labels = common::labels(seqs.len());
            let mut grad = vec![0.0; net.params().len()];
            let loss = net.loss_and_grad(&seqs, &labels, &objective(), &mut grad, 0).unwrap();
            let ref_loss = reference::loss(&net, &refs, &labels, &objective());
            assert!((loss - ref_loss).abs() < 1e-12, "{cell} x{layers}: loss {loss} vs {ref_loss}");
            let mut worst = 0.0f64;
            for (i, &g) in grad.iter().enumerate() {
                let h = 1e-5;
                let w = net.params()[i];
                net.params_mut()[i] = w + h;
                let up = reference::loss(&net, &refs, &labels, &objective());
                net.params_mut()[i] = w - h;
                let down = reference::loss(&net, &refs, &labels, &objective());
                net.params_mut()[i] = w;
                let fd = (up - down) / (2.0 * h);
                let gap = (fd - g).abs() / g.abs().max(1.0);
                worst = worst.max(gap);
                let name = &net.tensors().iter().find(|t| t.range.contains(&i)).unwrap().name;
                assert!(gap < 1e-7, "{cell} x{layers} param {i} ({name}): fd {fd} vs {g}");
            }
            println!("{cell} x{layers}: worst relative gap {worst:e} over {} params", grad.len());
        }
    }
}

/// A sequence's gradient does not depend on its batch-mates: the batch gradient (no L2) is the
/// mean of the single-sequence gradients. This is the "padded steps get zero gradient" check.
#[test]
fn batch_gradient_is_the_mean_of_single_sequence_gradients() {
    let obj = Objective { l2: 0.0, class_weights: None };
    for cell in CellKind::ALL {
        let net: Network<f64> = Network::new(config(cell, 2), 0).unwrap();
        let seqs = common::sequences(3, &LENS, 2);
        let labels = common::labels(seqs.len());
        let n = net.params().len();
        let mut batch = vec![0.0; n];
        net.loss_and_grad(&seqs, &labels, &obj, &mut batch, 0).unwrap();
        let mut mean = vec![0.0; n];
        for (s, &y) in seqs.iter().zip(&labels) {
            let mut g = vec![0.0; n];
            net.loss_and_grad(&[s], &[y], &obj, &mut g, 0).unwrap();
            for (m, g) in mean.iter_mut().zip(g) {
                *m += g / seqs.len() as f64;
            }
        }
        let gap = batch.iter().zip(&mean).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-13, "{cell}: gap {gap:e}");
    }
}

/// A batch of 40 is cut in two halves, each with its own passes (on two threads when
/// there are two): its gradient is still the mean of the single-sequence gradients, on one
/// thread and on two alike.
#[test]
fn a_batch_cut_in_halves_has_the_whole_batch_gradient() {
    let obj = Objective { l2: 0.0, class_weights: None };
    let lens: Vec<usize> = (0..40).map(|i| 1 + (i * 7) % 6).collect();
    for cell in CellKind::ALL {
        let net: Network<f64> = Network::new(config(cell, 2), 3).unwrap();
        let seqs = common::sequences(3, &lens, 4);
        let labels = common::labels(seqs.len());
        let n = net.params().len();
        let (mut one, mut two) = (vec![0.0; n], vec![0.0; n]);
        let l1 = net.loss_and_grad(&seqs, &labels, &obj, &mut one, 1).unwrap();
        let l2 = net.loss_and_grad(&seqs, &labels, &obj, &mut two, 2).unwrap();
        assert_eq!((l1.to_bits(), &one), (l2.to_bits(), &two), "{cell}: threads changed it");
        let (mut mean, mut loss) = (vec![0.0; n], 0.0);
        for (s, &y) in seqs.iter().zip(&labels) {
            let mut g = vec![0.0; n];
            loss += net.loss_and_grad(&[s], &[y], &obj, &mut g, 1).unwrap() / 40.0;
            for (m, g) in mean.iter_mut().zip(g) {
                *m += g / 40.0;
            }
        }
        let gap = one.iter().zip(&mean).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-13, "{cell}: gap {gap:e}");
        assert!((l1 - loss).abs() < 1e-12, "{cell}: loss {l1} against {loss}");
    }
}

/// The f32 path against the f64 one at the paper's sizes (hidden 50) and input 200, lengths up to
/// 10. Tolerances: logits 1e-4 absolute; gradients 1e-3 of the largest gradient entry.
#[test]
fn f32_fast_path_matches_f64() {
    let lens: Vec<usize> = (0..40).map(|i| 1 + (i * 7) % 10).collect();
    for cell in CellKind::ALL {
        for layers in [1, 3] {
            let cfg = NetworkConfig { cell, layers, hidden: 50, input: 200 };
            let net64: Network<f64> = Network::new(cfg, 8).unwrap();
            let net32: Network<f32> = net64.cast();
            let seqs = common::sequences(200, &lens, 4);
            let labels = common::labels(seqs.len());
            let (z64, z32) = (net64.logits(&seqs, 0).unwrap(), net32.logits(&seqs, 0).unwrap());
            let zgap = z64.iter().zip(&z32).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            let (mut g64, mut g32) =
                (vec![0.0; net64.params().len()], vec![0.0; net64.params().len()]);
            net64.loss_and_grad(&seqs, &labels, &objective(), &mut g64, 0).unwrap();
            net32.loss_and_grad(&seqs, &labels, &objective(), &mut g32, 0).unwrap();
            let scale = g64.iter().map(|g| g.abs()).fold(0.0, f64::max);
            let ggap = g64.iter().zip(&g32).map(|(a, &b)| (a - b as f64).abs()).fold(0.0, f64::max);
            println!("{cell} x{layers}: logit gap {zgap:e}, gradient gap {:e}", ggap / scale);
            assert!(zgap < 1e-4, "{cell} x{layers}: logit gap {zgap:e}");
            assert!(ggap < 1e-3 * scale, "{cell} x{layers}: gradient gap {ggap:e} of {scale:e}");
        }
    }
}
