//! `cinet missing` and `cinet outlier` against the contract of `../shared/docs/design.md`:
//! one JSON object per scene, in order, with the contract's fields; unknown
//! labels reported, never a crash; and `reproduce reasoning` writing its report.

mod util;

use serde_json::Value;
use util::Dir;

/// Two contexts of four objects each (`k*` kitchen, `b*` bath), 60 scenes.
fn training_scenes() -> String {
    let mut s = String::new();
    for i in 0..60 {
        let p = if i % 2 == 0 { "k" } else { "b" };
        let objs: Vec<String> =
            (0..4).filter(|j| (i / 2 + j) % 4 != 3).map(|j| format!("\"{p}{j}\"")).collect();
        let cat = if p == "k" { "kitchen" } else { "bathroom" };
        let split = if i < 40 { "train" } else { "test" };
        s += &format!(
            "{{\"objects\": [{}], \"room_type\": \"{cat}\", \"split\": \"{split}\"}}\n",
            objs.join(", ")
        );
    }
    s
}

/// A directory with a model fitted to [`training_scenes`] at `model.json`.
fn fitted(name: &str) -> Dir {
    let d = Dir::new(name);
    d.write("train.jsonl", &training_scenes());
    let out = d.run(
        &[
            "fit",
            "--scenes",
            "train.jsonl",
            "--contexts",
            "2",
            "--alpha",
            "0.1",
            "--out",
            "model.json",
            "--json",
        ],
        "",
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    d
}

/// Standard output as one JSON object per line.
fn json_lines(out: &std::process::Output) -> Vec<Value> {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l:?}")))
        .collect()
}

const QUERIES: &str = "{\"objects\": [\"k0\", \"k1\", \"k2\"]}\n\
    {\"objects\": [\"k0\", \"zebra\", \"k1\", \"b2\"]}\n\
    \n\
    {\"objects\": []}\n\
    {\"objects\": [\"b1\"]}\n";

fn keys(v: &Value) -> Vec<&str> {
    v.as_object().unwrap().keys().map(|k| k.as_str()).collect()
}

#[test]
fn missing_prints_one_object_per_scene_as_the_contract_says() {
    let d = fitted("missing");
    let out = d.run(
        &["missing", "--model", "model.json", "--scenes", "-", "--top", "3", "--json"],
        QUERIES,
    );
    let v = json_lines(&out);
    assert_eq!(v.len(), 4, "one line per scene, blank lines carry none");
    for (i, s) in v.iter().enumerate() {
        assert_eq!(s["scene"], i);
        assert_eq!(keys(s), ["line", "missing", "scene", "unknown"]);
        let m = s["missing"].as_array().unwrap();
        assert_eq!(m.len(), 3);
        for x in m {
            assert_eq!(keys(x), ["object", "p"]);
            assert!(x["p"].as_f64().unwrap() > 0.0);
        }
    }
    assert_eq!(v[0]["missing"][0]["object"], "k3", "the kitchen's fourth object");
    assert_eq!(v[1]["unknown"], serde_json::json!(["zebra"]));
    assert_eq!(v[3]["line"], 5);
    let listed: Vec<&str> =
        v[0]["missing"].as_array().unwrap().iter().map(|x| x["object"].as_str().unwrap()).collect();
    assert!(!listed.contains(&"k0") && !listed.contains(&"k1"));
}

