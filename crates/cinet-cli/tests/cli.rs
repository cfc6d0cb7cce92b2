//! The command-line contract of `../shared/docs/design.md`: flags, `--json` outputs, exit
//! codes and error messages, run through the real binary.

mod util;

use util::{one_json, Dir};

#[test]
fn synth_writes_the_corpus_and_its_truth() {
    let d = Dir::new("synth");
    let out = d.run(
        &[
            "synth",
            "--contexts",
            "3",
            "--scenes",
            "20",
            "--scene-size",
            "15",
            "--seed",
            "4",
            "--out",
            "c.jsonl",
            "--json",
        ],
        "",
    );
    let v = one_json(&out);
    assert_eq!(
        v,
        serde_json::json!({"contexts": 3, "scenes": 20, "tokens": 300,
                           "format": "cinet.synth", "version": 1})
    );
    let text = std::fs::read_to_string(d.path("c.jsonl")).unwrap();
    assert_eq!(text.lines().count(), 20);
    let first: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(first["objects"].as_array().unwrap().len(), 15);
    let truth = cinet_lda::synth::Truth::load(&d.path("c.jsonl.truth.json")).unwrap();
    assert_eq!(
        (truth.k, truth.phi.len(), truth.theta.len(), truth.objects.len()),
        (3, 3, 20, 1000)
    );
    // Same seed, same bytes.
    d.run(
        &[
            "synth",
            "--contexts",
            "3",
            "--scenes",
            "20",
            "--scene-size",
            "15",
            "--seed",
            "4",
            "--out",
            "again.jsonl",
        ],
        "",
    );
    assert_eq!(text, std::fs::read_to_string(d.path("again.jsonl")).unwrap());
}

