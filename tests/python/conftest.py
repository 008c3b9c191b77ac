"""What the Python tests share: the package from the source tree, the repository's paths,
the interpreter for child processes, and the skip of test modules that need the
compiled module.

pytest loads this file before the test modules of this folder (ctest runs each file on
its own, `python3 -m pytest tests/python/test_x.py`, and still picks it up), so
`import multilift` in a test module finds python/multilift without PYTHONPATH; the
compiled module comes from PYTHONPATH (ctest: build/python) or from build/python beside
the source tree (python/multilift/__init__.py).

    from conftest import REPO, PYTHON, python_env, require_core
    require_core()         # the module is skipped when multilift._multilift is missing
"""

import os
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PYTHON_SOURCE = os.path.join(REPO, "python")
if PYTHON_SOURCE not in sys.path:
    sys.path.insert(0, PYTHON_SOURCE)

# Children run Debian's interpreter, which has numpy (the first python3 on PATH may not).
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable

NO_CORE = ("the compiled module multilift._multilift is not built "
           "(cmake --build build; PYTHONPATH=python:build/python)")


def python_env():
    """os.environ with python/ first on PYTHONPATH, for `python3 -m multilift...` children."""
    e = dict(os.environ)
    e["PYTHONPATH"] = PYTHON_SOURCE + (os.pathsep + e["PYTHONPATH"] if e.get("PYTHONPATH")
                                       else "")
    return e


def require_core():
    """Skip the calling test module when the compiled module is not built: call it at the
    top, before the module uses multilift (some do at import, to subclass its types)."""
    return pytest.importorskip("multilift._multilift", reason=NO_CORE)