#[test]
fn outlier_prints_one_object_per_scene_as_the_contract_says() {
    let d = fitted("outlier");
    let out = d.run(&["outlier", "--model", "model.json", "--scenes", "-", "--json"], QUERIES);
    let v = json_lines(&out);
    assert_eq!(v.len(), 4);
    for (i, s) in v.iter().enumerate() {
        assert_eq!(s["scene"], i);
        assert_eq!(keys(s), ["line", "outlier", "scene", "scores", "unknown"]);
    }
    assert_eq!(v[1]["outlier"], "b2", "the bathroom object in a kitchen");
    assert_eq!(keys(&v[1]["scores"]), ["b2", "k0", "k1"]);
    assert_eq!(v[1]["unknown"], serde_json::json!(["zebra"]));
    let s = &v[1]["scores"];
    assert!(s["b2"].as_f64().unwrap() < s["k0"].as_f64().unwrap());
    // Empty and one-object scenes: nothing to compare, no outlier.
    for s in &v[2..] {
        assert_eq!(s["outlier"], Value::Null);
        assert_eq!(s["scores"], serde_json::json!({}));
    }
    // Same seed, same answer, with either fold-in.
    for fold in ["fixed-point", "gibbs"] {
        let args =
            ["outlier", "--model", "model.json", "--scenes", "-", "--json", "--fold-in", fold];
        let (a, b) = (d.run(&args, QUERIES), d.run(&args, QUERIES));
        assert_eq!(a.stdout, b.stdout);
        assert_eq!(json_lines(&a)[1]["outlier"], "b2");
    }
}

#[test]
fn states_average_the_contexts_leave_the_file_alone_and_one_is_the_saved_state() {
    let d = fitted("states");
    let before = std::fs::read(d.path("model.json")).unwrap();
    let ask_every = |states: &str, every: &str| {
        let args = ["missing", "--model", "model.json", "--scenes", "-", "--top", "8"];
        let flags = ["--states", states, "--states-every", every, "--json"];
        let out = d.run(&[&args[..], &flags[..]].concat(), QUERIES);
        let p: Vec<Vec<f64>> = json_lines(&out)
            .iter()
            .map(|s| {
                s["missing"].as_array().unwrap().iter().map(|m| m["p"].as_f64().unwrap()).collect()
            })
            .collect();
        p
    };
    let ask = |states: &str| ask_every(states, "1");
    let (one, many) = (ask("1"), ask("30"));
    assert_eq!(many, ask("30"), "the same file gives the same answers");
    assert_ne!(one, many, "30 states are not the saved one");
    assert_eq!(ask_every("1", "5"), one, "one state is the saved one, however far apart");
    let default = d.run(
        &["missing", "--model", "model.json", "--scenes", "-", "--top", "8", "--json"],
        QUERIES,
    );
    assert_eq!(json_lines(&default).len(), one.len());
    assert_eq!(std::fs::read(d.path("model.json")).unwrap(), before, "the file is not changed");
    // Refused before any input is read: no standard input to write into a closed pipe.
    let out = d.run(&["outlier", "--model", "model.json", "--scenes", "-", "--states", "0"], "");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--states"));
    let args = ["outlier", "--model", "model.json", "--scenes", "-", "--states-every", "0"];
    let out = d.run(&args, "");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--states-every"));
}

#[test]
fn states_every_spaces_the_averaged_states() {
    // Two contexts sharing objects, so the chain keeps moving (on
    // [`training_scenes`]' separate contexts every state after the first is
    // the same, and any spacing averages alike).
    let d = Dir::new("states-every");
    let scenes: String = (0..60)
        .map(|i| {
            let objs: Vec<String> =
                (0..5).map(|j| format!("\"o{}\"", (i * 7 + j * (1 + i % 2)) % 9)).collect();
            format!("{{\"objects\": [{}]}}\n", objs.join(", "))
        })
        .collect();
    d.write("train.jsonl", &scenes);
    let fit = ["fit", "--scenes", "train.jsonl", "--contexts", "3", "--out", "model.json"];
    assert!(d.run(&fit, "").status.success());
    let ask = |every: &str| {
        let args = ["missing", "--model", "model.json", "--scenes", "-", "--top", "9", "--json"];
        let flags = ["--states", "20", "--states-every", every];
        d.run(&[&args[..], &flags[..]].concat(), "{\"objects\": [\"o1\", \"o2\"]}\n").stdout
    };
    let spaced = ask("5");
    assert_eq!(spaced, ask("5"), "the same file gives the same answers");
    assert_ne!(spaced, ask("1"), "states 5 sweeps apart are not consecutive ones");
}

