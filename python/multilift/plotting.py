"""The CLI's figures and replay page of a Result or a run folder (matplotlib, headless)."""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import warnings

from . import runio
from .result import Result


def plot(result, out_dir=None, at=None, replay=True):
    """The CLI's figures (snapshot, load_position, errors, forces; PNG and SVG) and
    replay page of a Result or a run folder; returns the written paths, the replay page
    last.

    For a run folder they go to out_dir or RUN_DIR/figures, and the page to
    RUN_DIR/replay.html, as `multilift plot`. For a Result both go to out_dir or, when not
    given, to a new temporary folder (the run is written to a temporary run folder first,
    then removed). `at`: time of the 3D snapshot [s] (default: the end). Needs
    python3-matplotlib. The page needs the replay template (installed with the package,
    or built into build/viewer/); without it a warning says so and only the figures are
    written. replay=False: figures only.
    """
    if at is not None:  # as the command line's --at (a later time is warned of there)
        try:
            at = float(at)
        except (TypeError, ValueError):
            raise TypeError(f"plot: at is a time [s], got {at!r}") from None
        if not (math.isfinite(at) and at >= 0.0):
            raise ValueError(f"plot: at must be a finite time >= 0 s, got {at!r}")
    from .figures import make_figures  # matplotlib, headless (Agg)

    if isinstance(result, Result):
        if out_dir is None:
            out_dir = tempfile.mkdtemp(prefix=f"multilift-{result.name}-figures-")
        out_dir = os.fspath(out_dir)
        page = os.path.join(out_dir, "replay.html")
        if result.run_dir and os.path.exists(os.path.join(result.run_dir, runio.TRAJECTORY)):
            return make_figures(result.run_dir, out_dir=out_dir, at=at) + _replay(
                result.run_dir, page, replay)
        tmp = tempfile.mkdtemp(prefix="multilift-run-")
        try:
            # The folder is named after the run, as the CLI's results/<name>/.
            run_dir = result.save(os.path.join(tmp, result.name))
            return make_figures(run_dir, out_dir=out_dir, at=at) + _replay(run_dir, page, replay)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    run_dir = os.fspath(result)
    return make_figures(run_dir, out_dir=None if out_dir is None else os.fspath(out_dir),
                        at=at) + _replay(run_dir, None, replay)


def _replay(run_dir, out, wanted):
    """[the replay page written from run_dir to out (None: RUN_DIR/replay.html)], or []."""
    if not wanted:
        return []
    from .replay import write_replay
    from .report import default_template

    template = default_template()
    if not os.path.isfile(template):
        warnings.warn(f"multilift.plot: no replay page: the replay template {template} is "
                      "missing (install the package with `pip install .` where node is "
                      "installed, or build it: viewer/build.sh build/viewer/"
                      "replay-template.html)", RuntimeWarning, stacklevel=3)
        return []
    return [write_replay(run_dir, template, out=out)]
