//! `cargo xtask`: automation for ignis.
fn main() {
    eprintln!("xtask: no task implemented yet");
    std::process::exit(2);
}