#[test]
fn chains_average_their_answers_the_same_way_twice_and_infer_refuses_them() {
    let d = fitted("chains");
    let args = ["missing", "--model", "model.json", "--scenes", "-", "--top", "2", "--json"];
    let run = |extra: &[&str]| json_lines(&d.run(&[&args[..], extra].concat(), QUERIES));
    let many = run(&["--chains", "3", "--chain-sweeps", "50"]);
    assert_eq!(many, run(&["--chains", "3", "--chain-sweeps", "50"]), "the same answers twice");
    assert_ne!(many, run(&[]), "three chains are not the model alone");
    // The scene k0 k1 k2 misses k3, whichever chains answer.
    assert_eq!(many[0]["missing"][0]["object"], "k3");
    assert_eq!(keys(&many[1]), keys(&run(&[])[1]), "the contract's fields");
    let out = d.run(
        &["outlier", "--model", "model.json", "--scenes", "-", "--chains", "2", "--json"],
        QUERIES,
    );
    let v = json_lines(&out);
    assert_eq!(v[1]["outlier"], "b2", "k0, k1 and b2: the bath object is out of place");
    for (cmd, extra) in
        [("infer", vec!["--chains", "2"]), ("missing", vec!["--chains", "2", "--fold-in", "gibbs"])]
    {
        let base = [cmd, "--model", "model.json", "--scenes", "-"];
        let out = d.run(&[&base[..], &extra].concat(), "");
        assert!(!out.status.success(), "{cmd} {extra:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--chains"), "{cmd} {extra:?}");
    }
}

