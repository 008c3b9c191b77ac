"""The CLI's figures of a Result or a run folder (matplotlib, headless)."""

from __future__ import annotations

import os
import shutil
import tempfile

from . import runio
from .result import Result


def plot(result, out_dir=None, at=None):
    """The CLI's figures (snapshot, load_position, errors, forces; PNG and SVG) of a
    Result or a run folder; returns the written paths.

    For a run folder they go to out_dir or RUN_DIR/figures, as `multilift plot`. For a
    Result they go to out_dir or, when not given, to a new temporary folder (the run is
    written to a temporary run folder first, then removed). `at`: time of the 3D
    snapshot [s] (default: the end). Needs python3-matplotlib.
    """
    from .figures import make_figures  # matplotlib, headless (Agg)

    if isinstance(result, Result):
        if out_dir is None:
            out_dir = tempfile.mkdtemp(prefix=f"multilift-{result.name}-figures-")
        if result.run_dir and os.path.exists(os.path.join(result.run_dir, runio.TRAJECTORY)):
            return make_figures(result.run_dir, out_dir=os.fspath(out_dir), at=at)
        tmp = tempfile.mkdtemp(prefix="multilift-run-")
        try:
            # The folder is named after the run, as the CLI's results/<name>/.
            run_dir = result.save(os.path.join(tmp, result.name))
            return make_figures(run_dir, out_dir=os.fspath(out_dir), at=at)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    return make_figures(os.fspath(result), out_dir=None if out_dir is None else
                        os.fspath(out_dir), at=at)
