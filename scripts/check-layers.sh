#!/bin/sh
# The floors of docs/architecture.md: a header of a module may include headers of its own
# module and of modules earlier in this list, never later ones. Exit 1 naming each breach.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
order="core schedule world motion gen heuristics io render milp workers search learn methods bench cli python"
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
for header in "$root"/include/headstart/*/*.hpp "$root"/src/*/*.hpp; do
  module=$(basename "$(dirname "$header")")
  mine=$(rank "$module")
  for used in $(sed -n 's@^#include "headstart/\([a-z_]*\)/.*@\1@p' "$header" | sort -u); do
    if [ "$(rank "$used")" -gt "$mine" ]; then
      echo "check-layers: ${header#"$root"/} ($module) includes headstart/$used/ (a higher floor)"
      status=1
    fi
  done
done
[ $status -eq 0 ] && echo "check-layers: every header includes only its floor and those below"
exit $status
