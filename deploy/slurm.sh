#!/bin/bash
# A sweep as a Slurm job array: each array task runs one shard, SLURM_ARRAY_TASK_ID of SHARDS,
# then a dependent job merges them.
#
#     sbatch --array=0-15 deploy/slurm.sh studies/bound.toml out/bound 16
#     sbatch --dependency=afterok:<array job id> --wrap "taskilc sweep merge out/bound"
#
# Rerun one task after a failure or a cancel, alone, with the same SHARDS:
#
#     sbatch --array=2 deploy/slurm.sh studies/bound.toml out/bound 16
#
# SHARDS (the number of shards, passed as taskilc's --shard-count) is what the shards are of,
# not the size of the array that happens to run. Without it taskilc takes the count the shard
# files already in OUT_DIR record, else SLURM_ARRAY_TASK_COUNT; a count that contradicts
# OUT_DIR's files is refused (exit code 2, one line naming both).
#
# Each task asks for one CPU, which any node has, and runs the sweep's cases on as many threads
# as Slurm gives it (--jobs follows SLURM_CPUS_PER_TASK). For more cores per task, say so when
# submitting, e.g. `sbatch --cpus-per-task=8 --array=0-15 deploy/slurm.sh ...`, or add a line
# `#SBATCH --cpus-per-task=8` below (no more than a node has, or the job pends forever).
#
# The output folder must be on a file system every node sees; a task that is requeued or rerun
# resumes where it stopped (finished cases are kept in shard-K-of-N.jsonl, never run twice).
#SBATCH --job-name=taskilc-sweep
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
usage="usage: sbatch --array=0-N deploy/slurm.sh SWEEP.toml OUT_DIR [SHARDS]"
sweep="${1:?$usage}"
out="${2:?$usage}"
shards="${3:-}"
count=()
if [ -n "$shards" ]; then
    count=(--shard-count "$shards")
fi
exec taskilc sweep "$sweep" --out "$out" "${count[@]}" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet
