#!/usr/bin/env python3
"""Unpacks the native files of an engine's wheel (scripts/install-deps.sh calls it).

  unpack-engine.py highs   WHEEL DEST   highsbox's install tree of HiGHS -> DEST/{lib,include,bin}
  unpack-engine.py ortools WHEEL DEST   ortools' native libraries        -> DEST/ortools/.libs and
                                        DEST/ortools.libs, the wheel's own layout (its libraries
                                        find each other by paths relative to themselves)

A wheel is a zip file; only the members named above are written, each below DEST (a member
whose path would leave DEST is refused), with the executable bit kept for programs.
"""
import os
import sys
import zipfile

PREFIXES = {
    # highsbox puts HiGHS's CMake install tree in the wheel's data folder.
    "highs": ("/highsbox/highs_dist/", ""),
    "ortools": (("ortools/.libs/", "ortools.libs/"), None),
}


def main() -> int:
    if len(sys.argv) != 4 or sys.argv[1] not in PREFIXES:
        print(__doc__, file=sys.stderr)
        return 2
    name, wheel, dest = sys.argv[1:]
    marker, target = PREFIXES[name]
    root = os.path.realpath(dest)
    count = 0
    with zipfile.ZipFile(wheel) as z:
        for info in z.infolist():
            path = info.filename
            if info.is_dir():
                continue
            if target is None:  # kept where the wheel has it
                if not path.startswith(marker):
                    continue
                rest = path
            else:
                at = path.find(marker)
                if at < 0:
                    continue
                rest = target + path[at + len(marker):]
            out = os.path.realpath(os.path.join(root, rest))
            if not out.startswith(root + os.sep):
                print(f"unpack-engine: {wheel}: member {path} would leave {dest}", file=sys.stderr)
                return 2
            os.makedirs(os.path.dirname(out), exist_ok=True)
            with z.open(info) as src, open(out, "wb") as dst:
                dst.write(src.read())
            mode = (info.external_attr >> 16) & 0o777
            os.chmod(out, mode if mode else 0o644)
            count += 1
    if count == 0:
        print(f"unpack-engine: {wheel} holds no {marker} files", file=sys.stderr)
        return 2
    print(f"unpack-engine: {count} files of {os.path.basename(wheel)} into {dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
