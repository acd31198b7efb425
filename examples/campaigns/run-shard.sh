#!/usr/bin/env bash
# Runs shard I of K of an armguard campaign into SHARDS/I, as a job of a
# scheduler (GNU parallel, Slurm): it can be run again after any end.
#   run-shard.sh SHARDS I K --count N --seed S [other 'armguard campaign' options]
# - a shard already finished is left as it is (a rerun of the job array or
#   of GNU parallel's --resume-failed costs nothing);
# - an interrupted shard (SIGINT, SIGTERM: a Slurm preemption or time
#   limit) is continued with --resume, keeping its finished runs;
# - exit 0 also when the shard found unsafe runs (armguard's exit 1): the
#   job did its work, and the merge reports them; any other failure (2 bad
#   input, 3 a run failed, 4 interrupted) is the job's failure, so that the
#   scheduler retries it or the merge does not run.
# ARMGUARD names the armguard program (default: armguard on PATH). The
# shard runs on ARMGUARD_SHARD_THREADS threads (default 1: a scheduler
# runs one job per core) unless the options give --threads.
set -uo pipefail
if [ $# -lt 3 ]; then
  echo "usage: run-shard.sh SHARDS I K --count N --seed S [campaign options]" >&2
  exit 2
fi
shards="$1" index="$2" of="$3"
shift 3
armguard="${ARMGUARD:-armguard}"
out="$shards/$index"
resume=()
if [ -f "$out/campaign.json" ]; then
  if grep -q '"interrupted": false' "$out/campaign.json"; then
    echo "shard $index/$of: finished before, in $out"
    exit 0
  fi
  resume=(--resume)
fi
threads=(--threads "${ARMGUARD_SHARD_THREADS:-1}")
for option in "$@"; do
  case "$option" in --threads | --threads=* | -j*) threads=() ;; esac
done
mkdir -p "$shards"
"$armguard" campaign --shard "$index/$of" --out "$out" "${threads[@]}" "${resume[@]}" "$@"
status=$?
[ "$status" -eq 1 ] && status=0
exit "$status"
