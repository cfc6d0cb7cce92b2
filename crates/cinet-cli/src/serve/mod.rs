//! `cinet serve`: an HTTP JSON service around one context model.
//!
//! Learning and answering are kept apart so a query never waits for a
//! learning step: one thread (the learner) owns the model and the policy,
//! takes `POST /scenes` jobs from a queue, runs the online step of `cinet run`
//! on each, and publishes a new [`Snapshot`] (the frozen model: the names,
//! the LDA state) by swapping an `Arc` under a lock held only for the swap:
//! at once when the model grew, else at most every [`PUBLISH_EVERY`] (20 ms)
//! while scenes arrive and 20 ms after the last. A second thread (the
//! averager) makes the [`Answers`] of the latest snapshot, its contexts
//! averaged over `--states` states, while queries read them or once
//! learning pauses, and swaps them in the same way, so no query waits for
//! those sweeps either. Queries clone the current `Arc`s and answer on
//! tokio's workers: `/model` and `/health` from the snapshot, `/infer`,
//! `/missing` and `/outlier` from the answers, behind the snapshot while
//! scenes arrive and the same as the commands' once they stop. The learner
//! writes a snapshot of the model to `--out` every `--snapshot-every`
//! seconds if it changed, and once more on SIGINT or SIGTERM, through the
//! atomic writer (`cinet_bits::save`).

use std::io::Cursor;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, RwLock};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use axum::extract::{Query, State};
use axum::http::StatusCode;
use axum::routing::{get, post};
use axum::{Json, Router};
use cinet::context_model::{ContextModel, PolicyState};
use cinet::inspect::{self, context_names};
use cinet::lda::scenes::{RawScene, ReadOptions, SceneReader};
use cinet::policy::cinet::StreamNote;
use cinet::reasoning::{Completer, Ensemble, FoldInMethod, Memory, Reasoner};
use cinet::{Policy, Schedule};
use serde_json::{json, Value};
use tokio::sync::oneshot;

use crate::resolve::{Serve, Start};

#[cfg(feature = "zenoh")]
mod zenoh;

/// The model as of the last learning batch.
struct Snapshot {
    /// Every context's name (the user's, else automatic).
    names: Vec<String>,
    lda: cinet::lda::LdaModel,
    user_names: inspect::ContextNames,
}

impl Snapshot {
    fn of(model: &ContextModel) -> Snapshot {
        let t = Instant::now();
        let snap = Snapshot {
            names: context_names(model.lda(), model.names()),
            lda: model.lda().clone(),
            user_names: model.names().clone(),
        };
        tracing::debug!(micros = t.elapsed().as_micros() as u64, "snapshot published");
        snap
    }
}

/// How /infer, /missing and /outlier read a snapshot: the fold-in, the
/// states averaged and the sweeps between two (`--states`, `--states-every`),
/// the remembered scenes mixed in (`--neighbours`, `--neighbour-share`) and
/// the completer (`--completer`, `--completer-share`).
type Reading = (FoldInMethod, (usize, usize), Option<(usize, f64)>, Option<(Arc<Completer>, f64)>);

/// What /infer, /missing and /outlier answer from: one snapshot's contexts
/// averaged as `cinet missing` averages them, with that snapshot's names,
/// and its scenes mixed in where `--neighbours` asks.
struct Answers {
    snapshot: Arc<Snapshot>,
    reasoner: Reasoner,
    mixed: Option<Ensemble>,
}

impl Answers {
    /// `snapshot`'s answers: about `states * every` sweeps of a copy of its
    /// model, and an index of its scenes.
    fn of(snapshot: Arc<Snapshot>, reading: &Reading) -> Answers {
        let t = Instant::now();
        let (fold_in, (states, every), memory, completer) = reading;
        let reasoner = Reasoner::averaged_every(&snapshot.lda, *states, *every, *fold_in);
        let mixed = (memory.is_some() || completer.is_some()).then(|| {
            let mut e = Ensemble::of(reasoner.clone());
            if let Some((n, share)) = memory {
                e = e.with_memory(Memory::from_model(&snapshot.lda, *n), *share);
            }
            if let Some((c, share)) = completer {
                // Aligned to this snapshot's objects: the model may know more than the completer.
                e = e.with_completer(Completer::clone(c).align(snapshot.lda.vocabulary()), *share);
            }
            e
        });
        tracing::debug!(micros = t.elapsed().as_micros() as u64, "query contexts averaged");
        Answers { snapshot, reasoner, mixed }
    }

