#!/bin/bash
# A sweep as a Slurm job array: each array task runs one shard (taskilc reads
# SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT), then a dependent job merges them.
#
#     sbatch --array=0-15 deploy/slurm.sh studies/bound.toml out/bound
#     sbatch --dependency=afterok:<array job id> --wrap "taskilc sweep merge out/bound"
#
# The output folder must be on a file system every node sees; a task that is requeued resumes
# where it stopped (finished cases are kept in shard-K-of-N.jsonl).
#SBATCH --job-name=taskilc-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
sweep="${1:?usage: sbatch --array=0-N deploy/slurm.sh SWEEP.toml OUT_DIR}"
out="${2:?usage: sbatch --array=0-N deploy/slurm.sh SWEEP.toml OUT_DIR}"
exec taskilc sweep "$sweep" --out "$out" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet
