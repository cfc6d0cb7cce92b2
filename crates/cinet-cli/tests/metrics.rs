//! `estimate --policy metric:perplexity` end to end on a synthetic world of
//! well-separated contexts, and `run` refusing it.

#[allow(dead_code)] // each test binary uses a part of the helpers
mod util;

use util::{one_json, Dir};

#[test]
fn the_lowest_held_out_perplexity_finds_a_well_separated_world() {
    let d = Dir::new("perplexity");
    let synth = ["synth", "--contexts", "3", "--scenes", "300", "--seed", "5", "--out", "c.jsonl"];
    let out = d.run(&[&synth[..], &["-q"]].concat(), "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let est = ["estimate", "--scenes", "c.jsonl", "--policy", "metric:perplexity"];
    let v = one_json(&d.run(&[&est[..], &["--max-contexts", "6", "--json", "-q"]].concat(), ""));
    assert_eq!(v["contexts"].as_u64(), Some(3), "{v}");
    // A metric walks to the limit and scores every K; the best score wins.
    let trace = v["trace"].as_array().unwrap();
    let scores: Vec<f64> = trace.iter().map(|t| t["score"].as_f64().unwrap()).collect();
    assert_eq!(scores.len(), 6, "{trace:?}");
    let best = (0..6).max_by(|&a, &b| scores[a].total_cmp(&scores[b])).unwrap();
    assert_eq!(best, 2, "{scores:?}");
    assert!(scores[2] > scores[0] + 0.1, "{scores:?}");
    let out = d.run(&["run", "--scenes", "c.jsonl", "--policy", "metric:perplexity"], "");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("use `cinet estimate`"));
}
