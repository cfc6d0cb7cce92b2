//! The `cinet` binary: parses arguments, resolves them into library calls,
//! and prints results. Glue, not a library: the algorithms live in the
//! `cinet-lda` and `cinet` crates, the experiments and figures in
//! `cinet-experiments`.

mod args;
mod dataset;
mod demo;
mod estimate;
mod fit;
mod input;
mod missing;
mod outlier;
mod query;
mod reproduce;
mod run;
mod synth;
mod train;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = args::Cli::parse();
    let result = match cli.command {
        args::Command::Synth(a) => synth::run(a),
        args::Command::Fit(a) => fit::run(a),
        args::Command::Demo(a) => demo::run(a),
        args::Command::Dataset(a) => dataset::run(a),
        args::Command::Train(a) => train::run(a),
        args::Command::Evaluate(a) => train::evaluate(a),
        args::Command::Estimate(a) => estimate::run(a),
        args::Command::Run(a) => run::run(a),
        args::Command::Missing(a) => missing::run(a),
        args::Command::Outlier(a) => outlier::run(a),
        args::Command::Reproduce(a) => reproduce::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cinet: error: {e:#}");
            std::process::ExitCode::from(exit_code(&e))
        }
    }
}

/// 2 for a parameter out of range (as clap exits on a bad flag), else 1.
fn exit_code(e: &anyhow::Error) -> u8 {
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

/// A p(add) for text output: three decimals, or "-" where the policy was not asked.
pub(crate) fn p_text(p: Option<f64>) -> String {
    p.map_or("-".into(), |p| format!("{p:.3}"))
}

/// Prints one JSON value on its own line of standard output.
pub(crate) fn print_json(v: &serde_json::Value) {
    println!("{v}");
}