#[test]
fn neighbours_mix_in_the_remembered_scenes_and_share_zero_is_the_contexts_alone() {
    let d = fitted("neighbours");
    let args = ["missing", "--model", "model.json", "--scenes", "-", "--top", "3", "--json"];
    let run = |extra: &[&str]| json_lines(&d.run(&[&args[..], extra].concat(), QUERIES));
    let alone = run(&[]);
    let mixed = run(&["--neighbours", "10"]);
    assert_ne!(mixed, alone, "the memory's answer is mixed in");
    assert_eq!(mixed[0]["missing"][0]["object"], "k3", "k0 k1 k2 misses k3 either way");
    assert_eq!(keys(&mixed[1]), keys(&alone[1]), "the contract's fields");
    let p = |v: &[serde_json::Value]| v[0]["missing"][0]["p"].as_f64().unwrap();
    assert!(p(&mixed) > 0.0 && p(&mixed) < 1.0);
    assert_eq!(run(&["--neighbours", "10", "--neighbour-share", "0"]), alone);
    let out = d.run(
        &["outlier", "--model", "model.json", "--scenes", "-", "--neighbours", "10", "--json"],
        QUERIES,
    );
    assert_eq!(json_lines(&out)[1]["outlier"], "b2");
    for extra in [
        vec!["infer", "--neighbours", "5"],
        vec!["missing", "--neighbours", "5", "--fold-in", "gibbs"],
        vec!["missing", "--neighbours", "5", "--neighbour-share", "1.5"],
    ] {
        let out = d.run(&[&extra[..], &["--model", "model.json", "--scenes", "-"]].concat(), "");
        assert!(!out.status.success(), "{extra:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("neighbour"), "{extra:?}");
    }
}

#[test]
fn a_trained_completer_mixes_in_and_share_zero_is_the_rest_alone() {
    let d = fitted("completer");
    let train = ["train-completer", "--model", "model.json", "--out", "c.safetensors"];
    let out = d.run(&[&train[..], &["--hidden", "16", "--epochs", "30", "--json"]].concat(), "");
    let summary = &json_lines(&out)[0];
    assert_eq!(summary["format"], "cinet.train-completer");
    assert_eq!((summary["objects"].clone(), summary["scenes"].clone()), (8.into(), 60.into()));
    let args = ["missing", "--model", "model.json", "--scenes", "-", "--top", "3", "--json"];
    let run = |extra: &[&str]| json_lines(&d.run(&[&args[..], extra].concat(), QUERIES));
    let alone = run(&[]);
    let mixed = run(&["--completer", "c.safetensors"]);
    assert_ne!(mixed, alone, "the completer's answer is mixed in");
    assert_eq!(mixed[0]["missing"][0]["object"], "k3", "k0 k1 k2 misses k3 either way");
    assert_eq!(keys(&mixed[1]), keys(&alone[1]), "the contract's fields");
    assert_eq!(run(&["--completer", "c.safetensors", "--completer-share", "0"]), alone);
    let both = run(&["--completer", "c.safetensors", "--neighbours", "10"]);
    assert_ne!(both, mixed, "with the memory too");
    let out = d.run(
        &[
            "outlier",
            "--model",
            "model.json",
            "--scenes",
            "-",
            "--completer",
            "c.safetensors",
            "--json",
        ],
        QUERIES,
    );
    assert_eq!(json_lines(&out)[1]["outlier"], "b2");
    d.write("bad.safetensors", "{}");
    for (extra, says) in [
        (vec!["infer", "--completer", "c.safetensors"], "completer"),
        (vec!["missing", "--completer", "c.safetensors", "--fold-in", "gibbs"], "completer"),
        (
            vec!["missing", "--completer", "c.safetensors", "--completer-share", "1.5"],
            "completer-share",
        ),
        (vec!["missing", "--completer", "nope.safetensors"], "nope.safetensors"),
        (vec!["missing", "--completer", "bad.safetensors"], "bad.safetensors"),
        (vec!["missing", "--completer", "model.json"], "model.json"),
    ] {
        let out = d.run(&[&extra[..], &["--model", "model.json", "--scenes", "-"]].concat(), "");
        assert!(!out.status.success(), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{extra:?}: {err}");
    }
    let out = d.run(&["train-completer", "--model", "model.json", "--out", "x", "--drop", "1"], "");
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("drop"));
}

#[test]
fn bad_lines_fail_or_are_skipped_and_reported() {
    let d = fitted("bad");
    let input = "{\"objects\": [\"k0\", \"k1\"]}\nnot json\n{\"objects\": [\"b0\", \"b1\"]}\n";
    let out = d.run(&["outlier", "--model", "model.json", "--scenes", "-", "--json"], input);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("-:2: not valid JSON"));
    let out = d
        .run(&["missing", "--model", "model.json", "--scenes", "-", "--json", "--skip-bad"], input);
    let v = json_lines(&out);
    assert_eq!(
        (v[0]["scene"].clone(), v[1]["scene"].clone(), v[1]["line"].clone()),
        (0.into(), 1.into(), 3.into())
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("skipped 1 bad line"));
    // A missing model file is an error (input from a file: the command stops
    // before it reads standard input).
    d.write("q.jsonl", input);
    let out = d.run(&["missing", "--model", "nope.json", "--scenes", "q.jsonl"], "");
    assert!(!out.status.success());
}

