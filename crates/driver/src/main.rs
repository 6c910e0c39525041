//! `ignis` command-line entry point.
fn main() {
    eprintln!("ignis: no subcommand implemented yet");
    std::process::exit(2);
}
