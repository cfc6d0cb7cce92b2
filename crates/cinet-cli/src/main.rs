//! The `cinet` binary: parses arguments (`args`), resolves them once into
//! checked library parameters (`resolve`), runs the command and prints
//! results. Glue, not a library: the algorithms live in the `cinet-lda` and
//! `cinet` crates, the experiments and figures in `cinet-experiments`.

mod args;
mod dataset;
mod demo;
mod estimate;
mod fit;
mod infer;
mod input;
mod inspect;
mod manual;
mod missing;
mod outlier;
mod progress;
mod query;
mod reproduce;
mod resolve;
mod run;
mod serve;
mod synth;
mod train;
mod train_completer;

use args::Command;
use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = args::Cli::parse();
    init_logging();
    progress::set_quiet(cli.quiet);
    let _ = COMMAND.set(command_name(&cli.command));
    tracing::debug!(command = COMMAND.get().map(String::as_str), "starting");
    // Raw flags, resolved once into checked settings, then run.
    let result = match cli.command {
        Command::Synth(a) => resolve::synth(a).and_then(synth::run),
        Command::Fit(a) => resolve::fit(a).and_then(fit::run),
        Command::Demo(a) => resolve::demo(a).and_then(demo::run),
        Command::Dataset(a) => resolve::dataset(a).and_then(dataset::run),
        Command::Train(a) => resolve::train(a).and_then(train::run),
        Command::Evaluate(a) => resolve::evaluate(a).and_then(train::evaluate),
        Command::Reproduce(a) => resolve::reproduce(a).and_then(reproduce::run),
        Command::Estimate(a) => resolve::estimate(a).and_then(estimate::run),
        Command::Run(a) => resolve::run(a).and_then(run::run),
        Command::Missing(a) => resolve::missing(a).and_then(missing::run),
        Command::Outlier(a) => resolve::outlier(a).and_then(outlier::run),
        Command::Inspect(a) => resolve::inspect(a).and_then(inspect::run),
        Command::Infer(a) => resolve::infer(a).and_then(infer::run),
        Command::TrainCompleter(a) => resolve::train_completer(a).and_then(train_completer::run),
        Command::Serve(a) => resolve::serve(a).and_then(serve::run),
        Command::Completions(a) => manual::completions(a),
        Command::Man(a) => manual::man(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // The reader of standard output has gone: nothing is left to say.
        Err(e) if is_broken_pipe(&e) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cinet: error: {e:#}");
            std::process::ExitCode::from(exit_code(&e))
        }
    }
}

/// 2 for a parameter out of range (as clap exits on a bad flag), 128 + the
/// signal for a `run` stopped by one (after its model was saved), else 1.
fn exit_code(e: &anyhow::Error) -> u8 {
    if let Some(i) = e.downcast_ref::<run::Interrupted>() {
        return 128 + i.signal as u8;
    }
    let usage = e.chain().any(|c| {
        matches!(
            c.downcast_ref::<cinet::Error>(),
            Some(
                cinet::Error::InvalidParam { .. }
                    | cinet::Error::UnknownPolicy { .. }
                    | cinet::Error::Lda(cinet_lda::Error::InvalidParam { .. })
            )
        ) || matches!(
            c.downcast_ref::<cinet_lda::Error>(),
            Some(cinet_lda::Error::InvalidParam { .. })
        )
    });
    if usage {
        2
    } else {
        1
    }
}

/// A p(add) for text output: three decimals, or "-" where the policy was not
/// asked or p is not a number (JSON says null for both).
pub(crate) fn p_text(p: Option<f64>) -> String {
    p.map_or("-".into(), |p| num(p, 3))
}

/// A number for text output with `decimals` decimals; "-" where it is not
/// finite, as JSON has null there (serde_json writes NaN and infinities as null).
pub(crate) fn num(x: f64, decimals: usize) -> String {
    if x.is_finite() {
        format!("{x:.decimals$}")
    } else {
        "-".into()
    }
}

/// The command running, as `format` names it: `fit`, `reproduce.fig4`, ...
static COMMAND: std::sync::OnceLock<String> = std::sync::OnceLock::new();

/// The version of every command's `--json` output (the `version` field).
pub(crate) const OUTPUT_VERSION: u32 = 1;

