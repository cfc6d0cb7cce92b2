//! Every out-of-range parameter gives one line naming it and exit code 2,
//! the code clap gives a malformed flag, before any work is done.

#[allow(dead_code)] // each test binary uses a part of the helpers
mod util;

use util::Dir;

#[test]
fn out_of_range_parameters_name_themselves_and_exit_2() {
    let d = Dir::new("params");
    d.write("s.jsonl", "{\"objects\": [\"cup\", \"plate\"]}\n{\"objects\": [\"desk\"]}\n");
    let cases: &[(&[&str], &str)] = &[
        (&["estimate", "--scenes", "s.jsonl", "--alpha", "0"], "alpha"),
        (&["estimate", "--scenes", "s.jsonl", "--beta=-1"], "beta"),
        (&["estimate", "--scenes", "s.jsonl", "--max-contexts", "0"], "max-contexts"),
        (&["estimate", "--scenes", "s.jsonl", "--threshold", "2"], "threshold"),
        (&["estimate", "--scenes", "s.jsonl", "--threshold", "NaN"], "threshold"),
        (&["estimate", "--scenes", "s.jsonl", "--sweep", "0"], "sweep"),
        (&["estimate", "--scenes", "s.jsonl", "--policy", "fixed:0"], "policy"),
        (&["run", "--scenes", "s.jsonl", "--alpha", "0"], "alpha"),
        (&["run", "--scenes", "s.jsonl", "--threshold=-0.5"], "threshold"),
        (&["fit", "--scenes", "s.jsonl", "--contexts", "0"], "contexts"),
        (&["fit", "--scenes", "s.jsonl", "--contexts", "2", "--alpha", "0"], "alpha"),
        (&["synth", "--contexts", "0", "--scenes", "5", "--out", "x.jsonl"], "contexts"),
        (&["train", "--dataset", "d.bin", "--out", "n", "--lr=-1"], "lr"),
        (&["train", "--dataset", "d.bin", "--out", "n", "--l2", "inf"], "l2"),
        (&["evaluate", "--dataset", "d.bin", "--net", "n", "--threshold", "2"], "threshold"),
        (
            &["synth", "--contexts", "2", "--scenes", "5", "--scene-size", "2.5", "--out", "x"],
            "scene-size",
        ),
        (&["dataset", "--k-min", "3", "--k-max", "2", "--out", "d.bin"], "k-max"),
        (&["dataset", "--budget", "0", "--out", "d.bin"], "budget"),
        (&["dataset", "--budget", "100", "--grow-sweeps", "5", "--out", "d.bin"], "budget"),
    ];
    for (args, name) in cases {
        let out = d.run(args, "");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(name), "{args:?} should name {name}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
