#!/usr/bin/env bash
# Run a PIF map (experiments/pif_map.json by default) as a Slurm job array of SHARDS shards,
# then merge them. Build once beforehand: cargo build --release.
#
#   sbatch --array=1-8 --export=ALL,SHARDS=8 experiments/slurm/pif_map.sbatch     # the shards
#   sbatch --dependency=afterok:<array job id> --export=ALL,MERGE=1,SHARDS=8 \
#          experiments/slurm/pif_map.sbatch                                     # the merge
#   sbatch --array=3 --export=ALL,SHARDS=8 experiments/slurm/pif_map.sbatch     # re-run task 3
#
# Shard K of N is `rheo map --shard K/N --resume` into $OUT/shard_K_of_N: a re-run task keeps
# the points it finished before. N is SHARDS; it may be left out only when the array is the
# whole range 1-N (or 0-(N-1)), where it is the array's task count. Task ids count from 1; a
# 0-based array (--array=0-7) is recognised by its first id, and a single re-run task of one
# needs SHARD_BASE=0 (e.g. --array=3 --export=ALL,SHARDS=8,SHARD_BASE=0 re-runs shard 4).
# Sparse arrays (--array=1,3) work with SHARDS set.
#
# MAP, OUT and RHEO are relative to the directory sbatch was called from ($SLURM_SUBMIT_DIR);
# the experiment files the map names are relative to the map file's own folder. Logs go to
# $OUT/logs/ (shard_K_of_N.out, merge-<job id>.out), not to the submit directory.
#SBATCH --job-name=rheo-pif-map
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=/dev/null
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
MAP=${MAP:-experiments/pif_map.json}
OUT=${OUT:-reports/pif_map}
RHEO=${RHEO:-target/release/rheo}
mkdir -p "$OUT/logs"
fail() { echo "pif_map.sbatch: $*" >&2; exit 2; }

if [[ "${MERGE:-0}" == 1 ]]; then
  N=${SHARDS:?set SHARDS to the number of shards}
  exec >>"$OUT/logs/merge-${SLURM_JOB_ID:-local}.out" 2>&1
  shards=()
  for k in $(seq 1 "$N"); do shards+=("$OUT/shard_${k}_of_${N}"); done
  exec "$RHEO" merge --out "$OUT" "${shards[@]}"
fi

ID=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=1-N --export=ALL,SHARDS=N}
MIN=${SLURM_ARRAY_TASK_MIN:-$ID}
MAX=${SLURM_ARRAY_TASK_MAX:-$ID}
COUNT=${SLURM_ARRAY_TASK_COUNT:-1}
BASE=${SHARD_BASE:-$([[ "$MIN" == 0 ]] && echo 0 || echo 1)}
if [[ -n "${SHARDS:-}" ]]; then
  N=$SHARDS
elif [[ "$COUNT" -gt 1 && "$MIN" == "$BASE" && $((MAX - MIN + 1)) == "$COUNT" ]]; then
  N=$COUNT   # the whole range: its size is the number of shards
else
  fail "array $MIN-$MAX ($COUNT tasks) is not the whole range of shards: set SHARDS"
fi
K=$((ID - BASE + 1))
((K >= 1 && K <= N)) || fail "task $ID is shard $K, outside 1..$N (SHARDS=$N, SHARD_BASE=$BASE)"
exec >>"$OUT/logs/shard_${K}_of_${N}.out" 2>&1
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "$RHEO" map "$MAP" --shard "$K/$N" --resume --quiet --out "$OUT/shard_${K}_of_${N}"
