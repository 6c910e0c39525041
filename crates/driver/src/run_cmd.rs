//! The `run` and `check` subcommands: argument structs and their entry points (the work is
//! in [`crate::run`]).

use std::io::IsTerminal;
use std::path::PathBuf;

use crate::run::{check_model, describe, execute, load_case, resume, RunError, RunOptions};

/// `ignis run CASE --out DIR [--set k=v]... [--force] [--quiet]`, or
/// `ignis run --resume --out DIR [--restart-at T] [--set end_time=...]...`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// The case file (RON). Optional with --resume: the case stored in DIR is used (if given,
    /// a warning says when it differs from the stored one).
    #[arg(required_unless_present_any = ["resume", "restart_at"])]
    pub case: Option<PathBuf>,
    /// Output directory (must not exist, unless --force or --resume).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Override a field of the case: `path.to.field=value` (RON value), repeatable, applied
    /// in order; e.g. `--set hot_spots.temperature=800`. With --resume only `end_time`,
    /// `verdict.stop_on_go`, `verdict.stop_on_burnout`, `numerics.max_steps` and
    /// `numerics.min_dt`, applied after the stored overrides (e.g. `--set end_time=0.02`
    /// extends a finished run).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Continue the run in DIR from its last checkpoint: a killed run goes on; a finished one
    /// goes on only if --set or --restart-at changes something (else nothing to do).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Restart the run in DIR from its newest checkpoint at or before this time (s),
    /// cutting the output after it (implies --resume). Checkpoints are kept every
    /// `output.checkpoint_interval` and at the end.
    #[arg(long, value_name = "SECONDS", conflicts_with = "force")]
    pub restart_at: Option<f64>,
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
    let resuming = args.resume || args.restart_at.is_some();
    let mut opts = RunOptions {
        out_dir: Some(args.out.clone()),
        quiet: args.quiet,
        progress: !args.quiet && std::io::stderr().is_terminal(),
        resume: resuming,
        force: args.force,
        ..RunOptions::default()
    };
    let outcome = if resuming {
        opts.restart_at = args.restart_at;
        opts.resume_overrides = args.set.clone();
        let given = match &args.case {
            Some(case) => Some(load_case(case, &[] as &[String])?),
            None => None,
        };
        resume(&args.out, given.as_ref(), &opts, std::time::Instant::now())?
    } else {
        let case = args
            .case
            .as_ref()
            .expect("clap requires CASE without --resume");
        execute(&load_case(case, &args.set)?, &opts)?
    };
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
    for w in loaded.case.warnings() {
        eprintln!("{}: warning: {w}", loaded.file);
    }
    Ok(())
}