/// The command's name in `format` fields.
fn command_name(c: &Command) -> String {
    let name = match c {
        Command::Synth(_) => "synth",
        Command::Fit(_) => "fit",
        Command::Demo(_) => "demo",
        Command::Dataset(_) => "dataset",
        Command::Train(_) => "train",
        Command::Evaluate(_) => "evaluate",
        Command::Reproduce(r) => return format!("reproduce.{}", reproduce_name(&r.what)),
        Command::Estimate(_) => "estimate",
        Command::Run(_) => "run",
        Command::Missing(_) => "missing",
        Command::Outlier(_) => "outlier",
        Command::Inspect(_) => "inspect",
        Command::Infer(_) => "infer",
        Command::TrainCompleter(_) => "train-completer",
        Command::Serve(_) => "serve",
        Command::Completions(_) => "completions",
        Command::Man(_) => "man",
    };
    name.to_owned()
}

fn reproduce_name(w: &args::ReproduceWhat) -> &'static str {
    match w {
        args::ReproduceWhat::Table1(_) => "table1",
        args::ReproduceWhat::Reasoning(_) => "reasoning",
        args::ReproduceWhat::Estimate(_) => "estimate",
        args::ReproduceWhat::Fig4(_) => "fig4",
        args::ReproduceWhat::Fig5(_) => "fig5",
        args::ReproduceWhat::Real(_) => "real",
        args::ReproduceWhat::Like(_) => "like",
        args::ReproduceWhat::Krecovery(_) => "krecovery",
    }
}

/// Logs to standard error at the level RUST_LOG sets (warnings by default).
fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::builder()
        .with_default_directive(tracing::Level::WARN.into())
        .from_env_lossy();
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .try_init();
}

/// `learned_priors` of the JSON outputs: `{alpha, beta}` where the model
/// learned them (`--learn-priors`), else null.
pub(crate) fn learned_priors(m: &cinet::ContextModel) -> serde_json::Value {
    m.learned_priors().map_or(
        serde_json::Value::Null,
        |(alpha, beta)| serde_json::json!({"alpha": alpha, "beta": beta}),
    )
}

/// Prints one JSON value on its own line of standard output. A standalone
/// object gets `"format": "cinet.COMMAND"` and `"version"` where it has none.
pub(crate) fn print_json(v: &serde_json::Value) {
    let mut v = v.clone();
    if let serde_json::Value::Object(m) = &mut v {
        let command = COMMAND.get().map_or("cinet", String::as_str);
        m.entry("format").or_insert_with(|| format!("cinet.{command}").into());
        m.entry("version").or_insert_with(|| OUTPUT_VERSION.into());
    }
    out_line(format_args!("{v}"));
}

/// Writes one line to standard output. Where the reader has gone (`| head
/// -1`), the command has nothing left to say: the process ends quietly
/// with exit 0, as `head`'s other writers do; any other write error ends it
/// with a message and exit 1. Commands that must save first (`run`) write
/// through their own handle and check [`is_broken_pipe`].
pub(crate) fn out_line(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let written = out.write_fmt(args).and_then(|_| out.write_all(b"\n")).and_then(|_| out.flush());
    if let Err(e) = written {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("cinet: error: writing standard output: {e}");
        std::process::exit(1);
    }
}

/// `println!` through [`out_line`]: quiet exit 0 on a closed pipe, never a panic.
#[macro_export]
macro_rules! outln {
    ($($t:tt)*) => { $crate::out_line(format_args!($($t)*)) };
}

/// Whether `e` (or what caused it) is a write to a closed pipe.
pub(crate) fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn text_numbers_say_dash_where_json_says_null() {
        assert_eq!(super::num(f64::NAN, 3), "-");
        assert_eq!(super::num(f64::INFINITY, 1), "-");
        assert_eq!(super::num(0.12345, 3), "0.123");
        assert_eq!(super::p_text(Some(f64::NAN)), "-");
        assert_eq!(super::p_text(None), "-");
        assert_eq!(super::p_text(Some(0.5)), "0.500");
        assert_eq!(serde_json::json!(f64::NAN), serde_json::Value::Null);
    }
}
