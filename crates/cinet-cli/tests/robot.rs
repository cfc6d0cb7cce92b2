//! On a robot (issue 12): `inspect` says what each context is, `infer`
//! answers which context a scene is, and detections come in as a
//! perception stack emits them (scored objects, vision_msgs arrays, nested
//! fields, ids passed through to every output line).

mod util;

use serde_json::{json, Value};
use util::{one_json, Dir};

/// Three contexts of six objects each (`k*` kitchen, `b*` bath, `o*`
/// office), 90 scenes of four objects, in turn.
fn three_rooms() -> String {
    let mut s = String::new();
    for i in 0..90 {
        let p = ["k", "b", "o"][i % 3];
        let objs: Vec<String> = (0..4).map(|j| format!("\"{p}{}\"", (i / 3 + j) % 6)).collect();
        s += &format!("{{\"objects\": [{}], \"seq\": {i}}}\n", objs.join(", "));
    }
    s
}

fn ok(out: &std::process::Output) {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
}

fn json_lines(out: &std::process::Output) -> Vec<Value> {
    ok(out);
    let text = String::from_utf8(out.stdout.clone()).unwrap();
    text.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"))).collect()
}

/// A directory with `rooms.jsonl`, an LDA model `lda.json` and a context
/// model `cm.json` (grown to three contexts by `estimate --policy fixed:3`).
fn models(name: &str) -> Dir {
    let d = Dir::new(name);
    d.write("rooms.jsonl", &three_rooms());
    let fit = ["fit", "--scenes", "rooms.jsonl", "--contexts", "3", "--alpha", "0.1"];
    ok(&d.run(&[&fit[..], &["--out", "lda.json"]].concat(), ""));
    let est = ["estimate", "--scenes", "rooms.jsonl", "--policy", "fixed:3", "--alpha", "0.1"];
    ok(&d.run(&[&est[..], &["--out", "cm.json"]].concat(), ""));
    d
}

/// The room prefix of every top object of every context, checking that
/// each context's top objects are all of one room.
fn rooms_of(v: &Value) -> Vec<String> {
    let mut rooms = vec![];
    for c in v["contexts"].as_array().unwrap() {
        let top: Vec<&str> =
            c["top"].as_array().unwrap().iter().map(|t| t["object"].as_str().unwrap()).collect();
        assert_eq!(top.len(), 4);
        let room = &top[0][..1];
        assert!(top.iter().all(|o| o.starts_with(room)), "a mixed context: {c}");
        assert!(c["name"].as_str().unwrap().split('+').all(|o| o.starts_with(room)), "{c}");
        rooms.push(room.to_owned());
    }
    rooms.sort();
    rooms
}

#[test]
fn inspect_finds_each_true_context_in_both_model_kinds() {
    let d = models("inspect");
    for (model, kind) in [("lda.json", "lda-model"), ("cm.json", "context-model")] {
        let v = one_json(&d.run(&["inspect", "--model", model, "--top", "4", "--json"], ""));
        assert_eq!((v["format"].clone(), v["version"].clone()), (json!("cinet.inspect"), json!(1)));
        assert_eq!(v["kind"], kind);
        assert_eq!(rooms_of(&v), ["b", "k", "o"], "{model}");
        let scenes: u64 = v["contexts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                assert!((c["share"].as_f64().unwrap() - 1.0 / 3.0).abs() < 0.05, "{c}");
                c["scenes"].as_u64().unwrap()
            })
            .sum();
        assert_eq!(scenes, 90);
        let text = d.run(&["inspect", "--model", model], "");
        ok(&text);
        let text = String::from_utf8(text.stdout).unwrap();
        assert!(text.starts_with("3 contexts over 90 scenes, 18 objects"), "{text}");
    }
}

