#!/usr/bin/env bash
# An armguard campaign in K shards as a Slurm job array, and a merge job
# that runs when every shard has finished (docs/campaigns.md).
#   slurm-submit.sh --count N --seed S --shards K --out DIR
#                   [--sbatch "extra sbatch options"] [-- other 'armguard campaign' options]
# Array task I runs shard I/K into DIR/shards/I (slurm-shard.sbatch); the
# merge job (slurm-merge.sbatch, --dependency=afterok on the array) writes
# DIR/merged. DIR and this folder must be on a file system the nodes share.
# A task that was preempted or hit its time limit resumes when requeued or
# resubmitted (run-shard.sh). Prints the two job ids.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage="usage: slurm-submit.sh --count N --seed S --shards K --out DIR [--sbatch OPTIONS] [-- campaign options]"
count="" seed="" shards="" out="" extra=""
while [ $# -gt 0 ]; do
  case "$1" in
    --count) count="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --shards) shards="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --sbatch) extra="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "slurm-submit.sh: unknown option '$1'; $usage" >&2; exit 2 ;;
  esac
done
if [ -z "$count" ] || [ -z "$seed" ] || [ -z "$out" ] || ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "slurm-submit.sh: --count, --seed, --out and --shards K (an integer >= 1) are required; $usage" >&2
  exit 2
fi
mkdir -p "$out/shards" "$out/slurm"
out="$(cd "$out" && pwd)"
# The batch scripts run from Slurm's spool, not from here: they find
# run-shard.sh through ARMGUARD_CAMPAIGN_SCRIPTS.
export ARMGUARD_CAMPAIGN_SCRIPTS="$here"
# shellcheck disable=SC2086  # $extra is a list of sbatch options
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" --job-name=armguard-shards \
  --output="$out/slurm/shard-%a.out" $extra \
  "$here/slurm-shard.sbatch" "$out" "$shards" --count "$count" --seed "$seed" "$@")
array="${array%%;*}"  # --parsable prints "id" or "id;cluster"
# shellcheck disable=SC2086
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" --job-name=armguard-merge \
  --output="$out/slurm/merge.out" $extra "$here/slurm-merge.sbatch" "$out" "$shards")
echo "submitted: shards job array $array (tasks 0-$((shards - 1))), merge job ${merge%%;*}"
