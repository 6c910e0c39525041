//! `ignis` command-line entry point.
//!
//! One clap derive enum, [`Command`], with one variant per subcommand; each variant's
//! arguments and `run` function live in a library module of the driver
//! (`ignis::laws_cmd` for `laws`, `ignis::run_cmd` for `run` and `check`,
//! `ignis::compare_cmd` for `compare`). Exit codes: 0
//! success, 2 bad input (clap errors, [`ignis::laws_cmd::UsageError`], invalid cases), 3 a
//! numerical failure of `run`, 1 other failures (I/O).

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
    /// Run a case: fields.nc, particles.nc, history.csv, summary.json and pictures in --out.
    /// Exit 0 for a finished run (GO or NO GO), 2 for bad input, 3 for a numerical failure.
    Run(ignis::run_cmd::RunArgs),
    /// Validate a case file (and --set overrides) without running it. Exit 2 if invalid.
    Check(ignis::run_cmd::CheckArgs),
    /// Overlay the histories of run directories in one picture (--out, default compare.png).
    /// Exit 2 for a directory that is not a run directory.
    Compare(ignis::compare_cmd::CompareArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Laws(args) => ignis::laws_cmd::run(args),
        Command::Run(args) => {
            init_tracing(args.quiet);
            return run_exit(ignis::run_cmd::run(args));
        }
        Command::Check(args) => return run_exit(ignis::run_cmd::check(args)),
        Command::Compare(args) => ignis::compare_cmd::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ignis: error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}

/// Log lines of `run` go to stderr (level from `RUST_LOG`, default `info`).
fn init_tracing(quiet: bool) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| {
        tracing_subscriber::EnvFilter::new(if quiet { "warn" } else { "info" })
    });
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}

/// Prints a run/check error and maps it to its exit code (0, 1, 2 or 3).
fn run_exit(result: Result<(), ignis::run::RunError>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(e.exit_code())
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
