"""The examples in examples/python run (short versions, headless) and write their plots.

    PYTHONPATH=python:build/python /usr/bin/python3 -m pytest tests/python/test_examples.py
"""

import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "python"))
pytest.importorskip("multilift._multilift", reason="the compiled module multilift._multilift is not built")
pytest.importorskip("matplotlib")

PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run_example(name, out_dir):
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(REPO, "python")] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    r = subprocess.run([PYTHON, os.path.join(REPO, "examples", "python", name), "--quick",
                        "--out", str(out_dir)], env=env, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_gain_sweep(tmp_path):
    out = run_example("gain_sweep.py", tmp_path)
    assert (tmp_path / "gain_sweep.png").read_bytes().startswith(PNG_SIGNATURE)
    rows = (tmp_path / "gain_sweep.csv").read_text().splitlines()
    assert rows[0] == "k_q,settling_time,ok" and len(rows) == 4
    assert "k_q =  16.00: settling time" in out


def test_wind_gust(tmp_path):
    out = run_example("wind_gust.py", tmp_path)
    assert (tmp_path / "wind_gust.png").read_bytes().startswith(PNG_SIGNATURE)
    assert "largest change of |e_y| caused by the gust" in out
