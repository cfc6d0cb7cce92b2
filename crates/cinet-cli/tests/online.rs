//! `cinet estimate` and `cinet run` through the real binary: the JSON
//! contract, file and standard input alike, resuming, and bad lines in a stream.

mod util;

use serde_json::Value;
use util::{one_json, Dir};

fn lines(out: &std::process::Output) -> Vec<Value> {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// Drops the wall-clock field so runs can be compared.
fn without_seconds(mut v: Vec<Value>) -> Vec<Value> {
    if let Some(s) = v.last_mut().and_then(|l| l.get_mut("summary")) {
        s.as_object_mut().unwrap().remove("seconds");
    }
    v
}

#[test]
fn estimate_finds_k_on_small_seeded_corpora_and_follows_the_contract() {
    let d = Dir::new("estimate");
    let mut stopped = 0;
    for (k, seed) in [(2, "11"), (4, "12")] {
        d.run(
            &[
                "synth",
                "--contexts",
                &k.to_string(),
                "--scenes",
                "300",
                "--seed",
                seed,
                "--out",
                "c.jsonl",
            ],
            "",
        );
        let v =
            one_json(&d.run(&["estimate", "--scenes", "c.jsonl", "--out", "m.json", "--json"], ""));
        // Within one of k on these small corpora; exactness is measured on
        // many worlds by `cinet reproduce estimate`, not on one seed here.
        let found = v["contexts"].as_u64().unwrap() as usize;
        assert!(found.abs_diff(k) <= 1, "{v}");
        let trace = v["trace"].as_array().unwrap();
        assert_eq!(trace.len(), found);
        for (i, t) in trace.iter().enumerate() {
            assert_eq!(t["contexts"], i + 1);
            assert!(
                t["p_increment"].as_f64().unwrap() >= 0.0 && t["entropy"].as_f64().unwrap() > 0.0
            );
        }
        let a = v["assignments"].as_array().unwrap();
        assert_eq!(a.len(), 300);
        assert!(a.iter().all(|c| c.as_u64().unwrap() < found as u64));
        stopped = found;
    }
    // The context model that estimate saved answers scene questions too.
    let out =
        d.run(&["missing", "--model", "m.json", "--scenes", "c.jsonl", "--top", "2", "--json"], "");
    let answers = lines(&out);
    assert_eq!(answers.len(), 300);
    assert_eq!(answers[0]["missing"].as_array().unwrap().len(), 2);
    // --sweep goes on past the stop and still reports the first stop.
    let v = one_json(&d.run(&["estimate", "--scenes", "c.jsonl", "--sweep", "6", "--json"], ""));
    assert_eq!(
        (v["contexts"].as_u64(), v["trace"].as_array().unwrap().len()),
        (Some(stopped as u64), 6)
    );
    let v =
        one_json(&d.run(&["estimate", "--scenes", "c.jsonl", "--policy", "fixed:3", "--json"], ""));
    assert_eq!(v["contexts"], 3);
    let out = d.run(&["estimate", "--scenes", "c.jsonl", "--policy", "wishful"], "");
    assert!(
        !out.status.success() && String::from_utf8_lossy(&out.stderr).contains("unknown policy")
    );
}

#[test]
fn run_over_a_file_and_over_standard_input_agree_and_resume_continues() {
    let d = Dir::new("run");
    d.run(
        &[
            "synth",
            "--contexts",
            "3",
            "--scenes",
            "80",
            "--scene-size",
            "40",
            "--seed",
            "5",
            "--out",
            "c.jsonl",
        ],
        "",
    );
    let text = std::fs::read_to_string(d.path("c.jsonl")).unwrap();
    let file = without_seconds(lines(&d.run(&["run", "--scenes", "c.jsonl", "--json"], "")));
    let stdin = without_seconds(lines(&d.run(&["run", "--scenes", "-", "--json"], &text)));
    assert_eq!(file, stdin);
    assert_eq!(file.len(), 81);
    for (i, s) in file[..80].iter().enumerate() {
        assert_eq!(s["scene"], i);
        for field in ["contexts", "p_increment", "context", "entropy"] {
            assert!(s.get(field).is_some(), "{field} missing from {s}");
        }
    }
    assert_eq!(file[80]["summary"]["scenes"], 80);
    // Stop after 50 scenes, save, resume with the other 30: the same answers.
    let (head, tail): (Vec<&str>, Vec<&str>) =
        (text.lines().take(50).collect(), text.lines().skip(50).collect());
    d.write("head.jsonl", &(head.join("\n") + "\n"));
    d.write("tail.jsonl", &(tail.join("\n") + "\n"));
    lines(&d.run(&["run", "--scenes", "head.jsonl", "--out", "m.json", "--json"], ""));
    let resumed =
        lines(&d.run(&["run", "--scenes", "tail.jsonl", "--resume", "m.json", "--json"], ""));
    assert_eq!(&resumed[..30], &file[50..80]);
}

#[test]
fn a_bad_line_mid_stream_stops_with_its_line_and_keeps_what_was_learned() {
    let d = Dir::new("runbad");
    let good = "{\"objects\": [\"cup\", \"plate\", \"fork\"]}\n";
    let text = format!("{good}{good}{{\"objects\": \"cup\"}}\n{good}");
    d.write("s.jsonl", &text);
    let out = d.run(&["run", "--scenes", "s.jsonl", "--out", "m.json", "--json"], "");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("s.jsonl:3:"), "{err}");
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 2);
    let m = cinet::context_model::ContextModel::load(&d.path("m.json")).unwrap();
    assert_eq!(m.lda().scenes(), 2);
    let v = lines(&d.run(&["run", "--scenes", "s.jsonl", "--skip-bad", "--json"], ""));
    assert_eq!(v.len(), 4);
    assert_eq!(v[3]["summary"]["skipped_lines"], serde_json::json!([3]));
    assert_eq!(v[3]["summary"]["scenes"], 3);
}
