"""The compiled module of `pip install .`, built with this repository's CMake project.

setuptools drives the build (pyproject.toml); the extension multilift._multilift is the
CMake target multilift_python, built for the interpreter running pip, and the replay
template (the CMake target viewer: node and npm) goes into the package beside it, so
that an installed package writes replay pages without the source tree. Environment:
MULTILIFT_CMAKE_ARGS (more -D options), MULTILIFT_JOBS (parallel jobs, default 2).
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def _version():
    text = (ROOT / "CMakeLists.txt").read_text(encoding="utf-8")
    return re.search(r"project\(multilift VERSION ([0-9.]+)", text).group(1)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        if shutil.which("cmake") is None:
            sys.exit("multilift: building the Python module needs cmake (apt-get install cmake, "
                     "or scripts/install-deps)")
        target = Path(self.get_ext_fullpath(ext.name)).resolve()
        build = Path(self.build_temp).resolve() / "cmake"
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     "-DMULTILIFT_BUILD_TESTS=OFF", "-DMULTILIFT_BUILD_BENCH=OFF",
                     f"-DMULTILIFT_PYTHON={sys.executable}"]
        configure += os.environ.get("MULTILIFT_CMAKE_ARGS", "").split()
        jobs = os.environ.get("MULTILIFT_JOBS", "2")
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "multilift_python",
                        "-j", jobs], check=True)
        built = sorted((build / "python" / "multilift").glob("_multilift*.so"))
        if not built:
            sys.exit(f"multilift: CMake built no Python module in {build}/python/multilift "
                     "(are python3-dev and pybind11-dev installed? scripts/install-deps)")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)
        template = build / "viewer" / "replay-template.html"
        if shutil.which("node"):
            subprocess.run(["cmake", "--build", str(build), "--target", "viewer"], check=True)
        if template.exists():
            shutil.copyfile(template, target.parent / "replay-template.html")
        else:
            print("multilift: warning: node was not found, so the package has no replay "
                  "template: multilift.plot writes figures but no replay page", file=sys.stderr)


# setuptools' own build folders inside CMake's (which also holds the CMake build of the
# module), never in the source tree.
PIP_BUILD = ROOT / "build" / "pip"
PIP_BUILD.mkdir(parents=True, exist_ok=True)

setup(
    version=_version(),
    ext_modules=[CMakeExtension("multilift._multilift")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": str(PIP_BUILD)}, "egg_info": {"egg_base": str(PIP_BUILD)}},
)
