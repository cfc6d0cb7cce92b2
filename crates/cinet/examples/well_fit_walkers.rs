//! A probe: do networks and `rule-split` count right when they read
//! well-fitted models (each fit given the held-out criterion's budget of
//! token updates) rather than `estimate`'s quick ones? One model of the whole
//! corpus is grown one context at a time with `budget / tokens` sweeps a fit;
//! at each K every network given and rule-split are asked of it, and each
//! one's first stop is printed. With `HELDOUT=1` the held-out criterion's
//! walk grows the model instead (its folds beside it) and its answer is
//! printed too.
//!
//! `cargo run --release -p cinet --example well_fit_walkers -- SCENES.jsonl ALPHA`
//! (`NETS=a.safetensors,b.safetensors`, default: the shipped network;
//! `BUDGET=T`, default the held-out criterion's; `KMAX=K`, default 40;
//! `FITS=N` for the held-out walk, as `heldout_walk`; `TAU=x`: rule-split's
//! threshold, default `RULE_SPLIT_TAU`).

use cinet::heldout::{budget_sweeps, choose, walk, HeldOut};
use cinet::net::IncrementNet;
use cinet::policy::{first_stop, SplitRule, RULE_SPLIT_TAU};
use cinet::{ContextModel, ContextModelParams};
use cinet_lda::{read_corpus, ReadOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = std::path::Path::new(&args[1]);
    let alpha: f64 = args[2].parse().expect("ALPHA");
    let corpus = read_corpus(path, &ReadOptions::new("objects")).expect("scenes").corpus;
    let env = |name: &str| std::env::var(name).ok().map(|v| v.parse::<usize>().expect(name));
    let mut ho = HeldOut { fits: env("FITS"), shed: false, ..HeldOut::default() };
    if let Some(b) = env("BUDGET") {
        ho.budget = b;
    }
    let kmax = env("KMAX").unwrap_or(40);
    let nets: Vec<(String, IncrementNet)> = match std::env::var("NETS") {
        Ok(list) => list
            .split(',')
            .map(|f| {
                (f.to_owned(), IncrementNet::load(std::path::Path::new(f)).expect("a network"))
            })
            .collect(),
        Err(_) => vec![("default".into(), cinet::net::default_net())],
    };
    let tau = std::env::var("TAU").map_or(RULE_SPLIT_TAU, |t| t.parse().expect("TAU"));
    let rule = SplitRule { tau };
    // (K, p of each network, rule-split's answer)
    let mut asked: Vec<(usize, Vec<f64>, f64)> = vec![];
    let mut ask = |model: &ContextModel| {
        let ps: Vec<f64> =
            nets.iter().map(|(_, n)| n.p_increment(&model.summary(n.slots())) as f64).collect();
        let r = rule.adds(model.gains()) as u8 as f64;
        eprintln!("K {:2}  p {ps:.3?}  rule-split {r}", model.contexts());
        let stopped = ps.iter().all(|&p| p <= 0.5) && r == 0.0;
        asked.push((model.contexts(), ps, r));
        stopped
    };
    let mut heldout = None;
    if std::env::var("HELDOUT").is_ok_and(|v| v == "1") {
        let params = ContextModelParams { alpha, ..ContextModelParams::default() };
        let points = walk(&corpus, &params, &ho, kmax, |model, _| {
            ask(model);
        })
        .expect("walk");
        heldout = Some(points[choose(&points).expect("a point")].contexts);
    } else {
        let sweeps = budget_sweeps(ho.budget, corpus.tokens(), ho.sweeps);
        let params = ContextModelParams {
            alpha,
            fit_sweeps: sweeps,
            grow_sweeps: sweeps,
            ..ContextModelParams::default()
        };
        let mut model = ContextModel::fit(&corpus, params).expect("a fit");
        loop {
            let stopped = ask(&model);
            if model.contexts() >= kmax || stopped || !model.grow() {
                break;
            }
        }
    }
    let last = asked.last().map_or(0, |a| a.0);
    let mut line = format!("{}", path.display());
    if let Some(h) = heldout {
        line += &format!("\theldout {h}");
    }
    for (i, (name, _)) in nets.iter().enumerate() {
        let stop = first_stop(asked.iter().map(|a| (a.0, a.1[i])), 0.5).unwrap_or(last);
        line += &format!("\t{name} {stop}");
    }
    let split = first_stop(asked.iter().map(|a| (a.0, a.2)), 0.5).unwrap_or(last);
    println!("{line}\trule-split {split}");
}
