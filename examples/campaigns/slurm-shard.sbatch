#!/usr/bin/env bash
# One task of slurm-submit.sh's job array: shard $SLURM_ARRAY_TASK_ID of K.
#   sbatch --array=0-K-1 slurm-shard.sbatch DIR K --count N --seed S [campaign options]
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --requeue
set -euo pipefail
if [ $# -lt 2 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "slurm-shard.sbatch: run as a task of a job array: sbatch --array=0-K-1 slurm-shard.sbatch DIR K --count N --seed S" >&2
  exit 2
fi
out="$1" shards="$2"
shift 2
scripts="${ARMGUARD_CAMPAIGN_SCRIPTS:?set by slurm-submit.sh: the folder of run-shard.sh}"
# One shard per task, on the task's CPUs.
export ARMGUARD_SHARD_THREADS="${SLURM_CPUS_PER_TASK:-1}"
exec "$scripts/run-shard.sh" "$out/shards" "$SLURM_ARRAY_TASK_ID" "$shards" "$@"
