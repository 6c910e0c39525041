//! Runs a case (no output files) and prints its verdict, end, mass balance error and energy
//! imbalance over the heat released by the reaction — the balances the robustness study
//! prints, for one chosen run.
//!
//! `cargo run --release -p ignis --example run_balance -- CASE.ron [PATH=VALUE ...]`
//! e.g. `... -- cases/plate-1spot-sliding.ron hot_spots.temperature=1083
//! verdict.stop_on_go=false`.

use ignis::run::{execute, load_case, RunError, RunOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((case, sets)) = args.split_first() else {
        eprintln!("usage: run_balance CASE.ron [PATH=VALUE ...]");
        std::process::exit(2);
    };
    let loaded = load_case(case.as_ref(), sets).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let opts = RunOptions {
        quiet: true,
        ..RunOptions::default()
    };
    let (summary, balance, end) = match execute(&loaded, &opts) {
        Ok(o) => (o.summary, o.balance, "finished".to_owned()),
        Err(RunError::Numerical { summary, balance }) => {
            let why = summary.failure.as_ref().map(|f| f.message.clone());
            (
                *summary,
                balance,
                format!("FAILED: {}", why.unwrap_or_default()),
            )
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1)
        }
    };
    println!(
        "verdict {:?}, t_end {:e} s, {end}",
        summary.verdict, summary.t_end_s
    );
    println!(
        "ignition {:?} s, burn-out {:?} s",
        summary.ignition_time_s, summary.burnout_time_s
    );
    println!("mass balance error {:e}", summary.mass_balance_error);
    println!(
        "energy imbalance {:e} J/m, heat released {:e} J/m, ratio {:e}",
        balance.energy_imbalance_j_per_m,
        balance.heat_released_j_per_m,
        balance.energy_imbalance_j_per_m / balance.heat_released_j_per_m
    );
    println!("smallest dt {:e} s", balance.min_dt_s);
}