#[test]
fn synth_like_samples_scenes_that_look_like_the_file_given() {
    let d = Dir::new("synth-like");
    let real = d.write(
        "real.jsonl",
        &(0..60)
            .map(|i| match i % 3 {
                0 => r#"{"objects": ["cup", "plate", "sink", "wall"]}"#,
                1 => r#"{"objects": ["bed", "pillow", "lamp", "wall"]}"#,
                _ => r#"{"objects": ["desk", "monitor", "chair"]}"#,
            })
            .collect::<Vec<_>>()
            .join("\n"),
    );
    let real = real.to_str().unwrap();
    let args = ["synth", "--like", real, "--contexts", "3", "--scenes", "200", "--seed", "2"];
    let v = one_json(&d.run(&[&args[..], &["--out", "like.jsonl", "--json"]].concat(), ""));
    assert_eq!((v["contexts"].as_u64(), v["scenes"].as_u64()), (Some(3), Some(200)));
    // One context a scene in the real file: the fitted concentration is low.
    assert!(v["calibration"]["alpha"].as_f64().unwrap() < 0.5, "{v}");
    let text = std::fs::read_to_string(d.path("like.jsonl")).unwrap();
    let scenes: Vec<serde_json::Value> =
        text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(scenes.len(), 200);
    for s in &scenes {
        let o: Vec<&str> =
            s["objects"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
        // The real sizes (3 or 4) and the real labels, each once.
        assert!((3..=4).contains(&o.len()), "{o:?}");
        let mut u = o.clone();
        u.sort_unstable();
        u.dedup();
        assert_eq!(u.len(), o.len());
    }
    let truth = cinet_lda::synth::Truth::load(&d.path("like.jsonl.truth.json")).unwrap();
    assert_eq!((truth.k, truth.objects.len(), truth.theta.len()), (3, 10, 200));
    // Without --scenes, as many scenes as the file; --alpha does not go with --like.
    let v = one_json(&d.run(&["synth", "--like", real, "--out", "all.jsonl", "--json"], ""));
    assert_eq!((v["scenes"].as_u64(), v["contexts"].as_u64()), (Some(60), Some(25)));
    let out = d.run(&["synth", "--like", real, "--alpha", "0.5", "--out", "x.jsonl"], "");
    assert!(!out.status.success());
    let out = d.run(&["synth", "--like", "nope.jsonl", "--out", "x.jsonl"], "");
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.jsonl"));
}

#[test]
fn estimate_by_hdp_reports_the_live_contexts_of_a_well_separated_world() {
    let d = Dir::new("hdp");
    let synth = ["synth", "--contexts", "3", "--scenes", "300", "--objects", "200", "--seed", "1"];
    let small = ["--scene-size", "40", "--alpha", "0.2", "--out", "c.jsonl"];
    assert!(d.run(&[&synth[..], &small[..]].concat(), "").status.success());
    let est = ["estimate", "--scenes", "c.jsonl", "--policy", "hdp", "--out", "m.json", "--json"];
    let v = one_json(&d.run(&est, ""));
    let k = v["contexts"].as_u64().unwrap();
    assert_eq!(v["assignments"].as_array().unwrap().len(), 300);
    // Every context found, and a few small ones that an HDP at eta 0.01 keeps alive.
    assert!((3..=7).contains(&k), "{k} live contexts for 3");
    let ins = one_json(&d.run(&["inspect", "--model", "m.json", "--json"], ""));
    let mut shares: Vec<f64> = ins["contexts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["p_context"].as_f64().unwrap())
        .collect();
    shares.sort_by(|a, b| b.total_cmp(a));
    assert!(shares[..3].iter().sum::<f64>() > 0.95, "the 3 largest hold the mass: {shares:?}");
    // `run` re-counts the scenes seen with the HDP as their number doubles,
    // and at the end counts all 300: there it agrees with `estimate`.
    let out = d.run(&["run", "--scenes", "c.jsonl", "--policy", "hdp", "--json"], "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    let s = &last["summary"];
    assert_eq!(s["policy"], "hdp");
    assert_eq!(s["settled"]["scenes"], 300, "{s}");
    assert_eq!(s["contexts"].as_u64(), Some(k), "run and estimate: {s}");
}

#[test]
fn fit_json_follows_the_contract() {
    let d = Dir::new("fit");
    d.run(
        &[
            "synth",
            "--contexts",
            "3",
            "--scenes",
            "60",
            "--scene-size",
            "30",
            "--seed",
            "1",
            "--out",
            "c.jsonl",
        ],
        "",
    );
    let out = d.run(
        &[
            "fit",
            "--scenes",
            "c.jsonl",
            "--contexts",
            "3",
            "--sweeps",
            "30",
            "--seed",
            "2",
            "--truth",
            "c.jsonl.truth.json",
            "--out",
            "m.json",
            "--json",
        ],
        "",
    );
    let v = one_json(&out);
    assert_eq!(v["contexts"], 3);
    assert_eq!(v["sweeps"], 30);
    assert!(v["log_likelihood"].as_f64().unwrap() < 0.0);
    let objects = v["objects"].as_array().unwrap();
    let rows = v["p_object_given_context"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        let r = r.as_array().unwrap();
        assert_eq!(r.len(), objects.len());
        let s: f64 = r.iter().map(|x| x.as_f64().unwrap()).sum();
        assert!((s - 1.0).abs() < 1e-9);
    }
    assert!(v["recovery"]["mean_tv"].as_f64().unwrap() < 0.2, "{}", v["recovery"]);
    let m = cinet_lda::LdaModel::load(&d.path("m.json")).unwrap();
    assert_eq!(m.contexts(), 3);
    assert_eq!(m.scenes(), 60);
    // Standard input gives the same fit as the file.
    let text = std::fs::read_to_string(d.path("c.jsonl")).unwrap();
    let w = one_json(&d.run(
        &["fit", "--scenes", "-", "--contexts", "3", "--sweeps", "30", "--seed", "2", "--json"],
        &text,
    ));
    assert_eq!(w["p_object_given_context"], v["p_object_given_context"]);
    assert_eq!(w["log_likelihood"], v["log_likelihood"]);
}

#[test]
fn bad_input_names_file_and_line_or_is_skipped_and_reported() {
    let d = Dir::new("bad");
    d.write("s.jsonl", "{\"objects\": [\"cup\", \"plate\"]}\n{\"objects\": [\"cup\", 3]}\nnot json\n{\"things\": []}\n{\"objects\": [\"fridge\"]}\n");
    let out = d.run(&["fit", "--scenes", "s.jsonl", "--contexts", "2", "--sweeps", "3"], "");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("s.jsonl:2:"), "{err}");
    assert!(out.stdout.is_empty());
    let out = d.run(
        &["fit", "--scenes", "s.jsonl", "--contexts", "2", "--sweeps", "3", "--skip-bad", "--json"],
        "",
    );
    let v = one_json(&out);
    assert_eq!(v["scenes"], 2);
    assert_eq!(v["skipped_lines"], serde_json::json!([2, 3, 4]));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("skipped 3 bad line(s)"), "{err}");
    // A custom field name.
    d.write("f.jsonl", "{\"labels\": [\"a\", \"b\"]}\n");
    let v = one_json(&d.run(
        &[
            "fit",
            "--scenes",
            "f.jsonl",
            "--objects-field",
            "labels",
            "--contexts",
            "1",
            "--sweeps",
            "1",
            "--json",
        ],
        "",
    ));
    assert_eq!(v["objects"], serde_json::json!(["a", "b"]));
}

#[test]
fn bad_parameters_and_missing_files_are_clear_errors() {
    let d = Dir::new("params");
    for (args, want) in [
        (&["fit", "--scenes", "nope.jsonl", "--contexts", "2"][..], "nope.jsonl"),
        (&["fit", "--scenes", "-", "--contexts", "0"][..], "contexts"),
        (&["synth", "--contexts", "2", "--scenes", "3", "--beta=-1", "--out", "x"][..], "beta"),
        (
            &["synth", "--contexts", "2", "--scenes", "3", "--scene-size", "2.5", "--out", "x"][..],
            "scene-size",
        ),
    ] {
        let out = d.run(args, "");
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn demo_grows_to_the_true_number_of_contexts_and_plots_it() {
    let d = Dir::new("demo");
    let v = one_json(
        &d.run(&["demo", "--contexts", "3", "--scenes", "300", "--out", "plots", "--json"], ""),
    );
    assert_eq!(v["true_contexts"], 3);
    assert_eq!(v["contexts"], 3, "{v}");
    assert!(v["mean_tv"].as_f64().unwrap() < 0.1, "{v}");
    assert!(d.path("plots/demo.png").exists() && d.path("plots/demo.svg").exists());
}

#[test]
fn fit_learns_the_priors_on_request_and_reports_them() {
    let d = Dir::new("priors");
    let synth = ["synth", "--contexts", "3", "--scenes", "200", "--alpha", "0.2", "--seed", "4"];
    d.run(&[&synth[..], &["--out", "c.jsonl"]].concat(), "");
    let fit = ["fit", "--scenes", "c.jsonl", "--contexts", "3", "--sweeps", "100", "--json"];
    let fixed = one_json(&d.run(&fit, ""));
    assert_eq!((fixed["alpha"].as_f64(), fixed["beta"].as_f64()), (Some(0.9), Some(0.01)));
    let learned = one_json(&d.run(&[&fit[..], &["--learn-priors"]].concat(), ""));
    let alpha = learned["alpha"].as_f64().unwrap();
    assert!(alpha > 0.1 && alpha < 0.4, "{learned}");
}

#[test]
fn the_network_policy_on_sparse_or_presence_only_scenes_points_to_the_heldout_policy() {
    let d = Dir::new("sparse-note");
    let scene = |i: usize, size: usize| {
        let objects: Vec<String> =
            (0..size).map(|j| format!("\"o{}\"", (i * 7 + j) % 40)).collect();
        format!("{{\"objects\": [{}]}}\n", objects.join(", "))
    };
    d.write("sparse.jsonl", &(0..110).map(|i| scene(i, 6)).collect::<String>());
    // 30 objects a scene, each once (as AI2-THOR's rooms), and 60 over 40 labels: counted.
    d.write("once.jsonl", &(0..110).map(|i| scene(i, 30)).collect::<String>());
    d.write("dense.jsonl", &(0..110).map(|i| scene(i, 60)).collect::<String>());
    let note = |args: &[&str]| {
        let out = d.run(args, "");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stderr).contains(
            "the heldout policy is the choice (README, \"Where it stands\"): --policy heldout",
        )
    };
    assert!(note(&["estimate", "--scenes", "sparse.jsonl", "--json"]));
    assert!(note(&["run", "--scenes", "sparse.jsonl", "--json"]));
    assert!(note(&["estimate", "--scenes", "once.jsonl", "--json"]));
    assert!(note(&["run", "--scenes", "once.jsonl", "--json"]));
    assert!(!note(&["estimate", "--scenes", "dense.jsonl", "--json"]));
    assert!(!note(&["run", "--scenes", "dense.jsonl", "--json"]));
    assert!(!note(&["estimate", "--scenes", "sparse.jsonl", "--policy", "rule-entropy", "--json"]));
}

#[test]
fn a_network_trained_on_budgeted_fits_is_read_on_budgeted_fits() {
    let d = Dir::new("budget");
    let dataset = ["dataset", "--train-worlds", "6", "--test-worlds", "2", "--scenes", "40"];
    let small = ["--scene-size", "10", "--k-max", "3", "--budget", "300000", "--quiet"];
    let built = d.run(&[&dataset[..], &small[..], &["--out", "ds.bin"]].concat(), "");
    assert!(built.status.success(), "{}", String::from_utf8_lossy(&built.stderr));
    let train = ["train", "--dataset", "ds.bin", "--input", "stats", "--max-epochs", "2"];
    let trained = d.run(&[&train[..], &["--hidden", "8", "--out", "n", "--quiet"]].concat(), "");
    assert!(trained.status.success(), "{}", String::from_utf8_lossy(&trained.stderr));
    let synth = ["synth", "--contexts", "2", "--scenes", "100", "--scene-size", "20"];
    assert!(d.run(&[&synth[..], &["--out", "c.jsonl", "--quiet"]].concat(), "").status.success());
    // 100 scenes of 20 objects: 2,000 tokens, so 300,000 updates are 150 sweeps a fit.
    let sweeps = |net: &[&str]| {
        let est = ["estimate", "--scenes", "c.jsonl", "--out", "m.json", "--quiet"];
        assert!(d.run(&[&est[..], net].concat(), "").status.success());
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.path("m.json")).unwrap()).unwrap();
        (m["params"]["fit_sweeps"].as_u64(), m["params"]["grow_sweeps"].as_u64())
    };
    assert_eq!(sweeps(&["--net", "n"]), (Some(150), Some(150)));
    assert_eq!(sweeps(&[]), (Some(100), Some(40)), "the shipped network: the model's own sweeps");
}
