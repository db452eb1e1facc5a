#!/bin/sh
# The floors of docs/architecture.md: a header or source file of a module may include headers
# of its own module and of modules earlier in this list, never later ones. Exit 1 naming each
# breach. One known breach is allowed, named below with its reason, so that a new one fails
# `make test`.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
order="core world schedule motion gen heuristics io render milp workers search learn methods bench cli python"
rank() {
  i=0
  for m in $order; do
    [ "$m" = "$1" ] && { echo $i; return; }
    i=$((i + 1))
  done
  echo "check-layers: module $1 is not in the list of floors" >&2
  exit 2
}
status=0
# learn/expert.cpp makes the expert's samples by running methods (training data, above the
# methods it trains for): it moves to a training floor above methods with train.cpp (issue 43).
allowed="src/learn/expert.cpp:methods"
for file in "$root"/include/headstart/*/*.hpp "$root"/src/*/*.hpp "$root"/src/*/*.cpp; do
  module=$(basename "$(dirname "$file")")
  mine=$(rank "$module")
  for used in $(sed -n 's@^#include "headstart/\([a-z_]*\)/.*@\1@p' "$file" | sort -u); do
    if [ "$(rank "$used")" -gt "$mine" ]; then
      case " $allowed " in *" ${file#"$root"/}:$used "*) continue ;; esac
      echo "check-layers: ${file#"$root"/} ($module) includes headstart/$used/ (a higher floor)"
      status=1
    fi
  done
done
[ $status -eq 0 ] && echo "check-layers: every header and source includes only its floor and those below (one named exception)"
exit $status
