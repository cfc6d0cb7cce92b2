//! Label clean-up (`--drop`, `--min-scenes`): what it removes is reported,
//! in the JSON output and on standard error, and a stream refuses what
//! needs the whole corpus.

#[allow(dead_code)] // each test binary uses a part of the helpers
mod util;

use util::{one_json, Dir};

#[test]
fn dropped_and_rare_labels_are_removed_and_reported() {
    let d = Dir::new("cleanup");
    let mut text = String::new();
    for i in 0..40 {
        let room = if i % 2 == 0 { "\"cup\", \"plate\", \"fridge\"" } else { "\"desk\", \"lamp\"" };
        text.push_str(&format!("{{\"objects\": [{room}, \"unknown\", \"rare{}\"]}}\n", i % 20));
    }
    d.write("s.jsonl", &text);
    let args = ["--scenes", "s.jsonl", "--drop", "unknown", "--min-scenes", "3", "--json"];
    let out = d.run(&[&["estimate"][..], &args, &["--policy", "fixed:2"]].concat(), "");
    let v = one_json(&out);
    let c = &v["cleanup"];
    assert_eq!(c["dropped_labels"], serde_json::json!([["unknown", 40]]), "{v}");
    assert_eq!((c["rare_objects"].as_u64(), c["rare_tokens"].as_u64()), (Some(20), Some(40)));
    assert_eq!(c["objects"], 5);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("dropped \"unknown\" (40 occurrences)"), "{err}");
    let fit = one_json(&d.run(&[&["fit", "--contexts", "2"][..], &args].concat(), ""));
    assert_eq!(fit["objects"].as_array().unwrap().len(), 5, "{fit}");
    // Without the flags nothing is removed and no clean-up is reported.
    let plain = one_json(&d.run(&["estimate", "--scenes", "s.jsonl", "--json"], ""));
    assert!(plain["cleanup"].is_null());
    // A stream cannot count scenes per object before learning from them.
    let out = d.run(&["run", "--scenes", "s.jsonl", "--min-scenes", "3"], "");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("min-scenes"));
}
