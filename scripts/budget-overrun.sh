#!/usr/bin/env bash
# The budget's table (docs/benchmarks.md, "The budget"): every METHOD on every INSTANCE with
# --time-limit LIMIT, one at a time; prints limit, method, instance, wall seconds (the whole
# command, process start included), the limit plus its grace, exit status, stop reason, the
# stage that found the schedule and the validator's verdict, tab-separated.
#   scripts/budget-overrun.sh LIMIT "METHOD ..." INSTANCE.json ...
set -euo pipefail
limit=$1; methods=$2; shift 2
hs=${HEADSTART:-build/headstart}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
grace=$(python3 -c "print(round(1 + 0.02 * $limit, 2))")
printf 'limit\tmethod\tinstance\twall_s\tlimit+grace\texit\tstop_reason\tbest_stage\tfeasible\n'
for inst in "$@"; do
  for m in $methods; do
    s=$(date +%s.%N)
    set +e
    "$hs" solve "$inst" --method "$m" --time-limit "$limit" --quiet --out "$out/s.json" > /dev/null 2>&1
    rc=$?
    set -e
    e=$(date +%s.%N)
    wall=$(python3 -c "print(round($e - $s, 2))")
    stop=-; stage=-; feasible=-
    if [ -f "$out/s.json" ]; then
      stop=$(python3 -c "import json;d=json.load(open('$out/s.json'));print(d.get('stop_reason','-'))")
      stage=$(python3 -c "import json;d=json.load(open('$out/s.json'));print(d.get('best_stage','-') or '-')")
      if "$hs" validate "$inst" "$out/s.json" > /dev/null 2>&1; then feasible=yes; else feasible=no; fi
      rm -f "$out/s.json"
    fi
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$limit" "$m" "$(basename "$inst")" "$wall" \
      "$(python3 -c "print($limit + $grace)")" "$rc" "$stop" "$stage" "$feasible"
  done
done
