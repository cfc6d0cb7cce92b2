//! `cinet serve` through the real binary (issue 12): started on a loopback
//! port, fed scenes and queries from several clients at once, stopped with
//! SIGTERM, restarted from its snapshot, and found to hold the same model.

mod util;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use util::{one_json, Dir};

/// A running `cinet serve` and its address.
struct Server {
    child: Child,
    addr: String,
}

impl Server {
    fn start(d: &Dir, extra: &[&str]) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_cinet"))
            .args(["serve", "--listen", "127.0.0.1:0", "--json"])
            .args(extra)
            .current_dir(d.path(""))
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
        let v: Value = serde_json::from_str(&first).unwrap_or_else(|e| panic!("{e}: {first:?}"));
        assert_eq!(v["format"], "cinet.serve");
        Server { child, addr: v["listen"].as_str().unwrap().to_owned() }
    }

    /// Sends SIGTERM and waits; returns standard error.
    fn stop(mut self) -> String {
        let pid = self.child.id().to_string();
        assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
        let status = self.child.wait().unwrap();
        let mut err = String::new();
        self.child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
        assert!(status.success(), "serve exited with {status}: {err}");
        err
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One HTTP/1.1 request; the status and the JSON body.
fn request(addr: &str, method: &str, path: &str, body: &str) -> (u16, Value) {
    let mut s = TcpStream::connect(addr).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut text = String::new();
    s.read_to_string(&mut text).unwrap();
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or_else(|| panic!("{text:?}"));
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    (status, serde_json::from_str(body).unwrap_or_else(|e| panic!("{e}: {body:?}")))
}

fn ok(addr: &str, method: &str, path: &str, body: &str) -> Value {
    let (status, v) = request(addr, method, path, body);
    assert_eq!(status, 200, "{method} {path} {body}: {v}");
    v
}

/// Scene `i` of client `c`: kitchen (`k*`) or bath (`b*`) objects, with an id.
fn scene(c: usize, i: usize) -> String {
    let p = if (c + i).is_multiple_of(2) { "k" } else { "b" };
    let objs: Vec<String> = (0..4).map(|j| format!("{p}{}", (i + j) % 6)).collect();
    json!({ "objects": objs, "seq": format!("{c}-{i}") }).to_string()
}

#[test]
fn serve_learns_answers_many_clients_and_resumes_from_its_snapshot() {
    let d = Dir::new("serve");
    let args = [
        "--out",
        "snap.json",
        "--policy",
        "fixed:2",
        "--warmup",
        "40",
        "--snapshot-every",
        "0.2",
        "--id-field",
        "seq",
        "--alpha",
        "0.1",
    ];
    let server = Server::start(&d, &args);
    let addr = server.addr.clone();
    assert_eq!(
        ok(&addr, "GET", "/health", ""),
        json!({"ok": true, "contexts": 1, "scenes": 0, "answers_scenes": 0})
    );
    // Four clients at once, each learning 30 scenes with queries between them.
    let clients: Vec<_> = (0..4)
        .map(|c| {
            let addr = addr.clone();
            std::thread::spawn(move || {
                for i in 0..30 {
                    let v = ok(&addr, "POST", "/scenes", &scene(c, i));
                    assert_eq!(v["id"], format!("{c}-{i}"), "the id passes through");
                    assert!(v["contexts"].as_u64().unwrap() >= 1 && v["theta"].is_array());
                    let q = ok(&addr, "POST", "/infer", &scene(c, i + 1));
                    assert_eq!(q["id"], format!("{c}-{}", i + 1));
                    let t = q["theta"].as_array().unwrap();
                    assert!(q["context"].as_u64().unwrap() < t.len() as u64);
                    let m = ok(&addr, "POST", "/missing?top=2", &scene(c, i));
                    assert!(m["missing"].as_array().unwrap().len() <= 2);
                    ok(&addr, "POST", "/outlier", &scene(c, i));
                    ok(&addr, "GET", "/health", "");
                }
            })
        })
        .collect();
    for c in clients {
        c.join().unwrap();
    }
    // Queries read a snapshot published at most 20 ms after the last scene,
    // and /infer, /missing and /outlier its contexts once the averager is done.
    let start = Instant::now();
    let health = loop {
        let h = ok(&addr, "GET", "/health", "");
        if h["scenes"] == 120 && h["answers_scenes"] == 120 {
            break h;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "never published: {h}");
        std::thread::sleep(Duration::from_millis(10));
    };
    assert_eq!(health["contexts"], 2);
    let model = ok(&addr, "GET", "/model?top=4", "");
    assert_eq!(
        (model["format"].as_str(), model["version"].as_u64()),
        (Some("cinet.inspect"), Some(1))
    );
    // Two contexts, each the objects of one room.
    let mut rooms: Vec<String> = model["contexts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let top: Vec<&str> = c["top"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| t["object"].as_str().unwrap())
                .collect();
            assert!(top.iter().all(|o| o[..1] == top[0][..1]), "{c}");
            top[0][..1].to_owned()
        })
        .collect();
    rooms.sort();
    assert_eq!(rooms, ["b", "k"]);
    // A bad request is a 400 that names the problem, and learns nothing.
    let (status, e) = request(&addr, "POST", "/scenes", "{\"objets\": []}");
    assert_eq!(status, 400);
    assert!(e["error"].as_str().unwrap().contains("no field \"objects\""), "{e}");
    assert_eq!(ok(&addr, "GET", "/health", "")["scenes"], 120);
    // An interval snapshot appears while serving.
    let start = Instant::now();
    while !d.path("snap.json").exists() {
        assert!(start.elapsed() < Duration::from_secs(30), "no interval snapshot");
        std::thread::sleep(Duration::from_millis(50));
    }
    let query = scene(0, 3);
    let answer = ok(&addr, "POST", "/infer", &query);
    let err = server.stop();
    assert!(err.contains("saved the model (120 scenes, 2 contexts) to snap.json"), "{err}");
    assert!(
        !err.contains("cinet: note: these"),
        "no note for a policy other than the network: {err}"
    );

    // The snapshot file is the model that GET /model showed.
    let mut file =
        one_json(&d.run(&["inspect", "--model", "snap.json", "--top", "4", "--json"], ""));
    file.as_object_mut().unwrap().remove("model");
    assert_eq!(file, model);

    // Restarted from the snapshot: the same model, the same answers.
    let again =
        Server::start(&d, &["--resume", "snap.json", "--out", "snap2.json", "--id-field", "seq"]);
    assert_eq!(ok(&again.addr, "GET", "/health", ""), health);
    assert_eq!(ok(&again.addr, "GET", "/model?top=4", ""), model);
    let mut answer2 = ok(&again.addr, "POST", "/infer", &query);
    answer2["scene"] = answer["scene"].clone();
    assert_eq!(answer2, answer);
    again.stop();
    assert_eq!(
        std::fs::read(d.path("snap2.json")).unwrap(),
        std::fs::read(d.path("snap.json")).unwrap(),
        "a snapshot of the resumed model, untouched, is the snapshot it resumed"
    );
}

