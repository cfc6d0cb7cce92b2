//! The `rule-split` threshold fitted on a dataset's training pairs, and how
//! it scores on the validation and test pairs beside a network, when one is
//! given. `cargo run --release -p cinet --example split_threshold -- DATASET [NET]`

use cinet::dataset::{store, Split};
use cinet::policy::SplitRule;
use cinet::training::{pairs_of, predict, score};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: split_threshold DATASET [NET]")?;
    let d = store::load(path.as_ref())?;
    let train = pairs_of(&d.pairs, Split::Train);
    let examples: Vec<(f64, bool)> =
        train.iter().map(|p| (p.max_split_gain(), p.label())).collect();
    let tau = SplitRule::fit(&examples).ok_or("the training pairs need both labels")?;
    println!("rule-split threshold fitted on {} training pairs: {tau:.4}", train.len());
    let net = args.next().map(|p| cinet::IncrementNet::load(p.as_ref())).transpose()?;
    for split in [Split::Validation, Split::Test] {
        let pairs = pairs_of(&d.pairs, split);
        if pairs.is_empty() {
            continue;
        }
        let rule = SplitRule { tau };
        let p: Vec<f32> =
            pairs.iter().map(|x| rule.adds([x.max_split_gain()]) as u8 as f32).collect();
        let s = score(&pairs, &p, 0.5);
        println!(
            "{split:?}: rule-split accuracy {:.4}, balanced {:.4}, k exact {:.3} ({} pairs)",
            s.accuracy,
            s.balanced_accuracy,
            s.estimate.exact,
            pairs.len()
        );
        if let Some(net) = &net {
            let s = score(&pairs, &predict(net.network(), &pairs, net.design(), 0), 0.5);
            println!(
                "{split:?}: network    accuracy {:.4}, balanced {:.4}, k exact {:.3}",
                s.accuracy, s.balanced_accuracy, s.estimate.exact
            );
        }
    }
    Ok(())
}
