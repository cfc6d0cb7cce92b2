//! How good are fits of sparse presence-only corpora, and does held-out
//! likelihood find k from them? A research probe, not a test.
//!
//! `cargo run --release -p cinet-lda --example sparse_fits -- SWEEPS SEED0 K...`

use cinet_lda::incremental::fold_in_ids;
use cinet_lda::rng::Rng;
use cinet_lda::synth::{sample_world, SceneSize, World, WorldParams};
use cinet_lda::{recover, LdaModel, LdaParams};

fn world(k: usize, seed: u64) -> World {
    let mut p = WorldParams::new(k, 1000);
    p.seed = seed;
    p.scene_size = SceneSize::Poisson(12.0);
    p.presence_only = true;
    sample_world(&p).unwrap()
}

/// Document completion: half of each held-out scene folds in, the other half is scored.
fn heldout(m: &LdaModel, scenes: &[Vec<u32>]) -> f64 {
    let (phi, k) = (m.phi_by_object(), m.contexts());
    let (mut ll, mut n) = (0.0, 0usize);
    for (i, s) in scenes.iter().enumerate() {
        let mut s = s.clone();
        Rng::new(i as u64).shuffle(&mut s);
        let h = s.len() / 2;
        let th = fold_in_ids(&phi, k, m.alpha(), &s[..h], 7 + i as u64);
        for &w in &s[h..] {
            ll += cinet_lda::p_object(&phi[w as usize * k..][..k], &th).ln();
            n += 1;
        }
    }
    ll / n as f64
}

/// Leave-one-out within each held-out scene: every object scored given the others.
fn avg_phi(m: &mut LdaModel, n: usize) -> Vec<f64> {
    let mut acc = m.phi_by_object();
    for _ in 1..n {
        m.sweep();
        for (a, p) in acc.iter_mut().zip(m.phi_by_object()) {
            *a += p;
        }
    }
    acc.iter_mut().for_each(|a| *a /= n as f64);
    acc
}

fn loo(m: &mut LdaModel, scenes: &[Vec<u32>]) -> (f64, usize) {
    let avg: usize = std::env::var("AVG").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let (phi, k) = (avg_phi(m, avg), m.contexts());
    if std::env::var("PRES").is_ok() {
        let sc: Vec<&[u32]> = scenes.iter().map(|s| s.as_slice()).collect();
        let (s, _) = cinet_lda::leave_one_out(&phi, k, m.alpha(), &sc, true, 7);
        return (s.log_likelihood, s.objects);
    }
    let (mut ll, mut n) = (0.0, 0usize);
    for (i, s) in scenes.iter().enumerate() {
        if s.len() < 2 {
            continue;
        }
        for j in 0..s.len() {
            let rest: Vec<u32> =
                s.iter().enumerate().filter(|&(x, _)| x != j).map(|(_, &o)| o).collect();
            let th = fold_in_ids(&phi, k, m.alpha(), &rest, 7 + (i * 64 + j) as u64);
            ll += cinet_lda::p_object(&phi[s[j] as usize * k..][..k], &th).ln();
            n += 1;
        }
    }
    (ll, n)
}

fn cv(w: &World, k: usize, sweeps: usize, folds: usize, seed: u64) {
    let kmax = (2 * k + 4).min(30);
    let mut total = vec![0.0; kmax + 1];
    let mut count = 0;
    let n = w.corpus.len();
    for f in 0..folds {
        let (mut tr, mut held) = (vec![], vec![]);
        for (d, s) in w.corpus.scenes().iter().enumerate() {
            if d % folds == f {
                held.push(s.objects.clone())
            } else {
                tr.push(s.clone())
            }
        }
        let train = cinet_lda::Corpus::from_parts(w.corpus.vocabulary().clone(), tr).unwrap();
        let _ = n;
        let mut g = LdaModel::fit(
            &train,
            &LdaParams { sweeps, seed: seed + f as u64, ..LdaParams::new(1) }.check().unwrap(),
        );
        for (kk, t) in total.iter_mut().enumerate().skip(1) {
            if kk > 1 {
                grow(&mut g, 100 * kk as u64 + seed + f as u64, sweeps);
            }
            let (ll, c) = loo(&mut g, &held);
            *t += ll;
            if kk == 1 {
                count += c;
            }
        }
    }
    let curve: Vec<f64> = total[1..].iter().map(|t| t / count as f64).collect();
    let best = 1 + (0..curve.len()).max_by(|&a, &b| curve[a].total_cmp(&curve[b])).unwrap();
    let near: Vec<String> = (1..=kmax).map(|kk| format!("{kk}:{:.4}", curve[kk - 1])).collect();
    println!("k={k} seed={seed} CV argmax {best}  [{}]", near.join(" "));
}

