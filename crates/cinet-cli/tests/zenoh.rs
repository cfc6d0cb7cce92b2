//! `cinet serve --zenoh` through the real binary (issue 12), built with
//! `--features zenoh`: scenes published on a key expression are learned and
//! answered on another. Loopback only: the service listens on 127.0.0.1,
//! the test's client connects there, and multicast and gossip scouting are
//! off on both sides.
#![cfg(feature = "zenoh")]

#[allow(dead_code)] // This test needs only `Dir::new` and `Dir::path`.
mod util;

use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};
use std::time::Duration;

use serde_json::Value;
use util::Dir;

/// A zenoh configuration on loopback, discovering nothing by itself.
fn config(mode: &str, endpoints: &str) -> String {
    format!(
        r#"{{ mode: "{mode}", {endpoints},
            scouting: {{ multicast: {{ enabled: false }}, gossip: {{ enabled: false }} }} }}"#
    )
}

/// The service, killed if the test fails before it is stopped.
struct Service(std::process::Child);

impl Drop for Service {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn scenes_published_on_zenoh_are_learned_and_answered() {
    let d = Dir::new("zenoh");
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let listen = format!(r#"listen: {{ endpoints: ["{endpoint}"] }}"#);
    std::fs::write(d.path("server.json5"), config("peer", &listen)).unwrap();
    let mut child = Service(
        Command::new(env!("CARGO_BIN_EXE_cinet"))
            .args(["serve", "--listen", "127.0.0.1:0", "--json", "--out", "snap.json"])
            .args(["--policy", "fixed:2", "--warmup", "0", "--id-field", "seq"])
            .args(["--zenoh", "test/detections", "--zenoh-answers", "test/contexts"])
            .args(["--zenoh-config", "server.json5"])
            .current_dir(d.path(""))
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let child = &mut child.0;
    // The address line comes once the zenoh session is open.
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
    assert!(first.contains("listen"), "{first:?}");

    let scenes = [
        r#"{"seq": 1, "objects": ["cup", "plate", "fridge"]}"#,
        r#"{"seq": 2, "detections": [{"results": [{"hypothesis": {"class_id": "bed", "score": 0.9}}]}]}"#,
        "not json",
        r#"{"seq": 4, "objects": ["cup", "sink"]}"#,
    ];
    let connect = format!(r#"connect: {{ endpoints: ["{endpoint}"] }}"#);
    let client = zenoh::Config::from_json5(&config("client", &connect)).unwrap();
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let answers: Vec<Value> = runtime.block_on(async {
        let session = zenoh::open(client).await.unwrap();
        let sub = session.declare_subscriber("test/contexts").await.unwrap();
        // Declarations travel to the service before the first scene does.
        tokio::time::sleep(Duration::from_millis(500)).await;
        let mut answers = vec![];
        for scene in scenes {
            session.put("test/detections", scene).await.unwrap();
            let sample = tokio::time::timeout(Duration::from_secs(20), sub.recv_async())
                .await
                .expect("an answer within 20 s")
                .unwrap();
            answers.push(serde_json::from_str(&sample.payload().try_to_string().unwrap()).unwrap());
        }
        answers
    });
    assert_eq!(answers[0]["id"], 1, "{}", answers[0]);
    assert_eq!(answers[0]["contexts"], 2);
    assert_eq!(answers[0]["theta"].as_array().map(Vec::len), Some(2));
    assert_eq!(answers[1]["id"], 2, "vision_msgs read: {}", answers[1]);
    assert!(answers[2]["error"].as_str().is_some_and(|e| e.contains("JSON")), "{}", answers[2]);
    assert_eq!((answers[3]["id"].as_u64(), answers[3]["scene"].as_u64()), (Some(4), Some(2)));

    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
    let status = child.wait().unwrap();
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    assert!(status.success(), "{err}");
    assert!(err.contains("saved the model (3 scenes, 2 contexts)"), "{err}");
    assert!(d.path("snap.json").exists());
}
