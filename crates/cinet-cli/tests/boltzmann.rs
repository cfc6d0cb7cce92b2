//! `estimate --policy irbm` and `--policy dibm` end to end on a synthetic
//! world of well-separated contexts, and `run` refusing them.

#[allow(dead_code)] // each test binary uses a part of the helpers
mod util;

use util::{one_json, Dir};

/// 3 contexts, 600 presence-only scenes of 8 objects out of 100, each scene
/// mostly of one context (alpha 0.1), each context on a few objects (beta 0.02).
fn world(d: &Dir) {
    let synth = ["synth", "--contexts", "3", "--scenes", "600", "--objects", "100", "--seed", "1"];
    let shape = ["--scene-size", "8", "--presence-only", "--alpha", "0.1", "--beta", "0.02"];
    let out = d.run(&[&synth[..], &shape[..], &["--out", "c.jsonl", "-q"]].concat(), "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn estimate_by_irbm_and_dibm_counts_a_well_separated_world() {
    let d = Dir::new("boltzmann");
    world(&d);
    for policy in ["irbm", "dibm"] {
        let est = ["estimate", "--scenes", "c.jsonl", "--policy", policy, "--json", "-q"];
        let v = one_json(&d.run(&est, ""));
        assert_eq!(v["format"].as_str(), Some("cinet.estimate"), "{v}");
        assert_eq!(v["version"].as_u64(), Some(1));
        let k = v["contexts"].as_u64().unwrap();
        // Measured: 3 for both (README, "How cinet decides").
        assert!((2..=5).contains(&k), "{policy}: {k} contexts for 3");
        assert_eq!(v["assignments"].as_array().unwrap().len(), 600);
        let trace = v["trace"].as_array().unwrap();
        assert_eq!(trace.len(), 1, "one count, one point: {trace:?}");
        assert_eq!(trace[0]["contexts"].as_u64(), Some(k));
        // Same seed, same answer.
        assert_eq!(one_json(&d.run(&est, "")), v);
        let out = d.run(&["run", "--scenes", "c.jsonl", "--policy", policy], "");
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("use `cinet estimate`"));
    }
}
