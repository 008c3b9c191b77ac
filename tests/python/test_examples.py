"""The examples in examples/python run (short versions, headless) and write their plots.

    PYTHONPATH=python:build/python /usr/bin/python3 -m pytest tests/python/test_examples.py
"""

import os
import subprocess

import pytest

from conftest import PYTHON, REPO, python_env, require_core

require_core()
pytest.importorskip("matplotlib")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run_example(name, out_dir):
    env = python_env()
    env["MPLBACKEND"] = "Agg"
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
