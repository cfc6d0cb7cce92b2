//! `cinet run`: the online loop over a stream of scenes, as a robot would
//! run it behind a detector. Each scene is read, learned from and reported
//! before the next line is read, so standard input works as a live stream.
//!
//! Nothing learned is lost: the model is saved (atomically) every
//! `--checkpoint-every` scenes and `--checkpoint-secs` seconds, at the end
//! of the input, when a bad line stops the run, when standard output's
//! reader goes away (quiet exit 0), and on SIGINT, SIGTERM and SIGHUP
//! (exit 128 + the signal). Lines are read on a thread of their own, so a
//! signal is answered while the loop waits for a detector's next line.

use std::io::Write;
use std::sync::mpsc;
use std::time::Instant;

use anyhow::Result;
use cinet::context_model::{ContextModel, PolicyState};
use cinet::online::{self, Settled, Step};
use cinet::policy::Policy;
use cinet_lda::scenes::RawScene;
use serde_json::json;

use crate::resolve::{Checkpoints, Run, Scenes, Start};

/// A run stopped by a signal, after its model was saved: exit 128 + `signal`.
#[derive(Debug)]
pub struct Interrupted {
    /// The signal's number.
    pub signal: i32,
    /// Scenes learned before it.
    pub scenes: usize,
    /// Where the model was saved, if anywhere.
    pub saved: Option<std::path::PathBuf>,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "stopped by {} after {} scenes", signal_name(self.signal), self.scenes)?;
        match &self.saved {
            Some(p) => write!(f, "; the model is saved in {}", p.display()),
            None => write!(f, "; nothing saved (no --out)"),
        }
    }
}

impl std::error::Error for Interrupted {}

/// What the loop waits for: the next line's scene, the end of the input, or a signal.
enum Event {
    Scene(cinet_lda::Result<RawScene>),
    End(Vec<usize>),
    Failed(anyhow::Error),
    Signal(i32),
}

