#!/bin/sh
# Runs the README's first example as written ("## A first example": its shell block, then its
# Python block) in a scratch folder, with the built program for build/headstart; exit 1 on the
# first command that fails. The quick-preset bench line is left out: it takes minutes, and
# `make demo` and the Bench tests run that path.
#   scripts/readme-examples.sh HEADSTART_BINARY [PYTHONPATH [PYTHON]]
# PYTHONPATH "-" runs the Python block with the package PYTHON has installed (default PYTHON:
# /usr/bin/python3).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$1
pythonpath=${2:-}
interpreter=${3:-/usr/bin/python3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# The quick start above the prose (its first sh block), `make` lines left out: they are the
# suite's own set-up.
quick=$(sed -n '1,/^## /p' "$root/README.md" | sed -n '/^```sh$/,/^```$/p' | sed '1d;$d')
[ -n "$quick" ] || { echo "readme-examples: no quick start (an sh block before the first section)" >&2; exit 1; }
printf '%s\n' "$quick" | while IFS= read -r line; do
  case "$line" in make*) continue ;; esac
  cmd=$(printf '%s' "$line" | sed "s#^build/headstart#$bin#; s/ *\# .*$//")
  echo "readme-examples: $cmd"
  sh -c "$cmd" > /dev/null || { echo "readme-examples: failed: $line" >&2; exit 1; }
done
section=$(sed -n '/^## A first example/,/^## /p' "$root/README.md")
shell=$(printf '%s\n' "$section" | sed -n '/^```sh$/,/^```$/p' | sed '1d;$d')
[ -n "$shell" ] || { echo "readme-examples: no shell block under '## A first example'" >&2; exit 1; }
printf '%s\n' "$shell" | while IFS= read -r line; do
  case "$line" in *"bench --preset"*) continue ;; esac
  cmd=$(printf '%s' "$line" | sed "s#^build/headstart#$bin#; s/ *\# .*$//")
  echo "readme-examples: $cmd"
  sh -c "$cmd" > /dev/null || { echo "readme-examples: failed: $line" >&2; exit 1; }
done
[ -z "$pythonpath" ] && exit 0
python=$(printf '%s\n' "$section" | sed -n '/^```python$/,/^```$/p' | sed '1d;$d')
[ -n "$python" ] || { echo "readme-examples: no Python block under '## A first example'" >&2; exit 1; }
printf '%s\n' "$python" > example.py
echo "readme-examples: $interpreter example.py"
if [ "$pythonpath" = "-" ]; then
  env -u PYTHONPATH "$interpreter" example.py
else
  PYTHONPATH=$pythonpath "$interpreter" example.py
fi
[ -s itinerary.csv ] || { echo "readme-examples: the Python example wrote no itinerary.csv" >&2; exit 1; }
