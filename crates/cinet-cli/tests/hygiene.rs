//! The command line a person expects (issue 12): `--version` with the
//! commit, completions, a man page, logs under RUST_LOG on standard error
//! only, and `format` and `version` on every standalone `--json` object.

mod util;

use std::process::Command;

use util::{one_json, Dir};

fn stdout(out: &std::process::Output) -> String {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone()).unwrap()
}

#[test]
fn version_names_the_commit() {
    let d = Dir::new("version");
    let v = stdout(&d.run(&["--version"], ""));
    assert!(v.starts_with(&format!("cinet {} (commit ", env!("CARGO_PKG_VERSION"))), "{v}");
    assert!(v.trim_end().ends_with(')'), "{v}");
}

#[test]
fn completions_and_man_page_cover_the_commands() {
    let d = Dir::new("completions");
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let s = stdout(&d.run(&["completions", shell], ""));
        assert!(s.contains("inspect") && s.contains("infer"), "{shell}");
    }
    let out = d.run(&["completions", "tcsh"], "");
    assert_eq!(out.status.code(), Some(2), "an unknown shell is a usage error");
    let man = stdout(&d.run(&["man"], ""));
    assert!(man.starts_with(".ie") && man.contains(".TH cinet 1"), "{}", &man[..80]);
    assert!(man.contains("inspect") && man.contains("RUST_LOG"));
    let out = d.run(&["man", "--out", "man"], "");
    assert!(out.status.success());
    for page in ["cinet.1", "cinet-inspect.1", "cinet-run.1", "cinet-reproduce-fig4.1"] {
        let text = std::fs::read_to_string(d.path("man").join(page)).unwrap();
        assert!(text.contains(".TH"), "{page}");
    }
}

#[test]
fn rust_log_goes_to_standard_error_and_json_keeps_standard_output() {
    let d = Dir::new("logs");
    let out = Command::new(env!("CARGO_BIN_EXE_cinet"))
        .args(["synth", "--contexts", "2", "--scenes", "5", "--out", "c.jsonl", "--json"])
        .current_dir(d.path(""))
        .env("RUST_LOG", "debug")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("DEBUG") && err.contains("starting"), "{err}");
    let v = one_json(&out);
    assert_eq!((v["format"].as_str(), v["version"].as_u64()), (Some("cinet.synth"), Some(1)));
    assert_eq!(v["scenes"], 5, "the contract's fields stay");
    // Without RUST_LOG there is no debug line.
    let quiet = d.run(&["synth", "--contexts", "2", "--scenes", "5", "--out", "c.jsonl"], "");
    assert!(!String::from_utf8_lossy(&quiet.stderr).contains("DEBUG"));
}

#[test]
fn every_standalone_json_object_carries_format_and_version() {
    let d = Dir::new("format");
    one_json(&d.run(
        &[
            "synth",
            "--contexts",
            "2",
            "--scenes",
            "40",
            "--objects",
            "30",
            "--scene-size",
            "8",
            "--out",
            "c.jsonl",
            "--json",
        ],
        "",
    ));
    let fit = one_json(&d.run(
        &[
            "fit",
            "--scenes",
            "c.jsonl",
            "--contexts",
            "2",
            "--sweeps",
            "20",
            "--out",
            "m.json",
            "--json",
        ],
        "",
    ));
    assert_eq!((fit["format"].as_str(), fit["version"].as_u64()), (Some("cinet.fit"), Some(1)));
    assert!(fit["p_object_given_context"].is_array());
    let est =
        one_json(&d.run(&["estimate", "--scenes", "c.jsonl", "--policy", "fixed:2", "--json"], ""));
    assert_eq!(est["format"], "cinet.estimate");
    assert!(est["trace"].is_array());
    d.write("names.json", "{\"0\": \"first\"}");
    let ins =
        one_json(&d.run(&["inspect", "--model", "m.json", "--names", "names.json", "--json"], ""));
    assert_eq!(ins["contexts"][0]["name"], "first");
    assert_eq!((ins["format"].as_str(), ins["version"].as_u64()), (Some("cinet.inspect"), Some(1)));
}

/// Runs `cinet ARGS` in `d` with `CINET_PROGRESS_SECONDS=0` (a progress
/// line per update, standard error being a pipe here).
fn with_progress(d: &Dir, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cinet"))
        .args(args)
        .current_dir(d.path(""))
        .env("CINET_PROGRESS_SECONDS", "0")
        .output()
        .unwrap()
}