pub fn run(mut a: Run) -> Result<()> {
    let mut model = match &a.start {
        Start::New(params) => ContextModel::new(params.clone())?,
        Start::Resume { path, given } => {
            let mut m = ContextModel::load(path)?;
            given.check_against(m.params(), path)?;
            restore_policy(&m, a.policy.as_mut(), path)?;
            m.set_threads(given.threads);
            m
        }
    };
    let events = listen(&a.scenes)?;
    let start = Instant::now();
    let mut saver = Saver::new(a.out.clone(), a.checkpoints);
    let (mut increments, mut removals, mut seen, mut failure) = (vec![], vec![], 0usize, None);
    // The first scene where the policy asked to grow past --max-contexts.
    let mut max_reached: Option<usize> = None;
    // The one note on scenes not of the network's kind, at the first decision.
    let mut note = cinet::policy::cinet::StreamNote::new();
    let progress = crate::progress::Progress::new("run", 0, "scenes");
    let mut out = std::io::stdout().lock();
    // After a signal, the scenes already read from the input are learned
    // (they are gone from the pipe), then the model is saved.
    let mut signal = None;
    let skipped = loop {
        let event = match signal {
            Some(_) => match events.try_recv() {
                Ok(event) => event,
                Err(_) => break vec![],
            },
            None => events.recv().expect("the reader thread sends End before it stops"),
        };
        let raw = match event {
            Event::Scene(Ok(raw)) => raw,
            Event::Scene(Err(e)) if a.scenes.options.skip_bad => {
                eprintln!("cinet: skipped {e}");
                continue;
            }
            Event::Scene(Err(e)) => {
                failure = Some(e);
                break vec![];
            }
            Event::End(skipped) => break skipped,
            Event::Failed(e) => return Err(e),
            Event::Signal(s) => {
                signal = Some(s);
                continue;
            }
        };
        let mut labels = raw.labels;
        crate::input::drop_labels(&mut labels, &a.scenes.cleanup);
        let s = online::scheduled_step(&mut model, &labels, a.policy.as_mut(), &a.schedule);
        seen += 1;
        if let Some(n) = note.step(&labels, s.p_increment.is_some(), &a.policy.name()) {
            crate::input::note_sparse(&n);
        }
        progress.set(seen as u64);
        if s.grew {
            increments.push(s.scene);
        }
        if s.shed {
            removals.push(s.scene);
        }
        let wanted = s.p_increment.is_some_and(|p| !cinet::policy::stops(p, a.policy.threshold()));
        if wanted && !s.grew && max_reached.is_none() {
            max_reached = Some(s.scene);
            eprintln!(
                "cinet: note: reached --max-contexts {} at scene {}; the policy asked for more",
                model.contexts(),
                s.scene
            );
        }
        let id = a.scenes.options.id_field.is_some().then_some(raw.id.as_ref());
        let written = writeln!(out, "{}", line(&s, id, a.json)).and_then(|_| out.flush());
        if let Err(e) = written {
            // Saved first, whatever the error: then a closed pipe is a quiet end.
            saver.save(&mut model, a.policy.as_ref())?;
            return Err(e.into());
        }
        saver.after_scene(&mut model, a.policy.as_ref())?;
    };
    progress.finish();
    // The end of the input (not a signal or a bad line): a policy that counts
    // contexts counts them on every scene once more, and the model moves there.
    let mut settled = None;
    if signal.is_none() && failure.is_none() && seen > 0 {
        settled = online::settle(&mut model, a.policy.as_mut());
        if let Some(s) = settled.as_ref().filter(|s| s.from != s.contexts) {
            eprintln!(
                "cinet: the input ended: {} contexts counted on its {} scenes; the model went from {} to {}",
                s.contexts, s.scenes, s.from, s.contexts
            );
        }
    }
    let at_max = max_reached;
    let summary = |model: &ContextModel, seen, skipped: &[usize], settled: &Option<Settled>| {
        let changes = Changes { increments: &increments, removals: &removals, settled };
        summary(model, seen, &changes, skipped, start, a.policy.as_ref(), at_max)
    };
    if let Some(signal) = signal {
        let saved = saver.save(&mut model, a.policy.as_ref())?;
        if a.json {
            // The summary goes out if anyone still reads; a closed pipe changes nothing now.
            let s = summary(&model, seen, &skipped, &settled);
            let _ = writeln!(out, "{s}");
        }
        if let Some(e) = failure {
            eprintln!("cinet: {e}");
        }
        return Err(Interrupted { signal, scenes: seen, saved }.into());
    }
    if seen == 0 && failure.is_none() && a.start.is_new() {
        let source = crate::input::name(&a.scenes);
        anyhow::bail!("{source}: no scenes in the input: nothing to learn from");
    }
    // What was learned is kept even when a bad line stops the run.
    saver.save(&mut model, a.policy.as_ref())?;
    if let Some(e) = failure {
        return Err(anyhow::Error::new(e).context(format!("stopped after {seen} scenes")));
    }
    if a.json {
        let s = summary(&model, seen, &skipped, &settled);
        writeln!(out, "{s}")?;
    } else {
        let contexts = model.contexts();
        let mut text =
            format!("{seen} scenes, {contexts} contexts (added at scenes {increments:?}");
        if !removals.is_empty() {
            text += &format!(", removed at scenes {removals:?}");
        }
        if let Some(s) = settled.as_ref().filter(|s| s.from != s.contexts) {
            text += &format!("; {} at the end of the input, counted on every scene", s.from);
        }
        writeln!(out, "{text})")?;
    }
    Ok(())
}

/// How the number of contexts changed over a run: the scenes where one was
/// added and removed, and what the end of the input did.
struct Changes<'a> {
    increments: &'a [usize],
    removals: &'a [usize],
    settled: &'a Option<Settled>,
}

/// The `{"summary": ...}` line; `max_reached` is the first scene where the
/// policy asked to grow past `--max-contexts`.
fn summary(
    model: &ContextModel,
    seen: usize,
    changes: &Changes,
    skipped: &[usize],
    start: Instant,
    policy: &dyn Policy,
    max_reached: Option<usize>,
) -> String {
    json!({"summary": {
        "scenes": seen, "contexts": model.contexts(), "increments": changes.increments,
        "removals": changes.removals, "settled": changes.settled,
        "skipped_lines": skipped, "seconds": start.elapsed().as_secs_f64(),
        "policy": policy.name(), "max_contexts_reached": max_reached,
        "learned_priors": crate::learned_priors(model),
        "format": "cinet.run", "version": crate::OUTPUT_VERSION,
    }})
    .to_string()
}