#[test]
fn serve_answers_queries_as_the_commands_do() {
    let d = Dir::new("serve-same");
    let scenes: String = (0..60).map(|i| scene(0, i) + "\n").collect();
    d.write("scenes.jsonl", &scenes);
    let args = ["estimate", "--scenes", "scenes.jsonl", "--policy", "fixed:2", "--out", "m.json"];
    assert!(d.run(&args, "").status.success());
    let query = json!({ "objects": ["k0", "k1", "b4"] }).to_string();
    d.write("q.jsonl", &(query.clone() + "\n"));
    // Each command's line, without the fields that number lines and queries.
    let command = |cmd: &str, extra: &[&str]| {
        let base = [cmd, "--model", "m.json", "--scenes", "q.jsonl", "--json"];
        let mut v = one_json(&d.run(&[&base[..], extra].concat(), ""));
        v.as_object_mut().unwrap().retain(|k, _| k != "line" && k != "scene");
        v
    };
    let served = |addr: &str, path: &str| {
        let mut v = ok(addr, "POST", path, &query);
        v.as_object_mut().unwrap().retain(|k, _| k != "scene");
        v
    };
    let mut answers = vec![];
    // (how the contexts are read, the memory mixed into /missing and /outlier)
    let memory: &[&str] = &["--neighbours", "20", "--neighbour-share", "0.5"];
    let train = ["train-completer", "--model", "m.json", "--out", "c.st", "--hidden", "8"];
    assert!(d.run(&[&train[..], &["--epochs", "3"]].concat(), "").status.success());
    let completer: &[&str] =
        &["--neighbours", "20", "--completer", "c.st", "--completer-share", "0.4"];
    let settings: [(&[&str], &[&str]); 5] = [
        (&["--states", "50"], &[]),
        (&["--states", "1"], &[]),
        (&["--states", "10", "--states-every", "3"], &[]),
        (&["--states", "10", "--states-every", "3"], memory),
        (&["--states", "10", "--states-every", "3"], completer),
    ];
    for (flag, mixed) in settings {
        let start = [&["--resume", "m.json", "--out", "s.json"][..], flag, mixed].concat();
        let server = Server::start(&d, &start);
        for (path, cmd) in
            [("/infer", "infer"), ("/missing?top=3", "missing"), ("/outlier", "outlier")]
        {
            let extra: Vec<&str> = match cmd {
                "missing" => [flag, mixed, &["--top", "3"]].concat(),
                "outlier" => [flag, mixed].concat(),
                _ => flag.to_vec(),
            };
            let (a, b) = (served(&server.addr, path), command(cmd, &extra));
            assert_eq!(a, b, "{path} with {flag:?} {mixed:?}");
            answers.push(a);
        }
        server.stop();
    }
    assert_ne!(answers[10], answers[7], "missing: the memory mixed in against the contexts alone");
    assert_eq!(answers[9], answers[6], "infer: the memory is no context");
    assert_ne!(answers[7], answers[4], "missing: 10 states 3 sweeps apart against one");
    assert_ne!(answers[13], answers[10], "missing: the completer mixed in too");
    assert_eq!(answers[12], answers[6], "infer: the completer is no context");
}

