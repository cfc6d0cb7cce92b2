//! Progress on standard error for commands that can run long: a bar on a
//! terminal, a line every few seconds otherwise (a log, a robot's journal),
//! nothing with `--quiet`. Standard output is never touched.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// `--quiet`, set once by `main`.
static QUIET: AtomicBool = AtomicBool::new(false);

/// Seconds between lines when standard error is not a terminal.
/// `CINET_PROGRESS_SECONDS` overrides it (0: a line per update, for tests).
const INTERVAL_SECONDS: f64 = 5.0;

/// Silences every progress report (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether `--quiet` was given.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A progress report over `total` units of work.
pub struct Progress {
    what: String,
    unit: &'static str,
    total: u64,
    mode: Mode,
}

enum Mode {
    Quiet,
    Bar(indicatif::ProgressBar),
    /// The time of the last line and the interval.
    Lines(Mutex<Instant>, Duration, Instant),
}

impl Progress {
    /// A report of `what` (a command's name) over `total` `unit`s.
    pub fn new(what: &str, total: u64, unit: &'static str) -> Progress {
        let mode = if QUIET.load(Ordering::Relaxed) {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(total);
            // No total (a stream, a walk of unknown length): a count, not a bar to nowhere.
            let template = if total > 0 {
                format!(
                    "{what}: {{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit}, eta {{eta}}"
                )
            } else {
                format!("{what}: {{elapsed_precise}} {{pos}} {unit}")
            };
            if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
                bar.set_style(style);
            }
            Mode::Bar(bar)
        } else {
            let secs = std::env::var("CINET_PROGRESS_SECONDS")
                .ok()
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|s| s.is_finite() && *s >= 0.0)
                .unwrap_or(INTERVAL_SECONDS);
            let now = Instant::now();
            Mode::Lines(Mutex::new(now), Duration::from_secs_f64(secs), now)
        };
        Progress { what: what.to_owned(), unit, total, mode }
    }

    /// `done` units are done.
    pub fn set(&self, done: u64) {
        match &self.mode {
            Mode::Quiet => {}
            Mode::Bar(bar) => bar.set_position(done),
            Mode::Lines(last, every, start) => {
                let Ok(mut last) = last.lock() else { return };
                if last.elapsed() < *every {
                    return;
                }
                *last = Instant::now();
                let (what, unit, total) = (&self.what, self.unit, self.total);
                let secs = start.elapsed().as_secs_f64();
                if total > 0 {
                    let pct = 100.0 * done as f64 / total as f64;
                    eprintln!("cinet: {what}: {done}/{total} {unit} ({pct:.0}%), {secs:.0} s");
                } else {
                    eprintln!("cinet: {what}: {done} {unit}, {secs:.0} s");
                }
            }
        }
    }

    /// Clears the bar (lines stay as they were written).
    pub fn finish(&self) {
        if let Mode::Bar(bar) = &self.mode {
            bar.finish_and_clear();
        }
    }
}