/// Hands the resumed model's saved policy state to the policy of the same name.
fn restore_policy(m: &ContextModel, policy: &mut dyn Policy, path: &std::path::Path) -> Result<()> {
    let Some(saved) = m.policy_state() else { return Ok(()) };
    if saved.name != policy.name() {
        eprintln!(
            "cinet: {} holds the state of policy {}; {} starts afresh",
            path.display(),
            saved.name,
            policy.name()
        );
        return Ok(());
    }
    policy.restore(&saved.state).map_err(|e| anyhow::Error::new(e.in_file(path)))
}

/// Starts the thread that reads scenes and the one that waits for signals;
/// both send to the channel returned.
fn listen(scenes: &Scenes) -> Result<mpsc::Receiver<Event>> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    // A short queue: after a signal the queued scenes are learned before the save.
    let (tx, rx) = mpsc::sync_channel(16);
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    let to_main = tx.clone();
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let _ = to_main.send(Event::Signal(signal));
        }
    });
    let scenes = scenes.clone();
    std::thread::spawn(move || {
        let mut reader = match crate::input::scenes(&scenes) {
            Ok(r) => r,
            Err(e) => return drop(tx.send(Event::Failed(e))),
        };
        for item in reader.by_ref() {
            let stop = item.is_err() && !scenes.options.skip_bad;
            if tx.send(Event::Scene(item)).is_err() || stop {
                return;
            }
        }
        let skipped = reader.skipped().iter().map(|s| s.line).collect();
        let _ = tx.send(Event::End(skipped));
    });
    Ok(rx)
}

/// Saves the model to `--out` when a checkpoint is due and when asked.
struct Saver {
    out: Option<std::path::PathBuf>,
    every: Checkpoints,
    since: usize,
    last: Instant,
}

impl Saver {
    fn new(out: Option<std::path::PathBuf>, every: Checkpoints) -> Self {
        Saver { out, every, since: 0, last: Instant::now() }
    }

    /// Counts a scene and saves if a checkpoint is due.
    fn after_scene(&mut self, model: &mut ContextModel, policy: &dyn Policy) -> Result<()> {
        self.since += 1;
        let by_count = self.every.scenes.is_some_and(|n| self.since >= n);
        let by_time = self.every.seconds.is_some_and(|t| self.last.elapsed().as_secs_f64() >= t);
        if by_count || by_time {
            self.save(model, policy)?;
        }
        Ok(())
    }

    /// Saves the model with the policy's state; returns where, if anywhere.
    fn save(
        &mut self,
        model: &mut ContextModel,
        policy: &dyn Policy,
    ) -> Result<Option<std::path::PathBuf>> {
        let Some(path) = &self.out else { return Ok(None) };
        let state = policy.state().map(|state| PolicyState { name: policy.name(), state });
        model.set_policy_state(state);
        model.save(path)?;
        (self.since, self.last) = (0, Instant::now());
        Ok(Some(path.clone()))
    }
}

/// SIGINT, SIGTERM or SIGHUP by name.
fn signal_name(signal: i32) -> String {
    match signal {
        signal_hook::consts::SIGINT => "SIGINT".into(),
        signal_hook::consts::SIGTERM => "SIGTERM".into(),
        signal_hook::consts::SIGHUP => "SIGHUP".into(),
        s => format!("signal {s}"),
    }
}

/// The line printed for one scene: its JSON object, or a sentence.
fn line(s: &Step, id: Option<Option<&serde_json::Value>>, json: bool) -> String {
    if json {
        let mut v = json!({
            "scene": s.scene, "contexts": s.contexts, "p_increment": s.p_increment,
            "context": s.context, "entropy": s.entropy, "theta": s.theta,
        });
        if let Some(id) = id {
            v["id"] = id.cloned().unwrap_or(serde_json::Value::Null);
        }
        return v.to_string();
    }
    let id = match id.flatten() {
        Some(serde_json::Value::String(s)) => format!(" ({s})"),
        Some(v) => format!(" ({v})"),
        None => String::new(),
    };
    format!(
        "scene {:5}{id}: {} contexts, p(add) = {}, context {}, entropy {}",
        s.scene,
        s.contexts,
        crate::p_text(s.p_increment),
        s.context,
        crate::num(s.entropy, 4)
    )
}
