#!/bin/bash
# A sweep as a Slurm job array: 16 tasks, each running its shard of the cases (skinbot reads
# SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT and SLURM_ARRAY_TASK_MIN), 2 cores each.
# Submit from the repository after `cargo build --release`; merge when all have finished:
#   sbatch examples/slurm/sweep.sbatch
#   target/release/skinbot sweep-merge sweep-out
#SBATCH --job-name=skinbot-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
set -euo pipefail
target/release/skinbot sweep sweeps/mass-friction-mc.toml -o sweep-out --jobs "${SLURM_CPUS_PER_TASK:-2}"
