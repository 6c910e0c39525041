//! One test binary (its tests run in parallel) for the commands users type: the README's and
//! docs/cases.md's shell blocks, and the Slurm sweep with stub `sbatch`/`srun`.

mod readme_commands;
mod slurm_sweep;
