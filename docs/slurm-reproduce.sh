#!/bin/bash
# Example Slurm job array for `cargo xtask reproduce` (see docs/reproduce.md).
# Submit: sbatch docs/slurm-reproduce.sh
# Then, after the array finished: target/release/xtask reproduce --merge shards/*
#SBATCH --job-name=somersault-shard
#SBATCH --array=1-16
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
set -euo pipefail
cargo build --release -p xtask
RAYON_NUM_THREADS=$SLURM_CPUS_PER_TASK \
  target/release/xtask reproduce --quiet --shard "${SLURM_ARRAY_TASK_ID}/16" --out "shards/${SLURM_ARRAY_TASK_ID}"