#[test]
fn reproduce_reasoning_writes_its_report() {
    let d = Dir::new("reproduce");
    let once =
        "{\"objects\": [\"k0\", \"unicorn\"], \"room_type\": \"kitchen\", \"split\": \"train\"}\n";
    d.write("data.jsonl", &(training_scenes() + once));
    let out = d.run(
        &[
            "reproduce",
            "reasoning",
            "--data",
            "data.jsonl",
            "--out",
            "res",
            "--sweeps",
            "30",
            "--min-trials",
            "50",
            "--min-scenes",
            "2",
            "--json",
        ],
        "",
    );
    let v = util::one_json(&out);
    assert!(v["trials"].as_u64().unwrap() >= 50);
    let md = std::fs::read_to_string(d.path("res/reasoning.md")).unwrap();
    assert!(md.contains("official split") && md.contains("| popularity |"), "{md}");
    assert!(md.contains("at least 2 training scenes: 8 kept, 1 removed from every scene"), "{md}");
    let csv = std::fs::read_to_string(d.path("res/reasoning.csv")).unwrap();
    assert!(csv.starts_with("dataset,method,"));
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert!(
        csv.contains(",outlier_uniform_5_9,outlier_uniform_10_up,missing_top5_vs_cooccurrence,")
    );
    assert_eq!(head.last(), Some(&"outlier_uniform_vs_cooccurrence_half"));
    assert!(md.contains("## By scene size") && md.contains("missing top-5, 10+ objects"), "{md}");
    assert!(csv.contains("cinet-grown, K = "));
    // The lead over co-occurrence: none for co-occurrence itself, and
    // popularity's is the difference of the two rows' accuracies.
    assert!(md.contains("## Against co-occurrence"), "{md}");
    let col = |name: &str| head.iter().position(|&h| h == name).unwrap();
    let row = |method: &str| -> Vec<String> {
        let line = csv.lines().find(|l| l.contains(&format!(",\"{method}\","))).unwrap();
        line.replace(&format!("\"{method}\""), method).split(',').map(String::from).collect()
    };
    let (pop, co) = (row("popularity"), row("co-occurrence"));
    assert_eq!(co[col("missing_top5_vs_cooccurrence")], "");
    let num = |r: &[String], c: &str| r[col(c)].parse::<f64>().unwrap();
    let lead = num(&pop, "missing_top5") - num(&co, "missing_top5");
    assert!((num(&pop, "missing_top5_vs_cooccurrence") - lead).abs() < 2e-4, "{csv}");
    assert!(num(&pop, "missing_top5_vs_cooccurrence_half") > 0.0);
    // States spaced apart: the averaged rows say so; the trials are the same.
    let args =
        ["reproduce", "reasoning", "--data", "data.jsonl", "--out", "spaced", "--sweeps", "30"];
    let more = ["--min-trials", "50", "--min-scenes", "2", "--states-every", "3", "--json"];
    let spaced = util::one_json(&d.run(&[&args[..], &more[..]].concat(), ""));
    assert_eq!(spaced["trials"], v["trials"]);
    let md3 = std::fs::read_to_string(d.path("spaced/reasoning.md")).unwrap();
    assert!(md3.contains("50 states 3 sweeps apart, fixed-point fold-in"), "{md3}");
    assert!(md3.contains("49 more states, one every 3 sweeps, of a copy"), "{md3}");
    let trials3 = std::fs::read_to_string(d.path("spaced/trials.jsonl")).unwrap();
    assert_eq!(trials3, std::fs::read_to_string(d.path("res/trials.jsonl")).unwrap());
    // The trials file: a versioned header, then every training scene and
    // every trial, in the data's labels.
    assert!(v["trials_file"].as_str().unwrap().ends_with("trials.jsonl"));
    let text = std::fs::read_to_string(d.path("res/trials.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> =
        text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let h = &lines[0];
    assert_eq!(
        (h["format"].as_str(), h["version"].as_u64()),
        (Some("cinet-reasoning-trials"), Some(1))
    );
    let (train, trials) = (h["train_scenes"].as_u64().unwrap(), h["trials"].as_u64().unwrap());
    assert_eq!((lines.len() as u64, trials), (1 + train + trials, v["trials"].as_u64().unwrap()));
    let vocab: Vec<&str> =
        h["vocabulary"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
    assert!(!vocab.contains(&"unicorn"), "seen in one training scene: removed");
    let labels = |x: &serde_json::Value| -> Vec<String> {
        x.as_array().unwrap().iter().map(|o| o.as_str().unwrap().to_owned()).collect()
    };
    for t in &lines[1 + train as usize..] {
        let (rest, removed) = (labels(&t["rest"]), t["removed"].as_str().unwrap());
        assert!(!rest.contains(&removed.to_owned()) && vocab.contains(&removed), "{t}");
        for kind in ["uniform", "popular"] {
            let (scene, intruder) =
                (labels(&t[kind]["scene"]), t[kind]["intruder"].as_str().unwrap());
            assert!(scene.contains(&intruder.to_owned()) && !rest.contains(&intruder.to_owned()));
            assert_eq!(scene.len(), rest.len() + 1, "{t}");
        }
    }
}
