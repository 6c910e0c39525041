//! `cargo xtask`: automation for ignis — critical-temperature studies (the main job),
//! the paper's table, grid convergence, sensitivity, sweeps (local or Slurm) and the
//! benchmark summary. Every run happens in-process through the driver library.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use xtask::bisect::SearchParams;
use xtask::study::{self, StudySettings};
use xtask::sweep;
use xtask::tasks;

#[derive(Parser)]
#[command(
    name = "cargo xtask",
    about = "ignis automation: critical-temperature studies and more"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Options shared by every task that runs critical-temperature studies.
#[derive(Args, Clone, Debug)]
struct StudyArgs {
    /// Half-width of the final bracket, K.
    #[arg(long, default_value_t = 0.5)]
    tol: f64,
    /// Temperatures evaluated in parallel per round (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Override a case field for every run (repeatable), e.g. `--set initial.theta_g=0.05`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// Ignore cached runs (results are still stored).
    #[arg(long)]
    no_cache: bool,
    /// Folder of the run cache (default: target/xtask/cache of the repository).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
}

impl StudyArgs {
    fn jobs(&self) -> usize {
        self.jobs.unwrap_or_else(study::cores)
    }
    fn settings(&self, lo: Option<f64>, hi: Option<f64>, verbose: bool) -> StudySettings {
        StudySettings {
            search: SearchParams {
                lo,
                hi,
                tol: self.tol,
                jobs: self.jobs(),
                ..Default::default()
            },
            overrides: self.sets.clone(),
            use_cache: !self.no_cache,
            verbose,
            cache_dir: self.cache_dir.clone(),
            need_history: false,
        }
    }
}

