//! The typed command line: a bad name or count is a clap error that names
//! its flag (exit 2) before any work is done, and networks go to `--net`,
//! never `--model` (`../shared/docs/design.md`, "The command-line contract").

mod util;

use std::process::Output;

use serde_json::Value;
use util::{one_json, Dir};

/// Asserts `out` failed with exit code 2, naming `flag` on standard error.
fn refused(args: &[&str], out: &Output, flag: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(flag), "{args:?} should name {flag}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?}");
}

#[test]
fn bad_names_and_counts_are_clap_errors_naming_the_flag() {
    let d = Dir::new("typed");
    d.write("s.jsonl", "{\"objects\": [\"cup\", \"plate\"]}\n");
    let s = ["--scenes", "s.jsonl"];
    let cases: &[(&[&str], &str)] = &[
        (&["estimate", s[0], s[1], "--policy", "wishful"], "--policy"),
        (&["run", s[0], s[1], "--policy", "fixed:x"], "--policy"),
        (&["train", "--dataset", "d.bin", "--out", "n", "--cell", "transformer"], "--cell"),
        (&["train", "--dataset", "d.bin", "--out", "n", "--input", "pixels"], "--input"),
        (&["train", "--dataset", "d.bin", "--out", "n", "--layers", "0"], "--layers"),
        (&["dataset", "--out", "d.bin", "--shard", "4/4"], "--shard"),
        (&["dataset", "--out", "d.bin", "--shard", "1"], "--shard"),
        (&["missing", "--model", "m.json", s[0], s[1], "--fold-in", "em"], "--fold-in"),
        (&["missing", "--model", "m.json", s[0], s[1], "--top", "0"], "--top"),
        (&["outlier", "--model", "m.json", s[0], s[1], "--fold-in", "x"], "--fold-in"),
        (&["evaluate", "--dataset", "d.bin", "--net", "n", "--split", "all"], "--split"),
        (&["run", s[0], s[1], "--decide-every", "0"], "--decide-every"),
        (&["reproduce", "fig5", "--out", "f", "--decide-every", "0"], "--decide-every"),
        (&["reproduce", "fig5", "--out", "f", "--truths", "5,0"], "--truths"),
        (&["reproduce", "table1", "--out", "t", "--cells", "lstm,gru2"], "--cells"),
        (&["reproduce", "table1", "--out", "t", "--inputs", "pc,nope"], "--inputs"),
        // The old name of `reproduce estimate --sweep` is still taken.
        (&["reproduce", "estimate", "--out", "e", "--kmax", "0"], "--sweep"),
    ];
    for (args, flag) in cases {
        refused(args, &d.run(args, ""), flag);
    }
    // A metric has no online form: `run` refuses it, naming the policy.
    let args = ["run", s[0], s[1], "--policy", "metric:deveaud2014"];
    refused(&args, &d.run(&args, ""), "policy");
}

#[test]
fn an_unknown_real_set_is_refused_with_the_sets_listed_before_any_work() {
    let d = Dir::new("typed-sets");
    let out = d.run(&["reproduce", "real", "--sets", "ai2,sun8al", "--out", "r"], "");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("--sets: unknown set \"sun8al\""), "{err}");
    assert!(err.contains("sun8all") && err.contains("ai2"), "{err}");
    assert!(!d.path("r").exists(), "nothing written");
}

#[test]
fn names_are_read_in_any_case_lists_split_at_commas_and_old_names_stay() {
    let d = Dir::new("typed-ok");
    // Parsing gets as far as the missing dataset file: the flags were taken.
    let out = d.run(&["train", "--dataset", "nope.bin", "--out", "n", "--cell", "GRU"], "");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("nope.bin"), "{err}");
    let args =
        ["reproduce", "table1", "--out", "t", "--dataset", "nope.bin", "--cells", "lstm, GRU"];
    let out = d.run(&[&args[..], &["--inputs", "pc,stats", "--layers", "1,2"]].concat(), "");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("nope.bin"), "{err}");
    // The old names of the experiments' network flags are still taken.
    for args in [
        &["reproduce", "fig4", "--out", "f", "--model", "nope.safetensors"][..],
        &["reproduce", "fig5", "--out", "f", "--net", "nope.safetensors"],
        &["reproduce", "estimate", "--out", "e", "--models", "a.safetensors,nope.safetensors"],
    ] {
        let out = d.run(args, "");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(".safetensors"), "{args:?}: {err}");
    }
}

/// A directory holding a tiny network, `net.safetensors`, trained on a tiny
/// dataset, and a corpus `c.jsonl`.
fn with_a_network(name: &str) -> Dir {
    let d = Dir::new(name);
    let ok = |out: Output| {
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    };
    ok(d.run(
        &[
            "dataset",
            "--k-max",
            "3",
            "--train-worlds",
            "6",
            "--test-worlds",
            "2",
            "--scenes",
            "60",
            "--scene-size",
            "10",
            "--sweeps",
            "10",
            "--grow-sweeps",
            "5",
            "--out",
            "d.bin",
        ],
        "",
    ));
    ok(d.run(
        &[
            "train",
            "--dataset",
            "d.bin",
            "--cell",
            "rnn",
            "--layers",
            "1",
            "--hidden",
            "4",
            "--max-epochs",
            "2",
            "--out",
            "net.safetensors",
        ],
        "",
    ));
    ok(d.run(
        &["synth", "--contexts", "2", "--scenes", "60", "--scene-size", "20", "--out", "c.jsonl"],
        "",
    ));
    d
}

/// The p(add) of every k0 of an `estimate --json` run.
fn trace_p(v: &Value) -> Vec<f64> {
    v["trace"].as_array().unwrap().iter().map(|t| t["p_increment"].as_f64().unwrap()).collect()
}

#[test]
fn networks_go_to_net_and_model_is_refused_naming_net() {
    let d = with_a_network("net");
    let est = ["estimate", "--scenes", "c.jsonl", "--json"];
    let default = one_json(&d.run(&est, ""));
    let given = one_json(&d.run(&[&est[..], &["--net", "net.safetensors"]].concat(), ""));
    assert_eq!(given["assignments"].as_array().unwrap().len(), 60);
    assert_ne!(trace_p(&given)[0], trace_p(&default)[0], "--net must change the network asked");
    let out = d.run(&["run", "--scenes", "c.jsonl", "--net", "net.safetensors", "--json"], "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let args = ["evaluate", "--dataset", "d.bin", "--net", "net.safetensors", "--json"];
    assert!(one_json(&d.run(&args, ""))["pairs"].as_u64().unwrap() > 0);
    // `--model` names a context or LDA model, never a network.
    for args in [
        &["estimate", "--scenes", "c.jsonl", "--model", "net.safetensors"][..],
        &["run", "--scenes", "c.jsonl", "--model", "net.safetensors"],
        &["evaluate", "--dataset", "d.bin", "--model", "net.safetensors"],
    ] {
        let out = d.run(args, "");
        refused(args, &out, "--net");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--model"));
    }
    // Each file kind given where the other is meant says what it is.
    d.run(&["fit", "--scenes", "c.jsonl", "--contexts", "2", "--out", "m.json"], "");
    let out = d.run(&["estimate", "--scenes", "c.jsonl", "--net", "m.json"], "");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("context or LDA model"), "{err}");
    let out = d.run(&["missing", "--model", "net.safetensors", "--scenes", "c.jsonl"], "");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("--net"), "{err}");
}
