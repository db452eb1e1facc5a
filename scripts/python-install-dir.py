"""Prints the folder the Python package goes to for an install prefix (cmake --install).

The folder of this interpreter's own search path nearest under the prefix: its site
folders (site.getsitepackages(): /usr/local/lib/python3.11/dist-packages on Debian) and the
user's (site.getusersitepackages(): ~/.local/lib/python3.11/site-packages). A prefix the
interpreter does not search gets PREFIX/lib/pythonX.Y/site-packages, and a note on standard
error saying to put it on PYTHONPATH.
"""

import os
import site
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: python-install-dir.py PREFIX")
    prefix = os.path.realpath(os.path.expanduser(sys.argv[1]))
    candidates = list(site.getsitepackages())
    user = site.getusersitepackages()
    if user:
        candidates.append(user)
    # The folder nearest the prefix: /usr/lib/python3/dist-packages for /usr, not
    # /usr/local/lib/python3.11/dist-packages, which lies under /usr too.
    under = []
    for folder in candidates:
        real = os.path.realpath(folder)
        if real == prefix or real.startswith(prefix.rstrip(os.sep) + os.sep):
            under.append((len(os.path.relpath(real, prefix).split(os.sep)), folder))
    if under:
        print(min(under)[1])
        return
    version = "python%d.%d" % sys.version_info[:2]
    folder = os.path.join(prefix, "lib", version, "site-packages")
    sys.stderr.write(
        "headstart: %s does not search %s; the Python package goes to %s: put it on "
        "PYTHONPATH\n" % (sys.executable, prefix, folder))
    print(folder)


if __name__ == "__main__":
    main()
