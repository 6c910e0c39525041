//! Computes the identity of the model code for the run cache: a SHA-256 over the sources
//! and manifests of the crates a run executes (laws, grid, pic, solver, driver) and the
//! lock file. Changes to xtask itself (reports, tables, plots) keep cached runs valid;
//! any change to the model code invalidates them.

use sha2::{Digest, Sha256};
use std::fs;
use std::path::{Path, PathBuf};

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            collect(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = vec![root.join("Cargo.lock"), root.join("Cargo.toml")];
    for krate in ["laws", "grid", "pic", "solver", "driver"] {
        let dir = root.join("crates").join(krate);
        files.push(dir.join("Cargo.toml"));
        let src = dir.join("src");
        println!("cargo:rerun-if-changed={}", src.display());
        collect(&src, &mut files);
    }
    files.sort();
    let mut h = Sha256::new();
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        let rel = f.strip_prefix(&root).unwrap_or(f);
        h.update(rel.to_string_lossy().as_bytes());
        h.update(fs::read(f).unwrap_or_default());
    }
    let id: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    println!("cargo:rustc-env=IGNIS_MODEL_ID={id}");
}
