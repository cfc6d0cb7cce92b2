//! `estimate` and `run --learn-priors`: alpha and beta learned by Minka's
//! fixed point, reported in the output and kept in the model file, and a
//! resumed model that did not learn them refusing the flag (issue 9, item 2).

#[allow(dead_code)] // each test binary uses a part of the helpers
mod util;

use util::{one_json, Dir};

#[test]
fn learned_priors_are_reported_saved_and_refused_on_a_model_that_did_not_learn_them() {
    let d = Dir::new("priors");
    // Scenes of mostly one context each (alpha 0.05), far from the start of 0.9.
    let synth = ["synth", "--contexts", "3", "--scenes", "300", "--objects", "120", "--seed", "6"];
    let shape = ["--scene-size", "10", "--poisson", "--presence-only", "--alpha", "0.05"];
    assert!(d.run(&[&synth[..], &shape, &["--out", "c.jsonl"]].concat(), "").status.success());
    let estimate = ["estimate", "--scenes", "c.jsonl", "--policy", "fixed:3", "--json"];
    let v = one_json(&d.run(&[&estimate[..], &["--learn-priors", "--out", "l.json"]].concat(), ""));
    let (alpha, beta) =
        (v["learned_priors"]["alpha"].as_f64(), v["learned_priors"]["beta"].as_f64());
    let (alpha, beta) = (alpha.expect("learned alpha"), beta.expect("learned beta"));
    assert!(alpha < 0.5, "alpha {alpha} did not move from 0.9 towards 0.05: {v}");
    assert!(beta > 0.0 && beta != 0.01, "beta {beta}");
    // The given priors are still the start, as before.
    assert_eq!((v["alpha"].as_f64(), v["beta"].as_f64()), (Some(0.9), Some(0.01)));
    // Without the flag nothing is learned.
    let plain = one_json(&d.run(&[&estimate[..], &["--out", "p.json"]].concat(), ""));
    assert_eq!(plain["learned_priors"], serde_json::Value::Null);
    // The model file holds the learned values: a resumed run reports them again.
    let tail = "{\"objects\": [\"o1\", \"o2\", \"o3\"]}\n";
    d.write("tail.jsonl", tail);
    let run = ["run", "--scenes", "tail.jsonl", "--policy", "fixed:3", "--json"];
    let out = d.run(&[&run[..], &["--resume", "l.json"]].concat(), "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let summary: serde_json::Value =
        serde_json::from_str(text.lines().last().expect("a summary line")).unwrap();
    let resumed = summary["summary"]["learned_priors"]["alpha"].as_f64().expect("learned alpha");
    // One scene folded in online learns no prior: the file's value, exactly.
    assert_eq!(resumed, alpha);
    // A model that kept its priors refuses --learn-priors on resume, naming the flag.
    let out = d.run(&[&run[..], &["--resume", "p.json", "--learn-priors"]].concat(), "");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("learn-priors") && !err.contains("panicked"), "{err}");
}
