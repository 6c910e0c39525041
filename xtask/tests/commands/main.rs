//! One test binary (its tests run in parallel) for the commands users type: the README's and
//! docs/cases.md's shell blocks, and the Slurm sweep with stub `sbatch`/`srun`.

mod readme_commands;
mod slurm_sweep;

/// Writes an executable script.
fn write_exe(path: &std::path::Path, text: &str) {
    std::fs::write(path, text).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}
