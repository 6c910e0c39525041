//! The shell commands of README.md and docs/cases.md, run as written: every ```sh block is
//! extracted and run by `bash -e` in a scratch folder holding a link to `cases/`, with a
//! stub `cargo` first on PATH that runs the binaries this test suite built —
//! `cargo run --release -p ignis -- ARGS` runs `ignis ARGS`, `cargo xtask ARGS` runs
//! `xtask ARGS` — so no cargo build happens inside the test. Two substitutions, both for the
//! fresh-machine block only: its `cargo test --workspace` is this test suite itself (the stub
//! skips it), and its critical-temperature study of the paper's case (about 4 minutes) runs
//! on the quick case `cases/hotspot-coarse.ron` to ±20 K from [1100, 1400] K. Each command
//! must exit 0 and what it says it writes must be there.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const XTASK: &str = env!("CARGO_BIN_EXE_xtask");

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The `ignis` binary of this build (target/<profile>/ignis), built if it is not there.
/// `cargo test --workspace` (the README's and CI's test command) builds it with this suite;
/// under `cargo test -p xtask` alone an `ignis` binary left from an earlier build would be
/// used as it is, so run `cargo build -p ignis` first there.
fn ignis_binary() -> PathBuf {
    let dir = Path::new(XTASK).parent().unwrap().to_path_buf();
    let exe = dir.join(format!("ignis{}", std::env::consts::EXE_SUFFIX));
    if !exe.is_file() {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
        let profile = if dir.ends_with("release") {
            vec!["--release"]
        } else {
            vec![]
        };
        let st = Command::new(cargo)
            .args(["build", "-p", "ignis", "--bin", "ignis"])
            .args(profile)
            .current_dir(root())
            .status()
            .unwrap();
        assert!(st.success(), "building ignis failed");
    }
    exe
}

/// The ```sh blocks of a Markdown file, in order.
fn sh_blocks(path: &Path) -> Vec<String> {
    let text = fs::read_to_string(path).unwrap();
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```sh") => current = Some(String::new()),
            (Some(_), l) if l.starts_with("```") => blocks.push(current.take().unwrap()),
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            _ => {}
        }
    }
    assert!(
        current.is_none(),
        "{}: unterminated code block",
        path.display()
    );
    blocks
}

const CARGO_STUB: &str = r#"#!/bin/bash
# Stub cargo for the README test: runs the binaries the test suite built.
set -euo pipefail
if [ "$1" = "run" ] && [ "$2" = "--release" ] && [ "$3" = "-p" ] && [ "$4" = "ignis" ] && [ "$5" = "--" ]; then
    shift 5
    exec "$IGNIS_BIN" "$@"
elif [ "$1" = "xtask" ]; then
    shift
    exec "$XTASK_BIN" "$@"
elif [ "$1" = "test" ] && [ "$2" = "--workspace" ] && [ "$#" = 2 ]; then
    echo "(cargo test --workspace: the suite this test is part of; not run again)"
    exit 0
fi
echo "stub cargo: no rule for: cargo $*" >&2
exit 97
"#;

fn run_block(work: &Path, bin: &Path, name: &str, block: &str) {
    let script = work.join(format!("{name}.sh"));
    fs::write(&script, format!("set -euo pipefail\nset -x\n{block}")).unwrap();
    let o = Command::new("bash")
        .arg(&script)
        .current_dir(work)
        .env(
            "PATH",
            format!("{}:{}", bin.display(), std::env::var("PATH").unwrap()),
        )
        .env("IGNIS_BIN", ignis_binary())
        .env("XTASK_BIN", XTASK)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name} failed ({:?}):\n{block}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn readme_and_case_reference_commands_run_as_written() {
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join("work");
    let bin = tmp.path().join("bin");
    fs::create_dir_all(&work).unwrap();
    fs::create_dir_all(&bin).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(root().join("cases"), work.join("cases")).unwrap();
    crate::write_exe(&bin.join("cargo"), CARGO_STUB);

    let readme = sh_blocks(&root().join("README.md"));
    assert!(
        readme.len() >= 2,
        "README.md has {} sh blocks",
        readme.len()
    );
    // The fresh-machine block: exactly the two set-up commands.
    let fresh: Vec<&str> = readme[0].lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(fresh.len(), 2, "the fresh-machine block: {fresh:?}");
    assert!(fresh[0].starts_with("cargo xtask critical-temp cases/hotspot-2pct.ron"));
    assert_eq!(fresh[1].trim(), "cargo test --workspace");
    let quick = readme[0].replace(
        "cases/hotspot-2pct.ron",
        "cases/hotspot-coarse.ron --lo 1100 --hi 1400 --tol 20",
    );
    run_block(&work, &bin, "readme-0", &quick);
    assert!(work.join("runs/hotspot-2pct-tc/summary.json").is_file());
    assert!(work.join("runs/hotspot-2pct-tc/history.png").is_file());
    for (k, block) in readme.iter().enumerate().skip(1) {
        run_block(&work, &bin, &format!("readme-{k}"), block);
    }
    // What the "Using it" block says it leaves.
    for f in [
        "runs/hotspot-coarse/fields.nc",
        "runs/hotspot-coarse/particles.nc",
        "runs/hotspot-coarse/history.png",
        "runs/coarse-1000/summary.json",
        "runs/compare.png",
    ] {
        assert!(work.join(f).is_file(), "{f} missing");
    }

    let cases = sh_blocks(&root().join("docs/cases.md"));
    assert!(!cases.is_empty(), "docs/cases.md has no sh block");
    for (k, block) in cases.iter().enumerate() {
        run_block(&work, &bin, &format!("cases-{k}"), block);
    }
}
