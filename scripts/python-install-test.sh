#!/bin/sh
# The Python package installed three ways, each into a scratch place, then used from there
# with no PYTHONPATH (the CTest python-install):
#  1. pip install --no-build-isolation . into a venv made with --system-site-packages (Debian's
#     numpy and setuptools; offline: --no-index), then the README's first example as written
#     with that venv's python;
#  2. pip install --user (PYTHONUSERBASE a scratch folder; Debian's pip needs
#     --break-system-packages for --user, PEP 668), imported by /usr/bin/python3;
#  3. cmake --install BUILD --prefix P with P the user base: the package lands where
#     /usr/bin/python3 looks, and finds the models installed in P/share/headstart;
# and a venv without system packages, which has no numpy, gets an error naming numpy and the
# interpreter. The CMake build in BUILD is reused (HEADSTART_BUILD_DIR): nothing is rebuilt.
#   scripts/python-install-test.sh BUILD_DIR HEADSTART_BINARY
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
bin=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "python-install-test: $*" >&2; exit 1; }

echo "python-install-test: 1. pip install into a venv"
/usr/bin/python3 -m venv --system-site-packages "$work/venv"
(cd "$root" && HEADSTART_BUILD_DIR=$build "$work/venv/bin/python" -m pip install -q \
  --no-build-isolation --no-index --disable-pip-version-check .) || fail "pip install into a venv failed"
where=$(cd "$work" && env -u PYTHONPATH "$work/venv/bin/python" -c 'import headstart; print(headstart.__file__)')
case "$where" in "$work/venv/"*) ;; *) fail "the venv imported headstart from $where" ;; esac
sh "$root/scripts/readme-examples.sh" "$bin" - "$work/venv/bin/python" || fail "the README's example failed in the venv"

echo "python-install-test: 2. pip install --user"
(cd "$root" && PYTHONUSERBASE=$work/user HEADSTART_BUILD_DIR=$build /usr/bin/python3 -m pip install -q \
  --user --break-system-packages --no-build-isolation --no-index --disable-pip-version-check .) \
  || fail "pip install --user failed"
where=$(cd "$work" && env -u PYTHONPATH PYTHONUSERBASE=$work/user /usr/bin/python3 -c 'import headstart; print(headstart.__file__)')
case "$where" in "$work/user/"*) ;; *) fail "--user: imported headstart from $where" ;; esac

echo "python-install-test: 3. cmake --install into the user base"
PYTHONUSERBASE=$work/prefix cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" 2>&1 \
  || { cat "$work/install.log"; fail "cmake --install failed"; }
! grep -q "does not search" "$work/install.log" || { cat "$work/install.log"; fail "cmake --install chose a folder python3 does not search"; }
out=$(cd "$work" && env -u PYTHONPATH -u HEADSTART_MODELS PYTHONUSERBASE=$work/prefix /usr/bin/python3 -c '
import os, headstart as hs
inst = hs.generate(agents=3, tasks=6, seed=4)
r = hs.solve(inst, method="bcrl")
print(hs.__file__, os.environ["HEADSTART_MODELS"], r.feasible)')
case "$out" in
  "$work/prefix/lib/"*"/headstart/__init__.py $work/prefix/share/headstart/models True") ;;
  *) fail "cmake --install: $out" ;;
esac

echo "python-install-test: 4. an interpreter without numpy"
/usr/bin/python3 -m venv "$work/bare"
site=$(dirname "$(dirname "$where")")
if (cd "$work" && PYTHONPATH=$site "$work/bare/bin/python" -c 'import headstart' 2> "$work/err"); then
  fail "a venv without numpy imported headstart without complaint"
fi
grep -q "headstart needs numpy, which this interpreter ($work/bare/bin/python) cannot import" "$work/err" \
  || { cat "$work/err"; fail "no error naming numpy and the interpreter"; }
echo "python-install-test: passed"
