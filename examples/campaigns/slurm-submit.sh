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
script=slurm-submit.sh own="sbatch"
usage="usage: slurm-submit.sh --count N --seed S --shards K --out DIR [--sbatch OPTIONS] [-- campaign options]"
source "$here/campaign-options.sh" "$@"
mkdir -p "$out/slurm"
# The batch scripts run from Slurm's spool, not from here: they find
# run-shard.sh through ARMGUARD_CAMPAIGN_SCRIPTS.
export ARMGUARD_CAMPAIGN_SCRIPTS="$here"
# shellcheck disable=SC2086  # $sbatch is a list of sbatch options
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" --job-name=armguard-shards \
  --output="$out/slurm/shard-%a.out" $sbatch \
  "$here/slurm-shard.sbatch" "$out" "$shards" --count "$count" --seed "$seed" "${campaign_options[@]}")
array="${array%%;*}"  # --parsable prints "id" or "id;cluster"
# shellcheck disable=SC2086
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" --job-name=armguard-merge \
  --output="$out/slurm/merge.out" $sbatch "$here/slurm-merge.sbatch" "$out" "$shards")
echo "submitted: shards job array $array (tasks 0-$((shards - 1))), merge job ${merge%%;*}"
