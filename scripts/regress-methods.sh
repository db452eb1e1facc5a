#!/bin/bash
# A regression bench of a refactoring: the same instances, seeds and methods with the binary
# before and after, one command at a time, alternating (docs/architecture.md).
#   scripts/regress-methods.sh OLD_BINARY NEW_BINARY OUT_FOLDER > results.txt
# One line per run: old|new instance method rc status stop_reason makespan seconds. Compare
# the pairs with scripts/regress-methods.sh --compare results.txt.
set -u
if [ "${1:-}" = "--compare" ]; then
  python3 - "$2" <<'PY'
import statistics as st, sys
pairs = {}
for line in open(sys.argv[1]):
    f = line.split()
    if f and f[0] in ("old", "new"):
        pairs.setdefault((f[1], f[2]), {})[f[0]] = (f[3], f[4], f[-2], float(f[-1]))
same = [k for k, v in pairs.items() if "old" in v and "new" in v and v["old"][:3] == v["new"][:3]]
for k, v in pairs.items():
    if k not in same:
        print("differs:", *k, v.get("old"), v.get("new"))
ratios = [v["new"][3] / v["old"][3] for v in pairs.values() if "old" in v and "new" in v]
print(f"{len(pairs)} pairs, {len(same)} with the same exit, status and makespan; "
      f"time new/old median {st.median(ratios):.3f}, range {min(ratios):.3f}-{max(ratios):.3f}")
PY
  exit 0
fi
OLD=$1; NEW=$2; OUT=$3
mkdir -p $OUT/inst
for s in 24000 24001 24002 24003 24004 24005; do
  [ -f $OUT/inst/s$s.json ] || $NEW generate --agents 10 --tasks 20 --seed $s --out $OUT/inst/s$s.json >/dev/null 2>&1
done
for s in 930000 930001; do
  [ -f $OUT/inst/b$s.json ] || $NEW generate --agents 20 --tasks 100 --seed $s --out $OUT/inst/b$s.json >/dev/null 2>&1
done
run() {  # tag bin inst method args...
  local tag=$1 bin=$2 inst=$3 name=$4; shift 4
  local f=$OUT/$tag-$(basename $inst .json)-$name.json
  local t0=$(date +%s.%N)
  $bin solve $inst "$@" --out $f --quiet >/dev/null 2>&1
  local rc=$?
  local t1=$(date +%s.%N)
  python3 - "$f" "$tag" "$(basename $inst .json)" "$name" "$rc" "$(awk "BEGIN{print $t1 - $t0}")" <<'PY'
import json,sys
f,tag,inst,name,rc,sec=sys.argv[1:]
try:
    d=json.load(open(f)); ms=d["makespan"]
    st=d.get("status","") or ("feasible" if d["validation"]["feasible"] else "infeasible"); stop=d.get("stop_reason","")
except Exception as e:
    ms=None; st="none"; stop=""
print(f"{tag} {inst} {name} rc={rc} {st} {stop or '-'} {ms if ms is None else round(ms,3)} {float(sec):.2f}")
PY
}
for inst in $OUT/inst/s*.json; do
  for pair in "edf:--method edf" "cedf:--method cedf" "bcrl:--method bcrl" "cedf64:--method cedf --policy-rollouts 64" \
              "milp:--method milp --warm-start cedf --time-limit 30" "repair:--method repair" \
              "lnsmilp:--method lns+milp --time-limit 30" "cutoff:--method lns+milp --hand-off cutoff --time-limit 30" \
              "auto:--time-limit 30"; do
    name=${pair%%:*}; args=${pair#*:}
    for tag in old new; do bin=$OLD; [ $tag = new ] && bin=$NEW; run $tag $bin $inst $name $args; done
  done
done
for inst in $OUT/inst/b*.json; do
  for pair in "cedf:--method cedf" "repair:--method repair --time-limit 20" "lns:--method lns --time-limit 10" "auto:--time-limit 10"; do
    name=${pair%%:*}; args=${pair#*:}
    for tag in old new; do bin=$OLD; [ $tag = new ] && bin=$NEW; run $tag $bin $inst $name $args; done
  done
done