    /// Whether the answers need work of their own, and so their own thread:
    /// one state without memory or completer is the snapshot's, read at once.
    fn averaged((_, (states, _), memory, completer): &Reading) -> bool {
        *states > 1 || memory.is_some() || completer.is_some()
    }
}

/// The longest a published snapshot lags the model while scenes arrive
/// (growth is published at once). Making a snapshot costs about as much as
/// one online step at 25 contexts, so one per scene would halve learning.
const PUBLISH_EVERY: Duration = Duration::from_millis(20);

/// A learning job and where its answer goes.
enum Job {
    Learn(RawScene, oneshot::Sender<Value>),
    Stop,
}

/// What every handler shares.
struct App {
    snapshot: RwLock<Arc<Snapshot>>,
    answers: RwLock<Arc<Answers>>,
    jobs: mpsc::Sender<Job>,
    options: ReadOptions,
    cleanup: cinet::lda::Cleanup,
    /// Queries answered, numbering the `scene` of query answers.
    queries: AtomicUsize,
    /// Whether a query has read the answers since the averager last looked.
    asked: AtomicBool,
}

/// The `Arc` under `lock`, whatever a panicking writer left.
fn read<T>(lock: &RwLock<Arc<T>>) -> Arc<T> {
    match lock.read() {
        Ok(s) => Arc::clone(&s),
        Err(poisoned) => Arc::clone(&poisoned.into_inner()),
    }
}

/// Puts `value` under `lock`, whatever a panicking writer left.
fn swap<T>(lock: &RwLock<Arc<T>>, value: Arc<T>) {
    match lock.write() {
        Ok(mut s) => *s = value,
        Err(poisoned) => *poisoned.into_inner() = value,
    }
}

impl App {
    fn current(&self) -> Arc<Snapshot> {
        read(&self.snapshot)
    }

    /// The queries' answers (and word to the averager that they are wanted).
    fn answers(&self) -> Arc<Answers> {
        self.asked.store(true, Ordering::Relaxed);
        read(&self.answers)
    }

    /// The request body as one scene, read by the same rules as a line of a scene file.
    fn scene(&self, body: &str) -> Result<RawScene, (StatusCode, Json<Value>)> {
        // JSON strings hold no raw line breaks, so a pretty-printed body is one line.
        let line: String =
            body.chars().map(|c| if c == '\n' || c == '\r' { ' ' } else { c }).collect();
        let mut reader = SceneReader::new(Cursor::new(line), "request", &self.options);
        match reader.next() {
            Some(Ok(mut raw)) => {
                crate::input::drop_labels(&mut raw.labels, &self.cleanup);
                Ok(raw)
            }
            Some(Err(e)) => Err(bad_request(e.to_string())),
            None => Err(bad_request("request: an empty body; want one scene".into())),
        }
    }

    /// The per-scene answer with the scene's id where `--id-field` is given.
    fn line(&self, i: usize, raw: &RawScene, fields: Value) -> Value {
        let mut v = crate::query::scene_line(i, raw, &self.options, fields);
        if let Some(m) = v.as_object_mut() {
            m.remove("line");
        }
        v
    }
}

fn bad_request(problem: String) -> (StatusCode, Json<Value>) {
    (StatusCode::BAD_REQUEST, Json(json!({ "error": problem })))
}

type Answer = Result<Json<Value>, (StatusCode, Json<Value>)>;

