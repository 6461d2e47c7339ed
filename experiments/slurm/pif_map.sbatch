#!/usr/bin/env bash
# Run experiments/pif_map.json as a Slurm job array of N shards, then merge them.
#
#   sbatch --array=1-8 experiments/slurm/pif_map.sbatch            # the shards
#   sbatch --dependency=afterok:<array job id> --export=ALL,MERGE=1,SHARDS=8 \
#          experiments/slurm/pif_map.sbatch                         # the merge, once they finish
#
# Each array task runs `rheo map --shard K/N` into reports/pif_map/shard_K_of_N (rerun a failed
# task as is: --resume keeps its finished points); the merge job combines every shard folder
# into reports/pif_map with `rheo merge`. Build once beforehand: cargo build --release.
#SBATCH --job-name=rheo-pif-map
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=rheo-pif-map-%A_%a.out
set -euo pipefail
MAP=${MAP:-experiments/pif_map.json}
OUT=${OUT:-reports/pif_map}
RHEO=${RHEO:-target/release/rheo}
if [[ "${MERGE:-0}" == 1 ]]; then
  N=${SHARDS:?set SHARDS to the array size}
  shards=()
  for k in $(seq 1 "$N"); do shards+=("$OUT/shard_${k}_of_${N}"); done
  exec "$RHEO" merge --out "$OUT" "${shards[@]}"
fi
K=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=1-N}
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array: sbatch --array=1-N}
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "$RHEO" map "$MAP" --shard "$K/$N" --resume --out "$OUT/shard_${K}_of_${N}"
