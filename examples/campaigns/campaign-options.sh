# Sourced by parallel.sh and slurm-submit.sh, with their arguments:
#   source campaign-options.sh "$@"
# Reads --count N, --seed S, --shards K, --out DIR and the script's own
# options (the words in $own, each taking one value, into the variable of
# that name: "--jobs 4" sets $jobs) up to "--"; the arguments after "--"
# (options of 'armguard campaign') go to the array campaign_options.
# Exits 2 with $usage on anything else or on a missing one; makes
# DIR/shards and sets out to DIR's absolute path.
# In: script (the caller's name), usage, own.
count="" seed="" shards="" out=""
for name in $own; do printf -v "$name" '%s' ""; done
campaign_options=()
while [ $# -gt 0 ]; do
  option="${1#--}"
  case "$1" in
    --) shift; campaign_options=("$@"); break ;;
    --count | --seed | --shards | --out) ;;
    *) [[ "$1" == --* && " $own " == *" $option "* ]] || {
         echo "$script: unknown option '$1'; $usage" >&2
         exit 2
       } ;;
  esac
  [ $# -ge 2 ] || { echo "$script: $1 needs a value; $usage" >&2; exit 2; }
  printf -v "$option" '%s' "$2"
  shift 2
done
if [ -z "$count" ] || [ -z "$seed" ] || [ -z "$out" ] || ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "$script: --count, --seed, --out and --shards K (an integer >= 1) are required; $usage" >&2
  exit 2
fi
mkdir -p "$out/shards"
out="$(cd "$out" && pwd)"
