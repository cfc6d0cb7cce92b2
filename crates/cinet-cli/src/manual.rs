//! `cinet completions` and `cinet man`: generated from the clap definitions,
//! so they never drift from `--help`.

use std::io::Write;

use anyhow::{Context, Result};
use clap::CommandFactory;

use crate::args::{Cli, CompletionsArgs, ManArgs};

/// Prints the completion script of `a.shell`.
pub fn completions(a: CompletionsArgs) -> Result<()> {
    let mut cmd = Cli::command();
    let mut out = std::io::stdout().lock();
    clap_complete::generate(a.shell, &mut cmd, "cinet", &mut out);
    out.flush().context("writing standard output")
}

/// Prints cinet.1, or writes every page into `a.out`.
pub fn man(a: ManArgs) -> Result<()> {
    let cmd = Cli::command();
    match &a.out {
        None => {
            let mut out = std::io::stdout().lock();
            clap_mangen::Man::new(cmd).render(&mut out).context("writing standard output")?;
            out.flush().context("writing standard output")
        }
        Some(dir) => {
            std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
            clap_mangen::generate_to(cmd, dir).with_context(|| dir.display().to_string())?;
            eprintln!("cinet: wrote the man pages to {}", dir.display());
            Ok(())
        }
    }
}
