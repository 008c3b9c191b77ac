"""`pip install .` as docs/python.md gives it, with Debian's build tools and no network:
the package installed into a folder of its own, then used from a fresh interpreter that
sees nothing of the source or build tree. MULTILIFT_SOURCE_DIR: the repository;
MULTILIFT_BIN: the C++ command line, for comparison."""

import os
import shutil
import subprocess
import sys

import pytest

SOURCE = os.environ.get("MULTILIFT_SOURCE_DIR",
                        os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
CLI = os.environ.get("MULTILIFT_BIN")
SCENARIO = os.path.join(SOURCE, "scenarios", "paper-relative-n4.yaml")


def _clean_env(target):
    """Only the installed folder on the path: no MULTILIFT_* variable, no PYTHONPATH of
    the tree."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("MULTILIFT_") and k not in ("PYTHONPATH", "LD_PRELOAD")}
    env["PYTHONPATH"] = str(target)
    env["MPLBACKEND"] = "Agg"
    return env


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    target = tmp_path_factory.mktemp("site")
    env = dict(os.environ, PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    env.pop("PYTHONPATH", None)
    done = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation",
                           "--no-deps", "--target", str(target), SOURCE],
                          env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return target


def _python(installed, cwd, *args, code=None):
    argv = [sys.executable] + (["-c", code] if code else list(args))
    return subprocess.run(argv, cwd=cwd, env=_clean_env(installed), capture_output=True, text=True)


def test_the_installed_package_holds_the_module_and_the_replay_template(installed):
    package = installed / "multilift"
    assert list(package.glob("_multilift*.so")), os.listdir(package)
    assert (package / "replay-template.html").is_file()
    assert (package / "__main__.py").is_file()


def test_a_fresh_interpreter_runs_and_plots_from_the_installed_package(installed, tmp_path):
    pytest.importorskip("matplotlib")
    shutil.copy(SCENARIO, tmp_path)
    code = """
import os, multilift
assert multilift.__file__.startswith(os.environ["PYTHONPATH"]), multilift.__file__
r = multilift.run("paper-relative-n4.yaml")
assert r.ok and r.summary["figures"]["final_e_y"] < 1e-9, r.summary["figures"]["final_e_y"]
paths = multilift.plot(r, "figures")
assert paths[-1].endswith("replay.html") and os.path.getsize(paths[-1]) > 100000, paths
print(multilift.__file__)
"""
    done = _python(installed, tmp_path, code=code)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(installed / "multilift" / "__init__.py")


@pytest.mark.skipif(not CLI, reason="MULTILIFT_BIN (the C++ command line) not given")
def test_python_m_multilift_run_is_the_command_line(installed, tmp_path):
    pytest.importorskip("matplotlib")
    sets = ["--set", "duration=2"]
    py = _python(installed, tmp_path, "-m", "multilift", "run", SCENARIO, "-o", "py", *sets)
    cli = subprocess.run([CLI, "run", SCENARIO, "-o", "cli", *sets], cwd=tmp_path,
                         capture_output=True, text=True)
    assert py.returncode == cli.returncode == 0, py.stderr
    assert py.stdout == "py\n"
    assert (tmp_path / "py" / "trajectory.csv").read_bytes() == \
        (tmp_path / "cli" / "trajectory.csv").read_bytes()
    for name in ("summary.json", "replay.html", "figures/errors.svg"):
        assert (tmp_path / "py" / name).is_file(), name
    # The warnings and the report lines are the command line's, the folder names aside.
    assert py.stderr.replace("/py/", "/cli/") == cli.stderr

    bad = ["--set", "vehicles.9.mass=1"]
    py = _python(installed, tmp_path, "-m", "multilift", "run", SCENARIO, *bad)
    cli = subprocess.run([CLI, "run", SCENARIO, *bad], cwd=tmp_path, capture_output=True,
                         text=True)
    assert py.returncode == cli.returncode == 2
    assert py.stderr == cli.stderr and "vehicles.9" in py.stderr
    assert not (tmp_path / "results").exists()  # nothing written on bad input

    py = _python(installed, tmp_path, "-m", "multilift", "validate", SCENARIO)
    cli = subprocess.run([CLI, "validate", SCENARIO], capture_output=True, text=True)
    assert py.returncode == cli.returncode == 0
    assert py.stdout == cli.stdout
