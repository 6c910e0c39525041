//! `ignis` command-line entry point.
//!
//! One clap derive enum, [`Command`], with one variant per subcommand; each variant's
//! arguments and `run` function live in a library module of the driver
//! (`ignis::laws_cmd` for `laws`). Exit codes: 0 success, 2 bad input (clap errors and
//! [`ignis::laws_cmd::UsageError`]), 1 other failures (I/O).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// ignis: hot-spot ignition of solid explosives (two-phase particle-in-cell model).
#[derive(Debug, Parser)]
#[command(name = "ignis", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands of `ignis`.
#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate every coupling law (EOS, drag, heat exchange, reaction) at one state, or
    /// tabulate (--sweep, --csv) and plot (--plot) them against temperature.
    Laws(ignis::laws_cmd::LawsArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Laws(args) => ignis::laws_cmd::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ignis: error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}

/// 2 for bad input, 1 for anything else.
fn exit_code(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<ignis::laws_cmd::UsageError>().is_some() {
        2
    } else {
        1
    }
}
