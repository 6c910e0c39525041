//! Prints cell fields of a run's `fields.nc` against time, for chosen cells: what the
//! laws saw in the discrete state of a cell (docs/validation.md quotes such traces).
//!
//! `cargo run --release -p ignis --example probe_cells -- DIR VAR[,VAR...] I,J [I,J ...]`
//! e.g. `... -- runs/plate velocity_gas_x,exchange_slip 10,0 10,1`: one line per record,
//! the time then each variable at each cell.

use netcdf3::FileReader;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: probe_cells DIR VAR[,VAR...] I,J [I,J ...]");
        std::process::exit(2);
    }
    let path = std::path::Path::new(&args[0]).join("fields.nc");
    let vars: Vec<&str> = args[1].split(',').collect();
    let cells: Vec<(usize, usize)> = args[2..]
        .iter()
        .map(|a| {
            let (i, j) = a.split_once(',').expect("cell as I,J");
            (i.parse().expect("I"), j.parse().expect("J"))
        })
        .collect();
    let mut r = FileReader::open(&path).unwrap_or_else(|e| {
        eprintln!("{}: {e:?}", path.display());
        std::process::exit(2)
    });
    let times = r.read_var_f64("time").expect("time");
    let nx = r.read_var_f64("x").expect("x").len();
    let ny = r.read_var_f64("y").expect("y").len();
    let data: Vec<Vec<f64>> = vars
        .iter()
        .map(|v| r.read_var_f64(v).unwrap_or_else(|e| panic!("{v}: {e:?}")))
        .collect();
    print!("{:>12}", "time_s");
    for v in &vars {
        for (i, j) in &cells {
            print!(" {:>16}", format!("{v}({i},{j})"));
        }
    }
    println!();
    for (k, t) in times.iter().enumerate() {
        print!("{t:>12.4e}");
        for d in &data {
            for &(i, j) in &cells {
                print!(" {:>16.6e}", d[k * nx * ny + j * nx + i]);
            }
        }
        println!();
    }
}
