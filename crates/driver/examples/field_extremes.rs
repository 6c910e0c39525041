//! Prints, for each record of a run's `fields.nc`, where a cell variable is largest and
//! smallest, with the other chosen variables at those cells: which cell a run's extremes
//! sit in (docs/validation.md quotes such tables).
//!
//! `cargo run --release -p ignis --example field_extremes -- DIR VAR [VAR ...]`
//! e.g. `... -- runs/go temperature_gas theta_g pressure`: one line per record with the
//! time, then for the maximum and the minimum of the first variable its value, its cell
//! `(i, j)` and the other variables there.

use netcdf3::FileReader;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: field_extremes DIR VAR [VAR ...]");
        std::process::exit(2);
    }
    let path = std::path::Path::new(&args[0]).join("fields.nc");
    let mut r = FileReader::open(&path).unwrap_or_else(|e| {
        eprintln!("{}: {e:?}", path.display());
        std::process::exit(2)
    });
    let times = r.read_var_f64("time").expect("time");
    let nx = r.read_var_f64("x").expect("x").len();
    let ny = r.read_var_f64("y").expect("y").len();
    let n = nx * ny;
    let data: Vec<Vec<f64>> = args[1..]
        .iter()
        .map(|v| {
            r.read_var_f64(v).unwrap_or_else(|e| {
                eprintln!("{v}: {e:?}");
                std::process::exit(2)
            })
        })
        .collect();
    let at = |k: usize, c: usize| {
        let mut s = format!("({}, {})", c % nx, c / nx);
        for (v, d) in args[2..].iter().zip(&data[1..]) {
            s.push_str(&format!(" {v} {:.4e}", d[k * n + c]));
        }
        s
    };
    for (k, t) in times.iter().enumerate() {
        let rec = &data[0][k * n..(k + 1) * n];
        let finite = || rec.iter().enumerate().filter(|(_, x)| x.is_finite());
        let (Some(hi), Some(lo)) = (
            finite().max_by(|a, b| a.1.total_cmp(b.1)),
            finite().min_by(|a, b| a.1.total_cmp(b.1)),
        ) else {
            println!("{t:.6e} no finite value");
            continue;
        };
        println!(
            "{t:.6e} max {:.4e} at {} | min {:.4e} at {}",
            hi.1,
            at(k, hi.0),
            lo.1,
            at(k, lo.0)
        );
    }
}
