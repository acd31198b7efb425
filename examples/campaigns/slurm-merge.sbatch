#!/usr/bin/env bash
# slurm-submit.sh's merge job, after every shard of the array finished:
#   sbatch --dependency=afterok:ARRAY slurm-merge.sbatch DIR K
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "slurm-merge.sbatch: usage: sbatch slurm-merge.sbatch DIR K" >&2
  exit 2
fi
out="$1" shards="$2"
dirs=()
for ((i = 0; i < shards; ++i)); do dirs+=("$out/shards/$i"); done
exec "${ARMGUARD:-armguard}" campaign merge "${dirs[@]}" --out "$out/merged"