#[test]
fn progress_lines_go_to_standard_error_unless_quiet() {
    let d = Dir::new("progress");
    let synth = ["synth", "--contexts", "2", "--scenes", "120", "--objects", "30"];
    assert!(d
        .run(&[&synth[..], &["--scene-size", "8", "--out", "c.jsonl"]].concat(), "")
        .status
        .success());
    let fit = ["fit", "--scenes", "c.jsonl", "--contexts", "2", "--sweeps", "30", "--json"];
    let out = with_progress(&d, &fit);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cinet: fit: 10/30 sweeps (33%)"), "{err}");
    assert!(err.contains("cinet: fit: 30/30 sweeps (100%)"), "{err}");
    one_json(&out);
    let run = ["run", "--scenes", "c.jsonl", "--policy", "fixed:1", "--json"];
    let err = String::from_utf8_lossy(&with_progress(&d, &run).stderr).into_owned();
    assert!(err.contains("cinet: run: 120 scenes"), "{err}");
    let est = ["estimate", "--scenes", "c.jsonl", "--policy", "fixed:2", "--sweep", "3", "--json"];
    let err = String::from_utf8_lossy(&with_progress(&d, &est).stderr).into_owned();
    assert!(err.contains("cinet: estimate: 3/3 contexts (100%)"), "{err}");
    let heldout = ["estimate", "--scenes", "c.jsonl", "--policy", "heldout", "--sweep", "3"];
    let err = String::from_utf8_lossy(&with_progress(&d, &heldout).stderr).into_owned();
    // The walk goes up and back down once per alpha: its count only rises.
    let counts: Vec<u64> = err
        .lines()
        .filter_map(|l| l.strip_prefix("cinet: estimate: ")?.split(' ').next()?.parse().ok())
        .collect();
    assert!(counts.len() > 3 && counts.windows(2).all(|w| w[1] == w[0] + 1), "{err}");
    assert!(err.contains(" models scored, "), "{err}");
    let dataset = ["dataset", "--train-worlds", "10", "--test-worlds", "2", "--scenes", "40"];
    let small = ["--scene-size", "10", "--k-max", "3", "--out", "ds.bin", "--quiet"];
    assert!(d.run(&[&dataset[..], &small[..]].concat(), "").status.success());
    let train =
        ["train", "--dataset", "ds.bin", "--max-epochs", "3", "--hidden", "8", "--out", "n"];
    let err = String::from_utf8_lossy(&with_progress(&d, &train).stderr).into_owned();
    assert!(err.contains("cinet: train: 1/3 epochs (33%)"), "{err}");
    let fitted = ["fit", "--scenes", "c.jsonl", "--contexts", "2", "--out", "m.json", "--quiet"];
    assert!(d.run(&fitted, "").status.success());
    let infer = ["infer", "--model", "m.json", "--scenes", "c.jsonl"];
    let err = String::from_utf8_lossy(&with_progress(&d, &infer).stderr).into_owned();
    assert!(err.contains("cinet: infer: 120 scenes"), "{err}");
    for args in [&fit[..], &run[..], &est[..], &train[..], &infer[..]] {
        let out = with_progress(&d, &[args, &["--quiet"]].concat());
        assert!(out.status.success());
        assert_eq!(String::from_utf8_lossy(&out.stderr), "", "quiet");
    }
}

#[test]
fn reaching_max_contexts_is_said() {
    let d = Dir::new("maxk");
    let synth = ["synth", "--contexts", "4", "--scenes", "300", "--objects", "80", "--seed", "3"];
    assert!(d
        .run(&[&synth[..], &["--scene-size", "30", "--out", "c.jsonl"]].concat(), "")
        .status
        .success());
    let est = ["estimate", "--scenes", "c.jsonl", "--policy", "fixed:4", "--max-contexts", "2"];
    let out = d.run(&[&est[..], &["--json"]].concat(), "");
    let v = one_json(&out);
    assert_eq!(
        (v["contexts"].as_u64(), v["max_contexts_reached"].as_bool()),
        (Some(2), Some(true))
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("reached --max-contexts 2"));
    let run =
        ["run", "--scenes", "c.jsonl", "--policy", "fixed:4", "--max-contexts", "2", "--json"];
    let out = d.run(&run, "");
    let text = String::from_utf8(out.stdout.clone()).unwrap();
    let summary: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert!(summary["summary"]["max_contexts_reached"].as_u64().is_some(), "{summary}");
    assert_eq!(summary["summary"]["format"], "cinet.run");
    assert!(String::from_utf8_lossy(&out.stderr).contains("reached --max-contexts 2 at scene"));
    // Below the limit nothing is said.
    let out = d.run(&["estimate", "--scenes", "c.jsonl", "--policy", "fixed:2", "--json"], "");
    assert_eq!(one_json(&out)["max_contexts_reached"], false);
}

#[test]
fn reproduce_targets_answer_json() {
    let d = Dir::new("reproduce");
    let args = ["reproduce", "fig5", "--out", "f5", "--truths", "2", "--scenes", "150", "--json"];
    let v = one_json(&d.run(&args, ""));
    assert_eq!(
        (v["format"].as_str(), v["version"].as_u64()),
        (Some("cinet.reproduce.fig5"), Some(1))
    );
    let files: Vec<&str> =
        v["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    assert_eq!(files, ["f5/fig5.csv", "f5/fig5.svg", "f5/fig5.png"]);
    assert!(files.iter().all(|f| d.path(f).exists()));
    // The other targets take the flag too.
    for target in ["table1", "estimate", "fig4", "reasoning"] {
        let help = String::from_utf8(d.run(&["reproduce", target, "--help"], "").stdout).unwrap();
        assert!(help.contains("--json"), "{target}");
    }
}
