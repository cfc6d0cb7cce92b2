//! `cinet fit --threads N`, and `estimate` and `run` with it: the same model
//! file at any N for a seed, and a bad N refused with the flag named (issue
//! 11, item 2).

#[allow(dead_code)] // each test binary uses a part of the helpers
mod util;

use util::{one_json, Dir};

#[test]
fn fit_writes_the_same_model_on_one_thread_and_on_two() {
    let d = Dir::new("threads");
    let synth = ["synth", "--contexts", "4", "--scenes", "400", "--seed", "2", "--out", "c.jsonl"];
    assert!(d.run(&synth, "").status.success());
    let fit = |threads: &str, out: &str| {
        let args = ["fit", "--scenes", "c.jsonl", "--contexts", "4", "--sweeps", "25"];
        let out = d.run(&[&args[..], &["--threads", threads, "--out", out, "--json"]].concat(), "");
        let v = one_json(&out);
        assert_eq!(v["threads"], threads.parse::<u64>().unwrap(), "{v}");
    };
    fit("1", "one.json");
    fit("2", "two.json");
    let (one, two) =
        (std::fs::read(d.path("one.json")).unwrap(), std::fs::read(d.path("two.json")).unwrap());
    assert!(one == two, "--threads 1 and --threads 2 wrote different models");
    // Without the flag: the serial sampler, another chain.
    let serial = ["fit", "--scenes", "c.jsonl", "--contexts", "4", "--sweeps", "25"];
    let out = d.run(&[&serial[..], &["--out", "serial.json", "--json"]].concat(), "");
    assert_eq!(one_json(&out)["threads"], serde_json::Value::Null);
    assert!(std::fs::read(d.path("serial.json")).unwrap() != one);
}

#[test]
fn a_bad_thread_count_names_the_flag_and_exits_2() {
    let d = Dir::new("threads-bad");
    d.write("s.jsonl", "{\"objects\": [\"cup\", \"plate\"]}\n");
    for bad in ["0", "two", "-1", ""] {
        let flag = format!("--threads={bad}");
        let out = d.run(&["fit", "--scenes", "s.jsonl", "--contexts", "2", &flag], "");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--threads {bad:?}: {err}");
        assert!(err.contains("--threads"), "--threads {bad:?}: {err}");
        assert!(!err.contains("panicked"), "--threads {bad:?}: {err}");
    }
}

#[test]
fn estimate_and_run_on_threads_give_the_same_model_at_any_count() {
    let d = Dir::new("threads-estimate-run");
    let synth = ["synth", "--contexts", "3", "--scenes", "300", "--objects", "200", "--seed", "4"];
    assert!(d
        .run(&[&synth[..], &["--scene-size", "40", "--out", "c.jsonl"]].concat(), "")
        .status
        .success());
    // 12,000 tokens: two scene groups and two object groups, two cells a round.
    let file = |name: &str| std::fs::read(d.path(name)).unwrap();
    for cmd in ["estimate", "run"] {
        let mut models = vec![];
        for threads in [None, Some("1"), Some("2")] {
            let out = format!("{cmd}-{}.json", threads.unwrap_or("none"));
            let mut args = vec![cmd, "--scenes", "c.jsonl", "--out", &out];
            if let Some(t) = threads {
                args.extend(["--threads", t]);
            }
            let o = d.run(&args, "");
            assert!(o.status.success(), "{cmd}: {}", String::from_utf8_lossy(&o.stderr));
            models.push(file(&out));
        }
        assert_eq!(models[1], models[2], "{cmd}: one thread and two");
        assert_ne!(models[0], models[1], "{cmd}: the partitioned sweeps are another chain");
    }
    let o = d.run(&["estimate", "--scenes", "c.jsonl", "--threads", "0"], "");
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("threads"));
}
