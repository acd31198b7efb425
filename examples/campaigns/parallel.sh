#!/usr/bin/env bash
# An armguard campaign in K shards run by GNU parallel, on this machine or
# across hosts, then merged (docs/campaigns.md).
#   parallel.sh --count N --seed S --shards K --out DIR [--jobs J]
#               [--sshlogin LOGINS] [-- other 'armguard campaign' options]
# Writes DIR/shards/<I> (one campaign folder per shard), DIR/parallel.log
# (GNU parallel's job log) and DIR/merged (what 'armguard campaign' of the
# whole writes). Run it again with the same arguments after an
# interruption: every shard's job runs again, and run-shard.sh keeps the
# finished shards and resumes the interrupted ones.
# --jobs J: shards at once per host (default: its cores; each shard runs on
# one thread unless the options after -- give --threads). --sshlogin:
# GNU parallel's list of hosts ("4/host1,4/host2,:" for 4 jobs on each
# and this machine); DIR and this folder must then be on a file system
# every host mounts at the same path, and armguard on every host's PATH (or
# ARMGUARD, passed on with --env, the same path on each).
# Exit: the merge's (0 all safe, 1 any unsafe, 3 a run failed), 2 for bad
# usage, 5 when shards failed to finish (their jobs are in the log).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
script=parallel.sh own="jobs sshlogin"
usage="usage: parallel.sh --count N --seed S --shards K --out DIR [--jobs J] [--sshlogin LOGINS] [-- campaign options]"
source "$here/campaign-options.sh" "$@"
command -v parallel > /dev/null || { echo "parallel.sh: GNU parallel is not installed (Debian: apt-get install parallel)" >&2; exit 2; }
options=(--joblog "$out/parallel.log" --halt never --line-buffer --tag)
[ -n "$jobs" ] && options+=(--jobs "$jobs")
[ -n "$sshlogin" ] && options+=(--sshlogin "$sshlogin" --env ARMGUARD)
# One job per shard.
if ! seq 0 $((shards - 1)) | parallel "${options[@]}" \
    "$here/run-shard.sh" "$out/shards" {} "$shards" --count "$count" --seed "$seed" "${campaign_options[@]}"; then
  echo "parallel.sh: some shards did not finish (see $out/parallel.log); run the same command again to continue them" >&2
  exit 5
fi
dirs=()
for ((i = 0; i < shards; ++i)); do dirs+=("$out/shards/$i"); done
exec "${ARMGUARD:-armguard}" campaign merge "${dirs[@]}" --out "$out/merged"