fn joint(m: &LdaModel) -> f64 {
    (m.log_likelihood() + m.log_p_z()) / m.tokens() as f64
}

fn grow(m: &mut LdaModel, seed: u64, sweeps: usize) {
    let best = (0..m.contexts())
        .map(|c| m.split_test_within(c, seed + c as u64, usize::MAX))
        .max_by(|a, b| a.gain().total_cmp(&b.gain()))
        .unwrap();
    m.apply_split(&best).unwrap();
    m.run_sweeps(sweeps);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sweeps: usize = args[0].parse().unwrap();
    let seed0: u64 = args[1].parse().unwrap();
    if let Some(folds) = std::env::var("CV").ok().and_then(|v| v.parse().ok()) {
        for a in &args[2..] {
            let k: usize = a.parse().unwrap();
            for s in 0..2u64 {
                cv(&world(k, seed0 + 1000 * k as u64 + s), k, sweeps, folds, s);
            }
        }
        return;
    }
    let ks: Vec<usize> = args[2..].iter().map(|a| a.parse().unwrap()).collect();
    for &k in &ks {
        for s in 0..2u64 {
            let w = world(k, seed0 + 1000 * k as u64 + s);
            let mut train = w.corpus.clone();
            train.truncate(800);
            let held: Vec<Vec<u32>> =
                w.corpus.scenes()[800..].iter().map(|s| s.objects.clone()).collect();
            let truth = w.truth.phi_over(train.vocabulary());
            // True-ish start: each token drawn from its posterior under the truth.
            let mut rng = Rng::new(5);
            let mut z = vec![];
            for (d, sc) in train.scenes().iter().enumerate() {
                for &o in &sc.objects {
                    let p: Vec<f64> =
                        (0..k).map(|c| w.truth.theta[d][c] * truth[c][o as usize]).collect();
                    let tot: f64 = p.iter().sum();
                    let mut u = rng.uniform() * tot;
                    let mut c = 0;
                    while c + 1 < k && u > p[c] {
                        u -= p[c];
                        c += 1;
                    }
                    z.push(c as u32);
                }
            }
            let pk = LdaParams { sweeps, seed: s, ..LdaParams::new(k) }.check().unwrap();
            let mut tm = LdaModel::from_assignments(&train, &pk, &z).unwrap();
            tm.run_sweeps(sweeps);
            let tv = |m: &LdaModel| recover(&m.p_object_given_context(), &truth).unwrap().mean_tv;
            println!(
                "k={k} s={s} tokens={} TRUE-start: heldout {:.4} joint {:.4} tv {:.3}",
                train.tokens(),
                heldout(&tm, &held),
                joint(&tm),
                tv(&tm)
            );
            let kmax = (2 * k + 4).min(30);
            let mut g = LdaModel::fit(
                &train,
                &LdaParams { sweeps, seed: s, ..LdaParams::new(1) }.check().unwrap(),
            );
            let (mut best_r, mut best_g) = ((0, f64::MIN), (0, f64::MIN));
            for kk in 1..=kmax {
                if kk > 1 {
                    grow(&mut g, 100 * kk as u64 + s, sweeps);
                }
                let r = LdaModel::fit(
                    &train,
                    &LdaParams { sweeps, seed: s + 17, ..LdaParams::new(kk) }.check().unwrap(),
                );
                let (hr, hg) = (heldout(&r, &held), heldout(&g, &held));
                if hr > best_r.1 {
                    best_r = (kk, hr);
                }
                if hg > best_g.1 {
                    best_g = (kk, hg);
                }
                let mark = if kk == k {
                    format!(" tv r {:.3} g {:.3}", tv(&r), tv(&g))
                } else {
                    String::new()
                };
                println!(
                    "  K={kk:2} random: heldout {hr:.4} joint {:.4} | grown: heldout {hg:.4} joint {:.4}{mark}",
                    joint(&r),
                    joint(&g)
                );
            }
            println!("k={k} s={s} argmax heldout: random {} grown {}", best_r.0, best_g.0);
        }
    }
}