pub fn run(s: Serve) -> Result<()> {
    let model = match &s.start {
        Start::New(params) => ContextModel::new(params.clone())?,
        Start::Resume { path, given } => {
            let mut m = ContextModel::load(path)?;
            given.check_against(m.params(), path)?;
            m.set_threads(given.threads);
            m
        }
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let (jobs, queue) = mpsc::channel();
    let completer = match &s.completer {
        Some((file, share)) => Some((Arc::new(Completer::load(file)?), *share)),
        None => None,
    };
    let reading = (s.fold_in, s.states, s.memory, completer);
    let first = Arc::new(Snapshot::of(&model));
    let app = Arc::new(App {
        snapshot: RwLock::new(Arc::clone(&first)),
        answers: RwLock::new(Arc::new(Answers::of(first, &reading))),
        jobs,
        options: s.options.clone(),
        cleanup: s.cleanup.clone(),
        queries: AtomicUsize::new(0),
        asked: AtomicBool::new(false),
    });
    let (averager, to_average) = if Answers::averaged(&reading) {
        let (tx, snapshots) = mpsc::channel::<Arc<Snapshot>>();
        let app = Arc::clone(&app);
        let thread = std::thread::Builder::new()
            .name("cinet-averager".into())
            .spawn({
                let reading = reading.clone();
                move || average(&app, &snapshots, reading)
            })
            .context("starting the averager")?;
        (Some(thread), Some(tx))
    } else {
        (None, None)
    };
    let learner = {
        let app = Arc::clone(&app);
        let (spec, net, threshold) = s.policy.clone();
        let (out, every, schedule) = (s.out.clone(), s.snapshot_every, s.schedule);
        std::thread::Builder::new()
            .name("cinet-learner".into())
            .spawn(move || {
                let mut policy = match spec.build_online(net, threshold) {
                    Ok(policy) => policy,
                    Err(e) => return Err(anyhow::Error::new(e)),
                };
                // A resumed model's policy state goes back to the policy of the same name.
                if let Some(saved) = model.policy_state().filter(|s| s.name == policy.name()) {
                    if let Err(problem) = policy.restore(&saved.state) {
                        eprintln!("cinet: the saved policy state is not used: {problem}");
                    }
                }
                let learner = Learner {
                    model,
                    policy,
                    schedule,
                    out,
                    every,
                    reading,
                    to_average,
                    dirty: false,
                    note: StreamNote::new(),
                };
                learner.run(&app, queue)
            })
            .context("starting the learner")?
    };
    let served = runtime.block_on(serve(Arc::clone(&app), s.listen, s.json, s.zenoh));
    // Whatever stopped the server, the learner saves and stops.
    let _ = app.jobs.send(Job::Stop);
    let saved = learner.join().map_err(|_| anyhow::anyhow!("the learner panicked"))?;
    // The learner's end closes the averager's queue.
    if let Some(thread) = averager {
        thread.join().map_err(|_| anyhow::anyhow!("the averager panicked"))?;
    }
    served?;
    saved
}

/// How long the learner must publish nothing before the averager takes up
/// a snapshot no query has asked for: learning has paused, and the next
/// query should find the model's own answers.
const AT_REST: Duration = Duration::from_millis(50);

/// The averager: the answers of the latest snapshot the learner published
/// (older ones queued behind it are skipped), until the learner stops. It
/// averages at once when a query has read the answers since the last
/// averaging, else once the learner has published nothing for [`AT_REST`]:
/// scenes learned with nobody asking cost no sweeps of it.
fn average(app: &App, snapshots: &mpsc::Receiver<Arc<Snapshot>>, reading: Reading) {
    let mut pending: Option<Arc<Snapshot>> = None;
    let make = |snapshot| swap(&app.answers, Arc::new(Answers::of(snapshot, &reading)));
    loop {
        match snapshots.recv_timeout(AT_REST) {
            Ok(first) => {
                pending = Some(snapshots.try_iter().last().unwrap_or(first));
                if app.asked.swap(false, Ordering::Relaxed) {
                    if let Some(snapshot) = pending.take() {
                        make(snapshot);
                    }
                }
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Some(snapshot) = pending.take() {
                    make(snapshot);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
    }
}

/// Serves until SIGINT or SIGTERM, with the zenoh bridge beside the routes if asked for.
async fn serve(
    app: Arc<App>,
    listen: std::net::SocketAddr,
    json: bool,
    bridge: Option<crate::resolve::Zenoh>,
) -> Result<()> {
    let listener = tokio::net::TcpListener::bind(listen)
        .await
        .with_context(|| format!("listening on {listen}"))?;
    let addr = listener.local_addr().context("the address served")?;
    // Opened before the address is announced, so a bad configuration stops the start.
    #[cfg(feature = "zenoh")]
    let _bridge = match bridge {
        Some(z) => Some(zenoh::Bridge::open(&z).await?.spawn(Arc::clone(&app))),
        None => None,
    };
    #[cfg(not(feature = "zenoh"))]
    debug_assert!(bridge.is_none(), "resolve::serve refuses --zenoh without the feature");
    if json {
        crate::print_json(&json!({ "listen": addr.to_string() }));
    }
    eprintln!("cinet: serving on http://{addr} (SIGINT or SIGTERM to stop)");
    let router = Router::new()
        .route("/scenes", post(learn))
        .route("/infer", post(infer))
        .route("/missing", post(missing))
        .route("/outlier", post(outlier))
        .route("/model", get(model))
        .route("/health", get(health))
        .with_state(app);
    axum::serve(listener, router).with_graceful_shutdown(shutdown()).await.context("serving")?;
    eprintln!("cinet: stopping");
    Ok(())
}

/// Resolves on SIGINT or SIGTERM.
async fn shutdown() {
    let interrupt = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = interrupt => {}
        () = terminate => {}
    }
}

/// `POST /scenes`: learn from the scene; the answer is its `run` line.
async fn learn(State(app): State<Arc<App>>, body: String) -> Answer {
    learn_scene(&app, &body).await
}

/// Queues one scene (a request body, a zenoh sample) for the learner; its `run` line.
async fn learn_scene(app: &App, body: &str) -> Answer {
    let raw = app.scene(body)?;
    let (tx, rx) = oneshot::channel();
    let unavailable =
        || (StatusCode::SERVICE_UNAVAILABLE, Json(json!({ "error": "the learner has stopped" })));
    app.jobs.send(Job::Learn(raw, tx)).map_err(|_| unavailable())?;
    rx.await.map(Json).map_err(|_| unavailable())
}

/// `POST /infer`: the scene's `infer` line, learning nothing.
async fn infer(State(app): State<Arc<App>>, body: String) -> Answer {
    let raw = app.scene(&body)?;
    let a = app.answers();
    let i = app.queries.fetch_add(1, Ordering::Relaxed);
    let ctx = a.reasoner.context(&raw.labels, crate::query::scene_seed(0, i));
    let c = cinet::lda::argmax(&ctx.theta);
    let known = raw.labels.len() - ctx.unknown.len();
    let fields = json!({
        "context": c, "name": a.snapshot.names[c], "p": ctx.theta[c], "theta": ctx.theta,
        "known": known, "unknown": ctx.unknown,
    });
    Ok(Json(app.line(i, &raw, fields)))
}

/// `?top=N` of `/missing` and `/model`.
#[derive(serde::Deserialize)]
struct Top {
    top: Option<usize>,
}

/// `POST /missing?top=N`: the scene's `missing` line (10 objects by default).
async fn missing(State(app): State<Arc<App>>, Query(q): Query<Top>, body: String) -> Answer {
    let raw = app.scene(&body)?;
    let a = app.answers();
    let i = app.queries.fetch_add(1, Ordering::Relaxed);
    let (top, seed) = (q.top.unwrap_or(10), crate::query::scene_seed(0, i));
    let m = match &a.mixed {
        Some(e) => e.missing(&raw.labels, top),
        None => a.reasoner.missing(&raw.labels, top, seed),
    };
    let missing: Vec<_> = m.missing.iter().map(|(o, p)| json!({ "object": o, "p": p })).collect();
    Ok(Json(app.line(i, &raw, json!({ "missing": missing, "unknown": m.unknown }))))
}

/// `POST /outlier`: the scene's `outlier` line.
async fn outlier(State(app): State<Arc<App>>, body: String) -> Answer {
    let raw = app.scene(&body)?;
    let a = app.answers();
    let i = app.queries.fetch_add(1, Ordering::Relaxed);
    let o = match &a.mixed {
        Some(e) => e.outlier(&raw.labels),
        None => a.reasoner.outlier(&raw.labels, crate::query::scene_seed(0, i)),
    };
    let scores: serde_json::Map<String, Value> =
        o.scores.iter().map(|(l, s)| (l.clone(), json!(s))).collect();
    let fields = json!({ "outlier": o.outlier, "scores": scores, "unknown": o.unknown });
    Ok(Json(app.line(i, &raw, fields)))
}

/// `GET /model?top=N`: `inspect`'s object.
async fn model(State(app): State<Arc<App>>, Query(q): Query<Top>) -> Json<Value> {
    let snap = app.current();
    let mut v = inspect::inspect(&snap.lda, &snap.user_names, q.top.unwrap_or(10)).to_json();
    v["kind"] = json!("context-model");
    Json(v)
}

/// `GET /health`: the snapshot's contexts and scenes, and the scenes of the
/// one the query answers come from (behind it while the averager works).
async fn health(State(app): State<Arc<App>>) -> Json<Value> {
    // Read past App::answers: asking after the model's health is no query.
    let (snap, answers) = (app.current(), read(&app.answers));
    Json(json!({
        "ok": true, "contexts": snap.lda.contexts(), "scenes": snap.lda.scenes(),
        "answers_scenes": answers.snapshot.lda.scenes(),
    }))
}

/// The learning thread's state.
struct Learner {
    model: ContextModel,
    policy: Box<dyn Policy>,
    schedule: Schedule,
    out: PathBuf,
    every: Duration,
    /// How the queries read each snapshot.
    reading: Reading,
    /// The averager's queue, where the queries' answers need sweeps
    /// ([`Answers::averaged`]); else the learner makes them as it publishes.
    to_average: Option<mpsc::Sender<Arc<Snapshot>>>,
    /// Learned from since the last snapshot.
    dirty: bool,
    /// The one note on scenes not of the network's kind, at the first
    /// decision, as `cinet run` makes it.
    note: StreamNote,
}

impl Learner {
    /// Takes jobs until `Stop` (or every sender is gone), then saves.
    fn run(mut self, app: &App, queue: mpsc::Receiver<Job>) -> Result<()> {
        let mut last_save = Instant::now();
        let mut last_publish = Instant::now();
        // Learned from since the last published snapshot.
        let mut stale = false;
        loop {
            let mut wait = self.every.saturating_sub(last_save.elapsed());
            if stale {
                wait = wait.min(PUBLISH_EVERY.saturating_sub(last_publish.elapsed()));
            }
            let first = match queue.recv_timeout(wait) {
                Ok(job) => job,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if stale && last_publish.elapsed() >= PUBLISH_EVERY {
                        self.publish(app);
                        (stale, last_publish) = (false, Instant::now());
                    }
                    if last_save.elapsed() >= self.every {
                        self.snapshot_to_disk();
                        last_save = Instant::now();
                    }
                    continue;
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            };
            // Everything queued now is one batch, learned in arrival order.
            let mut batch = vec![first];
            batch.extend(queue.try_iter());
            let stop = batch.iter().any(|j| matches!(j, Job::Stop));
            let (mut replies, contexts) = (vec![], self.model.contexts());
            for job in batch {
                if let Job::Learn(raw, reply) = job {
                    replies.push((self.step(app, &raw), reply));
                }
            }
            stale |= !replies.is_empty();
            // Growth is published at once; other changes at most every PUBLISH_EVERY.
            if stale
                && (self.model.contexts() != contexts || last_publish.elapsed() >= PUBLISH_EVERY)
            {
                self.publish(app);
                (stale, last_publish) = (false, Instant::now());
            }
            let snap = app.current();
            for (mut answer, reply) in replies {
                let c = answer["context"].as_u64().unwrap_or(0) as usize;
                answer["name"] = json!(snap.names.get(c));
                let _ = reply.send(answer);
            }
            if stop {
                break;
            }
        }
        if stale {
            self.publish(app);
        }
        self.save()?;
        let (scenes, contexts) = (self.model.lda().scenes(), self.model.contexts());
        eprintln!(
            "cinet: saved the model ({scenes} scenes, {contexts} contexts) to {}",
            self.out.display()
        );
        Ok(())
    }

    /// Swaps in a snapshot of the model as it is now, and queues it for the
    /// averager (or swaps in its answers at once, where they need no sweeps).
    fn publish(&self, app: &App) {
        let snap = Arc::new(Snapshot::of(&self.model));
        swap(&app.snapshot, Arc::clone(&snap));
        match &self.to_average {
            // The averager stops only after the learner, so a send cannot fail.
            Some(queue) => {
                let _ = queue.send(snap);
            }
            None => swap(&app.answers, Arc::new(Answers::of(snap, &self.reading))),
        }
    }

    /// The online step of `cinet run` on one scene; its `run` line, but for the name.
    fn step(&mut self, app: &App, raw: &RawScene) -> Value {
        let s = cinet::scheduled_step(
            &mut self.model,
            &raw.labels,
            self.policy.as_mut(),
            &self.schedule,
        );
        self.dirty = true;
        if let Some(n) = self.note.step(&raw.labels, s.p_increment.is_some(), &self.policy.name()) {
            crate::input::note_sparse(&n);
        }
        if s.grew {
            tracing::info!(scene = s.scene, contexts = s.contexts, "grew a context");
        }
        // "name" is filled in when the batch is published.
        let fields = json!({
            "contexts": s.contexts, "p_increment": s.p_increment, "context": s.context,
            "name": null, "entropy": s.entropy, "theta": s.theta,
        });
        app.line(s.scene, raw, fields)
    }

    /// An interval snapshot: saved if the model changed, a failure logged, not fatal.
    fn snapshot_to_disk(&mut self) {
        if self.dirty {
            if let Err(e) = self.save() {
                tracing::error!("snapshot failed: {e:#}");
                eprintln!("cinet: snapshot failed: {e:#}");
            }
        }
    }

    fn save(&mut self) -> Result<()> {
        let policy = &self.policy;
        let state = policy.state().map(|state| PolicyState { name: policy.name(), state });
        self.model.set_policy_state(state);
        let model = &self.model;
        cinet_bits::save::write_atomic(&self.out, |w| model.write_json(w))
            .with_context(|| format!("{}: writing the snapshot", self.out.display()))?;
        self.dirty = false;
        tracing::info!(path = %self.out.display(), scenes = self.model.lda().scenes(), "snapshot");
        Ok(())
    }
}
