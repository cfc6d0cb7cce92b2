//! `serve --zenoh KEYEXPR`: the service's learning route over zenoh, for a
//! robot whose perception stack publishes detections there (ROS 2 reaches
//! zenoh through rmw_zenoh). Each sample on the key expression is one scene,
//! read exactly as a `POST /scenes` body; its answer (the `run` line, or
//! `{"error": ...}` naming the problem) is published on `--zenoh-answers`.
//! Samples are learned one after another in arrival order, as HTTP scenes are.
//!
//! Not for: queries (`/infer`, `/missing`, `/outlier` stay on HTTP), nor
//! zenoh's routing and discovery, which its configuration file sets.

use std::sync::Arc;

use anyhow::{anyhow, Result};
use serde_json::json;

use super::App;
use crate::resolve::Zenoh;

/// An open session with the subscriber and the publisher declared.
pub(super) struct Bridge {
    // Kept open while the bridge runs.
    _session: zenoh::Session,
    scenes: zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    answers: zenoh::pubsub::Publisher<'static>,
    key: String,
}

/// The running bridge; dropping it stops it.
pub(super) struct Running(tokio::task::JoinHandle<()>);

impl Drop for Running {
    fn drop(&mut self) {
        self.0.abort();
    }
}

impl Bridge {
    /// Opens the session and declares both keys; an error names what failed.
    pub(super) async fn open(z: &Zenoh) -> Result<Bridge> {
        let config = match &z.config {
            Some(path) => zenoh::Config::from_file(path)
                .map_err(|e| anyhow!("{}: the zenoh configuration: {e}", path.display()))?,
            None => zenoh::Config::default(),
        };
        let session =
            zenoh::open(config).await.map_err(|e| anyhow!("opening the zenoh session: {e}"))?;
        let scenes = session
            .declare_subscriber(z.scenes.clone())
            .await
            .map_err(|e| anyhow!("--zenoh {:?}: {e}", z.scenes))?;
        let answers = session
            .declare_publisher(z.answers.clone())
            .await
            .map_err(|e| anyhow!("--zenoh-answers {:?}: {e}", z.answers))?;
        eprintln!("cinet: learning from zenoh {:?}, answering on {:?}", z.scenes, z.answers);
        Ok(Bridge { _session: session, scenes, answers, key: z.scenes.clone() })
    }

    /// Learns from every sample until the session closes or the bridge is dropped.
    pub(super) fn spawn(self, app: Arc<App>) -> Running {
        // The whole bridge moves into the task: a closure that captured only the
        // fields it reads would drop the session, and zenoh closes it on drop.
        let bridge = self;
        Running(tokio::spawn(async move {
            let Bridge { _session, scenes, answers, key } = bridge;
            while let Ok(sample) = scenes.recv_async().await {
                let answer = match sample.payload().try_to_string() {
                    Ok(text) => match super::learn_scene(&app, &text).await {
                        Ok(line) => line.0,
                        Err((_, problem)) => problem.0,
                    },
                    Err(_) => json!({ "error": format!("{key}: a sample that is not UTF-8 text") }),
                };
                if let Err(e) = answers.put(answer.to_string()).await {
                    tracing::error!("zenoh: publishing an answer: {e}");
                }
            }
        }))
    }
}