#[test]
fn answers_catch_up_once_learning_pauses_though_nobody_asked() {
    let d = Dir::new("serve-rest");
    let server = Server::start(&d, &["--out", "m.json", "--policy", "fixed:2", "--warmup", "3"]);
    // Learning with no query: the averager waits for the learner to pause.
    for i in 0..30 {
        ok(&server.addr, "POST", "/scenes", &scene(i % 2, i));
    }
    let start = Instant::now();
    loop {
        let h = ok(&server.addr, "GET", "/health", "");
        if h["scenes"] == 30 && h["answers_scenes"] == 30 {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "the answers never caught up: {h}");
        std::thread::sleep(Duration::from_millis(10));
    }
    let query = json!({ "objects": ["k0", "k1", "b4"] }).to_string();
    let mut served = ok(&server.addr, "POST", "/missing?top=3", &query);
    server.stop();
    // The model saved on stop is the one learned: the command answers alike.
    d.write("q.jsonl", &(query + "\n"));
    let args = ["missing", "--model", "m.json", "--scenes", "q.jsonl", "--top", "3", "--json"];
    let mut command = one_json(&d.run(&args, ""));
    command.as_object_mut().unwrap().retain(|k, _| k != "line" && k != "scene");
    served.as_object_mut().unwrap().remove("scene");
    assert_eq!(served, command);
}

#[test]
fn the_network_policy_on_sparse_scenes_points_to_the_heldout_policy_once() {
    let d = Dir::new("serve-sparse");
    let server = Server::start(&d, &["--out", "m.json", "--warmup", "3"]);
    for i in 0..8 {
        let v = ok(&server.addr, "POST", "/scenes", &scene(0, i));
        assert!(v["contexts"].as_u64().unwrap() >= 1, "{v}");
    }
    let err = server.stop();
    let notes: Vec<&str> = err.lines().filter(|l| l.starts_with("cinet: note: these")).collect();
    assert_eq!(notes.len(), 1, "one note, at the first decision: {err}");
    assert!(notes[0].contains("4.0 objects on average") && notes[0].ends_with("--policy heldout"));
}

#[test]
fn serve_refuses_bad_settings_before_it_listens() {
    let d = Dir::new("serve-bad");
    d.write("lda.json", "{\"format\": \"cinet-lda-model\", \"format_version\": 1}");
    for (args, problem) in [
        (vec!["--out", "no/such/dir/m.json"], "cannot write snapshots there"),
        (vec!["--out", "m.json", "--policy", "metric:deveaud2014"], "use `cinet estimate`"),
        (vec!["--out", "m.json", "--snapshot-every", "0"], "snapshot-every"),
        (vec!["--out", "m.json", "--resume", "nope.json"], "nope.json"),
        (vec!["--out", "m.json", "--resume", "lda.json"], "not a cinet context model file"),
        (vec!["--out", "m.json", "--zenoh-answers", "a/b"], "--zenoh <KEYEXPR>"),
        #[cfg(not(feature = "zenoh"))]
        (vec!["--out", "m.json", "--zenoh", "a/b"], "built without zenoh"),
        #[cfg(feature = "zenoh")]
        (vec!["--out", "m.json", "--zenoh", "a/b", "--zenoh-config", "no.json5"], "no.json5"),
    ] {
        let out = d.run(&[&["serve", "--listen", "127.0.0.1:0"][..], &args].concat(), "");
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(problem), "{args:?}: {err}");
    }
}
