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
            std::process::ExitCode::FAILURE
        }
    }
}

/// Prints one JSON value on its own line of standard output.
pub(crate) fn print_json(v: &serde_json::Value) {
    println!("{v}");
}