#[test]
fn names_stay_with_the_model_through_run_resume() {
    let d = models("names");
    d.write("names.json", "{\"1\": \"bathroom\"}");
    for model in ["lda.json", "cm.json"] {
        let args = ["inspect", "--model", model, "--names", "names.json", "--json"];
        let v = one_json(&d.run(&args, ""));
        assert_eq!(v["contexts"][1]["name"], "bathroom");
        assert_eq!(v["contexts"][1]["named"], true);
        // Read back from the file, without --names.
        let v = one_json(&d.run(&["inspect", "--model", model, "--json"], ""));
        assert_eq!(v["contexts"][1]["name"], "bathroom", "{model}");
    }
    // The context model carries its names through the online loop.
    let run = ["run", "--scenes", "rooms.jsonl", "--resume", "cm.json", "--out", "cm2.json"];
    ok(&d.run(&[&run[..], &["--policy", "fixed:3"]].concat(), ""));
    let v = one_json(&d.run(&["inspect", "--model", "cm2.json", "--json"], ""));
    assert_eq!(v["contexts"][1]["name"], "bathroom");
    // infer names the scene's context by it.
    let v = json_lines(&d.run(&["infer", "--model", "cm2.json", "--scenes", "-", "--json"], ""));
    assert!(v.is_empty());
    // A bad names file names itself and leaves the model alone.
    let before = std::fs::read(d.path("lda.json")).unwrap();
    for (text, problem) in [
        ("{\"7\": \"attic\"}", "context 7 does not exist (the model has 3)"),
        ("[\"a\"]", "want a JSON object"),
        ("{\"x\": \"a\"}", "key \"x\" is not a context id"),
    ] {
        d.write("bad.json", text);
        let out = d.run(&["inspect", "--model", "lda.json", "--names", "bad.json"], "");
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("bad.json: names file: ") && err.contains(problem), "{err}");
    }
    assert_eq!(std::fs::read(d.path("lda.json")).unwrap(), before);
}

#[test]
fn inspect_refuses_what_is_not_a_model() {
    let d = models("refuse");
    let out = d.run(&["inspect", "--model", "rooms.jsonl"], "");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("rooms.jsonl: not a cinet context or LDA model file"), "{err}");
}

