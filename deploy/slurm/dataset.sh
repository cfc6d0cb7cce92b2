#!/usr/bin/env bash
# The increment network's training set on Slurm: an array job builds shard I
# of N (I = SLURM_ARRAY_TASK_ID), and a job that waits for the whole array
# merges them. Run from a directory on shared storage, with `cinet` on PATH:
#
#     bash deploy/slurm/dataset.sh [N] [-- DATASET-FLAGS...]
#
# N defaults to 16; the flags default to the paper's scale (`--paper --seed 0`)
# and must be the same in every shard. The merge is the one-process build
# byte for byte (crates/cinet-cli/tests/shards.rs).
set -euo pipefail
N=${1:-16}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
FLAGS=("$@")
[ ${#FLAGS[@]} -eq 0 ] && FLAGS=(--paper --seed 0)
mkdir -p shards logs
flags=$(printf ' %q' "${FLAGS[@]}")
array=$(sbatch --parsable --job-name=cinet-shards --array=0-$((N - 1)) \
  --cpus-per-task=2 --mem=2G --output=logs/shard-%a.log \
  --wrap="cinet dataset$flags --threads 2 --quiet --shard \${SLURM_ARRAY_TASK_ID}/$N \
--out shards/shard-\${SLURM_ARRAY_TASK_ID}.bin.tmp && \
mv shards/shard-\${SLURM_ARRAY_TASK_ID}.bin.tmp shards/shard-\${SLURM_ARRAY_TASK_ID}.bin")
sbatch --parsable --job-name=cinet-merge --dependency=afterok:"$array" --output=logs/merge.log \
  --wrap="cinet dataset --merge shards/shard-*.bin --out dataset.bin"
echo "submitted the array $array ($N shards) and its merge; the dataset goes to $(pwd)/dataset.bin"