// Parsed once per process: the size of the largest variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Find the hot-spot temperature separating GO from NO GO for one case.
    CriticalTemp {
        /// The case file (RON).
        case: PathBuf,
        /// A temperature known (or guessed) to be NO GO, K.
        #[arg(long)]
        lo: Option<f64>,
        /// A temperature known (or guessed) to be GO, K.
        #[arg(long)]
        hi: Option<f64>,
        #[command(flatten)]
        study: StudyArgs,
        /// Where to write the JSON report (default: under target/xtask/reports/).
        #[arg(long)]
        report: Option<PathBuf>,
        /// After the study, run the case at the lowest GO temperature with full output
        /// (fields, history, pictures) into this directory (replaced if it exists).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Critical temperatures of the six paper cases; writes docs/validation.md.
    Paper {
        #[command(flatten)]
        study: StudyArgs,
        /// Skip the pictures of a GO case.
        #[arg(long)]
        no_pictures: bool,
    },
    /// Tc on three grids (hot-spot area kept); observed order and Richardson estimate.
    Convergence {
        /// The case file (RON).
        case: PathBuf,
        /// Refinement factors of the case's grid (cells per direction), comma-separated;
        /// the order and the Richardson estimate need three.
        #[arg(long, value_delimiter = ',', default_value = "1,2,4")]
        factors: Vec<usize>,
        /// A temperature guessed NO GO, K: one for every grid, or one per factor,
        /// comma-separated (saves the bracketing rounds; the search still expands if a
        /// guess is wrong).
        #[arg(long, value_delimiter = ',')]
        lo: Vec<f64>,
        /// A temperature guessed GO, K: one for every grid, or one per factor.
        #[arg(long, value_delimiter = ',')]
        hi: Vec<f64>,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// dTc/dparam by central differences, ranked, with a tornado plot.
    Sensitivity {
        /// The case file (RON).
        case: PathBuf,
        /// Case paths to vary (repeatable; default: the documented uncertain inputs).
        #[arg(long = "param")]
        params: Vec<String>,
        /// Relative change of each parameter.
        #[arg(long, default_value_t = 0.1)]
        rel: f64,
        /// A temperature guessed NO GO for every variant, K (saves the bracketing rounds;
        /// a study whose Tc lies outside expands as usual).
        #[arg(long)]
        lo: Option<f64>,
        /// A temperature guessed GO for every variant, K.
        #[arg(long)]
        hi: Option<f64>,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// One critical-temperature study per value of a case parameter.
    Sweep {
        /// The case file (RON).
        case: PathBuf,
        /// Case path to sweep, e.g. `initial.theta_g`.
        #[arg(long)]
        param: String,
        /// Values, comma-separated (RON text each).
        #[arg(long)]
        values: Option<String>,
        /// Values as START:END:STEP.
        #[arg(long)]
        range: Option<String>,
        /// A temperature guessed NO GO for every value, K (saves bracketing rounds).
        #[arg(long)]
        lo: Option<f64>,
        /// A temperature guessed GO for every value, K.
        #[arg(long)]
        hi: Option<f64>,
        /// Write a Slurm job array into DIR instead of running (refused if DIR holds a
        /// sweep, unless --force).
        #[arg(long, value_name = "DIR")]
        emit_slurm: Option<PathBuf>,
        /// Replace the sweep in the --emit-slurm DIR (its reports, runs and logs removed).
        #[arg(long, requires = "emit_slurm")]
        force: bool,
        /// The xtask executable the Slurm tasks run (default: this one).
        #[arg(long, value_name = "PATH", requires = "emit_slurm")]
        binary: Option<PathBuf>,
        /// Slurm wall-time limit per task, e.g. 2:00:00 or 1-00:00:00.
        #[arg(long, requires = "emit_slurm")]
        time: Option<String>,
        /// Slurm memory per task, e.g. 4G.
        #[arg(long, requires = "emit_slurm")]
        mem: Option<String>,
        /// Slurm partition.
        #[arg(long, requires = "emit_slurm")]
        partition: Option<String>,
        /// Slurm account.
        #[arg(long, requires = "emit_slurm")]
        account: Option<String>,
        /// At most this many Slurm tasks at once.
        #[arg(long, value_name = "N", requires = "emit_slurm")]
        max_parallel: Option<usize>,
        /// Output folder of a local sweep (default: under target/xtask/sweeps/).
        #[arg(long, conflicts_with = "emit_slurm")]
        out: Option<PathBuf>,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// Assemble the reports of an emitted Slurm sweep into its table and plot.
    Gather {
        /// The folder given to `sweep --emit-slurm`.
        dir: PathBuf,
    },
    /// Run the benchmarks and end-to-end timings; rewrite docs/performance.md's tables.
    Bench {
        /// Skip the criterion benchmarks (only the end-to-end timings).
        #[arg(long)]
        no_criterion: bool,
        /// Also time the first millisecond of the hot-spot run on 42² and 84² cells with
        /// the solid's stress explicit and with its viscosity implicit (~15 minutes).
        #[arg(long)]
        fine: bool,
    },
    /// A seeded random set of runs through the violent phase (past GO): one line per run
    /// (verdict, how it ended, mass and energy balance, smallest Δt), then a summary.
    Robustness {
        /// Number of runs.
        #[arg(long, default_value_t = 40)]
        runs: usize,
        /// Seed of the random draws (the same seed gives the same runs).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Lowest hot-spot temperature drawn, K.
        #[arg(long, default_value_t = 700.0)]
        t_min: f64,
        /// Highest hot-spot temperature drawn, K.
        #[arg(long, default_value_t = 1800.0)]
        t_max: f64,
        /// End time of every run, s.
        #[arg(long, default_value_t = 0.01)]
        end_time: f64,
        /// Runs in parallel (default: the number of cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Override a case field for every run, after the drawn ones (repeatable), e.g.
        /// `--set numerics.solver.solid_pressure_gradient=faces`.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
        /// Where to write the JSON report (default: target/xtask/reports/robustness-SEED.json).
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

fn main() {
    let cli = Cli::parse();
    // Runs execute in parallel on a rayon pool: keep faer's own kernels sequential so
    // that threads are not oversubscribed (results do not depend on it).
    faer::set_global_parallelism(faer::Par::Seq);
    if let Err(e) = run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::CriticalTemp {
            case,
            lo,
            hi,
            study: args,
            report,
            out,
        } => {
            let mut settings = args.settings(lo, hi, true);
            settings.need_history = true;
            let pool = study::pool(settings.search.jobs)?;
            let rep = study::critical_temperature(&case, &settings, &pool)?;
            let path =
                report.unwrap_or_else(|| study::default_report_path(&case, &settings.overrides));
            study::write_report(&path, &rep)?;
            println!("report: {}", path.display());
            let loaded = ignis::run::load_case(&case, &settings.overrides)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let png = study::histories_path(&path);
            let name = case.file_stem().map_or_else(
                || case.display().to_string(),
                |s| s.to_string_lossy().into(),
            );
            let drawn = xtask::plots::draw_study_histories(
                &png,
                &name,
                1.0 - loaded.case.verdict.solid_fraction,
                &rep,
            )?;
            println!(
                "histories: {} ({} GO, {} NO GO runs drawn)",
                png.display(),
                drawn.go,
                drawn.no_go
            );
            if let Some(dir) = out {
                study::run_with_output(&case, &settings.overrides, rep.go_k, &dir)?;
            }
            // The documented last line of the command.
            println!("{}", rep.closing_line());
            Ok(())
        }
        Command::Paper {
            study: args,
            no_pictures,
        } => tasks::paper(&args.settings(None, None, true), !no_pictures),
        Command::Convergence {
            case,
            factors,
            lo,
            hi,
            study: args,
        } => {
            let per_grid = |v: &[f64], name: &str| -> Result<Vec<Option<f64>>> {
                match v.len() {
                    0 => Ok(vec![None; factors.len()]),
                    1 => Ok(vec![Some(v[0]); factors.len()]),
                    n if n == factors.len() => Ok(v.iter().map(|&t| Some(t)).collect()),
                    n => anyhow::bail!(
                        "--{name} has {n} values for {} factors: give one, or one per factor",
                        factors.len()
                    ),
                }
            };
            let brackets: Vec<_> = per_grid(&lo, "lo")?
                .into_iter()
                .zip(per_grid(&hi, "hi")?)
                .collect();
            tasks::convergence(&case, &factors, &brackets, &args.settings(None, None, true))
        }
        Command::Sensitivity {
            case,
            params,
            rel,
            lo,
            hi,
            study: args,
        } => {
            if !(rel > 0.0 && rel < 1.0) {
                bail!("--rel must be in (0, 1), got {rel}");
            }
            tasks::sensitivity(&case, &params, rel, &args.settings(lo, hi, true))
        }
        Command::Sweep {
            case,
            param,
            values,
            range,
            lo,
            hi,
            emit_slurm,
            force,
            binary,
            time,
            mem,
            partition,
            account,
            max_parallel,
            out,
            study: args,
        } => {
            let values = sweep::parse_values(values.as_deref(), range.as_deref())
                .map_err(anyhow::Error::msg)?;
            // Check the case and the parameter path before running or emitting anything.
            ignis::run::load_case(&case, &args.sets).map_err(|e| anyhow::anyhow!("{e}"))?;
            for v in &values {
                let mut sets = args.sets.clone();
                sets.push(format!("{param}={v}"));
                ignis::run::load_case(&case, &sets).map_err(|e| anyhow::anyhow!("{e}"))?;
            }
            let case_abs =
                std::fs::canonicalize(&case).with_context(|| format!("{}", case.display()))?;
            let mut manifest = sweep::Manifest {
                case: case_abs,
                param: param.clone(),
                values,
                overrides: args.sets.clone(),
                tol_k: args.tol,
                lo_k: lo,
                hi_k: hi,
                jobs: args.jobs(),
                binary: None,
                binary_source: None,
                slurm: sweep::SlurmOptions {
                    time,
                    mem,
                    partition,
                    account,
                    max_parallel,
                },
            };
            match emit_slurm {
                Some(dir) => {
                    if args.cache_dir.is_some() || args.no_cache {
                        bail!("--cache-dir and --no-cache are for local runs: each Slurm task has its own cache in DIR/runs/task-K/cache");
                    }
                    let bin = match binary {
                        Some(b) => b,
                        None => std::env::current_exe().context("finding this executable")?,
                    };
                    let bin = std::fs::canonicalize(&bin)
                        .with_context(|| format!("--binary {}", bin.display()))?;
                    if !bin.is_file() {
                        bail!("--binary {}: not a file", bin.display());
                    }
                    if dir.join("manifest.json").exists() && !force {
                        return Err(sweep::EmitError::Exists(dir.clone()).into());
                    }
                    // The tasks run a copy in the sweep folder, so that rebuilding xtask
                    // (any `cargo xtask ...`) cannot change or break a queued array.
                    let copy_dir = dir.join("bin");
                    std::fs::create_dir_all(&copy_dir)
                        .with_context(|| format!("creating {}", copy_dir.display()))?;
                    let copy = copy_dir.join(bin.file_name().unwrap_or("xtask".as_ref()));
                    if std::fs::canonicalize(&copy).ok().as_ref() != Some(&bin) {
                        std::fs::copy(&bin, &copy).with_context(|| {
                            format!("copying {} to {}", bin.display(), copy.display())
                        })?;
                    }
                    let copy = std::fs::canonicalize(&copy)
                        .with_context(|| format!("{}", copy.display()))?;
                    manifest.binary = Some(copy.clone());
                    manifest.binary_source = Some(bin.clone());
                    sweep::emit_slurm(&dir, &manifest, force)?;
                    println!(
                        "wrote {} tasks running {} (a copy of {}) to {}: submit with `sbatch {}`, then `cargo xtask gather {}`",
                        manifest.values.len(),
                        copy.display(),
                        bin.display(),
                        dir.display(),
                        dir.join("sweep.sbatch").display(),
                        dir.display()
                    );
                    Ok(())
                }
                None => {
                    let stem = case
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    let dir = out.unwrap_or_else(|| {
                        study::xtask_dir()
                            .join("sweeps")
                            .join(format!("{stem}-{param}"))
                    });
                    tasks::sweep_local(&dir, &manifest, &args.settings(lo, hi, true))
                }
            }
        }
        Command::Gather { dir } => tasks::gather(&dir),
        Command::Bench { no_criterion, fine } => tasks::bench(!no_criterion, fine),
        Command::Robustness {
            runs,
            seed,
            t_min,
            t_max,
            end_time,
            jobs,
            sets,
            report,
        } => {
            if !(t_min > 0.0 && t_max > t_min && end_time > 0.0 && runs > 0) {
                bail!("need runs > 0, end_time > 0 and 0 < t_min < t_max");
            }
            let settings = xtask::robustness::RobustnessSettings {
                runs,
                seed,
                t_min,
                t_max,
                end_time,
                jobs: jobs.unwrap_or_else(study::cores),
                overrides: sets,
            };
            let root = study::repo_root();
            let done = xtask::robustness::study(&root, &settings)?;
            let path = report.unwrap_or_else(|| xtask::robustness::default_report(&root, seed));
            xtask::robustness::write_report(&path, &done)?;
            println!("report: {}", path.display());
            println!("{}", xtask::robustness::summary_text(&done));
            Ok(())
        }
    }
}
