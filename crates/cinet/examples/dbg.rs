use cinet::dataset::{grow, DatasetParams};
use cinet_lda::{recover, synth};
fn main() {
    let p = DatasetParams::default();
    for k in [2usize, 5, 10] {
        let w = synth::sample_world(&synth::WorldParams { seed: 7, ..synth::WorldParams::new(k, 500) }).unwrap();
        let mut out = vec![];
        grow(&w.corpus, &p, k, 1, |m| {
            let r = recover(&m.p_object_given_context(), &w.truth.phi_over(m.vocabulary())).unwrap();
            let g = cinet::features::split::split_gains(m, 3);
            out.push(format!("k0={} tv={:.3} gains={:?}", m.contexts(), r.mean_tv, g.iter().map(|x| (x * 100.0).round() / 100.0).collect::<Vec<_>>()));
        });
        println!("k={k}\n  {}", out.join("\n  "));
    }
}