#[test]
fn infer_gives_each_scene_its_context_and_passes_ids_through() {
    let d = models("infer");
    let queries = "{\"objects\": [\"k0\", \"k1\", \"k2\"], \"header\": {\"stamp\": {\"sec\": 5}}}\n\
                   {\"objects\": [\"b0\", \"b1\", \"zebra\"], \"header\": {\"stamp\": {\"sec\": 6}}}\n\
                   {\"objects\": [\"k3\"]}\n";
    let args = ["infer", "--model", "lda.json", "--scenes", "-", "--json"];
    let v = json_lines(&d.run(&[&args[..], &["--id-field", "header.stamp"]].concat(), queries));
    assert_eq!(v.len(), 3);
    assert_eq!(v[0]["id"], json!({"sec": 5}));
    assert_eq!(v[1]["id"], json!({"sec": 6}));
    assert_eq!(v[2]["id"], Value::Null, "a line without the id field");
    assert_eq!(v[1]["unknown"], json!(["zebra"]));
    assert_eq!(v[2]["context"], v[0]["context"], "k3 is a kitchen object");
    assert_ne!(v[1]["context"], v[0]["context"]);
    let ins = one_json(&d.run(&["inspect", "--model", "lda.json", "--json"], ""));
    for s in &v {
        let c = s["context"].as_u64().unwrap() as usize;
        assert_eq!(s["name"], ins["contexts"][c]["name"]);
        let theta: Vec<f64> =
            s["theta"].as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect();
        assert_eq!(theta.len(), 3);
        assert!((theta.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        assert!(theta[c] > 0.8, "{s}");
    }
    // Nothing is learned: the model file is unchanged, the answer repeatable.
    let before = std::fs::read(d.path("lda.json")).unwrap();
    let again = json_lines(&d.run(&[&args[..], &["--id-field", "header.stamp"]].concat(), queries));
    assert_eq!(again, v);
    assert_eq!(std::fs::read(d.path("lda.json")).unwrap(), before);
    // Without --id-field there is no id.
    let v = json_lines(&d.run(&args, queries));
    assert!(v[0].get("id").is_none());
}

/// The kitchen scene as a ROS 2 bridge sends a `vision_msgs/Detection2DArray`.
fn detection_array(seq: u32, labels: &[(&str, f64)]) -> String {
    let dets: Vec<Value> = labels
        .iter()
        .map(|(l, s)| {
            json!({"id": "", "bbox": {"center": {"position": {"x": 1.0, "y": 2.0}}, "size_x": 3.0},
                   "results": [{"hypothesis": {"class_id": l, "score": s}, "pose": {}},
                               {"hypothesis": {"class_id": "zebra", "score": s / 2.0}}]})
        })
        .collect();
    json!({"header": {"stamp": {"sec": seq, "nanosec": 0}, "frame_id": "camera"}, "detections": dets})
        .to_string()
        + "\n"
}

#[test]
fn vision_msgs_and_scored_objects_are_read_and_ids_reach_every_command() {
    let d = models("detections");
    let vm = detection_array(1, &[("k0", 0.9), ("k1", 0.8), ("b4", 0.2)])
        + &detection_array(2, &[("b0", 0.9), ("b1", 0.7)]);
    let scored = "{\"seq\": \"a\", \"objects\": [{\"label\": \"k0\", \"score\": 0.9}, \
                  {\"label\": \"k1\", \"score\": 0.95}, {\"label\": \"b4\", \"score\": 0.1}, \"k2\"]}\n";
    d.write("vm.jsonl", &vm);
    d.write("scored.jsonl", scored);
    let cases = [
        ("vm.jsonl", "header.stamp.sec", vec![json!(1), json!(2)]),
        ("scored.jsonl", "seq", vec![json!("a")]),
    ];
    for (file, id, ids) in &cases {
        for format in ["auto", if *file == "vm.jsonl" { "vision-msgs" } else { "labels" }] {
            let q = ["--model", "lda.json", "--scenes", file, "--json", "--id-field", id];
            let q = [&q[..], &["--min-score", "0.5", "--format", format]].concat();
            let infer = json_lines(&d.run(&[&["infer"][..], &q].concat(), ""));
            let missing = json_lines(&d.run(&[&["missing", "--top", "2"][..], &q].concat(), ""));
            let outlier = json_lines(&d.run(&[&["outlier"][..], &q].concat(), ""));
            for lines in [&infer, &missing, &outlier] {
                let got: Vec<Value> = lines.iter().map(|l| l["id"].clone()).collect();
                assert_eq!(&got, ids, "{file} {format}");
            }
            // b4 is under the score threshold: the scene is all kitchen.
            assert!(
                infer[0]["theta"][infer[0]["context"].as_u64().unwrap() as usize].as_f64().unwrap()
                    > 0.8
            );
            assert_eq!(infer[0]["known"], if *file == "vm.jsonl" { 2 } else { 3 });
            assert!(!outlier[0]["scores"].as_object().unwrap().contains_key("b4"));
        }
    }
    // Below the threshold is left out; without one, b4 is the outlier.
    let out = json_lines(
        &d.run(&["outlier", "--model", "lda.json", "--scenes", "vm.jsonl", "--json"], ""),
    );
    assert_eq!(out[0]["outlier"], "b4");
    // run passes ids through too, and learns from detections.
    let run = ["run", "--scenes", "vm.jsonl", "--resume", "cm.json", "--json"];
    let v = json_lines(&d.run(&[&run[..], &["--id-field", "header.stamp"]].concat(), ""));
    assert_eq!(v[0]["id"], json!({"sec": 1, "nanosec": 0}));
    assert_eq!(v[1]["id"], json!({"sec": 2, "nanosec": 0}));
    assert!(v[2].get("summary").is_some());
    // A vision-msgs format on a labels file says what it wanted.
    let out = d.run(
        &["infer", "--model", "lda.json", "--scenes", "scored.jsonl", "--format", "vision-msgs"],
        "",
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("scored.jsonl:1: no field \"detections\""), "{err}");
}

#[test]
fn infer_can_weigh_objects_by_their_scores() {
    let d = models("weigh");
    let text = "{\"objects\": [\"k0\", \"k1\", {\"label\": \"b4\", \"score\": 0.05}]}\n\
                {\"objects\": [\"k0\", {\"label\": \"k1\", \"score\": 1.5}]}\n";
    d.write("s.jsonl", text);
    let args = ["infer", "--model", "lda.json", "--scenes", "s.jsonl", "--json"];
    let p = |v: &Value| v["p"].as_f64().unwrap();
    let plain = d.run(&args, "");
    let plain: Vec<Value> = String::from_utf8(plain.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let weighed = d.run(&[&args[..], &["--weigh-scores"]].concat(), "");
    assert!(!weighed.status.success(), "a score above 1 stops it");
    let err = String::from_utf8_lossy(&weighed.stderr);
    assert!(err.contains("s.jsonl:2: score 1.5 (object 1) is not in [0, 1]"), "{err}");
    let weighed: Vec<Value> = String::from_utf8(weighed.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(weighed.len(), 1, "the lines before the bad one are printed");
    assert_eq!(weighed[0]["context"], plain[0]["context"]);
    assert!(
        p(&weighed[0]) > p(&plain[0]),
        "an unsure intruder pulls less: {} vs {}",
        weighed[0],
        plain[0]
    );
    let out = d.run(&[&args[..], &["--weigh-scores", "--fold-in", "gibbs"]].concat(), "");
    assert_eq!(out.status.code(), Some(2));
}
