#!/usr/bin/env bash
# The search ablation where the full MILP finds nothing (20 x 100 and up): each variant is
# `headstart solve --method lns` for --time-limit seconds on every instance and LNS seed, and
# the variants of one (instance, seed) run back to back on one worker, their order rotated
# from job to job, so that all of them share the machine's conditions. Resumable: a finished
# run (its .json) is not run again. Analyse with scripts/lns-integral.py.
#
#   scripts/lns-ablation.sh [-b HEADSTART] [-t SECONDS] [-s "SEEDS"] [-j WORKERS] \
#       INSTANCE_DIR OUT_DIR VARIANT...
#
# VARIANT is NAME or NAME=EXTRA, EXTRA the solve options of that variant beside
# `--method lns --time-limit T --lns-seed S`; the built-in names:
#   cedf    --warm-start cedf                        (non-learned start, plain LNS)
#   csoft   --warm-start cedf --lns-guidance bcrl --prediction softmax
#   bplain  --warm-start bcrl                        (learned start, plain LNS)
#   soft    --warm-start bcrl --lns-guidance bcrl --prediction softmax
#   roll16  --warm-start bcrl --lns-guidance bcrl    (16 sampled rollouts' prediction)
#   auto    --method auto                            (solve's default, in place of lns)
# Which model "bcrl" is: $HEADSTART_MODELS (a folder with bcrl.pt), else the shipped one.
# Each run writes OUT_DIR/VARIANT/SEED-INSTANCE.json and .log (the log has the incumbents); a
# run that ends without a schedule (non-zero exit) writes SEED-INSTANCE.failed (its exit code)
# in place of the .json, and counts as finished.
set -euo pipefail

bin=headstart
limit=60
seeds="1 2"
workers=2
while getopts "b:t:s:j:" opt; do
  case $opt in
    b) bin=$OPTARG ;;
    t) limit=$OPTARG ;;
    s) seeds=$OPTARG ;;
    j) workers=$OPTARG ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))
if [ $# -lt 3 ]; then
  sed -n '2,21p' "$0" >&2
  exit 2
fi
instances=$1
out=$2
shift 2
names=()
extras=()
for v in "$@"; do
  name=${v%%=*}
  if [[ $v == *=* ]]; then
    extra=${v#*=}
  else
    case $name in
      cedf) extra="--warm-start cedf" ;;
      csoft) extra="--warm-start cedf --lns-guidance bcrl --prediction softmax" ;;
      bplain) extra="--warm-start bcrl" ;;
      soft) extra="--warm-start bcrl --lns-guidance bcrl --prediction softmax" ;;
      roll16) extra="--warm-start bcrl --lns-guidance bcrl" ;;
      auto) extra="--method auto" ;;  # solve's default: its own start and plan
      *) echo "lns-ablation: unknown variant \"$name\" (give NAME=OPTIONS)" >&2; exit 2 ;;
    esac
  fi
  names+=("$name")
  extras+=("$extra")
done
files=("$instances"/*.json)
if [ ! -e "${files[0]}" ]; then
  echo "lns-ablation: $instances: no instance files (*.json)" >&2
  exit 2
fi
command -v "$bin" > /dev/null || { echo "lns-ablation: $bin: not found" >&2; exit 2; }

worker() {
  local w=$1 j=0 n=${#names[@]}
  for s in $seeds; do
    for f in "${files[@]}"; do
      j=$((j + 1))
      [ $((j % workers)) -eq "$w" ] || continue
      local base
      base=$(basename "$f" .json)
      for ((r = 0; r < n; r++)); do
        local k=$(((r + j) % n))
        local dir="$out/${names[$k]}"
        mkdir -p "$dir"
        [ -f "$dir/$s-$base.json" ] || [ -f "$dir/$s-$base.failed" ] && continue
        # shellcheck disable=SC2086
        local method="--method lns"
        [[ " ${extras[$k]} " == *" --method "* ]] && method=""
        # shellcheck disable=SC2086
        "$bin" solve "$f" $method ${extras[$k]} --time-limit "$limit" --lns-seed "$s" \
          --out "$dir/$s-$base.json" > "$dir/$s-$base.log" 2>&1 || {
          echo $? > "$dir/$s-$base.failed"
          echo "lns-ablation: ${names[$k]} on $base seed $s failed (see $dir/$s-$base.log)" >&2
        }
      done
    done
  done
}

for ((w = 0; w < workers; w++)); do worker "$w" & done
wait
