"""Builds the Python package with the project's CMake build (pip install . runs it).

The compiled module comes from CMake's target headstart_python, in the folder named by
HEADSTART_BUILD_DIR (an existing build folder is reused: nothing is rebuilt that is up to date)
else build/ where `make` built the module for this interpreter, else build/pip (configured
here for this interpreter, without tests and benchmarks). The wheel
holds the pure-Python files, the module, the shipped models and HiGHS's worker with its npm
package where make deps installed it (python/headstart/__init__.py points the module at them).
HEADSTART_JOBS sets the build's parallel jobs (default: the number of cores).
"""

import os
import re
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = os.path.dirname(os.path.abspath(__file__))
SUFFIX = sysconfig.get_config_var("EXT_SUFFIX")


def cmake_build_dir():
    """HEADSTART_BUILD_DIR; else build/ where make has built the module for this Python (the
    README's set-up commands), so that nothing is built twice; else build/pip."""
    chosen = os.environ.get("HEADSTART_BUILD_DIR")
    if chosen:
        return os.path.abspath(chosen)
    made = os.path.join(ROOT, "build")
    if os.path.exists(os.path.join(made, "python", "headstart", "_headstart" + SUFFIX)):
        return made
    return os.path.join(ROOT, "build", "pip")


CMAKE_BUILD = cmake_build_dir()


def project_version():
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        match = re.search(r"project\(headstart\s+VERSION\s+([0-9.]+)", f.read())
    if not match:
        sys.exit("setup.py: no 'project(headstart VERSION ...)' in CMakeLists.txt")
    return match.group(1)


def terminal():
    """The user's terminal, where pip shows nothing of a build it runs (it captures the
    output and shows it only with -v); None without one (CI, a pipe)."""
    try:
        return open("/dev/tty", "w", encoding="utf-8")
    except OSError:
        return None


def run(command):
    """Runs a build step; its progress lines ("[ 42%] Building ...") also go to the terminal,
    so that `pip install .` shows the C++ build as it goes (minutes on 2 cores)."""
    print("setup.py: " + " ".join(command), flush=True)
    tty = terminal()
    if tty:
        print("headstart: " + " ".join(command[:3]) + " ...", file=tty, flush=True)
    with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, errors="replace") as proc:
        for line in proc.stdout:
            sys.stdout.write(line)
            if tty and (line.startswith("[") or "error" in line.lower()):
                print("headstart: " + line.rstrip(), file=tty, flush=True)
        code = proc.wait()
    if tty:
        tty.close()
    if code != 0:
        raise subprocess.CalledProcessError(code, command)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    """Builds headstart_python with CMake and copies the module where setuptools wants it."""

    def run(self):
        if shutil.which("cmake") is None:
            sys.exit("setup.py: cmake is not on PATH (Debian: apt-get install cmake, or make deps)")
        if not os.path.exists(os.path.join(CMAKE_BUILD, "CMakeCache.txt")):
            run(["cmake", "-S", ROOT, "-B", CMAKE_BUILD, "-DCMAKE_BUILD_TYPE=Release",
                 "-DHEADSTART_BUILD_TESTS=OFF", "-DHEADSTART_BUILD_BENCH=OFF",
                 "-DHEADSTART_PYTHON=ON", "-DPython3_EXECUTABLE=" + sys.executable])
        jobs = os.environ.get("HEADSTART_JOBS") or str(os.cpu_count() or 2)
        run(["cmake", "--build", CMAKE_BUILD, "--target", "headstart_python", "-j", jobs])
        built = os.path.join(CMAKE_BUILD, "python", "headstart")
        module = os.path.join(built, "_headstart" + SUFFIX)
        if not os.path.exists(module):
            found = [f for f in os.listdir(built) if f.startswith("_headstart.")] if os.path.isdir(built) else []
            sys.exit("setup.py: %s holds no _headstart%s for this interpreter (%s)%s: set "
                     "HEADSTART_BUILD_DIR to a folder configured with -DPython3_EXECUTABLE=%s, or "
                     "leave it unset" % (built, SUFFIX, sys.executable,
                                         (" but " + ", ".join(found)) if found else "",
                                         sys.executable))
        for ext in self.extensions:
            target = self.get_ext_fullpath(ext.name)
            os.makedirs(os.path.dirname(target), exist_ok=True)
            shutil.copyfile(module, target)
            shutil.copyfile(os.path.join(built, "_build_info.py"),
                            os.path.join(os.path.dirname(target), "_build_info.py"))


class BuildPy(build_py):
    """The pure-Python files, and the data the module looks up: models and the engines' workers."""

    def run(self):
        super().run()
        data = os.path.join(self.build_lib, "headstart", "data")
        models = os.path.join(data, "models")
        os.makedirs(models, exist_ok=True)
        for name in sorted(os.listdir(os.path.join(ROOT, "models"))):
            if name.endswith((".pt", ".json")):
                shutil.copyfile(os.path.join(ROOT, "models", name), os.path.join(models, name))
        # The engines' workers (built with the module) and the libraries they load, from
        # deps/engines (scripts/install-deps.sh); an engine the build left out is named.
        engines = os.path.join(data, "engines")
        shutil.rmtree(engines, ignore_errors=True)
        os.makedirs(engines, exist_ok=True)
        deps = os.path.join(ROOT, "deps", "engines")
        for worker, needs in (
                ("headstart-highs", [(os.path.join(deps, "highs", "lib", "libhighs.so"), "libhighs.so")]),
                ("headstart-cpsat", [(os.path.join(deps, "ortools", "ortools"), "ortools/ortools"),
                                     (os.path.join(deps, "ortools", "ortools.libs"), "ortools/ortools.libs")])):
            built = os.path.join(CMAKE_BUILD, "engines", worker)
            if not os.path.exists(built) or not all(os.path.exists(n) for n, _ in needs):
                print("setup.py: %s is not built (make deps fetches its engine, deps/engines.txt): "
                      "the package will lack it" % worker, flush=True)
                continue
            shutil.copy2(built, os.path.join(engines, worker))
            for source, target in needs:
                target = os.path.join(engines, target)
                if os.path.isdir(source):
                    shutil.copytree(source, target)
                else:
                    shutil.copy2(source, target)


setuptools_dir = os.path.join(CMAKE_BUILD, "setuptools")
os.makedirs(setuptools_dir, exist_ok=True)
setup(
    version=project_version(),
    packages=["headstart"],
    package_dir={"": "python"},
    package_data={"headstart": ["*.pyi", "py.typed"]},
    ext_modules=[CMakeExtension("headstart._headstart")],
    cmdclass={"build_ext": CMakeBuild, "build_py": BuildPy},
    options={"build": {"build_base": setuptools_dir}, "egg_info": {"egg_base": setuptools_dir}},
    zip_safe=False,
)
