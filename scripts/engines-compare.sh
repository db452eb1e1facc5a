#!/bin/sh
# The engines side by side on generated sites, one job at a time (docs/milp.md, "Native HiGHS
# and CP-SAT measured"): for each instance, cold CBC, cold HiGHS and cold CP-SAT (the full
# model, --method milp) with one thread or worker each, CP-SAT with two workers, and auto; the
# wall time of each command, its status, makespan and proven bound, and whether the validator
# accepts the schedule, one TSV line per run.
#   scripts/engines-compare.sh HEADSTART OUT AGENTS TASKS FIRST_SEED COUNT LIMIT [GENERATE_FLAGS...]
# e.g. scripts/engines-compare.sh build/headstart out/eng 10 20 24100 10 60
#      scripts/engines-compare.sh build/headstart out/tight 20 100 31 3 30 --deadline-slack 0.05 \
#        --release-slack 0.05 --precedence-density 0.4 --skill-probability 0.5
set -eu
[ $# -ge 7 ] || { sed -n '2,11p' "$0" >&2; exit 2; }
bin=$1 out=$2 agents=$3 tasks=$4 first=$5 count=$6 limit=$7
shift 7
mkdir -p "$out"
table="$out/runs.tsv"
[ -f "$table" ] || printf 'instance\trun\twall_s\tstatus\tstop_reason\tmakespan\tbound\tvalid\n' >"$table"
i=0
while [ $i -lt "$count" ]; do
  seed=$((first + i))
  inst="$out/i$seed.json"
  [ -f "$inst" ] || "$bin" generate --agents "$agents" --tasks "$tasks" --seed "$seed" "$@" --out "$inst" >/dev/null 2>&1
  for run in cbc highs cpsat cpsat2 auto; do
    case $run in
      cbc | highs | cpsat) args="--method milp --solver $run" ;;
      cpsat2) args="--method milp --solver cpsat --threads 2" ;;
      auto) args="--method auto" ;;
    esac
    sched="$out/s$seed-$run.json"
    rm -f "$sched"
    t0=$(date +%s.%N)
    # shellcheck disable=SC2086
    "$bin" solve "$inst" $args --time-limit "$limit" --out "$sched" >"$out/s$seed-$run.log" 2>&1 || true
    t1=$(date +%s.%N)
    python3 - "$inst" "$sched" "$run" "$t0" "$t1" "$seed" >>"$table" <<'EOF'
import json, os, subprocess, sys
inst, sched, run, t0, t1, seed = sys.argv[1:]
wall = float(t1) - float(t0)
if not os.path.exists(sched):
    print(f"{seed}\t{run}\t{wall:.2f}\tno-file\t-\t-\t-\tno")
    sys.exit(0)
d = json.load(open(sched))
solve = d.get("solve") or {}
bound = solve.get("bound")
valid = d.get("validation", {}).get("feasible")
mk = d.get("makespan")
print(f"{seed}\t{run}\t{wall:.2f}\t{d.get('status')}\t{d.get('stop_reason')}\t"
      f"{mk if mk is None else round(mk, 3)}\t{bound if bound is None else round(bound, 3)}\t"
      f"{'yes' if valid else 'no'}")
EOF
  done
  i=$((i + 1))
done
cat "$table"
