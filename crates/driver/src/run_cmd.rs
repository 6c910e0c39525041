//! The `run` and `check` subcommands: argument structs and their entry points (the work is
//! in [`crate::run`]).

use std::io::IsTerminal;
use std::path::PathBuf;

use crate::run::{check_model, describe, execute, load_case, RunError, RunOptions};

/// `ignis run CASE --out DIR [--set k=v]... [--resume] [--force] [--quiet]`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// The case file (RON). With --resume, the case stored in DIR is used instead.
    pub case: PathBuf,
    /// Output directory (must not exist, unless --force or --resume).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Override a field of the case: `path.to.field=value` (RON value), repeatable, applied
    /// in order; e.g. `--set hot_spots.temperature=800`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Continue the run in DIR from its last checkpoint (a finished run: nothing to do).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Overwrite the run files of an existing output directory.
    #[arg(long)]
    pub force: bool,
    /// No progress bar and no log lines (errors are still printed).
    #[arg(long, short)]
    pub quiet: bool,
}

/// `ignis check CASE [--set k=v]...`.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// The case file (RON).
    pub case: PathBuf,
    /// Override a field of the case, as for `run`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

/// Runs `ignis run`.
///
/// # Errors
/// The [`RunError`]; its [`RunError::exit_code`] is the process exit code.
pub fn run(args: &RunArgs) -> Result<(), RunError> {
    let loaded = load_case(&args.case, &args.set)?;
    let opts = RunOptions {
        out_dir: Some(args.out.clone()),
        quiet: args.quiet,
        progress: !args.quiet && std::io::stderr().is_terminal(),
        resume: args.resume,
        force: args.force,
    };
    let outcome = execute(&loaded, &opts)?;
    let s = &outcome.summary;
    if outcome.already_finished {
        eprintln!(
            "ignis: {} is a finished run (summary.json exists); nothing to do",
            args.out.display()
        );
    }
    if !args.quiet {
        println!(
            "{} at t = {:e} s ({} steps, {:.1} s wall){}; output in {}",
            crate::run::verdict_text(s.verdict),
            s.t_end_s,
            s.steps,
            s.wall_time_s,
            s.ignition_time_s
                .map(|t| format!(", ignition at t = {t:e} s"))
                .unwrap_or_default(),
            args.out.display()
        );
    }
    Ok(())
}

/// Runs `ignis check`: validates the case and prints what would be run.
///
/// # Errors
/// The input error (exit 2).
pub fn check(args: &CheckArgs) -> Result<(), RunError> {
    let loaded = load_case(&args.case, &args.set)?;
    check_model(&loaded)?;
    println!("{}", describe(&loaded));
    Ok(())
}
